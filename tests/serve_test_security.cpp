// `icutter serve` attacked as a hostile web page, a DNS-rebinding page or a greedy client
// would, over real HTTP on loopback: one test per rule of guard.h, http.h and
// serve_limits.h. After every refusal the session (revision, parts, labels, pending cut)
// and the state folder are checked unchanged.
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "document.h"
#include "http.h"
#include "icutter/io.h"
#include "serve_support.h"
#include "server.h"
#include "support/http_client.h"
#include "support/test_support.h"

namespace icutter::serve {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace test_support;
using test::Headers;
using test::HttpAnswer;
using test::HttpConnection;
using test::request_bytes;

// Every file under `dir` with its size: what a refusal must not change on disk.
std::string listing(const fs::path& dir) {
  std::string out;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file()) out += e.path().string() + " " + std::to_string(e.file_size()) + "\n";
  return out;
}

std::string error_status(const HttpAnswer& a) {
  try {
    return json::parse(a.body)["error"]["status"];
  } catch (const std::exception&) {
    return "not a JSON error: " + a.body.substr(0, 100);
  }
}

// A server on the demo shape behind the HTTP front, on an ephemeral loopback port.
struct Served {
  explicit Served(const std::string& name, const std::function<void(ServeOptions&)>& tweak = {},
                  HttpOptions http_options = {})
      : dir(test::temp_dir(name)) {
    ServeOptions options;
    options.state_dir = dir.string();
    options.demo_resolution = kResolution;
    if (tweak) tweak(options);
    server = std::make_unique<Server>(options);
    server->open_demo();
    http = std::make_unique<HttpServer>(*server, http_options);
    port = http->bind("127.0.0.1", 0);
    EXPECT_GT(port, 0);
    loop = std::thread([this] { http->listen(); });
  }
  ~Served() {
    http->stop();
    loop.join();
  }

  // The answer to `bytes`, also when the server answered (and closed) before taking all of them.
  HttpAnswer send(const std::string& bytes) {
    HttpConnection c(port);
    c.send(bytes);
    return c.read(std::chrono::seconds(30)).value_or(HttpAnswer{});
  }
  HttpAnswer ask(const std::string& method, const std::string& target, const Headers& headers = {},
                 const std::string& body = "") {
    return send(request_bytes(method, target, port, headers, body));
  }
  std::string origin() const { return "http://127.0.0.1:" + std::to_string(port); }
  // As the page asks: same origin, JSON.
  HttpAnswer page_post(const std::string& path, const std::string& body = "{}") {
    return ask("POST", path,
               {{"Content-Type", "application/json"}, {"Origin", origin()}, {"Sec-Fetch-Site", "same-origin"}}, body);
  }
  // What a refusal must leave as it was.
  std::string fingerprint() {
    const HttpAnswer state = ask("GET", "/api/state");
    EXPECT_EQ(state.status, 200) << state.body;
    const json s = json::parse(state.body)["state"];
    return s["revision"].dump() + s["mesh"].dump() + s["parts"].dump() + s["pending"].dump() +
           std::to_string(std::hash<std::string>()(ask("GET", "/api/labels.bin").body)) + "\n" + listing(dir);
  }

  fs::path dir;
  std::unique_ptr<Server> server;
  std::unique_ptr<HttpServer> http;
  std::thread loop;
  int port = 0;
};

// Two cuts accepted and a third pending: work a refusal must not touch.
void make_work(Served& s) {
  ASSERT_EQ(s.page_post("/api/cut", demo_cut(0).dump()).status, 200);
  ASSERT_EQ(s.page_post("/api/accept", R"({"name": "ear"})").status, 200);
  ASSERT_EQ(s.page_post("/api/cut", demo_cut(1).dump()).status, 200);
  ASSERT_EQ(s.page_post("/api/accept").status, 200);
  ASSERT_EQ(s.page_post("/api/cut", demo_cut(2).dump()).status, 200);
}

// Every route that changes something, with a body it would take.
std::vector<std::pair<std::string, std::string>> writes() {
  return {{"/api/cut", demo_cut(3).dump()},
          {"/api/accept", "{}"},
          {"/api/discard", "{}"},
          {"/api/part", R"({"label": 1, "name": "x"})"},
          {"/api/delete", R"({"label": 1})"},
          {"/api/clear", "{}"},
          {"/api/undo", "{}"},
          {"/api/redo", "{}"},
          {"/api/session", R"({"version": 1, "cuts": []})"},
          {"/api/open?name=x.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"}};
}

