// The `icutter serve` API without a browser: every route with good and bad input, through
// serve::Server::handle (no sockets), and the HTTP front on an ephemeral port.
#include <atomic>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "http.h"
#include "icutter/cutfile.h"
#include "icutter/demo.h"
#include "icutter/io.h"
#include "server.h"
#include "serve_support.h"
#include "support/http_client.h"
#include "support/test_support.h"

namespace icutter::serve {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using namespace test_support;

struct Api {
  explicit Api(const std::string& name, std::uint64_t max_upload = 64 << 20) : dir(test::temp_dir(name)) {
    ServeOptions options;
    options.state_dir = dir.string();
    options.demo_resolution = kResolution;
    options.limits.max_upload_bytes = max_upload;
    server = std::make_unique<Server>(options);
    server->open_demo();
  }
  Response get(const std::string& path, std::map<std::string, std::string> query = {}) {
    return server->handle(request("GET", path, "", std::move(query)));
  }
  Response post(const std::string& path, const std::string& body, std::map<std::string, std::string> query = {}) {
    return server->handle(request("POST", path, body, std::move(query)));
  }
  Response post(const std::string& path, const json& body = json::object()) { return post(path, body.dump()); }
  json state() { return json::parse(get("/api/state").body)["state"]; }
  std::string labels() { return get("/api/labels.bin").body; }

  fs::path dir;
  std::unique_ptr<Server> server;
};

std::string error_status(const Response& r) {
  const json j = json::parse(r.body);
  EXPECT_TRUE(j.contains("error")) << r.body;
  EXPECT_FALSE(j["error"]["message"].get<std::string>().empty());
  return j["error"]["status"];
}

int count_lines_starting(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) n += line.rfind(prefix, 0) == 0;
  return n;
}

TEST(ServeApi, ServesThePageAndNothingOutsideIt) {
  Api api("serve_static");
  const Response page = api.get("/");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.content_type.find("text/html"), std::string::npos);
  EXPECT_NE(page.body.find("importmap"), std::string::npos);
  for (const char* path : {"/style.css", "/app/main.js", "/vendor/three.module.js", "/vendor/three.core.js",
                           "/vendor/addons/controls/OrbitControls.js"}) {
    const Response r = api.get(path);
    EXPECT_EQ(r.status, 200) << path;
    EXPECT_GT(r.body.size(), 100u) << path;
  }
  for (const char* path : {"/../CMakeLists.txt", "/app/../../CMakeLists.txt", "/etc/passwd", "/app/", "/index.htm",
                           "/%2e%2e/CMakeLists.txt", "/vendor/../../web/package.json"}) {
    const Response r = api.get(path);
    EXPECT_EQ(r.status, 404) << path;
    EXPECT_EQ(error_status(r), "NotFound");
  }
  EXPECT_EQ(api.post("/", std::string("x")).status, 405);
  EXPECT_EQ(api.get("/api/nothing").status, 404);
  EXPECT_EQ(api.get("/api/cut").status, 405);
  EXPECT_EQ(api.post("/api/state").status, 405);
}

TEST(ServeApi, StateMeshAndLabels) {
  Api api("serve_state");
  const json s = api.state();
  const Mesh& m = demo().mesh;
  EXPECT_EQ(s["mesh"]["vertices"], m.vertex_count());
  EXPECT_EQ(s["mesh"]["triangles"], m.face_count());
  ASSERT_EQ(s["parts"].size(), 1u);
  EXPECT_EQ(s["parts"][0]["faces"], m.input_face_count);
  EXPECT_EQ(s["parts"][0]["export_triangles"], m.face_count());
  EXPECT_TRUE(s["pending"].is_null());
  EXPECT_FALSE(s["can_undo"].get<bool>());

  const Response mesh = api.get("/api/mesh.bin");
  ASSERT_EQ(mesh.body.size(), 8u + 12u * (m.vertex_count() + m.face_count()));
  std::uint32_t counts[2];
  std::memcpy(counts, mesh.body.data(), 8);
  EXPECT_EQ(counts[0], static_cast<std::uint32_t>(m.vertex_count()));
  EXPECT_EQ(counts[1], static_cast<std::uint32_t>(m.face_count()));
  float first[3];
  std::memcpy(first, mesh.body.data() + 8, 12);
  EXPECT_FLOAT_EQ(first[0], static_cast<float>(m.V(0, 0)));
  EXPECT_EQ(api.labels(), std::string(4 * m.face_count(), '\0'));
  EXPECT_EQ(api.get("/api/parts.bin").body.size(), 4u + 8u + 12u * (m.vertex_count() + m.face_count()));
  EXPECT_EQ(api.get("/api/pending.bin").status, 404);
  const json progress = json::parse(api.get("/api/progress").body);
  EXPECT_FALSE(progress["busy"].get<bool>());
}

