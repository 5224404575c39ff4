#include "icutter/session.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <map>
#include <optional>
#include <sstream>

#include "icutter/status.h"

namespace icutter {

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// The fraction of a triangle's area where the linear field is >= value.
double area_fraction_above(double f0, double f1, double f2, double value) {
  const double f[3] = {f0, f1, f2};
  int above = 0;
  for (double x : f) above += x >= value;
  if (above == 0) return 0;
  if (above == 3) return 1;
  // The lone corner a and the fractions along its two edges to the isoline.
  int a = 0;
  const bool lone_up = above == 1;
  while ((f[a] >= value) != lone_up) ++a;
  const double fa = f[a], fb = f[(a + 1) % 3], fc = f[(a + 2) % 3];
  const double tb = (value - fa) / (fb - fa), tc = (value - fa) / (fc - fa);
  const double lone = tb * tc;
  return lone_up ? lone : 1 - lone;
}

}  // namespace

struct CutSession::Segment {
  std::vector<char> faces;     // #F
  std::vector<char> vertices;  // #V
  Eigen::SparseMatrix<double> laplacian;
  std::unique_ptr<HarmonicSolver> solver;
  double area = 0;
  int triangle_count = 0;   // of the segment
  double laplacian_ms = 0;  // assembling the segment's Laplacian
  double factor_ms = 0;     // and factoring it
  bool factor_reported = false;
};

CutSession::CutSession(Mesh mesh, SessionOptions options) : mesh_(std::move(mesh)), options_(std::move(options)) {
  if (mesh_.face_count() == 0) throw Error(Status::EmptyMesh, "the mesh has no triangles");
  const auto start = std::chrono::steady_clock::now();
  auto progress = [&](const char* stage, double fraction) {
    if (options_.progress) options_.progress(stage, fraction);
  };
  progress("geometry", 0.0);
  auto t = std::chrono::steady_clock::now();
  geometry_ = compute_geometry(mesh_, options_.concavity);
  precompute_.geometry = ms_since(t);
  progress("laplacian", 0.3);
  t = std::chrono::steady_clock::now();
  weights_ = edge_weights(mesh_, geometry_, options_.weights);
  precompute_.laplacian = ms_since(t);
  // The ray-casting scene needs only the mesh: it is built on another thread while the
  // ordering (single-threaded METIS on big meshes) and the factorization run.
  auto build_raycaster = std::async(std::launch::async, [this] {
    const auto begin = std::chrono::steady_clock::now();
    auto raycaster = std::make_unique<RayCaster>(mesh_);
    return std::make_pair(std::move(raycaster), ms_since(begin));
  });
  triangle_labels_.assign(mesh_.face_count(), 0);
  split_ = SplitMesh(mesh_);
  sweep_ = std::make_unique<SweepWorkspace>();
  naive_sweep_ = std::make_unique<SweepWorkspace>();
  progress("factorization and ray casting", 0.4);
  const Segment& whole = segment(0);
  auto [raycaster, raycast_ms] = build_raycaster.get();
  raycaster_ = std::move(raycaster);
  precompute_.raycast = raycast_ms;
  precompute_.laplacian += whole.laplacian_ms;
  precompute_.ordering = whole.solver->ordering_ms();
  precompute_.factor = whole.factor_ms - precompute_.ordering;
  segments_[0]->factor_reported = true;
  precompute_.total = ms_since(start);
  progress("done", 1.0);
}

CutSession::~CutSession() = default;

void CutSession::reset() {
  triangle_labels_.assign(mesh_.face_count(), 0);
  label_count_ = 1;
  split_ = SplitMesh(mesh_);
  auto whole = std::move(segments_[0]);
  segments_.clear();
  // Segment 0 is the whole mesh again only if no cut had changed it.
  if (whole && static_cast<int>(std::count(whole->faces.begin(), whole->faces.end(), 1)) == mesh_.face_count())
    segments_[0] = std::move(whole);
}

