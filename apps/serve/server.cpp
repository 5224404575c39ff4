// The server's dispatch, the opening of meshes (demo, path, upload) and progress.
#include "server.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <string_view>

#include "assets.h"
#include "icutter/demo.h"
#include "icutter/status.h"

namespace icutter::serve {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// FNV-1a, for stable file names from paths and contents.
std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string hex(std::uint64_t v) {
  static const char* digits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[i] = digits[v & 15];
  return s;
}

std::string lower_extension(const std::string& name) {
  std::string ext = fs::path(name).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

bool is_hex_key(std::string_view text) {
  return text.size() == 16 && std::all_of(text.begin(), text.end(), [](char c) {
           return std::isdigit(static_cast<unsigned char>(c)) || (c >= 'a' && c <= 'f');
         });
}

// "<name>-<16 hex digits>.json" (a path's or an upload's) or "demo-r<digits>.json".
bool is_autosave_name(const std::string& file) {
  if (file.size() < 5 || file.compare(file.size() - 5, 5, ".json") != 0) return false;
  const std::string stem = file.substr(0, file.size() - 5);
  const auto dash = stem.rfind('-');
  if (dash == std::string::npos) return false;
  const std::string key = stem.substr(dash + 1);
  return is_hex_key(key) || (stem.rfind("demo-r", 0) == 0 && key.size() > 1 && key[0] == 'r' &&
                             std::all_of(key.begin() + 1, key.end(), ::isdigit));
}

// "<16 hex digits>.<mesh extension>".
bool is_upload_name(const std::string& file) {
  const auto dot = file.find('.');
  const std::string ext = dot == std::string::npos ? "" : file.substr(dot);
  return dot == 16 && is_hex_key(std::string_view(file).substr(0, 16)) &&
         (ext == ".obj" || ext == ".off" || ext == ".ply" || ext == ".stl");
}

}  // namespace

std::string content_key(const std::string& bytes) {
  return hex(fnv1a(bytes));
}

Response error_response(int status, const std::string& code, const std::string& message) {
  Response r;
  r.status = status;
  // Messages may quote what the client sent (a Host, a path): never let its bytes throw.
  r.body = json_text(json{{"error", {{"status", code}, {"message", message}}}});
  return r;
}

int http_status(Status status) {
  switch (status) {
    case Status::FileNotFound:
      return 404;
    case Status::UnsupportedFormat:
      return 415;
    case Status::TooLarge:
      return 413;
    case Status::StrokeMissesMesh:
    case Status::NoUsableIsoline:
    case Status::NumericalFailure:
      return 422;
    case Status::IoError:
      return 507;  // the server could not write: not the client's fault
    default:
      return 400;
  }
}

std::string safe_file_name(const std::string& text) {
  std::string out;
  for (char c : text) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
    out += ok ? c : '_';
    if (out.size() >= 60) break;
  }
  while (!out.empty() && out.front() == '.') out.erase(out.begin());
  return out.empty() ? "mesh" : out;
}

Server::Server(ServeOptions options) : options_(std::move(options)), guard_(options_.access) {}

std::uint64_t Server::body_limit(const Request& request) const {
  return request.path == "/api/open" ? options_.limits.max_upload_bytes : options_.limits.max_json_bytes;
}

Progress Server::progress() const {
  std::lock_guard lock(progress_mutex_);
  return progress_;
}

void Server::set_progress(const std::string& stage, double fraction) {
  {
    std::lock_guard lock(progress_mutex_);
    progress_.stage = stage;
    progress_.fraction = fraction;
  }
  if (options_.progress) options_.progress(stage, fraction);
}

std::string Server::open_mesh(Mesh mesh, const std::string& name, const std::string& source, const std::string& key) {
  SessionOptions session_options;
  // Loading the file is the first 10%, the precomputation the rest.
  session_options.progress = [this](const std::string& stage, double fraction) {
    set_progress(stage, 0.1 + 0.9 * fraction);
  };
  std::string autosave;
  if (!options_.state_dir.empty()) {
    // A folder we make is the user's alone: it holds their meshes and sessions.
    if (fs::create_directories(options_.state_dir)) fs::permissions(options_.state_dir, fs::perms::owner_all);
    autosave = (fs::path(options_.state_dir) / (safe_file_name(fs::path(name).stem().string()) + "-" + key + ".json"))
                   .string();
  }
  auto doc =
      std::make_shared<Document>(name, source, std::move(mesh), std::move(session_options), autosave, options_.limits);
  std::string line = doc->resume();
  const PrecomputeTimings& pre = doc->session().precompute_timings();
  const Mesh& m = doc->session().mesh();
  std::string summary = name + ": " + std::to_string(m.vertex_count()) + " vertices, " +
                        std::to_string(m.face_count()) + " triangles, precompute " +
                        std::to_string(static_cast<int>(pre.total)) + " ms";
  if (!line.empty()) summary += "; " + line;
  std::lock_guard lock(doc_mutex_);
  doc_ = std::move(doc);
  return summary;
}