TEST(ServeApi, CutAcceptDiscardAndTheirErrors) {
  Api api("serve_cut");
  const int triangles = demo().mesh.face_count();
  // Bad cuts: a 4xx, a JSON error, and nothing changes.
  const json cut = demo_cut(0);
  json no_camera = cut, off_mesh = cut, bad_camera = cut, bad_isoline = cut, empty = cut, bad_point = cut,
       per_pair = cut, stroke_cameras = cut;
  stroke_cameras["stroke_cameras"] = {cut["camera"], cut["camera"]};  // one stroke, two cameras
  per_pair["method"] = "icutter-per-pair";
  no_camera.erase("camera");
  off_mesh["strokes"] = {{{1, 1}, {3, 2}, {6, 3}}};
  bad_camera["camera"] = {{"width", 0},          {"height", 600},   {"eye", {0, 0, 3}},
                          {"target", {0, 0, 0}}, {"up", {0, 1, 0}}, {"fov_y_deg", 40}};
  bad_isoline["isoline"] = 99;
  empty["strokes"] = json::array();
  bad_point["strokes"] = {{{1, "x"}}};
  const std::vector<std::pair<std::string, std::pair<int, std::string>>> bad = {
      {"{not json", {400, "ParseError"}},
      {"[1, 2]", {400, "InvalidCutFile"}},
      {"", {400, "InvalidCutFile"}},
      {no_camera.dump(), {400, "InvalidCutFile"}},
      {off_mesh.dump(), {422, "StrokeMissesMesh"}},
      {bad_camera.dump(), {400, "InvalidCamera"}},
      {bad_isoline.dump(), {400, "InvalidCutFile"}},
      {empty.dump(), {400, "InvalidCutFile"}},
      {bad_point.dump(), {400, "InvalidCutFile"}},
      {per_pair.dump(), {400, "InvalidCutFile"}},
      {stroke_cameras.dump(), {400, "InvalidCutFile"}},
      {json{{"version", 1}, {"cuts", {cut, cut}}}.dump(), {400, "InvalidCutFile"}},
  };
  for (const auto& [body, expected] : bad) {
    const Response r = api.post("/api/cut", body);
    EXPECT_EQ(r.status, expected.first) << body.substr(0, 80) << " -> " << r.body;
    EXPECT_EQ(error_status(r), expected.second) << body.substr(0, 80);
  }
  EXPECT_EQ(api.state()["revision"], 0);
  EXPECT_EQ(error_status(api.post("/api/accept")), "InvalidCutFile");   // nothing pending
  EXPECT_EQ(error_status(api.post("/api/discard")), "InvalidCutFile");  // nothing pending

  const Response ok = api.post("/api/cut", cut);
  ASSERT_EQ(ok.status, 200) << ok.body;
  const json answer = json::parse(ok.body);
  EXPECT_GT(answer["cut"]["timings_ms"]["total"].get<double>(), 0);
  const json pending = answer["state"]["pending"];
  ASSERT_FALSE(pending.is_null());
  EXPECT_EQ(pending["isolines"].size(), 15u);
  const std::string mask = api.get("/api/pending.bin").body;
  ASSERT_EQ(static_cast<int>(mask.size()), triangles);
  EXPECT_EQ(std::count(mask.begin(), mask.end(), '\1'), pending["triangles"].get<int>());
  // Flip and another isoline are the same route with the spec changed.
  json flipped = cut;
  flipped["flip"] = true;
  const json f = json::parse(api.post("/api/cut", flipped).body)["state"]["pending"];
  EXPECT_TRUE(f["flip"].get<bool>());
  EXPECT_NE(f["triangles"], pending["triangles"]);
  json other = cut;
  int valid = 0;
  for (const json& c : pending["isolines"])
    if (c["valid"].get<bool>() && c["index"] != pending["chosen"]) valid = c["index"];
  ASSERT_GT(valid, 0);
  other["isoline"] = valid;
  EXPECT_EQ(json::parse(api.post("/api/cut", other).body)["state"]["pending"]["chosen"], valid);
  // A failing refinement keeps the pending cut as it was.
  EXPECT_EQ(api.post("/api/cut", off_mesh).status, 422);
  EXPECT_EQ(api.state()["pending"]["chosen"], valid);

  EXPECT_EQ(api.post("/api/discard").status, 200);
  EXPECT_TRUE(api.state()["pending"].is_null());
  ASSERT_EQ(api.post("/api/cut", cut).status, 200);
  EXPECT_EQ(error_status(api.post("/api/accept", json{{"name", 3}})), "InvalidCutFile");
  const Response accepted = api.post("/api/accept", json{{"name", "left ear"}});
  ASSERT_EQ(accepted.status, 200);
  const json s = json::parse(accepted.body)["state"];
  EXPECT_EQ(json::parse(accepted.body)["label"], 1);
  ASSERT_EQ(s["parts"].size(), 2u);
  EXPECT_EQ(s["parts"][1]["name"], "left ear");
  EXPECT_EQ(s["parts"][1]["triangles"], pending["triangles"]);
  EXPECT_EQ(s["parts"][0]["faces"].get<int>() + s["parts"][1]["faces"].get<int>(), demo().mesh.input_face_count);
  EXPECT_TRUE(s["pending"].is_null());
}