TEST(ServeGuard, HostMustNameThisServer) {
  Served s("guard_host", [](ServeOptions& o) { o.access.hosts = {"icutter.test"}; });
  make_work(s);
  const std::string before = s.fingerprint();
  const std::string p = std::to_string(s.port);
  const std::string other = std::to_string(s.port == 65535 ? 1 : s.port + 1);
  // A rebinding page sends its own name; a request with no Host names nobody.
  for (const std::string& host :
       std::vector<std::string>{"evil.example:" + p, "evil.example", "127.0.0.1.evil.example:" + p,
                                "localhost:" + other, "127.0.0.1", "[::1]:" + other, "localhost:" + p + "x", ""}) {
    for (const std::string& target :
         std::vector<std::string>{"/", "/api/state", "/api/mesh.bin", "/api/export/session.json",
                                  "/api/export/part?label=0", "/api/nothing"}) {
      const HttpAnswer a = s.ask("GET", target, {{"Host", host}});
      EXPECT_EQ(a.status, 403) << host << " " << target;
      EXPECT_EQ(error_status(a), "HostNotAllowed");
      EXPECT_EQ(a.body.find("\"state\""), std::string::npos);  // nothing of the session
    }
    for (const auto& [target, body] : writes()) {
      const HttpAnswer a =
          s.ask("POST", target, {{"Host", host}, {"Content-Type", "application/json"}, {"Origin", s.origin()}}, body);
      EXPECT_EQ(a.status, 403) << host << " " << target;
    }
  }
  EXPECT_EQ(s.fingerprint(), before);
  for (const std::string& host :
       std::vector<std::string>{"127.0.0.1:" + p, "localhost:" + p, "LocalHost.:" + p, "[::1]:" + p, "127.1.2.3:" + p,
                                "icutter.test:" + p, "ICUTTER.test:" + p})
    EXPECT_EQ(s.ask("GET", "/api/state", {{"Host", host}}).status, 200) << host;
  EXPECT_EQ(s.ask("GET", "/api/state", {{"Host", "other.test:" + p}}).status, 403);
}

TEST(ServeGuard, WritesMustComeFromThisOriginWithAJsonType) {
  Served s("guard_origin");
  make_work(s);
  const std::string before = s.fingerprint();
  const std::string other_port = "http://127.0.0.1:" + std::to_string(s.port == 65535 ? 1 : s.port + 1);
  for (const auto& [target, body] : writes()) {
    const bool upload = target.rfind("/api/open", 0) == 0;
    const std::string type = upload ? "application/octet-stream" : "application/json";
    struct Attack {
      Headers headers;
      int status;
      const char* code;
    };
    const std::vector<Attack> attacks = {
        // What a form or a "simple" fetch of another page can send without a preflight.
        {{{"Content-Type", "text/plain"}, {"Origin", "http://evil.example"}}, 403, "CrossSiteRequest"},
        {{{"Content-Type", "text/plain"}}, 415, "UnsupportedMediaType"},
        {{{"Content-Type", "text/plain;charset=UTF-8"}}, 415, "UnsupportedMediaType"},
        {{{"Content-Type", "application/x-www-form-urlencoded"}}, 415, "UnsupportedMediaType"},
        {{{"Content-Type", "multipart/form-data; boundary=x"}}, 415, "UnsupportedMediaType"},
        {{}, 415, "UnsupportedMediaType"},
        {{{"Content-Type", upload ? "application/json" : "application/octet-stream"}}, 415, "UnsupportedMediaType"},
        // The right type, from elsewhere.
        {{{"Content-Type", type}, {"Origin", "http://evil.example"}}, 403, "CrossSiteRequest"},
        {{{"Content-Type", type}, {"Origin", "null"}}, 403, "CrossSiteRequest"},
        {{{"Content-Type", type}, {"Origin", other_port}}, 403, "CrossSiteRequest"},
        {{{"Content-Type", type}, {"Origin", "https://127.0.0.1:" + std::to_string(s.port)}}, 403, "CrossSiteRequest"},
        {{{"Content-Type", type}, {"Sec-Fetch-Site", "cross-site"}}, 403, "CrossSiteRequest"},
        {{{"Content-Type", type}, {"Sec-Fetch-Site", "same-site"}}, 403, "CrossSiteRequest"},
        {{{"Content-Type", type}, {"Origin", s.origin()}, {"Sec-Fetch-Site", "cross-site"}}, 403, "CrossSiteRequest"},
    };
    for (const Attack& attack : attacks) {
      const HttpAnswer a = s.ask("POST", target, attack.headers, body);
      EXPECT_EQ(a.status, attack.status) << target << " " << json(attack.headers).dump();
      EXPECT_EQ(error_status(a), attack.code) << target;
      EXPECT_TRUE(a.header("access-control-allow-origin").empty());
    }
    // A CORS preflight is refused and grants nothing.
    const HttpAnswer preflight = s.ask("OPTIONS", target,
                                       {{"Origin", "http://evil.example"},
                                        {"Access-Control-Request-Method", "POST"},
                                        {"Access-Control-Request-Headers", "content-type"}});
    EXPECT_EQ(preflight.status, 403) << target;  // the guard: another origin
    EXPECT_TRUE(preflight.header("access-control-allow-origin").empty());
    EXPECT_TRUE(preflight.header("access-control-allow-headers").empty());
  }
  EXPECT_EQ(s.fingerprint(), before);
  // The page (same origin) and a script (JSON, no Origin) still write.
  EXPECT_EQ(s.page_post("/api/discard").status, 200);
  EXPECT_EQ(s.ask("POST", "/api/undo", {{"Content-Type", "application/json; charset=utf-8"}}, "{}").status, 200);
  EXPECT_NE(s.fingerprint(), before);
}

