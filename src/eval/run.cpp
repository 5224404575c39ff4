// `icutter eval`: simulated strokes on the PSB's human parts, cut by every method (eval.h).
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>

#include "eval_internal.h"
#include "icutter/eval.h"
#include "icutter/io.h"
#include "icutter/isoline.h"
#include "icutter/psb.h"
#include "icutter/simulate.h"
#include "icutter/status.h"

namespace icutter {

namespace detail {

std::vector<int> triangle_labels(const Mesh& mesh, const std::vector<int>& seg) {
  std::vector<int> labels(mesh.face_count());
  for (int t = 0; t < mesh.face_count(); ++t) labels[t] = seg[mesh.input_face[t]];
  return labels;
}

CutResult cut_with(CutSession& session, const EvalMethod& method, const CutSpec& spec, bool flip) {
  CutRequest request = to_request(spec, method.field);
  request.flip = flip;
  CutResult result = session.cut(request);
  if (method.part_holds_foreground && !result.part_is_region && !flip) {
    request.flip = true;
    result = session.cut(request);
  }
  return result;
}

SessionOptions session_options(const EvalMethod& method) {
  SessionOptions options;
  options.weights = method.weights;
  options.concavity = method.concavity;
  options.cut = method.cut;
  options.sampling = method.sampling;
  return options;
}

}  // namespace detail

namespace {

namespace fs = std::filesystem;
using detail::cut_with;
using detail::triangle_labels;

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// A model and the human segmentations (indices into model.humans) to evaluate on it.
struct Unit {
  PsbModel model;
  std::vector<int> humans;
};

struct UnitResult {
  bool ok = false;
  ModelInfo info;
  std::vector<StrokeCase> cases;
  std::vector<FullSegmentation> full;
  int without_view = 0;
};

double iou(const std::vector<char>& a, const std::vector<char>& b) {
  int both = 0, either = 0;
  for (std::size_t f = 0; f < a.size(); ++f) both += a[f] && b[f], either += a[f] || b[f];
  return either ? double(both) / either : 1.0;
}

// The sessions of one model: one per precomputation (weights, concavity rule).
class Sessions {
 public:
  explicit Sessions(const Mesh& mesh) : mesh_(mesh) {}
  CutSession& get(const EvalMethod& m) {
    const auto key = std::make_pair(static_cast<int>(m.weights), static_cast<int>(m.concavity));
    auto it = sessions_.find(key);
    if (it == sessions_.end()) {
      it = sessions_.emplace(key, std::make_unique<CutSession>(mesh_, detail::session_options(m))).first;
      precompute_ms += it->second->precompute_timings().total;
    }
    it->second->set_cut_options(m.cut);
    it->second->set_sampling_options(m.sampling);
    return *it->second;
  }
  double precompute_ms = 0;