const CutSession::Segment& CutSession::segment(int label) {
  if (auto it = segments_.find(label); it != segments_.end()) return *it->second;
  auto seg = std::make_unique<Segment>();
  const int nf = mesh_.face_count();
  seg->faces.assign(nf, 0);
  seg->vertices.assign(mesh_.vertex_count(), 0);
  std::vector<char> edge_used(geometry_.topology.edges.rows(), 0);
  for (int f = 0; f < nf; ++f) {
    if (triangle_labels_[f] != label) continue;
    seg->faces[f] = 1;
    seg->area += geometry_.face_area[f];
    ++seg->triangle_count;
    for (int k = 0; k < 3; ++k) {
      seg->vertices[mesh_.F(f, k)] = 1;
      edge_used[geometry_.topology.face_edges(f, k)] = 1;
    }
  }
  auto t = std::chrono::steady_clock::now();
  seg->laplacian = laplacian(mesh_.vertex_count(), geometry_.topology.edges, weights_, &edge_used);
  seg->laplacian_ms = ms_since(t);
  t = std::chrono::steady_clock::now();
  seg->solver = std::make_unique<HarmonicSolver>(seg->laplacian);
  seg->factor_ms = ms_since(t);
  return *segments_.emplace(label, std::move(seg)).first->second;
}