TEST(ServeGuard, ACrossSiteClearAndOpenLoseNoWork) {
  const fs::path dir = test::temp_dir("guard_lose_nothing");
  auto tweak = [&](ServeOptions& o) { o.state_dir = dir.string(); };
  {
    Served s("guard_lose_nothing_run", tweak);
    make_work(s);
    ASSERT_EQ(s.page_post("/api/accept").status, 200);
    // What the issue measured: a hostile page's clear, then its open of another mesh.
    for (const Headers& h : {Headers{{"Content-Type", "text/plain"}, {"Origin", "http://evil.example"}},
                             Headers{{"Content-Type", "text/plain"}},
                             Headers{{"Content-Type", "application/json"}, {"Sec-Fetch-Site", "cross-site"}}}) {
      EXPECT_NE(s.ask("POST", "/api/clear", h, "{}").status, 200);
      EXPECT_NE(s.ask("POST", "/api/open?name=x.obj", h, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").status, 200);
    }
  }
  Server again([&] {
    ServeOptions o;
    o.state_dir = dir.string();
    o.demo_resolution = kResolution;
    return o;
  }());
  EXPECT_NE(again.open_demo().find("resumed 3 cuts"), std::string::npos);
}

TEST(ServeGuard, BeyondLoopbackEveryRouteNeedsTheToken) {
  const std::string token = "0123456789abcdef0123456789abcdef";
  Served s("guard_token", [&](ServeOptions& o) { o.access.token = token; });
  const std::string cookie = "icutter_token_" + std::to_string(s.port);
  const Headers page_json = {{"Content-Type", "application/json"}, {"Origin", s.origin()}};
  for (const std::string& target :
       std::vector<std::string>{"/", "/app/main.js", "/api/state", "/api/mesh.bin", "/api/export/session.json",
                                "/api/state?token=" + token, "/?token=wrong"}) {
    const HttpAnswer a = s.ask("GET", target);
    EXPECT_EQ(a.status, 401) << target;
    EXPECT_EQ(error_status(a), "Unauthorized");
  }
  EXPECT_EQ(s.ask("POST", "/api/clear", page_json, "{}").status, 401);
  for (const std::string& wrong :
       std::vector<std::string>{"Bearer wrong", "Bearer " + token + "x", "Basic " + token, "Bearer"})
    EXPECT_EQ(s.ask("GET", "/api/state", {{"Authorization", wrong}}).status, 401) << wrong;
  EXPECT_EQ(s.ask("GET", "/api/state", {{"Cookie", cookie + "=wrong"}}).status, 401);
  EXPECT_EQ(s.ask("GET", "/api/state", {{"Cookie", "icutter_token_1=" + token}}).status, 401);  // another port's

  // A script: the bearer token.
  EXPECT_EQ(s.ask("GET", "/api/state", {{"Authorization", "Bearer " + token}}).status, 200);
  Headers script = page_json;
  script["Authorization"] = "bearer " + token;
  EXPECT_EQ(s.ask("POST", "/api/cut", script, demo_cut(0).dump()).status, 200);
  // The page: the printed address sets the cookie and leaves the token out of the address bar.
  const HttpAnswer opened = s.ask("GET", "/?token=" + token);
  EXPECT_EQ(opened.status, 303);
  EXPECT_EQ(opened.header("location"), "/");
  const std::string set_cookie = opened.header("set-cookie");
  EXPECT_EQ(set_cookie.rfind(cookie + "=" + token + ";", 0), 0u) << set_cookie;
  EXPECT_NE(set_cookie.find("HttpOnly"), std::string::npos);
  EXPECT_NE(set_cookie.find("SameSite=Strict"), std::string::npos);
  const Headers with_cookie = {{"Cookie", "other=1; " + cookie + "=" + token}};
  EXPECT_EQ(s.ask("GET", "/", with_cookie).status, 200);
  Headers page_write = page_json;
  page_write["Cookie"] = cookie + "=" + token;
  EXPECT_EQ(s.ask("POST", "/api/accept", page_write, "{}").status, 200);
  // The token does not let another origin write.
  page_write["Origin"] = "http://evil.example";
  EXPECT_EQ(s.ask("POST", "/api/clear", page_write, "{}").status, 403);
}

TEST(ServeLimits, BodiesAreBoundedAsTheyAreRead) {
  Served s("limits_bodies", [](ServeOptions& o) {
    o.limits.max_json_bytes = 64 << 10;
    o.limits.max_upload_bytes = 1 << 20;
  });
  make_work(s);
  const std::string before = s.fingerprint();
  const Headers json_type = {{"Content-Type", "application/json"}};
  // A chunked body counts as it arrives: 200 KiB in 8 KiB chunks against a 64 KiB limit.
  {
    HttpConnection c(s.port);
    std::string head = request_bytes("POST", "/api/session", s.port,
                                     {{"Content-Type", "application/json"}, {"Transfer-Encoding", "chunked"}});
    ASSERT_TRUE(c.send(head));
    const std::string chunk = "2000\r\n" + std::string(0x2000, ' ') + "\r\n";
    for (int k = 0; k < 25 && c.send(chunk); ++k) {
    }
    c.send("0\r\n\r\n");
    const std::optional<HttpAnswer> a = c.read(std::chrono::seconds(10));
    ASSERT_TRUE(a);
    EXPECT_EQ(a->status, 413);
    EXPECT_EQ(error_status(*a), "TooLarge");
  }
  // A chunked body within the limit is read as any other.
  {
    const std::string body = R"({"label": 1, "name": "chunked"})";
    char size[16];
    std::snprintf(size, sizeof size, "%zx", body.size());
    const HttpAnswer a =
        s.send(request_bytes("POST", "/api/part", s.port,
                             {{"Content-Type", "application/json"}, {"Transfer-Encoding", "chunked"}}) +
               size + "\r\n" + body + "\r\n0\r\n\r\n");
    EXPECT_EQ(a.status, 200) << a.body;
    EXPECT_EQ(s.page_post("/api/undo").status, 200);
  }
  // A declared length over the limit is refused before a byte of it is read.
  {
    HttpConnection c(s.port);
    const auto start = std::chrono::steady_clock::now();
    ASSERT_TRUE(c.send(request_bytes("POST", "/api/session", s.port,
                                     {{"Content-Type", "application/json"}, {"Content-Length", "1000000000000"}})));
    const std::optional<HttpAnswer> a = c.read(std::chrono::seconds(10));
    ASSERT_TRUE(a);
    EXPECT_EQ(a->status, 413);
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  }
  // Compressed bodies, or any coding but chunked: refused before decompressing anything.
  EXPECT_EQ(
      s.ask("POST", "/api/clear", {{"Content-Type", "application/json"}, {"Content-Encoding", "gzip"}}, "{}").status,
      415);
  EXPECT_EQ(
      s.ask("POST", "/api/clear", {{"Content-Type", "application/json"}, {"Content-Encoding", "br"}}, "{}").status,
      415);
  EXPECT_EQ(s.send(request_bytes("POST", "/api/clear", s.port,
                                 {{"Content-Type", "application/json"}, {"Transfer-Encoding", "gzip, chunked"}}) +
                   "2\r\n{}\r\n0\r\n\r\n")
                .status,
            415);
  // The JSON limit is not the upload limit: 100 KiB of JSON is too much, of mesh it is not.
  EXPECT_EQ(s.ask("POST", "/api/session", json_type, std::string(100 << 10, ' ')).status, 413);
  std::string obj = "# " + std::string(100 << 10, 'x') + "\n";
  obj += mesh_file_bytes("obj", demo().mesh.V, demo().mesh.F);
  EXPECT_EQ(s.ask("POST", "/api/open?name=big.obj", {{"Content-Type", "application/octet-stream"}}, obj).status, 200);
  EXPECT_EQ(
      s.ask("POST", "/api/open?name=big.obj", {{"Content-Type", "application/octet-stream"}}, std::string(2 << 20, 'v'))
          .status,
      413);
  // Headers over 32 KiB.
  EXPECT_EQ(s.ask("GET", "/api/state", {{"X-Padding", std::string(40 << 10, 'p')}}).status, 431);
  EXPECT_NE(s.fingerprint(), before);  // the good upload replaced the demo
}

int points_of(const json& cut) {
  int n = 0;
  for (const json& stroke : cut["strokes"]) n += static_cast<int>(stroke.size());
  return n;
}

TEST(ServeLimits, StrokesCutsAndSessionsAreCapped) {
  const fs::path dir = test::temp_dir("limits_strokes");
  int longest = 0;
  for (const CutSpec& spec : demo().cuts.cuts)
    for (const Stroke& stroke : spec.strokes) longest = std::max(longest, static_cast<int>(stroke.size()));
  ServeOptions options;
  options.state_dir = dir.string();
  options.demo_resolution = kResolution;
  options.limits.max_stroke_points = longest;
  options.limits.max_strokes_per_cut = 3;
  options.limits.max_document_points = points_of(demo_cut(0)) + points_of(demo_cut(1));  // two cuts
  Server server(options);
  server.open_demo();
  auto state = [&] { return server.handle(request("GET", "/api/state")).body + listing(dir); };
  const std::string before = state();
  json cut = demo_cut(0);
  const json stroke = cut["strokes"][0];
  // One stroke a point over the limit (the same path, points repeated).
  json dense = json::array();
  while (static_cast<int>(dense.size()) <= longest) dense.push_back(stroke[dense.size() % stroke.size()]);
  json too_long = cut;
  too_long["strokes"] = json::array({dense});
  Response r = server.handle(request("POST", "/api/cut", too_long.dump()));
  EXPECT_EQ(r.status, 413);
  EXPECT_NE(r.body.find("more than the limit of " + std::to_string(longest)), std::string::npos) << r.body;
  json too_many = cut;
  too_many["strokes"] = json::array({stroke, stroke, stroke, stroke});
  EXPECT_EQ(server.handle(request("POST", "/api/cut", too_many.dump())).status, 413);
  EXPECT_EQ(state(), before);
  // Two cuts fill the document; the third is refused and the two are kept.
  for (int c = 0; c < 2; ++c) {
    const Response made = server.handle(request("POST", "/api/cut", demo_cut(c).dump()));
    ASSERT_EQ(made.status, 200) << made.body;
    ASSERT_EQ(server.handle(request("POST", "/api/accept")).status, 200);
  }
  const std::string kept = state();
  r = server.handle(request("POST", "/api/cut", demo_cut(2).dump()));
  EXPECT_EQ(r.status, 413);
  EXPECT_EQ(json::parse(r.body)["error"]["status"], "TooLarge");
  // A session file past the document's points.
  EXPECT_EQ(server.handle(request("POST", "/api/session", cut_file_json(demo().cuts).dump())).status, 413);
  EXPECT_EQ(state(), kept);
}

TEST(ServeLimits, AMillionPointStrokeIsRefusedAtOnce) {
  ServeOptions options;
  options.demo_resolution = kResolution;
  Server server(options);
  server.open_demo();
  json cut = demo_cut(0);
  const json stroke = cut["strokes"][0];
  json dense = json::array();
  for (int k = 0; k < 1'000'000; ++k) dense.push_back(stroke[k % stroke.size()]);
  cut["strokes"] = json::array({dense});
  const auto start = std::chrono::steady_clock::now();
  const Response r = server.handle(request("POST", "/api/cut", cut.dump()));
  EXPECT_EQ(r.status, 413) << r.body.substr(0, 200);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
  EXPECT_TRUE(json::parse(server.handle(request("GET", "/api/state")).body)["state"]["pending"].is_null());
}

// Cut c of the demo with every stroke point repeated `times` times in place: the same cut,
// `times` as many bytes.
CutSpec heavy_cut(int c, int times) {
  CutSpec spec = demo().cuts.cuts.at(c);
  for (Stroke& stroke : spec.strokes) {
    Stroke dense;
    for (const Eigen::Vector2d& p : stroke)
      for (int k = 0; k < times; ++k) dense.push_back(p);
    stroke = dense;
  }
  return spec;
}

TEST(ServeLimits, UndoHistorySharesCutsAndIsBoundedInBytes) {
  Limits limits;
  limits.max_history_bytes = 2 << 20;
  limits.max_history_entries = 10'000;
  Document doc("demo", "demo", demo().mesh, {}, "", limits);
  const CutSpec first = heavy_cut(0, 400);  // tens of thousands of points
  std::uint64_t spec = 0;
  for (const Stroke& s : first.strokes) spec += s.size() * sizeof(Eigen::Vector2d);
  ASSERT_GT(spec, 100'000u);
  doc.set_pending(first);
  doc.accept(std::string("heavy"));
  const std::uint64_t after_accept = doc.history_bytes();
  // Renaming the part 200 times: each entry holds the cut by pointer, not a copy.
  for (int k = 0; k < 200; ++k) doc.set_part(1, "name " + std::to_string(k), std::nullopt);
  EXPECT_EQ(doc.history_entries(), 202u);
  EXPECT_LT(doc.history_bytes() - after_accept, 200u * 1024) << "each rename should add well under 1 KiB";
  EXPECT_LT(doc.history_bytes(), 2 * spec + 300u * 1024);
  // New heavy pending cuts, each its own bytes: the oldest entries go past the byte limit.
  for (int k = 0; k < 40; ++k) {
    doc.set_pending(heavy_cut(1 + k % 3, 400));
    EXPECT_LE(doc.history_bytes(), limits.max_history_bytes);
  }
  EXPECT_LT(doc.history_entries(), 242u);
  EXPECT_GT(doc.history_entries(), 3u);
  // What is kept still undoes.
  EXPECT_TRUE(doc.undo());
  EXPECT_TRUE(doc.redo());
}

TEST(ServeDisk, AFailedUploadLeavesNothing) {
  const fs::path dir = test::temp_dir("disk_failed_upload");
  ServeOptions options;
  options.state_dir = dir.string();
  options.demo_resolution = kResolution;
  Server server(options);
  server.open_demo();
  const std::string before = listing(dir);
  for (int k = 0; k < 200; ++k) {
    const std::string garbage = "OFF\n3 1 0\n0 0 0\n# " + std::to_string(k);
    const Response r = server.handle(request("POST", "/api/open", garbage, {{"name", "bad.off"}}));
    ASSERT_EQ(r.status, 400) << r.body;
  }
  EXPECT_EQ(listing(dir), before);
  EXPECT_FALSE(fs::exists(dir / "uploads") && !fs::is_empty(dir / "uploads"));
  const std::string obj = mesh_file_bytes("obj", demo().mesh.V, demo().mesh.F);
  ASSERT_EQ(server.handle(request("POST", "/api/open", obj, {{"name", "good.obj"}})).status, 200);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir / "uploads")) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(ServeDisk, UploadsAndAutosavesAreBoundedAndTheOpenOnesKept) {
  const fs::path dir = test::temp_dir("disk_bounded");
  const std::string obj = mesh_file_bytes("obj", demo().mesh.V, demo().mesh.F);
  ServeOptions options;
  options.state_dir = dir.string();
  options.demo_resolution = kResolution;
  options.limits.max_uploads_bytes = 3 * (obj.size() + 16);  // three uploads
  options.limits.max_autosaves = 2;
  options.limits.keep_recent = std::chrono::seconds(0);  // every file here is new
  Server server(options);
  server.open_demo();
  auto upload = [&](int k, bool cut) {
    const std::string body = "# upload " + std::to_string(k) + "\n" + obj;  // another file, another key
    ASSERT_EQ(server.handle(request("POST", "/api/open", body, {{"name", "m" + std::to_string(k) + ".obj"}})).status,
              200);
    if (cut) {
      ASSERT_EQ(server.handle(request("POST", "/api/cut", demo_cut(0).dump())).status, 200);
      ASSERT_EQ(server.handle(request("POST", "/api/accept")).status, 200);
    }
  };
  auto files = [&](const fs::path& folder, const std::string& ext) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(folder))
      if (e.path().extension() == ext) names.push_back(e.path().filename().string());
    return names;
  };
  upload(0, true);  // the oldest, with an autosave
  upload(1, false);
  upload(2, false);
  upload(3, false);  // four uploads: the oldest one no autosave refers to goes
  std::uintmax_t total = 0;
  for (const auto& e : fs::directory_iterator(dir / "uploads")) total += e.file_size();
  EXPECT_LE(total, options.limits.max_uploads_bytes);
  EXPECT_EQ(files(dir / "uploads", ".obj").size(), 3u);
  const json state = json::parse(server.handle(request("GET", "/api/state")).body)["state"];
  const std::string open_key = state["mesh"]["source"].get<std::string>().substr(7);
  EXPECT_TRUE(fs::exists(dir / "uploads" / (open_key + ".obj")));
  const std::string first_key = content_key("# upload 0\n" + obj);
  const std::string second_key = content_key("# upload 1\n" + obj);
  EXPECT_TRUE(fs::exists(dir / "uploads" / (first_key + ".obj"))) << "an upload with an autosave is kept longer";
  EXPECT_FALSE(fs::exists(dir / "uploads" / (second_key + ".obj")));
  // Autosaves: one per mesh with cuts; past two, the oldest goes, never the open one's.
  upload(4, true);
  upload(5, true);
  upload(6, true);
  upload(7, false);  // opening trims
  const std::vector<std::string> saves = files(dir, ".json");
  EXPECT_LE(saves.size(), 2u);
  for (const std::string& name : saves) EXPECT_EQ(name.find("m0-"), std::string::npos) << name;  // the oldest went
}