 private:
  const Mesh& mesh_;
  std::map<std::pair<int, int>, std::unique_ptr<CutSession>> sessions_;
};

// The best of the valid candidate isolines of a cut by IoU, each cut as `"isoline": i` asks.
void diagnose(CutSession& session, const EvalMethod& method, const CutSpec& spec, const CutResult& result,
              const std::vector<char>& truth, MethodOutcome& out) {
  for (const IsolineCandidate& c : result.candidates) {
    if (!c.valid) continue;
    CutSpec forced = spec;
    forced.isoline = c.index;
    try {
      std::vector<char> part(truth.size(), 0);
      for (int t : cut_with(session, method, forced).part_triangles) part[t] = 1;
      const double score = iou(part, truth);
      if (score > out.best_iou) out.best_iou = score, out.best_isoline = c.index;
    } catch (const Error&) {
      // not a usable isoline after all
    }
  }
}

MethodOutcome run_method(CutSession& session, const EvalMethod& method, const CutSpec& spec,
                         const std::vector<char>& truth, const std::vector<int>& truth_cut, const EdgeGraph& graph,
                         double radius, bool diagnose_failure,
                         const std::vector<const std::vector<int>*>& other_humans = {}) {
  MethodOutcome out;
  const Mesh& mesh = session.mesh();
  const auto start = std::chrono::steady_clock::now();
  CutResult result;
  try {
    result = cut_with(session, method, spec);
  } catch (const Error& e) {
    out.ms = ms_since(start);
    out.error = std::string(status_name(e.status())) + ": " + e.what();
    out.cut_discrepancy = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  out.ms = ms_since(start);
  out.chosen = result.chosen;
  out.naive_field = result.field_used == FieldMethod::Naive;
  std::vector<char> part(mesh.face_count(), 0);
  for (int t : result.part_triangles) part[t] = 1;
  // One pass gives the IoU (as iou() computes it) and which way it missed.
  int truth_count = 0, missed = 0, extra = 0;
  for (std::size_t f = 0; f < part.size(); ++f)
    truth_count += truth[f], missed += truth[f] && !part[f], extra += part[f] && !truth[f];
  const int either = truth_count + extra;
  out.iou = either ? double(truth_count - missed) / either : 1.0;
  out.missed = truth_count ? double(missed) / truth_count : 0;
  out.extra = truth_count ? double(extra) / truth_count : 0;
  if (diagnose_failure && out.iou < 0.9) {
    diagnose(session, method, spec, result, truth, out);
    out.seen_iou = detail::seen_iou(session, spec.camera, part, truth);
    out.other_human_iou = detail::best_segment_iou(part, other_humans);
  }
  std::vector<int> computed(part.begin(), part.end()), reference(truth.begin(), truth.end());
  out.rand_error = rand_index_error(computed, reference);
  out.cut_discrepancy = cut_discrepancy(graph, radius, cut_vertices(mesh, session.geometry().topology, computed),
                                        truth_cut, CutDiscrepancyForm::Paper);
  return out;
}

// The roughened variant v of a clean stroke, seeded by the case.
Stroke variant_stroke(const Stroke& clean, const EvalOptions& o, int model, int human, int label, int v) {
  std::seed_seq seq{o.seed, static_cast<unsigned>(model), static_cast<unsigned>(human), static_cast<unsigned>(label),
                    static_cast<unsigned>(v)};
  std::mt19937 rng(seq);
  std::uniform_real_distribution<double> unit(0, 1);
  StrokeSimulation r;
  r.seed = rng();
  r.offset_px = o.offset_px * (2 * unit(rng) - 1);
  r.wobble_px = o.wobble_px * (0.25 + 0.75 * unit(rng));
  r.end_change = o.end_change * (2 * unit(rng) - 1);
  return roughen_stroke(clean, r);
}

constexpr int kMaxLoops = 4;

}  // namespace

namespace detail {

double seen_iou(const CutSession& session, const Camera& camera, const std::vector<char>& part,
                const std::vector<char>& truth) {
  const Mesh& mesh = session.mesh();
  std::vector<char> seen_part, seen_truth;
  for (int f = 0; f < mesh.face_count(); ++f) {
    if (!part[f] && !truth[f]) continue;
    const Eigen::Vector3d centroid =
        (mesh.V.row(mesh.F(f, 0)) + mesh.V.row(mesh.F(f, 1)) + mesh.V.row(mesh.F(f, 2))).transpose() / 3;
    const auto pixel = camera.project(centroid);
    if (!pixel || pixel->x() < 0 || pixel->y() < 0 || pixel->x() >= camera.width() || pixel->y() >= camera.height())
      continue;
    const auto hit = session.raycaster().first_hit(camera.ray(pixel->x(), pixel->y()));
    if (!hit || hit->face != f) continue;
    seen_part.push_back(part[f]), seen_truth.push_back(truth[f]);
  }
  return seen_part.empty() ? -1.0 : iou(seen_part, seen_truth);
}

double best_segment_iou(const std::vector<char>& part, const std::vector<const std::vector<int>*>& segmentations) {
  double best = segmentations.empty() ? -1.0 : 0.0;
  const int part_count = static_cast<int>(std::count(part.begin(), part.end(), 1));
  for (const std::vector<int>* labels : segmentations) {
    std::vector<int> size, shared;  // per segment: its triangles, and those also in the part
    for (std::size_t f = 0; f < labels->size() && f < part.size(); ++f) {
      const int l = (*labels)[f];
      if (l < 0) continue;
      if (static_cast<std::size_t>(l) >= size.size()) size.resize(l + 1, 0), shared.resize(l + 1, 0);
      ++size[l], shared[l] += part[f] == 1;
    }
    for (std::size_t l = 0; l < size.size(); ++l) {
      const int either = size[l] + part_count - shared[l];
      if (either > 0) best = std::max(best, double(shared[l]) / either);
    }
  }
  return best;
}

FullPlan plan_full_segmentation(const CutSession& session, const std::vector<int>& labels,
                                const StrokeSimulation& view) {
  const Mesh& mesh = session.mesh();
  const MeshGeometry& geometry = session.geometry();
  std::vector<char> remaining(mesh.face_count(), 1);
  const double total = geometry.face_area.sum();
  FullPlan plan;
  for (;;) {
    std::map<int, double> area;
    for (int t = 0; t < mesh.face_count(); ++t)
      if (remaining[t]) area[labels[t]] += geometry.face_area[t];
    if (area.empty()) break;
    int largest = area.begin()->first;
    for (const auto& [l, a] : area)
      if (a > area[largest]) largest = l;
    if (area.size() < 2) {
      plan.last = area[largest] / total;
      break;
    }
    std::vector<GroundTruthPart> parts = ground_truth_parts(mesh, geometry, labels, 0.0, 1.0, &remaining, kMaxLoops);
    std::sort(parts.begin(), parts.end(), [](const GroundTruthPart& a, const GroundTruthPart& b) {
      const bool a_one = a.loops.size() == 1, b_one = b.loops.size() == 1;
      return a_one != b_one ? a_one : a.area_fraction < b.area_fraction;
    });
    std::set<int> without_view;
    bool cut = false;
    for (const GroundTruthPart& part : parts) {
      if (part.label == largest || area[part.label] < kTinyPart * total) continue;
      auto strokes = simulate_strokes(mesh, session.raycaster(), part.loops, view);
      if (!strokes) {
        without_view.insert(part.label);
        continue;
      }
      CutSpec spec;
      spec.camera = strokes->camera;
      spec.strokes = std::move(strokes->strokes);
      plan.steps.emplace_back(part.label, spec);
      plan.planned += area[part.label] / total;
      for (int t = 0; t < mesh.face_count(); ++t)
        if (labels[t] == part.label) remaining[t] = 0;
      cut = true;
      break;
    }
    if (cut) continue;
    // Nothing more to cut: every segment left but the largest, by why. A segment that is not
    // a part has too many loops or open chains, or no boundary at all.
    plan.last = area[largest] / total;
    for (const auto& [label, a] : area) {
      if (label == largest) continue;
      auto unbounded = [&, label = label] {
        std::vector<char> mask(mesh.face_count(), 0);
        for (int t = 0; t < mesh.face_count(); ++t) mask[t] = remaining[t] && labels[t] == label;
        return part_boundary_edges(mesh, geometry.topology, mask, &remaining).empty();
      };
      double FullPlan::*bucket = a < kTinyPart * total       ? &FullPlan::tiny
                                 : without_view.count(label) ? &FullPlan::without_view
                                 : unbounded()               ? &FullPlan::unbounded
                                                             : &FullPlan::several_loops;
      plan.*bucket += a / total;
    }
    break;
  }
  return plan;
}

FullSegmentation run_full_segmentation(CutSession& session, const EvalMethod& method, const std::vector<int>& labels,
                                       const std::vector<std::vector<int>>& all_humans, const StrokeSimulation& view) {
  const auto start = std::chrono::steady_clock::now();
  FullSegmentation full;
  const Mesh& mesh = session.mesh();
  full.segments = 1 + *std::max_element(labels.begin(), labels.end());
  StrokeSimulation steep = view;
  steep.steep_views = true;
  const FullPlan plan = plan_full_segmentation(session, labels, steep);
  full.planned = static_cast<int>(plan.steps.size());
  full.left_tiny = plan.tiny;
  full.left_several_loops = plan.several_loops;
  full.left_without_view = plan.without_view;
  full.left_unbounded = plan.unbounded;
  {
    // Every planned segment exact, everything else one region.
    std::set<int> planned;
    for (const auto& step : plan.steps) planned.insert(step.first);
    std::vector<int> exact(labels.size(), -1);
    for (std::size_t t = 0; t < labels.size(); ++t)
      if (planned.count(labels[t])) exact[t] = labels[t];
    full.plan_rand_error = rand_index_error(exact, labels);
  }
  session.reset();
  for (const auto& [label, spec] : plan.steps) {
    std::vector<char> truth(mesh.face_count());
    for (int t = 0; t < mesh.face_count(); ++t) truth[t] = labels[t] == label;
    try {
      CutResult result = cut_with(session, method, spec);
      // The user looks at the part and flips the cut when the other side is the one meant.
      std::vector<char> part(mesh.face_count(), 0), other(mesh.face_count(), 0);
      for (int t : result.part_triangles) part[t] = 1;
      for (int t = 0; t < mesh.face_count(); ++t) other[t] = session.triangle_labels()[t] == result.segment && !part[t];
      if (iou(other, truth) > iou(part, truth)) {
        result = cut_with(session, method, spec, !result.flipped);
        ++full.flipped;
      }
      session.apply(result);
      ++full.made;
    } catch (const Error&) {
      // the stroke gives no cut: the segment stays with the rest
    }
  }
  const std::vector<int>& computed = session.triangle_labels();
  full.scores = compare_segmentations(mesh, session.geometry(), computed, labels);
  for (const auto& other : all_humans) full.rand_error_all_humans += rand_index_error(computed, other);
  full.rand_error_all_humans /= std::max<std::size_t>(1, all_humans.size());
  session.reset();
  full.ms = ms_since(start);
  return full;
}

}  // namespace detail

namespace {

using detail::run_full_segmentation;

UnitResult run_unit(const Unit& unit, const EvalOptions& options, const std::vector<EvalMethod>& methods) {
  UnitResult out;
  const auto start = std::chrono::steady_clock::now();
  StrokeSimulation view;
  view.fill = options.view_fill;
  Mesh mesh = load_mesh(unit.model.mesh.string());
  out.info.load_ms = ms_since(start);
  out.info.id = unit.model.id;
  out.info.category = unit.model.category;
  out.info.vertices = mesh.vertex_count();
  out.info.faces = mesh.face_count();
  std::vector<std::vector<int>> humans;  // every human segmentation of the model, per triangle
  for (const fs::path& path : unit.model.humans) {
    const std::vector<int> seg = read_seg(path.string());
    if (static_cast<int>(seg.size()) != mesh.input_face_count)
      throw Error(Status::ParseError, path.string() + ": " + std::to_string(seg.size()) + " labels for " +
                                          std::to_string(mesh.input_face_count) + " faces");
    humans.push_back(triangle_labels(mesh, seg));
  }
  out.info.humans = static_cast<int>(humans.size());
  double pair_sum = 0;
  int pair_count = 0;
  for (std::size_t i = 0; i < humans.size(); ++i)
    for (std::size_t j = i + 1; j < humans.size(); ++j)
      pair_sum += rand_index_error(humans[i], humans[j]), ++pair_count;
  out.info.human_rand_error = pair_count ? pair_sum / pair_count : 0;
  out.info.humans_ms = ms_since(start) - out.info.load_ms;

  Sessions sessions(mesh);
  CutSession& main = sessions.get(methods[0]);
  const MeshGeometry& geometry = main.geometry();
  const EdgeGraph graph(mesh, geometry.topology);
  const double radius = average_radius(mesh);
  for (int k : unit.humans) {
    const std::vector<int>& labels = humans[k];
    std::vector<const std::vector<int>*> other_humans;  // for the diagnosis of a failure
    for (std::size_t h = 0; h < humans.size(); ++h)
      if (static_cast<int>(h) != k) other_humans.push_back(&humans[h]);
    for (const GroundTruthPart& part : ground_truth_parts(mesh, geometry, labels)) {
      auto t = std::chrono::steady_clock::now();
      const auto clean = simulate_stroke(mesh, main.raycaster(), part.loops[0], view);
      out.info.simulate_ms += ms_since(t);
      if (!clean) {
        ++out.without_view;
        continue;
      }
      std::vector<char> truth(mesh.face_count());
      for (int t = 0; t < mesh.face_count(); ++t) truth[t] = labels[t] == part.label;
      const std::vector<int> truth_cut =
          cut_vertices(mesh, geometry.topology, std::vector<int>(truth.begin(), truth.end()));
      const double truth_other_iou = options.diagnose ? detail::best_segment_iou(truth, other_humans) : -1.0;
      std::optional<SimulatedStroke> turned;  // the second stroke's view, after a failure
      if (options.second_stroke) {
        StrokeSimulation second = view;
        second.turn_from = &clean->camera;
        t = std::chrono::steady_clock::now();
        turned = simulate_stroke(mesh, main.raycaster(), part.loops[0], second);
        out.info.simulate_ms += ms_since(t);
      }
      for (int v = 0; v < options.variants; ++v) {
        StrokeCase c;
        c.model = unit.model.id;
        c.category = unit.model.category;
        c.human = k;
        c.label = part.label;
        c.variant = v;
        c.area_fraction = part.area_fraction;
        c.visible = clean->visible_fraction;
        c.truth_other_iou = truth_other_iou;
        c.spec.camera = clean->camera;
        c.spec.strokes = {variant_stroke(clean->stroke, options, c.model, k, part.label, v)};
        t = std::chrono::steady_clock::now();
        for (const EvalMethod& method : methods)
          c.outcomes.push_back(run_method(sessions.get(method), method, c.spec, truth, truth_cut, graph, radius,
                                          options.diagnose && &method == &methods[0], other_humans));
        if (options.second_stroke) {
          if (turned) {
            c.second_view = c.spec;
            // A person draws either way round: half the second strokes run backwards, which
            // the cut turns (orient_strokes_alike).
            Stroke second = variant_stroke(turned->stroke, options, c.model, k, part.label, options.variants + v);
            if (std::seed_seq seq{options.seed, unsigned(c.model), unsigned(k), unsigned(part.label), unsigned(v)};
                std::mt19937(seq)() % 2)
              std::reverse(second.begin(), second.end());
            c.second_view->strokes.push_back(std::move(second));
            c.second_view->stroke_cameras = {c.spec.camera, turned->camera};
          }
          for (std::size_t m = 0; m < methods.size(); ++m) {
            MethodOutcome& o = c.outcomes[m];
            o.iou_two_strokes = o.error.empty() ? o.iou : 0;
            if (o.iou_two_strokes < 0.9 && c.second_view) {
              const MethodOutcome two = run_method(sessions.get(methods[m]), methods[m], *c.second_view, truth,
                                                   truth_cut, graph, radius, false);
              o.iou_two_strokes = two.error.empty() ? two.iou : 0;
            }
          }
        }
        out.info.cut_ms += ms_since(t);
        out.cases.push_back(std::move(c));
      }
    }
  }
  const auto full_start = std::chrono::steady_clock::now();
  if (options.full_segmentation)
    for (int k : unit.humans) {
      FullSegmentation full = run_full_segmentation(sessions.get(methods[0]), methods[0], humans[k], humans, view);
      full.model = unit.model.id;
      full.category = unit.model.category;
      full.human = k;
      out.full.push_back(full);
    }
  out.info.full_ms = ms_since(full_start);
  out.info.precompute_ms = sessions.precompute_ms;
  out.ok = true;
  return out;
}

}  // namespace

EvalResults run_eval(const EvalOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<EvalMethod> methods = options.methods;
  if (methods.empty())
    for (const char* name : {"icutter", "naive", "cross-boundary", "uniform", "cotangent"})
      methods.push_back(eval_method(name));
  const fs::path segs = options.seg_dir.empty() ? psb_all_humans(options.psb) : options.seg_dir;
  std::vector<PsbModel> models = psb_models(options.psb, segs, options.category);
  std::erase_if(models, [&](const PsbModel& m) { return !in_split(m.id, options.split); });
  if (models.empty())
    throw Error(Status::FileNotFound, "no PSB model with a segmentation under " + options.psb.string() +
                                          (options.category.empty() ? "" : " in category " + options.category));
  // Without a limit, one unit per model with all its humans; with one, the first human of
  // every model first, so that a prefix spreads over the categories.
  std::vector<Unit> units;
  if (options.limit <= 0) {
    for (const PsbModel& m : models) {
      Unit u{m, {}};
      for (int k = 0; k < static_cast<int>(m.humans.size()); ++k) u.humans.push_back(k);
      units.push_back(std::move(u));
    }
  } else {
    std::size_t most = 0;
    for (const PsbModel& m : models) most = std::max(most, m.humans.size());
    for (std::size_t k = 0; k < most; ++k)
      for (const PsbModel& m : models)
        if (k < m.humans.size()) units.push_back(Unit{m, {static_cast<int>(k)}});
  }

  EvalResults results;
  for (const EvalMethod& m : methods) results.methods.push_back(m.name);
  std::mutex mutex;
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  const std::size_t chunk = std::max(1, 2 * arena.max_concurrency());
  std::map<int, ModelInfo> infos;
  for (std::size_t first = 0; first < units.size(); first += chunk) {
    const std::size_t last = std::min(units.size(), first + chunk);
    std::vector<UnitResult> done(last - first);
    arena.execute([&] {
      tbb::parallel_for(std::size_t(0), last - first, [&](std::size_t i) {
        const Unit& unit = units[first + i];
        const auto t = std::chrono::steady_clock::now();
        std::string line;
        try {
          done[i] = run_unit(unit, options, methods);
          std::ostringstream s;
          s << "model " << unit.model.id << " (" << unit.model.category << ", " << done[i].info.vertices
            << " vertices): " << unit.humans.size() << " segmentations, " << done[i].cases.size() << " strokes x "
            << methods.size() << " methods, " << done[i].full.size() << " full; " << ms_since(t) / 1000 << " s (load "
            << done[i].info.load_ms / 1000 << ", humans " << done[i].info.humans_ms / 1000 << ", precompute "
            << done[i].info.precompute_ms / 1000 << ", strokes " << done[i].info.simulate_ms / 1000 << ", cuts "
            << done[i].info.cut_ms / 1000 << ", full " << done[i].info.full_ms / 1000 << ")";
          line = s.str();
        } catch (const std::exception& e) {
          line = "model " + std::to_string(unit.model.id) + ": left out: " + e.what();
        }
        if (options.progress) {
          std::lock_guard<std::mutex> lock(mutex);
          options.progress(line);
        }
      });
    });
    for (UnitResult& r : done) {
      if (!r.ok) continue;
      if (options.limit > 0 && static_cast<int>(results.cases.size()) >= options.limit) break;
      std::vector<int> kept_humans;
      for (StrokeCase& c : r.cases) {
        if (options.limit > 0 && static_cast<int>(results.cases.size()) >= options.limit) break;
        if (kept_humans.empty() || kept_humans.back() != c.human) kept_humans.push_back(c.human);
        results.cases.push_back(std::move(c));
      }
      for (FullSegmentation& f : r.full)
        if (options.limit <= 0 || std::find(kept_humans.begin(), kept_humans.end(), f.human) != kept_humans.end())
          results.full.push_back(std::move(f));
      results.parts_without_view += r.without_view;
      infos.emplace(r.info.id, r.info);
    }
    if (options.limit > 0 && static_cast<int>(results.cases.size()) >= options.limit) break;
  }
  for (auto& [id, info] : infos) results.models.push_back(info);
  results.seconds = ms_since(start) / 1000;
  return results;
}

}  // namespace icutter
