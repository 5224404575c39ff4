// End-to-end on the Princeton Segmentation Benchmark (PSB): strokes simulated along the
// boundaries of the human ground-truth parts, cut by a CutSession, scored by IoU against
// the ground truth. Needs the PSB subset under <data>/psb (off/<id>.off, seg/<id>/<id>_0.seg,
// models.tsv); skips when it is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "icutter/io.h"
#include "icutter/psb.h"
#include "icutter/session.h"
#include "icutter/simulate.h"
#include "icutter/status.h"
#include "support/test_support.h"

namespace icutter {
namespace {

namespace fs = std::filesystem;

// The PSB's category of a model id (psb.h); "?" outside the benchmark's categories.
std::string category_of(int id) {
  const std::string name = psb_category(id);
  return name.empty() ? "?" : name;
}

// The model ids listed in models.tsv (first column, after the header), in file order.
std::vector<int> listed_models(const fs::path& tsv) {
  std::ifstream in(tsv);
  std::vector<int> ids;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    int id = 0;
    if (fields >> id) ids.push_back(id);
  }
  return ids;
}

// The first `per_category` listed models of every category: a deterministic spread.
std::vector<int> chosen_models(const std::vector<int>& listed, int per_category) {
  std::vector<int> sorted = listed;
  std::sort(sorted.begin(), sorted.end());
  std::map<std::string, int> taken;
  std::vector<int> ids;
  for (int id : sorted) {
    const std::string category = category_of(id);
    if (category == "?" || taken[category] >= per_category) continue;
    ++taken[category];
    ids.push_back(id);
  }
  return ids;
}

// The ground-truth labels per triangle (the segmentation is per input face).
std::vector<int> triangle_labels(const Mesh& mesh, const std::vector<int>& seg) {
  std::vector<int> labels(mesh.face_count());
  for (int t = 0; t < mesh.face_count(); ++t) labels[t] = seg[mesh.input_face[t]];
  return labels;
}

// IoU per input face between the faces labelled 1 in `a` and those where `b` is true.
double iou(const std::vector<int>& a, const std::vector<char>& b) {
  int both = 0, either = 0;
  for (std::size_t f = 0; f < a.size(); ++f) {
    const bool x = a[f] == 1, y = b[f];
    both += x && y;
    either += x || y;
  }
  return either ? double(both) / either : 1.0;
}

// The cut part of a result, per input face (1 = part).
std::vector<int> part_of_input_faces(const Mesh& mesh, const CutResult& result) {
  std::vector<int> labels(mesh.face_count(), 0);
  for (int t : result.part_triangles) labels[t] = 1;
  return input_face_labels(mesh, labels);
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double median(std::vector<double> x) {
  if (x.empty()) return 0;
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 ? x[n / 2] : (x[n / 2 - 1] + x[n / 2]) / 2;
}

double loop_length(const Mesh& mesh, const std::vector<int>& loop) {
  double length = 0;
  for (std::size_t k = 0; k < loop.size(); ++k)
    length += (mesh.V.row(loop[k]) - mesh.V.row(loop[(k + 1) % loop.size()])).norm();
  return length;
}

struct Case {
  int model = 0;
  std::string category;
  int label = 0;
  int faces = 0;
  double area_fraction = 0;
  double visible = 0;  // of the boundary loop, seen by the simulated camera
  double iou = 0;
  double iou_rest = 0;  // the cut part against the rest of the mesh: high when the sides are swapped
  int chosen = 0;
  double value = 0;
  int pairs = 0, samples = 0;
  double ms = 0;
  std::string error;  // StrokeMissesMesh / NoUsableIsoline: a failure
  // Diagnosis of a failure (IoU < 0.9).
  double truth_length = 0, chosen_length = 0;  // the ground-truth loop and the chosen isoline (3D)
  double field_part = 0, field_rest = 0;       // median field on the true part's and the rest's vertices
  int best_isoline = 0;                        // the candidate with the best IoU, in hindsight
  double best_iou = 0;
  std::string candidates;
};

// One line per candidate: index, value, score = centerness * concaveness, gamma, length, T_f inside.
std::string candidate_table(const CutResult& r) {
  std::ostringstream out;
  std::map<std::string, int> dropped;
  for (const StrokeSample& s : r.samples)
    if (!s.used) ++dropped[s.dropped_because];
  for (const auto& [why, n] : dropped) out << "      dropped " << n << " x " << why << "\n";
  char line[200];
  for (const IsolineCandidate& c : r.candidates) {
    if (!c.valid) continue;
    std::snprintf(line, sizeof line,
                  "      %2d  value %.3f  score %.3f = %.3f * %.3f  gamma %9.3f  length %8.4f  T_f %3d%s\n", c.index,
                  c.value, c.score, c.centerness, c.concaveness, c.mean_curvature, c.region.length,
                  c.foreground_in_region, c.index == r.chosen ? "  <- chosen" : "");
    out << line;
  }
  return out.str();
}

// Runs one case on the session; fills the scores and, on a failure, the diagnosis.
void run_case(CutSession& session, const std::vector<int>& seg, const GroundTruthPart& part,
              const SimulatedStroke& stroke, Case& c) {
  const Mesh& mesh = session.mesh();
  std::vector<char> truth(seg.size()), rest(seg.size());
  for (std::size_t f = 0; f < seg.size(); ++f) truth[f] = seg[f] == part.label, rest[f] = !truth[f];
  CutRequest request;
  request.camera = stroke.camera;
  request.strokes = {stroke.stroke};
  const auto start = std::chrono::steady_clock::now();
  CutResult result;
  try {
    result = session.cut(request);
    c.ms = ms_since(start);
  } catch (const Error& e) {
    c.ms = ms_since(start);
    c.error = std::string(status_name(e.status())) + ": " + e.what();
    EXPECT_TRUE(e.status() == Status::StrokeMissesMesh || e.status() == Status::NoUsableIsoline)
        << "model " << c.model << " segment " << c.label << ": " << c.error;
    return;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "model " << c.model << " segment " << c.label << ": " << e.what();
    c.error = e.what();
    return;
  }
  const std::vector<int> cut = part_of_input_faces(mesh, result);
  c.iou = iou(cut, truth);
  c.iou_rest = iou(cut, rest);
  c.chosen = result.chosen;
  c.value = result.candidates[result.chosen - 1].value;
  c.pairs = static_cast<int>(result.pairs.size());
  c.samples = static_cast<int>(result.samples.size());
  if (c.iou >= 0.9) return;

  c.truth_length = loop_length(mesh, part.loops[0]);
  c.chosen_length = result.candidates[result.chosen - 1].region.length;
  std::vector<char> on_part(mesh.vertex_count(), 0);
  for (int t = 0; t < mesh.face_count(); ++t)
    if (truth[mesh.input_face[t]])
      for (int k = 0; k < 3; ++k) on_part[mesh.F(t, k)] = 1;
  std::vector<double> field_part, field_rest;
  for (int v = 0; v < mesh.vertex_count(); ++v) (on_part[v] ? field_part : field_rest).push_back(result.field[v]);
  c.field_part = median(field_part);
  c.field_rest = median(field_rest);
  for (const IsolineCandidate& candidate : result.candidates) {
    if (!candidate.valid) continue;
    CutRequest forced = request;
    forced.isoline = candidate.index;
    double score = 0;
    try {
      score = iou(part_of_input_faces(mesh, session.cut(forced)), truth);
    } catch (const Error& e) {  // NoUsableIsoline: this isoline leaves no whole triangle on a side
      EXPECT_EQ(e.status(), Status::NoUsableIsoline) << e.what();
    }
    if (score > c.best_iou) c.best_iou = score, c.best_isoline = candidate.index;
  }
  c.candidates = candidate_table(result);
}

TEST(PsbSession, StrokesAlongHumanPartBoundariesCutThoseParts) {
  ICUTTER_REQUIRE_DATA(tsv, "psb/models.tsv");
  const fs::path psb = tsv.parent_path();
  const bool verbose = std::getenv("ICUTTER_PSB_VERBOSE") != nullptr;
  const auto start = std::chrono::steady_clock::now();
  const std::vector<int> ids = chosen_models(listed_models(tsv), 3);
  std::vector<Case> cases;
  int without_view = 0;
  std::map<std::string, int> without_view_in;  // per category
  for (int id : ids) {
    const fs::path off = psb / "off" / (std::to_string(id) + ".off");
    const fs::path seg_path = psb / "seg" / std::to_string(id) / (std::to_string(id) + "_0.seg");
    if (!fs::exists(off) || !fs::exists(seg_path)) {
      std::printf("model %d: %s is missing, left out\n", id, (fs::exists(off) ? seg_path : off).c_str());
      continue;
    }
    const std::vector<int> seg = read_seg(seg_path.string());
    CutSession session(load_mesh(off.string()));
    const Mesh& mesh = session.mesh();
    ASSERT_EQ(static_cast<int>(seg.size()), mesh.input_face_count) << seg_path;
    for (const GroundTruthPart& part : ground_truth_parts(mesh, session.geometry(), triangle_labels(mesh, seg))) {
      const auto stroke = simulate_stroke(mesh, session.raycaster(), part.loops[0]);
      if (!stroke) {
        ++without_view;
        ++without_view_in[category_of(id)];
        std::printf("model %d segment %d: no view shows its boundary, left out\n", id, part.label);
        continue;
      }
      Case c;
      c.model = id;
      c.category = category_of(id);
      c.label = part.label;
      c.faces = part.faces;
      c.area_fraction = part.area_fraction;
      c.visible = stroke->visible_fraction;
      run_case(session, seg, part, *stroke, c);
      cases.push_back(std::move(c));
    }
  }

  std::printf("\n%-6s %-10s %4s %7s %6s %5s %6s %6s %4s %6s %9s %7s\n", "model", "category", "seg", "#faces", "area",
              "vis", "IoU", "IoU~", "iso", "value", "pairs", "ms");
  std::vector<double> ious;
  int successes = 0, errors = 0, swapped = 0, selection = 0, no_isoline = 0;
  std::map<std::string, std::pair<int, int>> per_category;  // successes, cases
  for (const auto& [name, count] : without_view_in) per_category[name];
  for (const Case& c : cases) {
    const bool ok = c.iou >= 0.9;
    const bool swap = c.iou_rest > 0.5;
    std::printf("%-6d %-10s %4d %7d %6.3f %5.2f %6.3f %6.3f %4d %6.3f %4d/%4d %7.1f%s%s\n", c.model, c.category.c_str(),
                c.label, c.faces, c.area_fraction, c.visible, c.iou, c.iou_rest, c.chosen, c.value, c.pairs, c.samples,
                c.ms, swap ? "  sides swapped" : "", c.error.empty() ? "" : "  error");
    ious.push_back(c.iou);
    successes += ok;
    per_category[c.category].first += ok;
    per_category[c.category].second += 1;
    if (ok) continue;
    if (!c.error.empty())
      ++errors;
    else if (swap)
      ++swapped;
    else if (c.best_iou >= 0.9)
      ++selection;
    else
      ++no_isoline;
  }

  std::printf(
      "\nfailures (IoU < 0.9): chosen isoline and its length against the true boundary's, the median field "
      "on the true part and on the rest, the best candidate in hindsight\n");
  for (const Case& c : cases) {
    if (c.iou >= 0.9) continue;
    if (!c.error.empty()) {
      std::printf("  %d %s seg %d: %s\n", c.model, c.category.c_str(), c.label, c.error.c_str());
      continue;
    }
    std::printf(
        "  %d %s seg %d: IoU %.3f; isoline %d (%.3f), length %.3f vs %.3f; field %.3f on the part, %.3f "
        "on the rest; best isoline %d: IoU %.3f%s\n",
        c.model, c.category.c_str(), c.label, c.iou, c.chosen, c.value, c.chosen_length, c.truth_length, c.field_part,
        c.field_rest, c.best_isoline, c.best_iou,
        c.best_iou >= 0.9 ? "  (the choice failed)" : "  (no candidate reaches 0.9)");
    if (verbose) std::printf("%s", c.candidates.c_str());
  }
  std::printf("\nper category (IoU >= 0.9 / cases):");
  for (const auto& [name, counts] : per_category) {
    std::printf(" %s %d/%d", name.c_str(), counts.first, counts.second);
    if (without_view_in.count(name)) std::printf(" (+%d without a view)", without_view_in[name]);
    std::printf(",");
  }
  const int n = static_cast<int>(cases.size());
  const double rate = n ? double(successes) / n : 0;
  std::printf(
      "\nfailures: %d errors, %d sides swapped, %d a good isoline existed but another was chosen, %d no "
      "candidate reaches IoU 0.9\n",
      errors, swapped, selection, no_isoline);
  std::printf(
      "%zu models, %d cases (%d more parts without a view of their boundary): IoU >= 0.9 in %d = %.1f%%, "
      "median IoU %.3f, %.1f s\n",
      ids.size(), n, without_view, successes, 100 * rate, median(ious), ms_since(start) / 1000);

  ASSERT_GE(n, 30);
  // Measured (Release, 3 models a category, segmentation _0, default options): 198 of 213
  // cases = 93.0% with IoU >= 0.9, median IoU 0.981, with the cut refined onto the creases
  // near the isoline (crease cost to the power 0.25) and pulled along the stroke's lines
  // (196 = 92.0%, median 0.980, with Katz and Tal's linear crease cost; 194 = 91.1%, median 0.978, with
  // stop 11's pull toward the used samples' points and a band of 3 spacings; 187 = 87.8%,
  // median 0.974, with the isoline itself as the cut; 186 =
  // 87.3% also with kmin < 0 as the concavity test; 176 = 82.6% also with the paper's
  // k_gamma 5, the nearness factor at radius 1 and no part size factor). Before the
  // isovalues were spread over the field's range (and with ALGORITHM.md's H < 0 concavity
  // and feature points) it was 137 = 64.3%, median 0.939: the averaged field of point pairs
  // lies in a narrow band around 0.5, between two of the paper's isovalues i / 16. The
  // printed diagnosis splits the failures. The threshold sits about 8 points below the
  // measured rate.
  EXPECT_GE(rate, 0.83) << "IoU >= 0.9 in " << successes << " of " << n << " cases";
}

// The fast field (one factorization, sparse forward solves) equals the paper's per-pair
// Dirichlet solves on real meshes.
TEST(PsbSession, FastFieldEqualsPerPairFieldOnRealMeshes) {
  ICUTTER_REQUIRE_DATA(psb, "psb/off");
  for (int id : {1, 285, 381}) {
    ICUTTER_REQUIRE_DATA(off, "psb/off/" + std::to_string(id) + ".off");
    ICUTTER_REQUIRE_DATA(seg_path, "psb/seg/" + std::to_string(id) + "/" + std::to_string(id) + "_0.seg");
    const std::vector<int> seg = read_seg(seg_path.string());
    CutSession session(load_mesh(off.string()));
    const Mesh& mesh = session.mesh();
    ASSERT_EQ(static_cast<int>(seg.size()), mesh.input_face_count);
    // The first part with a view; when the default zoom limit leaves none (coarse meshes:
    // the loops then project below the simulator's minimum stroke length), a closer camera.
    std::optional<SimulatedStroke> stroke;
    int label = -1;
    StrokeSimulation simulation;
    for (double max_edge_px : {simulation.max_edge_px, 50.0}) {
      simulation.max_edge_px = max_edge_px;
      for (const GroundTruthPart& part : ground_truth_parts(mesh, session.geometry(), triangle_labels(mesh, seg)))
        if ((stroke = simulate_stroke(mesh, session.raycaster(), part.loops[0], simulation))) {
          label = part.label;
          break;
        }
      if (stroke) break;
    }
    ASSERT_TRUE(stroke) << "model " << id << ": no part with a visible boundary";
    CutRequest request;
    request.camera = stroke->camera;
    request.strokes = {stroke->stroke};
    const CutResult fast = session.cut(request);
    request.method = FieldMethod::PerPair;
    const CutResult slow = session.cut(request);
    ASSERT_EQ(fast.pairs.size(), slow.pairs.size());
    const double difference = (fast.field - slow.field).lpNorm<Eigen::Infinity>();
    std::printf(
        "model %d (%d vertices) segment %d (stroke with max_edge_px %g), %zu pairs: field fast %.1f ms, per pair "
        "%.1f ms (%.0fx), max |difference| %.2e\n",
        id, mesh.vertex_count(), label, simulation.max_edge_px, fast.pairs.size(), fast.timings.field,
        slow.timings.field, slow.timings.field / std::max(fast.timings.field, 1e-3), difference);
    EXPECT_LT(difference, 1e-8) << "model " << id;
    EXPECT_EQ(fast.field_used == FieldMethod::Naive, slow.field_used == FieldMethod::Naive) << "model " << id;
    EXPECT_EQ(fast.chosen, slow.chosen) << "model " << id;
    EXPECT_EQ(fast.part_triangles, slow.part_triangles) << "model " << id;
  }
}

}  // namespace
}  // namespace icutter