void Server::trim_state_dir() {
  if (options_.state_dir.empty()) return;
  try {
    trim_state_dir_or_throw();
  } catch (const std::exception&) {
    // A folder that cannot be listed or cleaned: the open document is fine, the next try may do.
  }
}

void Server::trim_state_dir_or_throw() {
  std::string open_autosave, open_upload_key;
  {
    std::lock_guard lock(doc_mutex_);
    if (doc_) {
      open_autosave = fs::path(doc_->autosave_path()).filename().string();
      if (doc_->source().rfind("upload:", 0) == 0) open_upload_key = doc_->source().substr(7);
    }
  }
  struct Entry {
    fs::path path;
    fs::file_time_type time;
    std::uintmax_t size;
    bool referred;  // an autosave holds cuts on it
  };
  // Only files of our own naming, never through a symlink (the folder may hold others'),
  // and none written lately (another server may have it open on the same folder).
  const auto recent = fs::file_time_type::clock::now() - options_.limits.keep_recent;
  auto list = [&](const fs::path& folder, auto ours) {
    std::vector<Entry> entries;
    std::error_code ec;
    if (fs::is_symlink(folder, ec)) return entries;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
      std::error_code e2;
      const fs::directory_entry& e = *it;
      if (e.is_symlink(e2) || !e.is_regular_file(e2) || !ours(e.path().filename().string())) continue;
      const auto time = e.last_write_time(e2);
      if (!e2 && time < recent) entries.push_back({e.path(), time, e.file_size(e2), false});
    }
    std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.time < b.time; });
    return entries;
  };
  const fs::path dir(options_.state_dir);
  std::vector<Entry> saves = list(dir, is_autosave_name);
  std::size_t kept = saves.size();
  std::set<std::string> referred;  // upload keys with an autosave: "<stem>-<key>.json"
  for (const Entry& a : saves) {
    std::error_code ec;
    if (kept > options_.limits.max_autosaves && a.path.filename() != open_autosave && fs::remove(a.path, ec)) {
      --kept;
      continue;
    }
    const std::string stem = a.path.stem().string();
    if (const auto dash = stem.rfind('-'); dash != std::string::npos) referred.insert(stem.substr(dash + 1));
  }
  std::vector<Entry> uploads = list(dir / "uploads", is_upload_name);
  std::uintmax_t total = 0;
  for (Entry& u : uploads) {
    total += u.size;
    u.referred = referred.count(u.path.stem().string()) > 0;
  }
  // Meshes no autosave refers to go first, then the others, oldest first.
  for (bool referred : {false, true})
    for (const Entry& u : uploads) {
      if (total <= options_.limits.max_uploads_bytes) return;
      if (u.referred != referred || u.path.stem().string() == open_upload_key) continue;
      std::error_code ec;
      if (fs::remove(u.path, ec)) total -= u.size;
    }
}

std::string Server::open_demo() {
  std::lock_guard open(open_mutex_);
  set_progress("building the demo shape", 0);
  DemoShape demo = demo_shape(options_.demo_resolution);
  std::string summary = open_mesh(std::move(demo.mesh), "demo", "demo", "r" + std::to_string(options_.demo_resolution));
  trim_state_dir();
  return summary;
}

std::string Server::open_path(const std::string& path) {
  std::lock_guard open(open_mutex_);
  set_progress("reading " + fs::path(path).filename().string(), 0);
  Mesh mesh = load_mesh(path, options_.load);
  std::error_code ec;
  const fs::path absolute = fs::weakly_canonical(fs::absolute(path), ec);
  std::string summary =
      open_mesh(std::move(mesh), fs::path(path).filename().string(), absolute.string(), hex(fnv1a(absolute.string())));
  trim_state_dir();
  return summary;
}