TEST(ServeApi, PartsUndoRedoDeleteClear) {
  Api api("serve_parts");
  ASSERT_EQ(api.post("/api/cut", demo_cut(0)).status, 200);
  ASSERT_EQ(api.post("/api/accept").status, 200);
  const std::string one = api.labels();
  ASSERT_EQ(api.post("/api/cut", demo_cut(1)).status, 200);
  ASSERT_EQ(api.post("/api/accept").status, 200);
  const std::string two = api.labels();
  EXPECT_NE(one, two);

  EXPECT_EQ(api.post("/api/part", json{{"label", 1}, {"name", "ear"}}).status, 200);
  EXPECT_EQ(api.post("/api/part", json{{"label", 2}, {"visible", false}}).status, 200);
  json s = api.state();
  EXPECT_EQ(s["parts"][1]["name"], "ear");
  EXPECT_FALSE(s["parts"][2]["visible"].get<bool>());
  for (const json& bad : {json{{"label", 9}, {"name", "x"}}, json{{"label", -1}, {"name", "x"}},
                          json{{"label", "1"}, {"name", "x"}}, json{{"label", 1}, {"name", 5}},
                          json{{"label", 1}, {"visible", "yes"}}, json{{"label", 1}}, json{{"name", "x"}}})
    EXPECT_EQ(api.post("/api/part", bad).status, 400) << bad;
  EXPECT_EQ(api.post("/api/part", std::string("[]")).status, 400);

  // Undo: visibility, name, then the second accept (its cut is pending again).
  EXPECT_TRUE(json::parse(api.post("/api/undo").body)["done"].get<bool>());
  EXPECT_TRUE(api.state()["parts"][2]["visible"].get<bool>());
  api.post("/api/undo");
  EXPECT_EQ(api.state()["parts"][1]["name"], "part 1");
  api.post("/api/undo");
  s = api.state();
  EXPECT_EQ(s["parts"].size(), 2u);
  EXPECT_FALSE(s["pending"].is_null());
  EXPECT_EQ(api.labels(), one);
  // Further back, past the first cut, then all the way forward again.
  for (int k = 0; k < 3; ++k) api.post("/api/undo");
  EXPECT_EQ(api.state()["parts"].size(), 1u);
  EXPECT_EQ(api.labels(), std::string(4 * demo().mesh.face_count(), '\0'));
  while (json::parse(api.post("/api/redo").body)["done"].get<bool>()) {
  }
  s = api.state();
  EXPECT_EQ(s["parts"].size(), 3u);
  EXPECT_EQ(s["parts"][1]["name"], "ear");
  EXPECT_EQ(api.labels(), two);
  EXPECT_FALSE(s["can_redo"].get<bool>());

  // Delete part 1: its cut goes, the second cut stays (as label 1).
  EXPECT_EQ(error_status(api.post("/api/delete", json{{"label", 0}})), "InvalidCutFile");
  EXPECT_EQ(api.post("/api/delete", json{{"label", 7}}).status, 400);
  EXPECT_EQ(api.post("/api/delete", json{{"label", "x"}}).status, 400);
  const Response deleted = api.post("/api/delete", json{{"label", 1}});
  ASSERT_EQ(deleted.status, 200) << deleted.body;
  EXPECT_EQ(json::parse(deleted.body)["removed_cuts"], 1);
  s = api.state();
  ASSERT_EQ(s["parts"].size(), 2u);
  EXPECT_EQ(s["parts"][1]["name"], "part 2");
  EXPECT_FALSE(s["parts"][1]["visible"].get<bool>());
  api.post("/api/undo");
  EXPECT_EQ(api.labels(), two);

  EXPECT_EQ(api.post("/api/clear").status, 200);
  EXPECT_EQ(api.state()["parts"].size(), 1u);
  api.post("/api/undo");
  EXPECT_EQ(api.labels(), two);
}