CutResult CutSession::cut(const CutRequest& request) {
  const auto start = std::chrono::steady_clock::now();
  CutResult result;
  // 3.1 sampling
  auto t = std::chrono::steady_clock::now();
  SamplingContext context{&request.camera, raycaster_.get(), &geometry_.curvatures.kmin, &geometry_.concave,
                          &geometry_.components.of_vertex};
  context.stroke_cameras = &request.stroke_cameras;
  context.mesh = &mesh_;
  context.topology = &geometry_.topology;
  result.samples = sample_strokes(request.strokes, context, options_.sampling);
  // The segment the strokes lie on: the label most of the stroke samples hit.
  std::map<int, int> votes;
  for (const StrokeSample& s : result.samples)
    if (s.face >= 0) ++votes[triangle_labels_[s.face]];
  if (votes.empty()) {
    if (label_count_ > 1)
      throw Error(Status::StrokeMissesMesh, "the stroke does not lie on the mesh: no stroke point hits it");
    votes[0] = 1;
  }
  result.segment = votes.begin()->first;
  for (const auto& [label, count] : votes)
    if (count > votes[result.segment]) result.segment = label;
  const Segment& seg = segment(result.segment);
  if (!seg.factor_reported) {  // a new segment's factorization is reported apart from the stroke
    result.timings.factor = seg.laplacian_ms + seg.factor_ms;
    segments_[result.segment]->factor_reported = true;
  }
  restrict_pairs(result.samples, seg.vertices, "a point lies outside the segment the stroke is on");
  for (StrokeSample& s : result.samples)
    if (s.used && seg.solver->component_of(s.pair.foreground) != seg.solver->component_of(s.pair.background)) {
      s.used = false;
      s.dropped_because = "the foreground and background points lie on different components";
    }
  result.turned_strokes = orient_strokes_alike(result.samples, *seg.solver);
  result.pairs = used_pairs(result.samples);
  result.timings.sampling = ms_since(t) - result.timings.factor;
  if (result.pairs.empty()) {
    std::map<std::string, int> reasons;
    for (const StrokeSample& s : result.samples) ++reasons[s.dropped_because];
    std::ostringstream why;
    why << "the stroke does not cross the mesh: no foreground/background pair left of " << result.samples.size()
        << " samples";
    for (const auto& [reason, count] : reasons) why << "; " << count << " x " << reason;
    throw Error(Status::StrokeMissesMesh, why.str());
  }

  // 3.2 field. The naive field's candidates compete (CutOptions::naive_candidates): from the
  // same factor its field comes with the averaged one, sharing their solves; for the
  // paper's per-pair way it is factored afresh, beside the averaged field's candidates.
  const bool with_naive = options_.cut.naive_candidates && request.method != FieldMethod::Naive &&
                          static_cast<int>(result.pairs.size()) <= options_.cut.naive_max_pairs;
  Eigen::VectorXd other_field;
  t = std::chrono::steady_clock::now();
  switch (request.method) {
    case FieldMethod::Fast:
      if (with_naive)
        seg.solver->averaged_and_naive_field(result.pairs, result.field, other_field);
      else
        result.field = seg.solver->averaged_field(result.pairs);
      break;
    case FieldMethod::PerPair:
      result.field = per_pair_field(seg.laplacian, result.pairs);
      break;
    case FieldMethod::Naive:
      result.field = naive_field(seg.laplacian, result.pairs);
      break;
  }
  result.field_used = request.method;
  result.timings.field = ms_since(t);

  // 3.3 isolines, the choice, the part
  t = std::chrono::steady_clock::now();
  std::vector<int> stroke_vertices;
  for (const StrokeSample& s : result.samples)
    if (s.used && s.vertex >= 0) stroke_vertices.push_back(s.vertex);
  // The naive field's candidates are made beside the averaged field's, with their own workspace.
  std::vector<IsolineCandidate> other_candidates;
  // Isolated: a thread waiting for the naive task takes no unrelated work (another model's
  // whole cut, in eval).
  tbb::this_task_arena::isolate([&] {
    tbb::task_group naive_task;
    if (with_naive)
      naive_task.run([&] {
        try {
          if (request.method == FieldMethod::PerPair) other_field = naive_field(seg.laplacian, result.pairs);
          if (other_field.size() == 0) return;  // no finite charges: the averaged field alone
          other_candidates = isoline_candidates(mesh_, geometry_, other_field, seg.faces, result.pairs, options_.cut,
                                                naive_sweep_.get(), stroke_vertices);
        } catch (const Error&) {  // a competitor that fails leaves the averaged field alone
          other_candidates.clear();
        }
      });
    try {
      result.candidates = isoline_candidates(mesh_, geometry_, result.field, seg.faces, result.pairs, options_.cut,
                                             sweep_.get(), stroke_vertices);
    } catch (...) {
      naive_task.wait();
      throw;
    }
    naive_task.wait();
  });
  // The field whose best candidate scores higher makes the cut; the other waits in case
  // that cut leaves no whole triangle on one side (a mesh of a few triangles).
  FieldMethod other_method = FieldMethod::Naive;
  if (with_naive) {
    const int mine = choose_isoline(result.candidates), other = choose_isoline(other_candidates);
    if (other > 0 && (mine == 0 || other_candidates[other - 1].score >
                                       options_.cut.naive_margin * result.candidates[mine - 1].score)) {
      std::swap(result.field, other_field);
      std::swap(result.candidates, other_candidates);
      other_method = result.field_used;
      result.field_used = FieldMethod::Naive;
    }
  }
  // The refined cut's costs depend on the stroke and the pairs, not on the field or the
  // candidate: made once for every trial of both fields. Only the plane into the rest
  // (CutPlaneNormal::IntoRest) depends on the candidate's side; refine fits it per trial.
  std::optional<RefineCosts> costs;
  if (options_.cut.refine_band > 0) costs = refine_costs(result, stroke_vertices);
  const RefineCosts* refine_with = costs ? &*costs : nullptr;
  try {
    cut_best(result, request, seg, refine_with, t);
  } catch (const Error& e) {
    if (e.status() != Status::NoUsableIsoline || choose_isoline(other_candidates) == 0) throw;
    result.field = std::move(other_field);
    result.candidates = std::move(other_candidates);
    result.field_used = other_method;
    cut_best(result, request, seg, refine_with, t);
  }
  result.timings.total = ms_since(start) - result.timings.factor;
  return result;
}

