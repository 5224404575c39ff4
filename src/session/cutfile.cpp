#include "icutter/cutfile.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "icutter/status.h"

namespace icutter {

namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& where, const std::string& what) {
  throw Error(Status::InvalidCutFile, where + " " + what);
}

Stroke parse_stroke(const json& j, const std::string& where) {
  if (!j.is_array()) bad(where, "must be an array of [x, y] pixel positions");
  Stroke stroke;
  stroke.reserve(j.size());
  for (std::size_t k = 0; k < j.size(); ++k) {
    const json& p = j[k];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      bad(where + "[" + std::to_string(k) + "]", "must be [x, y] numbers");
    stroke.emplace_back(p[0].get<double>(), p[1].get<double>());
  }
  return stroke;
}

// A camera at `path` of the cut file: its errors name the path ("cuts[0].camera.eye ...").
Camera parse_camera(const json& j, const std::string& path) {
  try {
    return Camera::from_json(j);
  } catch (const Error& e) {
    throw Error(e.status(), (path.empty() ? "" : path + ".") + e.what());
  }
}

CutSpec parse_cut(const json& j, const std::string& where) {
  if (!j.is_object()) bad(where, "must be an object with \"camera\" and \"strokes\"");
  CutSpec spec;
  if (!j.contains("camera")) bad(where + ".camera", "is missing");
  spec.camera = parse_camera(j["camera"], where);
  if (!j.contains("strokes")) bad(where + ".strokes", "is missing");
  const json& strokes = j["strokes"];
  if (!strokes.is_array()) bad(where + ".strokes", "must be an array of strokes");
  for (std::size_t s = 0; s < strokes.size(); ++s)
    spec.strokes.push_back(parse_stroke(strokes[s], where + ".strokes[" + std::to_string(s) + "]"));
  if (j.contains("stroke_cameras")) {
    const json& cameras = j["stroke_cameras"];
    if (!cameras.is_array() || cameras.size() != spec.strokes.size())
      bad(where + ".stroke_cameras", "must be an array of one camera (or null) per stroke");
    for (std::size_t s = 0; s < cameras.size(); ++s)
      spec.stroke_cameras.push_back(cameras[s].is_null()
                                        ? spec.camera
                                        : parse_camera(cameras[s], where + (where.empty() ? "" : ".") +
                                                                       "stroke_cameras[" + std::to_string(s) + "]"));
  }
  if (j.contains("flip")) {
    if (!j["flip"].is_boolean()) bad(where + ".flip", "must be true or false");
    spec.flip = j["flip"].get<bool>();
  }
  if (j.contains("isoline")) {
    const json& iso = j["isoline"];
    if (!iso.is_number_integer() || iso.get<long long>() < 1 || iso.get<long long>() > 15)
      bad(where + ".isoline", "must be an integer from 1 to 15");
    spec.isoline = iso.get<int>();
  }
  if (j.contains("method")) {
    if (!j["method"].is_string()) bad(where + ".method", "must be \"icutter\", \"icutter-per-pair\" or \"naive\"");
    try {
      spec.method = parse_field_method(j["method"].get<std::string>());
    } catch (const Error& e) {
      bad(where + ".method", "must be \"icutter\", \"icutter-per-pair\" or \"naive\"");
    }
  }
  return spec;
}

json point_json(const Eigen::Vector3d& p) {
  return json::array({p.x(), p.y(), p.z()});
}

}  // namespace

const char* field_method_name(FieldMethod method) {
  switch (method) {
    case FieldMethod::Fast:
      return "icutter";
    case FieldMethod::PerPair:
      return "icutter-per-pair";
    case FieldMethod::Naive:
      return "naive";
  }
  return "icutter";
}

FieldMethod parse_field_method(const std::string& name) {
  if (name == "icutter") return FieldMethod::Fast;
  if (name == "icutter-per-pair") return FieldMethod::PerPair;
  if (name == "naive") return FieldMethod::Naive;
  throw Error(Status::InvalidCutFile, "unknown method \"" + name + "\" (icutter, icutter-per-pair or naive)");
}

CutFile parse_cut_file(const json& j) {
  if (!j.is_object()) throw Error(Status::InvalidCutFile, "the cut file must be a JSON object");
  CutFile file;
  if (j.contains("cuts")) {
    if (j.contains("version") && !(j["version"].is_number_integer() && j["version"].get<long long>() == 1))
      bad("version", "must be 1");
    const json& cuts = j["cuts"];
    if (!cuts.is_array()) bad("cuts", "must be an array");
    for (std::size_t c = 0; c < cuts.size(); ++c)
      file.cuts.push_back(parse_cut(cuts[c], "cuts[" + std::to_string(c) + "]"));
  } else {
    file.cuts.push_back(parse_cut(j, ""));
  }
  return file;
}