Response Server::open_upload(Request& request) {
  const auto name_it = request.query.find("name");
  if (name_it == request.query.end() || name_it->second.empty())
    return error_response(400, "BadRequest", "POST /api/open needs ?name=FILE.obj|off|ply|stl");
  const std::string name = name_it->second;
  check_name(name, options_.limits.max_name_bytes, "the file name");
  const std::string ext = lower_extension(name);
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl")
    return error_response(415, "UnsupportedFormat", "cannot open \"" + name + "\": use .obj, .off, .ply or .stl");
  if (request.body.empty()) return error_response(400, "EmptyMesh", "the uploaded file is empty");
  if (request.body.size() > options_.limits.max_upload_bytes)
    return error_response(
        413, "TooLarge",
        "the upload is larger than the limit of " + std::to_string(options_.limits.max_upload_bytes >> 20) + " MB");
  std::unique_lock open(open_mutex_, std::try_to_lock);
  if (!open.owns_lock()) return error_response(409, "Busy", "another mesh is being opened");
  {
    std::lock_guard lock(progress_mutex_);
    progress_ = {true, "reading " + name, 0, ""};
  }
  const std::string key = content_key(request.body);
  try {
    const auto start = std::chrono::steady_clock::now();
    // Parsed from memory; only a mesh that parsed is kept in the state folder (so that the
    // user finds it beside its autosave), and nothing is written without one.
    LoadOptions load = options_.load;
    load.max_file_bytes = std::max<std::uint64_t>(load.max_file_bytes, options_.limits.max_upload_bytes);
    Mesh mesh = load_mesh_from_memory(request.body, name, load);
    set_progress("precomputing", 0.1);
    std::string summary = open_mesh(std::move(mesh), name, "upload:" + key, key);
    if (!options_.state_dir.empty()) {  // kept only now that it opened
      try {
        const fs::path folder = fs::path(options_.state_dir) / "uploads";
        fs::create_directories(folder);
        write_file_atomic((folder / (key + ext)).string(), request.body);
      } catch (const std::exception& e) {
        summary += std::string("; the upload could not be kept in the state folder: ") + e.what();
      }
      request.body.clear();
      request.body.shrink_to_fit();
      trim_state_dir();
    }
    std::lock_guard lock(progress_mutex_);
    progress_ = {false, "done", 1, ""};
    Response r;
    r.body = json_text(json{{"opened", summary}, {"ms", ms_since(start)}});
    return r;
  } catch (const Error& e) {
    std::lock_guard lock(progress_mutex_);
    progress_ = {false, "failed", 0, e.what()};
    return error_response(http_status(e.status()), status_name(e.status()), "cannot open " + name + ": " + e.what());
  } catch (const std::exception& e) {
    std::lock_guard lock(progress_mutex_);
    progress_ = {false, "failed", 0, e.what()};
    return error_response(400, "BadRequest", std::string("cannot open ") + name + ": " + e.what());
  }
}

Response Server::handle(Request request) {
  try {
    if (std::optional<Response> refusal = guard_.refuse(request)) return *refusal;
    Response r = route(request);
    for (auto& h : guard_.answer_headers(request)) r.headers.push_back(std::move(h));
    return r;
  } catch (const Error& e) {
    return error_response(http_status(e.status()), status_name(e.status()), e.what());
  } catch (const json::exception& e) {
    return error_response(400, "BadRequest", std::string("bad JSON: ") + e.what());
  } catch (const std::bad_alloc&) {
    return error_response(413, "TooLarge", "out of memory");
  } catch (const std::exception& e) {
    return error_response(400, "BadRequest", e.what());
  }
}

Response Server::route(Request& request) {
  const std::string& path = request.path;
  if (path.rfind("/api/", 0) != 0) {
    if (request.method != "GET" && request.method != "HEAD")
      return error_response(405, "MethodNotAllowed", request.method + " " + path);
    if (request.query.count("token")) {  // the token is now in a cookie: off the address bar
      Response r;
      r.status = 303;
      r.headers.push_back({"Location", "/"});
      r.body = "{}";
      return r;
    }
    const Asset* asset = find_asset(path == "/" ? "/index.html" : path);
    if (!asset) return error_response(404, "NotFound", "no such page: " + path);
    Response r;
    r.content_type = asset->mime;
    r.body.assign(reinterpret_cast<const char*>(asset->data), asset->size);
    return r;
  }
  if (path == "/api/progress") {
    const Progress p = progress();
    Response r;
    r.body = json_text({{"busy", p.busy},
                        {"stage", p.stage},
                        {"fraction", p.fraction},
                        {"error", p.error.empty() ? json(nullptr) : json(p.error)}});
    return r;
  }
  if (path == "/api/open") {
    if (request.method != "POST") return error_response(405, "MethodNotAllowed", "use POST /api/open");
    return open_upload(request);
  }
  std::lock_guard lock(doc_mutex_);
  if (!doc_) return error_response(409, "NoDocument", "no mesh is open yet");
  std::shared_ptr<Document> doc = doc_;
  return route_document(request, *doc);
}

}  // namespace icutter::serve
