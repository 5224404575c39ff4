// Known cuts for the browser test (tests/web/ui_test.mjs): for each, a camera, a stroke in
// its pixels, the stroke's points on the mesh in 3D (so the test can project them with the
// page's own camera) and the triangles of the part it should cut out.
//   web_fixture demo OUT.json               the demo's built-in strokes and parts
//   web_fixture mesh MESH SEG COUNT OUT.json simulated strokes along COUNT parts of a
//                                           ground-truth segmentation (.seg per input face)
// Only cases that the core itself cuts with IoU >= 0.95 are written, so that the browser
// test checks the page and the server, not the method.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "icutter/demo.h"
#include "icutter/io.h"
#include "icutter/session.h"
#include "icutter/simulate.h"
#include "icutter/status.h"

using namespace icutter;
using nlohmann::json;

namespace {

double iou(const std::vector<int>& a, const std::vector<char>& truth) {
  int inter = 0, uni = 0;
  std::vector<char> in_a(truth.size(), 0);
  for (int t : a) in_a[t] = 1;
  for (std::size_t t = 0; t < truth.size(); ++t) inter += in_a[t] && truth[t], uni += in_a[t] || truth[t];
  return uni ? static_cast<double>(inter) / uni : 0;
}

json stroke_case(const CutSession& session, const std::string& name, const Camera& camera, const Stroke& stroke,
                 const std::vector<char>& truth, double core_iou) {
  json pixels = json::array(), points = json::array(), part = json::array();
  for (const Eigen::Vector2d& p : stroke) {
    pixels.push_back({p.x(), p.y()});
    const auto hit = session.raycaster().first_hit(camera.ray(p.x(), p.y()));
    points.push_back(hit ? json{hit->point.x(), hit->point.y(), hit->point.z()} : json(nullptr));
  }
  for (std::size_t t = 0; t < truth.size(); ++t)
    if (truth[t]) part.push_back(t);
  return {{"name", name},  {"camera", camera.to_json()}, {"stroke", pixels}, {"points", points},
          {"truth", part}, {"core_iou", core_iou}};
}

// Cuts `stroke` on the segmentation so far and accepts the cut when its IoU with `truth`
// is at least `accept_from`; returns the IoU.
double cut_and_apply(CutSession& session, const Camera& camera, const Stroke& stroke, const std::vector<char>& truth,
                     double accept_from = 0) {
  CutRequest request;
  request.camera = camera;
  request.strokes = {stroke};
  const CutResult result = session.cut(request);
  const double score = iou(result.part_triangles, truth);
  if (score >= accept_from) session.apply(result);
  return score;
}

int demo(const std::string& out) {
  DemoShape shape = demo_shape();
  CutSession session(shape.mesh);
  json cases = json::array();
  for (std::size_t c = 0; c < shape.cuts.cuts.size(); ++c) {
    const CutSpec& spec = shape.cuts.cuts[c];
    std::vector<char> truth(shape.mesh.face_count(), 0);
    for (int t = 0; t < shape.mesh.face_count(); ++t) truth[t] = shape.part_of_face[t] == shape.cut_part[c];
    const double score = cut_and_apply(session, spec.camera, spec.strokes.at(0), truth);
    cases.push_back(
        stroke_case(session, shape.part_names.at(shape.cut_part[c]), spec.camera, spec.strokes.at(0), truth, score));
  }
  std::ofstream(out) << json{{"triangles", shape.mesh.face_count()}, {"cases", cases}}.dump(1);
  return 0;
}

int mesh(const std::string& path, const std::string& seg_path, int count, const std::string& out) {
  CutSession session(load_mesh(path));
  const Mesh& m = session.mesh();
  const std::vector<int> seg = read_seg(seg_path);
  if (static_cast<int>(seg.size()) != m.input_face_count) {
    std::cerr << "web_fixture: " << seg_path << " has " << seg.size() << " labels for " << m.input_face_count
              << " faces\n";
    return 1;
  }
  std::set<int> labels(seg.begin(), seg.end());
  double total = 0;
  for (int t = 0; t < m.face_count(); ++t) total += session.geometry().face_area[t];
  json cases = json::array();
  for (int label : labels) {
    if (static_cast<int>(cases.size()) >= count) break;
    std::vector<char> truth(m.face_count(), 0);
    double area = 0;
    for (int t = 0; t < m.face_count(); ++t)
      if ((truth[t] = seg[m.input_face[t]] == label)) area += session.geometry().face_area[t];
    if (area < 0.02 * total || area > 0.45 * total) continue;
    const auto loops = part_boundary_loops(m, session.geometry().topology, truth);
    if (loops.size() != 1) continue;
    const auto simulated = simulate_stroke(m, session.raycaster(), loops[0]);
    if (!simulated) continue;
    try {
      const double score = cut_and_apply(session, simulated->camera, simulated->stroke, truth, 0.95);
      if (score >= 0.95)
        cases.push_back(stroke_case(session, "segment " + std::to_string(label), simulated->camera, simulated->stroke,
                                    truth, score));
    } catch (const Error&) {  // this part's stroke does not cut: try the next part
    }
  }
  std::ofstream(out) << json{{"triangles", m.face_count()}, {"cases", cases}}.dump(1);
  return cases.size() == static_cast<std::size_t>(count) ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string what = argc > 1 ? argv[1] : "";
    if (what == "demo" && argc == 3) return demo(argv[2]);
    if (what == "mesh" && argc == 6) return mesh(argv[2], argv[3], std::stoi(argv[4]), argv[5]);
  } catch (const std::exception& e) {
    std::cerr << "web_fixture: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "usage: web_fixture demo OUT.json | web_fixture mesh MESH SEG COUNT OUT.json\n";
  return 2;
}