TEST(ServeNames, NamesAreUtf8AndCappedBeforeAnythingChanges) {
  Served s("names", [](ServeOptions& o) { o.limits.max_name_bytes = 200; });
  make_work(s);
  const std::string before = s.fingerprint();
  const Headers upload = {{"Content-Type", "application/octet-stream"}};
  const std::string mesh = mesh_file_bytes("obj", demo().mesh.V, demo().mesh.F);
  for (const char* name : {"%FF.obj", "%C0%AF.obj", "%ED%A0%80.obj", "caf%C3.obj"}) {
    const HttpAnswer a = s.ask("POST", std::string("/api/open?name=") + name, upload, mesh);
    EXPECT_EQ(a.status, 400) << name << " " << a.body;
  }
  EXPECT_EQ(s.ask("POST", "/api/open?name=" + std::string(300, 'a') + ".obj", upload, mesh).status, 400);
  EXPECT_EQ(s.page_post("/api/accept", json{{"name", std::string(900 << 10, 'n')}}.dump()).status, 400);
  EXPECT_EQ(s.page_post("/api/part", json{{"label", 1}, {"name", std::string(201, 'n')}}.dump()).status, 400);
  json session = json::parse(s.ask("GET", "/api/export/session.json").body);
  session["cuts"][0]["name"] = std::string(201, 'n');
  EXPECT_EQ(s.page_post("/api/session", session.dump()).status, 400);
  EXPECT_EQ(s.fingerprint(), before);
  EXPECT_EQ(s.page_post("/api/part", json{{"label", 1}, {"name", std::string(200, 'n')}}.dump()).status, 200);
  EXPECT_EQ(s.page_post("/api/part", json{{"label", 1}, {"name", "çà 🦊"}}.dump()).status, 200);
  EXPECT_EQ(s.ask("POST", "/api/open?name=caf%C3%A9.obj", upload, mesh).status, 200);
  EXPECT_EQ(json::parse(s.ask("GET", "/api/state").body)["state"]["mesh"]["name"], "café.obj");

  EXPECT_TRUE(is_utf8("ça 🦊"));
  for (const char* bad : {"\xff", "\xc0\xaf", "\xed\xa0\x80", "\xe2\x82", "\xf4\x90\x80\x80", "a\x80"})
    EXPECT_FALSE(is_utf8(bad)) << bad;
}