TEST(ServeApi, TheNextCutSplitsThePartItsStrokeLiesOn) {
  Api api("serve_nested");
  const int head = static_cast<int>(demo().cuts.cuts.size()) - 1;  // the head's cut, after the ears'
  ASSERT_EQ(demo().part_names.at(demo().cut_part.at(head)), "head");
  ASSERT_EQ(api.post("/api/cut", demo_cut(head)).status, 200);
  ASSERT_EQ(api.post("/api/accept").status, 200);
  const std::string before = api.labels();
  const Response ear = api.post("/api/cut", demo_cut(0));  // the left ear sits on the head
  ASSERT_EQ(ear.status, 200) << ear.body;
  EXPECT_EQ(json::parse(ear.body)["state"]["pending"]["segment"], 1);
  ASSERT_EQ(api.post("/api/accept").status, 200);
  const std::string after = api.labels();
  std::int32_t was = 0, now = 0;
  int moved = 0;
  for (std::size_t t = 0; t < after.size() / 4; ++t) {
    std::memcpy(&was, before.data() + 4 * t, 4);
    std::memcpy(&now, after.data() + 4 * t, 4);
    if (now == 2) {
      EXPECT_EQ(was, 1) << "triangle " << t << " of the ear was not on the head";
      ++moved;
    } else {
      EXPECT_EQ(now, was);
    }
  }
  EXPECT_GT(moved, 0);
}

TEST(ServeApi, ExportsAndSessions) {
  Api api("serve_export");
  ASSERT_EQ(api.post("/api/cut", demo_cut(0)).status, 200);
  ASSERT_EQ(api.post("/api/accept", json{{"name", "left ear"}}).status, 200);
  ASSERT_EQ(api.post("/api/cut", demo_cut(1)).status, 200);
  ASSERT_EQ(api.post("/api/accept").status, 200);
  const json s = api.state();

  for (int label = 0; label < 3; ++label) {
    const Response obj = api.get("/api/export/part", {{"label", std::to_string(label)}, {"format", "obj"}});
    ASSERT_EQ(obj.status, 200) << obj.body;
    EXPECT_FALSE(obj.filename.empty());
    EXPECT_EQ(count_lines_starting(obj.body, "f "), s["parts"][label]["export_triangles"].get<int>());
    const Response capped =
        api.get("/api/export/part", {{"label", std::to_string(label)}, {"format", "obj"}, {"cap", "1"}});
    EXPECT_GT(count_lines_starting(capped.body, "f "), count_lines_starting(obj.body, "f "));
    const Response ply = api.get("/api/export/part", {{"label", std::to_string(label)}, {"format", "ply"}});
    EXPECT_EQ(ply.body.rfind("ply\n", 0), 0u);
    EXPECT_NE(ply.body.find("element face " + std::to_string(s["parts"][label]["export_triangles"].get<int>())),
              std::string::npos);
  }
  EXPECT_NE(api.get("/api/export/part", {{"label", "1"}}).filename.find("left_ear"), std::string::npos);
  for (const auto& q : std::vector<std::map<std::string, std::string>>{
           {}, {{"label", "3"}}, {{"label", "-1"}}, {{"label", "1x"}}, {{"label", "1"}, {"cap", "2"}}})
    EXPECT_EQ(api.get("/api/export/part", q).status, 400);
  EXPECT_EQ(api.get("/api/export/part", {{"label", "1"}, {"format", "stl"}}).status, 415);

  // The part meshes the page shows: the same triangles as the exports.
  const std::string parts = api.get("/api/parts.bin").body;
  std::uint32_t labels_in = 0;
  std::memcpy(&labels_in, parts.data(), 4);
  ASSERT_EQ(labels_in, 3u);
  std::size_t offset = 4;
  for (int l = 0; l < 3; ++l) {
    std::uint32_t counts[2];
    ASSERT_LE(offset + 8, parts.size());
    std::memcpy(counts, parts.data() + offset, 8);
    EXPECT_EQ(static_cast<int>(counts[1]), s["parts"][l]["export_triangles"].get<int>());
    offset += 8 + 12 * (counts[0] + counts[1]);
  }
  EXPECT_EQ(offset, parts.size());

  const Response seg = api.get("/api/export/labels.seg");
  ASSERT_EQ(seg.status, 200);
  std::istringstream in(seg.body);
  std::vector<int> per(3, 0);
  int lines = 0;
  for (int l; in >> l; ++lines) ++per.at(l);
  EXPECT_EQ(lines, demo().mesh.input_face_count);
  for (int l = 0; l < 3; ++l) EXPECT_EQ(per[l], s["parts"][l]["faces"].get<int>());

  const Response file = api.get("/api/export/session.json");
  ASSERT_EQ(file.status, 200);
  const json session = json::parse(file.body);
  EXPECT_EQ(parse_cut_file(session).cuts.size(), 2u);  // a FORMATS.md cut file
  EXPECT_EQ(session["cuts"][0]["name"], "left ear");

  // Open it again after a clear: the same labels and names.
  const std::string labels = api.labels();
  api.post("/api/clear");
  ASSERT_EQ(api.post("/api/session", file.body).status, 200);
  EXPECT_EQ(api.labels(), labels);
  EXPECT_EQ(api.state()["parts"][1]["name"], "left ear");
  // Bad sessions change nothing.
  json off_mesh = session;
  off_mesh["cuts"][1]["strokes"] = {{{1, 1}, {2, 2}, {3, 3}}};
  const Response missing = api.post("/api/session", off_mesh);
  EXPECT_EQ(missing.status, 422);
  EXPECT_NE(json::parse(missing.body)["error"]["message"].get<std::string>().find("cut 2"), std::string::npos);
  EXPECT_EQ(api.post("/api/session", std::string("{\"cuts\": 3}")).status, 400);
  EXPECT_EQ(api.post("/api/session", std::string("nope")).status, 400);
  EXPECT_EQ(api.labels(), labels);
  EXPECT_EQ(api.state()["parts"].size(), 3u);
}