CutFile read_cut_file(const std::string& path, std::uint64_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(Status::FileNotFound, "the cut file is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(Status::FileNotFound, "cannot open the cut file");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_bytes)
    throw Error(Status::TooLarge, "the cut file has " + std::to_string(size) + " bytes, more than the limit of " +
                                      std::to_string(max_bytes));
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw Error(Status::ParseError, std::string("the cut file is not valid JSON: ") + e.what());
  }
  return parse_cut_file(j);
}

json cut_file_json(const CutFile& file) {
  json cuts = json::array();
  for (const CutSpec& spec : file.cuts) {
    json strokes = json::array();
    for (const Stroke& s : spec.strokes) {
      json stroke = json::array();
      for (const Eigen::Vector2d& p : s) stroke.push_back({p.x(), p.y()});
      strokes.push_back(stroke);
    }
    json cut = {{"camera", spec.camera.to_json()}, {"strokes", strokes}};
    if (!spec.stroke_cameras.empty()) {
      json cameras = json::array();
      for (const Camera& c : spec.stroke_cameras) cameras.push_back(c.to_json());
      cut["stroke_cameras"] = cameras;
    }
    if (spec.flip) cut["flip"] = true;
    if (spec.isoline) cut["isoline"] = spec.isoline;
    if (spec.method) cut["method"] = field_method_name(*spec.method);
    cuts.push_back(cut);
  }
  return {{"version", 1}, {"cuts", cuts}};
}

CutRequest to_request(const CutSpec& spec, std::optional<FieldMethod> method_override) {
  CutRequest request;
  request.camera = spec.camera;
  request.strokes = spec.strokes;
  request.stroke_cameras = spec.stroke_cameras;
  request.flip = spec.flip;
  request.isoline = spec.isoline;
  request.method = method_override ? *method_override : spec.method.value_or(FieldMethod::Fast);
  return request;
}

json cut_result_json(const CutSession& session, const CutResult& result, int label) {
  const Mesh& mesh = session.mesh();
  auto input_vertex = [&](int v) { return mesh.input_vertex.empty() ? v : mesh.input_vertex[v]; };
  json used = json::array(), dropped = json::array();
  for (const StrokeSample& s : result.samples) {
    if (s.used)
      used.push_back({{"stroke", s.stroke},
                      {"pixel", {s.pixel.x(), s.pixel.y()}},
                      {"foreground", input_vertex(s.pair.foreground)},
                      {"background", input_vertex(s.pair.background)},
                      {"k", s.k},
                      {"mu", s.pair.mu}});
    else
      dropped.push_back({{"stroke", s.stroke}, {"pixel", {s.pixel.x(), s.pixel.y()}}, {"reason", s.dropped_because}});
  }
  json isolines = json::array();
  for (const IsolineCandidate& c : result.candidates)
    isolines.push_back({{"index", c.index},
                        {"value", c.value},
                        {"valid", c.valid},
                        {"centerness", c.centerness},
                        {"mean_kmin", c.mean_curvature},
                        {"concaveness", c.concaveness},
                        {"near_stroke", c.near_stroke},
                        {"stroke_coverage", c.stroke_coverage},
                        {"part_fraction", c.part_fraction},
                        {"score", c.score},
                        {"length", c.region.length}});
  json polylines = json::array();
  for (const Polyline& line : result.cut) {
    json points = json::array();
    for (const EdgePoint& p : line.points) points.push_back(point_json(p.position));
    polylines.push_back({{"closed", line.closed}, {"points", points}});
  }
  int part_faces = 0;
  if (label >= 0)
    for (int l : session.input_face_labels()) part_faces += l == label;
  return {{"segment", result.segment},
          {"label", label},
          {"part",
           {{"label", label},
            {"faces", part_faces},
            {"triangles", result.part_triangles.size()},
            {"area", result.part_area},
            {"segment_area", result.segment_area},
            {"is_region_above_isoline", result.part_is_region}}},
          {"flip", result.flipped},
          {"turned_strokes", result.turned_strokes},
          // The field whose isoline is the cut: the averaged one, or the naive one when its
          // candidates scored higher (CutOptions::naive_candidates).
          {"field", result.field_used == FieldMethod::Naive ? "naive" : "averaged"},
          {"pairs", {{"used", used}, {"dropped", dropped}}},
          {"isolines", isolines},
          {"chosen", result.chosen},
          {"chosen_value", result.candidates.at(result.chosen - 1).value},
          {"cut", polylines},
          {"refined", result.refined},
          // The refined cut's cost per length (CutOptions::rerank_count chose by it).
          {"cut_mean_cost", result.cut_mean_cost},
          {"timings_ms",
           {{"factor", result.timings.factor},
            {"sampling", result.timings.sampling},
            {"field", result.timings.field},
            {"isolines", result.timings.isolines},
            {"refine", result.timings.refine},
            {"total", result.timings.total}}}};
}

}  // namespace icutter