TEST(ServeHttp, EveryAnswerSaysNosniffAndMayNotBeFramed) {
  Served s("headers", [](ServeOptions& o) { o.limits.max_json_bytes = 1024; });
  const std::vector<HttpAnswer> answers = {
      s.ask("GET", "/"),
      s.ask("GET", "/app/main.js"),
      s.ask("GET", "/nothing"),
      s.ask("GET", "/api/state", {{"Host", "evil.example"}}),
      s.ask("POST", "/api/session", {{"Content-Type", "application/json"}}, std::string(2048, ' ')),
      s.ask("GET", "/api/state", {{"X-Padding", std::string(40 << 10, 'p')}}),
      s.send("NOT HTTP\r\n\r\n"),
  };
  const std::vector<int> statuses = {200, 200, 404, 403, 413, 431, 400};
  for (std::size_t k = 0; k < answers.size(); ++k) {
    EXPECT_EQ(answers[k].status, statuses[k]) << k;
    EXPECT_EQ(answers[k].header("x-content-type-options"), "nosniff") << k;
    EXPECT_EQ(answers[k].header("content-security-policy"), "frame-ancestors 'none'") << k;
    EXPECT_EQ(answers[k].header("x-frame-options"), "DENY") << k;
    EXPECT_EQ(answers[k].header("referrer-policy"), "no-referrer") << k;
    EXPECT_EQ(answers[k].header("cache-control"), "no-store") << k;
    EXPECT_TRUE(answers[k].header("access-control-allow-origin").empty()) << k;
  }
}