TEST(ServeApi, AutosaveResumesAndIsAlwaysWhole) {
  const fs::path dir = test::temp_dir("serve_autosave");
  ServeOptions options;
  options.state_dir = dir.string();
  options.demo_resolution = kResolution;
  std::string labels;
  {
    Server server(options);
    EXPECT_EQ(server.open_demo().find("resumed"), std::string::npos);
    server.handle(request("POST", "/api/cut", demo_cut(0).dump()));
    server.handle(request("POST", "/api/accept", "{\"name\": \"ear\"}"));
    server.handle(request("POST", "/api/cut", demo_cut(1).dump()));  // pending at the end
    labels = server.handle(request("GET", "/api/labels.bin", "")).body;
  }
  std::vector<fs::path> saves;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".json") saves.push_back(e.path());
  ASSERT_EQ(saves.size(), 1u);
  std::ifstream in(saves[0]);
  const json saved = json::parse(in);  // whole JSON, a cut file
  EXPECT_EQ(parse_cut_file(saved).cuts.size(), 1u);
  {
    Server server(options);
    EXPECT_NE(server.open_demo().find("resumed 1 cuts"), std::string::npos);
    EXPECT_EQ(server.handle(request("GET", "/api/labels.bin", "")).body, labels);
    const json s = json::parse(server.handle(request("GET", "/api/state", "")).body)["state"];
    EXPECT_EQ(s["parts"][1]["name"], "ear");
    EXPECT_FALSE(s["pending"].is_null());
  }
  // A broken autosave: start afresh, say so.
  std::ofstream(saves[0]) << "{\"version\": 1, \"cuts\": [";
  Server server(options);
  EXPECT_NE(server.open_demo().find("starting afresh"), std::string::npos);
  EXPECT_EQ(json::parse(server.handle(request("GET", "/api/state", "")).body)["state"]["parts"].size(), 1u);
}