void CutSession::cut_best(CutResult& result, const CutRequest& request, const Segment& seg,
                          const RefineCosts* refine_with, std::chrono::steady_clock::time_point isolines_start) const {
  const CutOptions& options = options_.cut;
  std::vector<int> top;  // the valid candidates, best score first
  for (const IsolineCandidate& c : result.candidates)
    if (c.valid) top.push_back(c.index);
  const auto score = [&](int index) { return result.candidates[index - 1].score; };
  std::stable_sort(top.begin(), top.end(), [&](int a, int b) { return score(a) > score(b); });
  top.resize(std::min<std::size_t>(top.size(), std::max(options.rerank_count, 0)));
  if (request.isoline != 0 || !refine_with || top.size() < 2 || seg.triangle_count > options.rerank_max_triangles) {
    cut_part(result, request, seg, refine_with, isolines_start);
    return;
  }
  const auto trials_start = std::chrono::steady_clock::now();
  const double isolines_ms = ms_since(isolines_start);
  std::vector<CutResult> trials(top.size(), result);
  std::vector<double> merit(top.size(), 0);
  std::vector<std::exception_ptr> failed(top.size());  // set: that trial threw
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(std::size_t(0), top.size(), [&](std::size_t i) {
      // Caught here, not let through parallel_for: an exception would cancel the other
      // trials' own parallel loops half done.
      try {
        CutRequest forced = request;
        forced.isoline = top[i];
        cut_part(trials[i], forced, seg, refine_with, isolines_start);
        merit[i] = score(top[i]) * std::pow(trials[i].cut_mean_cost, -options.rerank_power) *
                   std::exp(-options.rerank_plane_weight * off_plane_ratio(trials[i].cut));
      } catch (...) {
        failed[i] = std::current_exception();
      }
    });
  });
  std::size_t best = top.size();
  for (std::size_t i = 0; i < top.size(); ++i) {
    if (!failed[i]) {
      if (best == top.size() || merit[i] > merit[best]) best = i;
      continue;
    }
    try {  // anything but a candidate that leaves no whole triangle is the cut's error
      std::rethrow_exception(failed[i]);
    } catch (const Error& e) {
      if (e.status() != Status::NoUsableIsoline) throw;
    }
  }
  if (best == top.size()) std::rethrow_exception(failed[0]);  // none cuts: the best score's error
  result = std::move(trials[best]);
  result.timings.isolines = isolines_ms;
  result.timings.refine = ms_since(trials_start);  // every trial's part and refine, in parallel
}

void CutSession::cut_part(CutResult& result, const CutRequest& request, const Segment& seg, const RefineCosts* costs,
                          std::chrono::steady_clock::time_point isolines_start) const {
  if (request.isoline != 0) {
    if (request.isoline < 1 || request.isoline > static_cast<int>(result.candidates.size()))
      throw Error(Status::InvalidCutFile, "isoline must be between 1 and " + std::to_string(result.candidates.size()));
    if (!result.candidates[request.isoline - 1].valid)
      throw Error(Status::NoUsableIsoline,
                  "isoline " + std::to_string(request.isoline) + " does not split the segment");
    result.chosen = request.isoline;
  } else {
    result.chosen = choose_isoline(result.candidates);
  }
  if (result.chosen == 0)
    throw Error(Status::NoUsableIsoline, "no isoline of the field splits the segment the stroke is on");
  IsolineCandidate& chosen = result.candidates[result.chosen - 1];
  fill_region_faces(mesh_, geometry_.topology, result.field, seg.faces, chosen);
  if (options_.cut.sides == CutSides::BackgroundSide)
    keep_background_piece(mesh_, geometry_.topology, result.field, seg.faces, result.pairs, chosen);
  const int nf = mesh_.face_count();
  result.part_region.assign(nf, 0);
  result.part_triangles.clear();
  auto above = [&](int f) {
    return area_fraction_above(result.field[mesh_.F(f, 0)], result.field[mesh_.F(f, 1)], result.field[mesh_.F(f, 2)],
                               chosen.value);
  };
  double region_area = 0;
  for (int f : chosen.region.faces) {
    result.part_region[f] = 1;
    region_area += above(f) * geometry_.face_area[f];
  }
  result.segment_area = seg.area;
  // The part is the smaller side by area, unless flipped.
  result.part_is_region = region_area <= seg.area - region_area;
  result.flipped = request.flip;
  if (request.flip) result.part_is_region = !result.part_is_region;
  result.part_area = result.part_is_region ? region_area : seg.area - region_area;
  for (int f = 0; f < nf; ++f) {
    if (!seg.faces[f]) continue;
    const bool in_region_side = result.part_region[f] && above(f) > 0.5;
    if (in_region_side == result.part_is_region) result.part_triangles.push_back(f);
  }
  result.cut = chosen.region.boundary;
  result.timings.isolines = ms_since(isolines_start);
  const auto t = std::chrono::steady_clock::now();
  result.refined = false;
  result.cut_mean_cost = 1;
  if (costs && result.candidates.size() > 1) refine(result, seg, *costs);
  result.timings.refine = ms_since(t);
  // Labels are per triangle: a part that gets none of them (or all of the segment's) would
  // be a cut that changes nothing, so it is refused (coarse meshes: two triangles, a cube).
  const int segment_triangles = seg.triangle_count;  // counted once, when the segment was made
  if (result.part_triangles.empty() || static_cast<int>(result.part_triangles.size()) == segment_triangles)
    throw Error(Status::NoUsableIsoline, "isoline " + std::to_string(result.chosen) +
                                             " leaves no whole triangle on one side (the mesh is too coarse there: " +
                                             std::to_string(segment_triangles) + " triangles in the segment)");
}

