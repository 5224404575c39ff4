// The document's routes: state, binary mesh data, cuts, parts, undo, sessions, exports.
#include <cstring>
#include <filesystem>

#include "icutter/io.h"
#include "icutter/status.h"
#include "server.h"

namespace icutter::serve {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Deeper JSON than any cut file needs (a cut file is at most 6 levels deep) is refused as it
// is parsed: copying or destroying a value nested 100,000 deep overflows the stack.
constexpr int kMaxJsonDepth = 32;

json parse_body(const Request& request) {
  if (request.body.empty()) return json::object();
  const json::parser_callback_t shallow = [](int depth, json::parse_event_t event, json&) {
    if (depth > kMaxJsonDepth &&
        (event == json::parse_event_t::object_start || event == json::parse_event_t::array_start))
      throw Error(Status::ParseError,
                  "the request body is nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    return true;
  };
  try {
    return json::parse(request.body, shallow);
  } catch (const json::exception& e) {
    throw Error(Status::ParseError, std::string("the request body is not valid JSON: ") + e.what());
  }
}

json object_body(const Request& request) {
  json body = parse_body(request);
  if (!body.is_object()) throw Error(Status::InvalidCutFile, "the request body must be a JSON object");
  return body;
}

int label_of(const json& body) {
  if (!body.contains("label") || !body["label"].is_number_integer())
    throw Error(Status::InvalidCutFile, "label must be an integer");
  const long long label = body["label"].get<long long>();
  if (label < 0 || label > 1'000'000) throw Error(Status::InvalidCutFile, "label is out of range");
  return static_cast<int>(label);
}

template <class T>
void append(std::string& out, const T& value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

// The per-pair field takes seconds to minutes on a big mesh and would hold the document
// that long: the server computes the fast field (or the naive one) only.
void refuse_slow_methods(const CutFile& file) {
  for (const CutSpec& spec : file.cuts)
    if (spec.method == FieldMethod::PerPair)
      throw Error(Status::InvalidCutFile,
                  "method \"icutter-per-pair\" is not served (it takes minutes on big meshes): use icutter cut");
}

Response binary(std::string body) {
  Response r;
  r.content_type = "application/octet-stream";
  r.body = std::move(body);
  return r;
}

Response state_response(Document& doc, json extra = json::object()) {
  extra["state"] = doc.state_json();
  Response r;
  r.body = json_text(extra);
  return r;
}

Response attachment(std::string body, const std::string& filename, const std::string& type) {
  Response r;
  r.content_type = type;
  r.body = std::move(body);
  r.filename = filename;
  return r;
}

Response export_part(const Request& request, Document& doc) {
  auto get = [&](const std::string& key, const std::string& fallback) {
    const auto it = request.query.find(key);
    return it == request.query.end() ? fallback : it->second;
  };
  const std::string label_text = get("label", "");
  int label = -1;
  try {
    std::size_t used = 0;
    label = std::stoi(label_text, &used);
    if (used != label_text.size()) label = -1;
  } catch (const std::exception&) {
  }
  const int labels = static_cast<int>(doc.state().parts.size());
  if (label < 0 || label >= labels)
    throw Error(Status::InvalidCutFile, "label must be an integer from 0 to " + std::to_string(labels - 1));
  const std::string format = get("format", "obj");
  if (format != "obj" && format != "ply") throw Error(Status::UnsupportedFormat, "format must be obj or ply");
  const std::string cap = get("cap", "0");
  if (cap != "0" && cap != "1") throw Error(Status::InvalidCutFile, "cap must be 0 or 1");
  RowMatrixX3d V;
  RowMatrixX3i F;
  doc.session().split_mesh().part(label, cap == "1", V, F);
  if (F.rows() == 0) throw Error(Status::EmptyMesh, "part " + std::to_string(label) + " has no triangles");
  const std::string name = safe_file_name(fs::path(doc.name()).stem().string() + "_part" + std::to_string(label) + "_" +
                                          doc.state().parts[label].name) +
                           "." + format;
  std::string bytes = mesh_file_bytes(format, V, F);
  return attachment(std::move(bytes), name, format == "obj" ? "model/obj" : "application/octet-stream");
}

}  // namespace

Response Server::route_document(const Request& request, Document& doc) {
  const std::string& path = request.path;
  const bool get = request.method == "GET" || request.method == "HEAD";
  const bool post = request.method == "POST";
  const std::string stem = safe_file_name(fs::path(doc.name()).stem().string());
  if (get) {
    if (path == "/api/state") return state_response(doc);
    if (path == "/api/mesh.bin") {
      const Mesh& m = doc.session().mesh();
      std::string out;
      out.reserve(8 + 12 * static_cast<std::size_t>(m.vertex_count() + m.face_count()));
      append(out, static_cast<std::uint32_t>(m.vertex_count()));
      append(out, static_cast<std::uint32_t>(m.face_count()));
      for (int v = 0; v < m.vertex_count(); ++v)
        for (int k = 0; k < 3; ++k) append(out, static_cast<float>(m.V(v, k)));
      for (int f = 0; f < m.face_count(); ++f)
        for (int k = 0; k < 3; ++k) append(out, static_cast<std::uint32_t>(m.F(f, k)));
      return binary(std::move(out));
    }
    if (path == "/api/parts.bin") {
      std::string out;
      const int labels = static_cast<int>(doc.state().parts.size());
      append(out, static_cast<std::uint32_t>(labels));
      for (int l = 0; l < labels; ++l) {
        RowMatrixX3d V;
        RowMatrixX3i F;
        doc.session().split_mesh().part(l, false, V, F);
        append(out, static_cast<std::uint32_t>(V.rows()));
        append(out, static_cast<std::uint32_t>(F.rows()));
        for (Eigen::Index v = 0; v < V.rows(); ++v)
          for (int k = 0; k < 3; ++k) append(out, static_cast<float>(V(v, k)));
        for (Eigen::Index f = 0; f < F.rows(); ++f)
          for (int k = 0; k < 3; ++k) append(out, static_cast<std::uint32_t>(F(f, k)));
      }
      return binary(std::move(out));
    }
    if (path == "/api/labels.bin") {
      std::string out;
      for (int l : doc.session().triangle_labels()) append(out, static_cast<std::int32_t>(l));
      return binary(std::move(out));
    }
    if (path == "/api/pending.bin") {
      const std::vector<std::uint8_t> mask = doc.pending_mask();
      if (mask.empty()) return error_response(404, "NoPendingCut", "there is no pending cut");
      return binary(std::string(mask.begin(), mask.end()));
    }
    if (path == "/api/export/part") return export_part(request, doc);
    if (path == "/api/export/labels.seg") {
      const std::vector<int> labels = doc.session().input_face_labels();
      return attachment(seg_file_bytes(labels), stem + ".seg", "text/plain");
    }
    if (path == "/api/export/session.json")
      return attachment(json_text(doc.session_file_json(), 1) + "\n", stem + "_cuts.json", "application/json");
  }
  if (post) {
    if (path == "/api/cut") {
      const json body = object_body(request);
      const CutFile file = parse_cut_file(body);
      if (file.cuts.size() != 1) throw Error(Status::InvalidCutFile, "POST /api/cut takes one cut");
      if (file.cuts[0].strokes.empty()) throw Error(Status::InvalidCutFile, "strokes is empty");
      refuse_slow_methods(file);
      json cut = doc.set_pending(file.cuts[0]);
      return state_response(doc, {{"cut", std::move(cut)}});
    }
    if (path == "/api/accept") {
      const json body = object_body(request);
      std::optional<std::string> name;
      if (body.contains("name")) {
        if (!body["name"].is_string()) throw Error(Status::InvalidCutFile, "name must be a string");
        name = body["name"].get<std::string>();
      }
      const int label = doc.accept(name);
      return state_response(doc, {{"label", label}});
    }
    if (path == "/api/discard") {
      doc.discard();
      return state_response(doc);
    }
    if (path == "/api/part") {
      const json body = object_body(request);
      std::optional<std::string> name;
      std::optional<bool> visible;
      if (body.contains("name")) {
        if (!body["name"].is_string()) throw Error(Status::InvalidCutFile, "name must be a string");
        name = body["name"].get<std::string>();
      }
      if (body.contains("visible")) {
        if (!body["visible"].is_boolean()) throw Error(Status::InvalidCutFile, "visible must be true or false");
        visible = body["visible"].get<bool>();
      }
      if (!name && !visible) throw Error(Status::InvalidCutFile, "give name or visible");
      doc.set_part(label_of(body), name, visible);
      return state_response(doc);
    }
    if (path == "/api/delete") {
      const int removed = doc.delete_part(label_of(object_body(request)));
      return state_response(doc, {{"removed_cuts", removed}});
    }
    if (path == "/api/clear") {
      doc.clear();
      return state_response(doc);
    }
    if (path == "/api/undo") return state_response(doc, {{"done", doc.undo()}});
    if (path == "/api/redo") return state_response(doc, {{"done", doc.redo()}});
    if (path == "/api/session") {
      const json body = object_body(request);
      refuse_slow_methods(parse_cut_file(body));
      doc.open_cut_file(body);
      return state_response(doc);
    }
  }
  static const char* known[] = {"/api/state",
                                "/api/mesh.bin",
                                "/api/labels.bin",
                                "/api/parts.bin",
                                "/api/pending.bin",
                                "/api/export/part",
                                "/api/export/labels.seg",
                                "/api/export/session.json",
                                "/api/cut",
                                "/api/accept",
                                "/api/discard",
                                "/api/part",
                                "/api/delete",
                                "/api/clear",
                                "/api/undo",
                                "/api/redo",
                                "/api/session"};
  for (const char* k : known)
    if (path == k) return error_response(405, "MethodNotAllowed", request.method + " is not allowed on " + path);
  return error_response(404, "NotFound", "no such route: " + path);
}

}  // namespace icutter::serve
