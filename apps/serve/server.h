// `icutter serve`: the page and the JSON API on one open mesh, independent of the sockets
// so that tests call it directly (http.cpp puts Boost.Beast in front of it).
//
// Routes (every error is a 4xx with {"error": {"status": <Status name>, "message": ...}};
// the HTTP front adds 408, 431, 503 and 500 of its own, with the same body):
//   GET  /, /app/*, /vendor/*  the page and its scripts (embedded in the binary; nothing
//                              is read from disk)
//   GET  /api/state            the document (mesh, parts with face counts, pending cut, undo;
//                              "segmentation" changes when the labels do)
//   GET  /api/progress         {"busy", "stage", "fraction", "error"} of the mesh being opened
//   GET  /api/mesh.bin         u32 #V, u32 #T, f32 #V x 3 positions, u32 #T x 3 triangles
//   GET  /api/labels.bin       i32 label per triangle (accepted cuts)
//   GET  /api/parts.bin        u32 #labels, then per label: u32 #V, u32 #T, f32 positions,
//                              u32 triangles: the part cut exactly along the isolines
//   GET  /api/pending.bin      u8 per triangle, 1 in the pending cut's part (404: none)
//   POST /api/cut              body: one cut of the cut file (camera, strokes, flip,
//                              isoline); computes it as the pending cut -> {"cut", "state"}
//                              (method "icutter-per-pair" is refused: too slow to hold the
//                              document)
//   POST /api/accept           body {"name"?}: the pending cut becomes a part
//   POST /api/discard          drops the pending cut
//   POST /api/part             body {"label", "name"?, "visible"?}
//   POST /api/delete           body {"label"}: the part goes back to the one it came from
//   POST /api/clear            no cuts
//   POST /api/undo, /api/redo
//   POST /api/session          body: a cut file; replaces the cuts with its cuts
//   POST /api/open?name=F.ext  body: a mesh file (obj, off, ply, stl); opens it instead
//   GET  /api/export/part?label=N&format=obj|ply&cap=0|1   one part as a mesh file
//   GET  /api/export/labels.seg                            a label per input face
//   GET  /api/export/session.json                          the cut file (with names)
// Mutating routes return {"state": ...}. Requests on the document are serialized.
// Every request first passes the Guard (guard.h: Host, token, same origin, content type);
// POST bodies are application/json, an upload's application/octet-stream.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "document.h"
#include "guard.h"
#include "icutter/io.h"
#include "icutter/status.h"

namespace icutter::serve {

struct ServeOptions {
  std::string state_dir;  // autosaves and uploads; empty: no autosave
  Limits limits;
  AccessOptions access;
  LoadOptions load;
  int demo_resolution = 96;
  // Also told every stage of opening a mesh (the CLI prints it on the terminal).
  std::function<void(const std::string& stage, double fraction)> progress;
};

struct Request {
  std::string method;  // "GET", "POST", ...
  std::string path;    // without the query
  std::map<std::string, std::string> query;
  std::map<std::string, std::string> headers;  // names in lower case
  std::string body;
};

struct Response {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::string filename;                                      // set: sent as an attachment with this name
  std::vector<std::pair<std::string, std::string>> headers;  // more headers (Set-Cookie, Location)
};

struct Progress {
  bool busy = false;
  std::string stage;
  double fraction = 0;
  std::string error;  // of the last open that failed
};

class Server {
 public:
  explicit Server(ServeOptions options);

  // Open a mesh as the document (resuming its autosave); throw icutter::Error.
  // Each returns a line for the terminal (what was resumed, the timings).
  std::string open_demo();
  std::string open_path(const std::string& path);

  // Answers one request: the guard's refusal, or the route's answer.
  Response handle(Request request);
  // The guard's refusal from the headers alone (the HTTP front asks before it reads a body).
  std::optional<Response> refuse(const Request& request) const { return guard_.refuse(request); }
  // The largest body `request` may have (the upload limit for a mesh, else the JSON limit).
  std::uint64_t body_limit(const Request& request) const;
  std::uint64_t largest_body() const {
    return std::max(options_.limits.max_upload_bytes, options_.limits.max_json_bytes);
  }
  // The port Host and Origin must name, once the socket is bound.
  void set_port(int port) { guard_.set_port(port); }
  Progress progress() const;
  const ServeOptions& options() const { return options_; }

 private:
  Response route(Request& request);
  Response route_document(const Request& request, Document& doc);
  Response open_upload(Request& request);
  std::string open_mesh(Mesh mesh, const std::string& name, const std::string& source, const std::string& key);
  void set_progress(const std::string& stage, double fraction);
  // Removes the oldest uploads and autosaves past the state folder's limits (never those
  // of the open document).
  void trim_state_dir();  // never throws
  void trim_state_dir_or_throw();

  ServeOptions options_;
  Guard guard_;
  std::mutex doc_mutex_;   // one request at a time on the document
  std::mutex open_mutex_;  // one mesh being opened at a time
  std::shared_ptr<Document> doc_;
  mutable std::mutex progress_mutex_;
  Progress progress_;
};

// A stable name for a file's contents (FNV-1a, 16 hex digits): uploads and their autosaves.
std::string content_key(const std::string& bytes);
// A JSON error response.
Response error_response(int status, const std::string& code, const std::string& message);
// The HTTP status for a library error (4xx for every input problem).
int http_status(Status status);
// A file name made from `text`: letters, digits, '-', '_' and '.', at most 60 characters.
std::string safe_file_name(const std::string& text);

}  // namespace icutter::serve