std::string demo_obj() {
  const fs::path file = test::temp_dir("serve_obj") / "small.obj";
  write_obj(file.string(), demo().mesh.V, demo().mesh.F);
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ServeApi, OpensUploadsAndRefusesBadOnes) {
  Api api("serve_upload", 1 << 20);
  ASSERT_EQ(api.post("/api/cut", demo_cut(0)).status, 200);
  const std::string obj = demo_obj();
  ASSERT_LT(obj.size(), 1u << 20);
  EXPECT_EQ(api.post("/api/open", obj).status, 400);                                 // no name
  EXPECT_EQ(api.post("/api/open", obj, {{"name", "x.xyz"}}).status, 415);            // no such format
  EXPECT_EQ(api.post("/api/open", std::string(), {{"name", "x.obj"}}).status, 400);  // empty
  EXPECT_EQ(api.post("/api/open", std::string(2 << 20, 'v'), {{"name", "x.obj"}}).status, 413);
  const Response garbage = api.post("/api/open", std::string("OFF\n3 1 0\n0 0 0\n"), {{"name", "bad.off"}});
  EXPECT_EQ(garbage.status, 400);
  EXPECT_EQ(error_status(garbage), "ParseError");
  EXPECT_EQ(api.get("/api/open").status, 405);
  EXPECT_FALSE(api.state()["pending"].is_null());  // the document is still there, untouched
  EXPECT_FALSE(json::parse(api.get("/api/progress").body)["error"].is_null());

  const Response opened = api.post("/api/open", obj, {{"name", "small.obj"}});
  ASSERT_EQ(opened.status, 200) << opened.body;
  const json s = api.state();
  EXPECT_EQ(s["mesh"]["name"], "small.obj");
  EXPECT_EQ(s["mesh"]["faces"], demo().mesh.face_count());
  EXPECT_TRUE(s["pending"].is_null());
  const json progress = json::parse(api.get("/api/progress").body);
  EXPECT_FALSE(progress["busy"].get<bool>());
  EXPECT_DOUBLE_EQ(progress["fraction"].get<double>(), 1.0);
  EXPECT_EQ(api.post("/api/cut", demo_cut(0)).status, 200);  // the same shape: the same cut works
}

TEST(ServeApi, ConcurrentRequestsAreSerialized) {
  Api api("serve_concurrent");
  std::atomic<int> ok{0}, client_errors{0}, other{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int k = 0; k < 6; ++k) {
        const Response r = t % 2 ? api.post("/api/cut", demo_cut((t + k) % 3)) : api.get("/api/state");
        (r.status == 200 ? ok : r.status < 500 ? client_errors : other)++;
        if (t == 0) api.post(k % 2 ? "/api/undo" : "/api/accept");
      }
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(other.load(), 0);
  EXPECT_GT(ok.load(), 12);
  const json s = api.state();
  int sum = 0;
  for (const json& p : s["parts"]) sum += p["faces"].get<int>();
  EXPECT_EQ(sum, demo().mesh.input_face_count);
}

TEST(ServeHttp, ServesOnAnEphemeralPortWithJsonErrors) {
  Api api("serve_http", 1 << 16);
  HttpServer http(*api.server);
  const int port = http.bind("127.0.0.1", 0);
  ASSERT_GT(port, 0);
  std::thread loop([&] { http.listen(); });
  test::HttpClient client(port);
  const auto state = client.get("/api/state");
  ASSERT_TRUE(state);
  EXPECT_EQ(state->status, 200);
  EXPECT_EQ(state->header("content-type"), "application/json");
  EXPECT_EQ(state->header("x-content-type-options"), "nosniff");
  EXPECT_EQ(state->header("content-security-policy"), "frame-ancestors 'none'");
  const auto cut = client.post("/api/cut", demo_cut(0).dump());
  ASSERT_TRUE(cut);
  EXPECT_EQ(cut->status, 200);
  const auto exported = client.get("/api/export/part?label=0&format=obj");
  ASSERT_TRUE(exported);
  EXPECT_NE(exported->header("content-disposition").find("attachment"), std::string::npos);
  EXPECT_EQ(exported->body.rfind("# written by icutter", 0), 0u);
  const auto big = client.post("/api/open?name=x.obj", std::string(1 << 17, 'v'), "application/octet-stream");
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
  EXPECT_EQ(json::parse(big->body)["error"]["status"], "TooLarge");
  const auto traversal = client.get("/../../etc/passwd");
  ASSERT_TRUE(traversal);
  EXPECT_EQ(traversal->status, 404);
  const auto head = client.request("HEAD", "/api/state", {}, "");
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
  EXPECT_TRUE(head->body.empty());
  HttpServer second(*api.server);
  EXPECT_EQ(second.bind("127.0.0.1", port), -1);  // the port is taken: no second listener on it
  const auto page = client.get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  http.stop();
  loop.join();
}

}  // namespace
}  // namespace icutter::serve