RefineCosts CutSession::refine_costs(const CutResult& result, const std::vector<int>& stroke_vertices) const {
  const CutOptions& options = options_.cut;
  RefineCosts costs;
  costs.convex_weight = options.refine_convex;
  if (options.refine_sharp_convex_deg > 0)
    costs.sharp_convex = 1 - std::cos(options.refine_sharp_convex_deg * M_PI / 180);
  costs.crease_power = options.refine_crease_power;
  costs.stroke_pull = options.refine_stroke_pull;
  const double pair_distance = median_pair_distance(mesh_, result.pairs);
  // The pull's stroke: its lines on the surface, or (gap 0, stop 11's) the used samples' points.
  if (options.refine_stroke_gap > 0)
    costs.stroke_lines = stroke_surface_lines(mesh_, result.samples, options.refine_stroke_gap * pair_distance);
  else
    for (int v : stroke_vertices) costs.stroke_lines.push_back({mesh_.V.row(v).transpose()});
  costs.stroke_radius = options.refine_stroke_radius * pair_distance;
  costs.max_distance = options.refine_reach * pair_distance;
  costs.far_distance = options.refine_far_reach * pair_distance;
  if (pair_distance > 0) costs.balloon = options.refine_balloon / pair_distance;
  // The plane into the rest depends on which side a candidate makes the part: refine sets
  // it per candidate.
  if (options.refine_plane_pull > 0) {
    costs.plane_pull = options.refine_plane_pull;
    costs.plane_radius = options.refine_plane_radius * pair_distance;
    costs.plane_walk = options.refine_plane_walk;
    if (options.refine_plane_normal == CutPlaneNormal::AcrossPairs) {
      std::vector<std::pair<int, int>> across;
      for (const VertexPair& pair : result.pairs) across.emplace_back(pair.background, pair.foreground);
      if (!stroke_plane(mesh_, costs.stroke_lines, across, costs.plane_point, costs.plane_normal)) costs.plane_pull = 0;
    }
  }
  return costs;
}