TEST(ServeHttp, HeadAnswersTheHeadersOfAGetAndTheConnectionGoesOn) {
  Served s("http_head");
  HttpConnection c(s.port);
  ASSERT_TRUE(c.send(request_bytes("HEAD", "/api/mesh.bin", s.port) + request_bytes("GET", "/api/mesh.bin", s.port)));
  const std::optional<HttpAnswer> head = c.read(std::chrono::seconds(10), true);
  const std::optional<HttpAnswer> get = c.read(std::chrono::seconds(10));
  ASSERT_TRUE(head && get);  // no stray body after the HEAD answer: the GET's answer reads whole
  EXPECT_EQ(head->status, 200);
  EXPECT_EQ(get->status, 200);
  EXPECT_GT(get->body.size(), 1000u);
  EXPECT_EQ(head->header("content-length"), std::to_string(get->body.size()));
}

TEST(ServeHttp, AKeptAliveConnectionTakesBodiesLongAfterItsFirst) {
  HttpOptions http;
  http.body_timeout = std::chrono::milliseconds(300);
  http.idle_timeout = std::chrono::milliseconds(5000);
  Served s("http_keep_alive_bodies", {}, http);
  HttpConnection c(s.port);
  const Headers json_type = {{"Content-Type", "application/json"}};
  for (int k = 0; k < 3; ++k) {  // each body a second after the one before: past the body timeout
    ASSERT_TRUE(c.send(request_bytes("POST", "/api/undo", s.port, json_type, "{}")));
    const std::optional<HttpAnswer> a = c.read(std::chrono::seconds(10));
    ASSERT_TRUE(a) << k;
    EXPECT_EQ(a->status, 200) << k << " " << a->body;
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  // A body that stops for longer than the body timeout: the connection is closed.
  HttpConnection stalled(s.port);
  ASSERT_TRUE(stalled.send(
      request_bytes("POST", "/api/session", s.port, {{"Content-Type", "application/json"}, {"Content-Length", "100"}}) +
      "{"));
  EXPECT_TRUE(stalled.closed_within(std::chrono::seconds(3)));
}

TEST(ServeHttp, SlowClientsCannotHoldTheServer) {
  HttpOptions http;
  http.header_timeout = std::chrono::milliseconds(800);
  http.idle_timeout = std::chrono::milliseconds(800);
  http.max_connections = 64;
  Served s("slow_clients", {}, http);
  // 40 connections that trickle their headers a byte at a time.
  std::vector<std::unique_ptr<HttpConnection>> slow;
  for (int k = 0; k < 40; ++k) {
    slow.push_back(std::make_unique<HttpConnection>(s.port));
    ASSERT_TRUE(slow.back()->send("GET /api/state HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(s.port) + "\r\n"));
  }
  const auto start = std::chrono::steady_clock::now();
  for (int round = 0; round < 3; ++round) {
    for (auto& c : slow) c->send("X");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  // Meanwhile a real request is answered at once.
  const auto asked = std::chrono::steady_clock::now();
  EXPECT_EQ(s.ask("GET", "/api/state").status, 200);
  EXPECT_LT(std::chrono::steady_clock::now() - asked, std::chrono::milliseconds(500));
  // Every slow connection is closed once its headers are past the deadline, trickle or not.
  for (auto& c : slow) {
    c->send("X");
    EXPECT_TRUE(c->closed_within(std::chrono::milliseconds(2000)));
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(4));
  // Past the connection limit: 503 at once, and the server answers again once they go.
  std::vector<std::unique_ptr<HttpConnection>> crowd;
  for (int k = 0; k < 70; ++k) crowd.push_back(std::make_unique<HttpConnection>(s.port));
  HttpConnection extra(s.port);
  extra.send(request_bytes("GET", "/api/state", s.port));
  const std::optional<HttpAnswer> busy = extra.read(std::chrono::seconds(2));
  ASSERT_TRUE(busy);
  EXPECT_EQ(busy->status, 503);
  crowd.clear();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(s.ask("GET", "/api/state").status, 200);
}

}  // namespace
}  // namespace icutter::serve

// ---------------------------------------------------------------------------------------
// Regressions: each an attack that once got through, named after what it did.

namespace icutter::serve {
namespace {

TEST(ServeRegressions, NonUtf8BytesInAQuotedHeaderOrPathKilledTheServer) {
  Served s("regression_utf8_headers");
  const std::string p = std::to_string(s.port);
  EXPECT_EQ(s.ask("GET", "/", {{"Host", "\xff"}}).status, 403);
  EXPECT_EQ(s.ask("GET", "/", {{"Host", std::string(99, 'a') + "\xc3\xa9:" + p}}).status, 403);  // cut mid-character
  EXPECT_EQ(s.ask("POST", "/api/clear", {{"Content-Type", "text/\xff"}}, "{}").status, 415);
  EXPECT_EQ(s.ask("POST", "/api/clear", {{"Content-Type", "application/json"}, {"Origin", "http://\xff"}}, "{}").status,
            403);
  EXPECT_EQ(
      s.ask("POST", "/api/clear", {{"Content-Type", "application/json"}, {"Content-Encoding", "\xff"}}, "{}").status,
      415);
  EXPECT_EQ(s.ask("POST", "/api/%FF", {{"Content-Type", "application/json"}}, "{}").status, 404);
  // A JSON body with raw bytes that are not UTF-8: its parse error quotes them.
  EXPECT_EQ(s.ask("POST", "/api/accept", {{"Content-Type", "application/json"}}, "{\"name\":\"\xff\"}").status, 400);
  EXPECT_EQ(s.ask("GET", "/api/state").status, 200);  // still alive
}

TEST(ServeRegressions, JsonNested100000DeepOverflowedTheStack) {
  Served s("regression_deep_json");
  const int depth = 100'000;
  std::string rest;
  for (int k = 0; k < depth; ++k) rest += "{\"a\":";
  rest += "1" + std::string(depth, '}');
  const HttpAnswer a =
      s.ask("POST", "/api/session", {{"Content-Type", "application/json"}}, "{\"cuts\": [], \"rest\": " + rest + "}");
  EXPECT_EQ(a.status, 400);
  EXPECT_EQ(error_status(a), "ParseError");
  std::string arrays = std::string(300'000, '[') + std::string(300'000, ']');
  EXPECT_EQ(s.ask("POST", "/api/cut", {{"Content-Type", "application/json"}}, arrays).status, 400);
  EXPECT_EQ(s.ask("GET", "/api/state").status, 200);
}

TEST(ServeRegressions, AnUploadThatParsedButCouldNotOpenStayedOnDisk) {
  Served s("regression_upload_left");
  // Finite coordinates whose products overflow: read fine, refused by the precomputation.
  const std::string mesh =
      "v 1e308 1e308 1e308\nv -1e308 1e308 0\nv 0 -1e308 1e308\nv 1e308 0 -1e308\n"
      "f 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n";
  const std::string before = s.fingerprint();
  const HttpAnswer a = s.ask("POST", "/api/open?name=huge.obj", {{"Content-Type", "application/octet-stream"}}, mesh);
  EXPECT_GE(a.status, 400);
  EXPECT_LT(a.status, 500);
  EXPECT_EQ(s.fingerprint(), before);
}

TEST(ServeRegressions, ConcurrentBodiesHadNoTotalBound) {
  HttpOptions http;
  http.max_body_bytes_in_flight = 1 << 20;
  Served s(
      "regression_bodies_in_flight",
      [](ServeOptions& o) {
        o.limits.max_upload_bytes = 1 << 20;
        o.limits.max_json_bytes = 64 << 10;
      },
      http);
  // Two uploads of 700 KB declared at once: the second does not fit beside the first (the
  // total is at least one largest upload and one largest JSON body: 1.06 MiB here).
  HttpConnection first(s.port), second(s.port);
  const Headers upload = {{"Content-Type", "application/octet-stream"}, {"Content-Length", std::to_string(700 << 10)}};
  ASSERT_TRUE(first.send(request_bytes("POST", "/api/open?name=a.obj", s.port, upload) + "v 0 0 0\n"));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(second.send(request_bytes("POST", "/api/open?name=b.obj", s.port, upload)));
  const std::optional<HttpAnswer> busy = second.read(std::chrono::seconds(5));
  ASSERT_TRUE(busy);
  EXPECT_EQ(busy->status, 503);
  EXPECT_EQ(error_status(*busy), "Busy");
}

TEST(ServeRegressions, ATrickledBodyHeldItsConnectionForever) {
  HttpOptions http;
  http.body_timeout = std::chrono::milliseconds(300);
  Served s("regression_trickled_body", {}, http);
  HttpConnection c(s.port);
  ASSERT_TRUE(c.send(request_bytes("POST", "/api/session", s.port,
                                   {{"Content-Type", "application/json"}, {"Content-Length", "1000"}})));
  for (int k = 0; k < 8; ++k) {  // a byte every 200 ms: each pause within the limit, 1.6 s in all
    c.send(" ");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  const std::optional<HttpAnswer> answer = c.read(std::chrono::seconds(3));
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->status, 408);
  EXPECT_NE(answer->body.find("too slowly"), std::string::npos) << answer->body;
}

TEST(ServeRegressions, CleaningTheStateFolderRemovedFilesOfOthers) {
  const fs::path dir = test::temp_dir("regression_foreign_files");
  for (int k = 0; k < 5; ++k) std::ofstream(dir / ("notes" + std::to_string(k) + ".json")) << "{}";
  const fs::path elsewhere = test::temp_dir("regression_foreign_files_elsewhere");
  for (int k = 0; k < 3; ++k) std::ofstream(elsewhere / ("0123456789abcde" + std::to_string(k) + ".obj")) << "v";
  fs::create_directory_symlink(elsewhere, dir / "uploads");
  {
    Served s("regression_foreign_files_run", [&](ServeOptions& o) {
      o.state_dir = dir.string();
      o.limits.max_autosaves = 1;
      o.limits.max_uploads_bytes = 1;
    });
    ASSERT_EQ(s.page_post("/api/cut", demo_cut(0).dump()).status, 200);
  }
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(fs::exists(dir / ("notes" + std::to_string(k) + ".json"))) << k;
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(fs::exists(elsewhere / ("0123456789abcde" + std::to_string(k) + ".obj")));
}

TEST(ServeRegressions, AMalformedChunkGotNoAnswer) {
  Served s("regression_bad_chunk");
  const std::string head = request_bytes("POST", "/api/clear", s.port,
                                         {{"Content-Type", "application/json"}, {"Transfer-Encoding", "chunked"}});
  EXPECT_EQ(s.send(head + "FFFFFFFFFFFFFFFFFFFF\r\n{}\r\n0\r\n\r\n").status, 400);
  EXPECT_EQ(s.send(head + "zz\r\n{}\r\n0\r\n\r\n").status, 400);
}

TEST(ServeRegressions, AnotherSitesPageCouldReadAndStartWork) {
  Served s("regression_cross_site_reads");
  for (const std::string& site : std::vector<std::string>{"cross-site", "same-site"}) {
    for (const std::string& target :
         std::vector<std::string>{"/api/state", "/api/mesh.bin", "/api/export/part?label=0&cap=1", "/api/progress"})
      EXPECT_EQ(s.ask("GET", target, {{"Sec-Fetch-Site", site}}).status, 403) << target;
    EXPECT_EQ(s.ask("GET", "/", {{"Sec-Fetch-Site", site}, {"Sec-Fetch-Mode", "navigate"}}).status, 200);
  }
  EXPECT_EQ(s.ask("GET", "/api/state", {{"Sec-Fetch-Site", "same-origin"}}).status, 200);
}

}  // namespace
}  // namespace icutter::serve