void CutSession::refine(CutResult& result, const Segment& seg, const RefineCosts& costs) const {
  const IsolineCandidate& chosen = result.candidates[result.chosen - 1];
  const double reach = options_.cut.refine_band * (result.candidates[1].value - result.candidates[0].value);
  const int nf = mesh_.face_count();
  std::vector<char> part(nf, 0);
  for (int f : result.part_triangles) part[f] = 1;
  // The faces of the first cut: those on the edges its isoline crosses.
  std::vector<int> near_cut;
  for (const Polyline& line : result.cut)
    for (const EdgePoint& p : line.points)
      if (p.edge >= 0)
        for (int j = geometry_.topology.edge_face_start[p.edge]; j < geometry_.topology.edge_face_start[p.edge + 1];
             ++j)
          near_cut.push_back(geometry_.topology.edge_faces[j]);
  // The balloon pushes toward the part the side rule chose: a flipped cut is refined as the
  // unflipped one and then flipped, so that a flip takes exactly the other side.
  auto other_side = [&](std::vector<char>& faces) {
    for (int f = 0; f < nf; ++f) faces[f] = seg.faces[f] && !faces[f];
  };
  std::vector<char> unflipped;  // made only for a flipped cut: no copy of #F on every stroke
  if (result.flipped) unflipped = part, other_side(unflipped);
  // The plane's steps run from each stroke point to its pair's point on the rest's side of
  // this candidate (unflipped, as the balloon): T_b when the part is the region {F >= value};
  // with IntoStraighterSide, to the part's side where that bends clearly less (plane_side,
  // which also pulls harder where the side runs straight on).
  RefineCosts sided = costs;
  const CutPlaneNormal plane_normal = options_.cut.refine_plane_normal;
  if (plane_normal != CutPlaneNormal::AcrossPairs && costs.plane_pull > 0) {
    const bool rest_holds_background = result.part_is_region != result.flipped;
    std::vector<std::pair<int, int>> into_rest, into_part;
    for (const StrokeSample& s : result.samples)
      if (s.used && s.vertex >= 0) {
        into_rest.emplace_back(s.vertex, rest_holds_background ? s.pair.background : s.pair.foreground);
        into_part.emplace_back(s.vertex, rest_holds_background ? s.pair.foreground : s.pair.background);
      }
    const PlaneSide side = plane_side(step_bend(mesh_, geometry_.normals, into_part),
                                      step_bend(mesh_, geometry_.normals, into_rest), costs.plane_pull, options_.cut);
    sided.plane_pull = side.pull;
    if (!stroke_plane(mesh_, costs.stroke_lines, side.into_part ? into_part : into_rest, sided.plane_point,
                      sided.plane_normal))
      sided.plane_pull = 0;
  }
  std::vector<int> moved;
  RefinedCutCost cut_cost;
  std::vector<char> refined =
      refine_part(mesh_, geometry_, result.field, seg.faces, result.flipped ? unflipped : part, chosen.value - reach,
                  chosen.value + reach, sided, &near_cut, &moved, &cut_cost);
  result.cut_mean_cost = cut_cost.mean();
  if (result.flipped) other_side(refined);
  if (refined == part) return;
  result.refined = true;
  result.part_triangles.clear();
  result.part_area = 0;
  for (int f = 0; f < nf; ++f)
    if (refined[f]) result.part_triangles.push_back(f), result.part_area += geometry_.face_area[f];
  moved.insert(moved.end(), near_cut.begin(), near_cut.end());
  result.cut = part_cut_lines(mesh_, geometry_.topology, seg.faces, refined, &moved);
}

int CutSession::apply(const CutResult& result) {
  const int label = label_count_++;
  const IsolineCandidate& chosen = result.candidates.at(result.chosen - 1);
  const Segment& seg = segment(result.segment);
  const int above_label = result.part_is_region ? label : result.segment;
  const int below_label = result.part_is_region ? result.segment : label;
  if (result.refined) {
    std::vector<char> part(mesh_.face_count(), 0);
    for (int f : result.part_triangles) part[f] = 1;
    split_.assign(result.segment, part, label);
  } else {
    split_.split(result.field, chosen.value, result.segment, seg.faces, result.part_region, above_label, below_label);
  }
  for (int f : result.part_triangles) triangle_labels_[f] = label;
  segments_.erase(result.segment);
  segments_.erase(label);
  return label;
}

std::vector<int> CutSession::input_face_labels() const {
  return icutter::input_face_labels(mesh_, triangle_labels_);
}

}  // namespace icutter
