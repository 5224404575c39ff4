// The methods `icutter eval` compares (eval.h).
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "icutter/eval.h"
#include "icutter/status.h"

namespace icutter {

namespace {

struct MethodChange {
  std::string description;
  std::function<void(EvalMethod&)> change;  // from the defaults
};

// Every method by name, and the names in the order they are listed (help, docs).
struct MethodTable {
  std::map<std::string, MethodChange> by_name;
  std::vector<std::string> names;
};

const MethodTable& methods() {
  static const MethodTable all = [] {
    MethodTable m;
    auto add = [&](const std::string& name, const std::string& description, auto&& change) {
      m.by_name[name] = {description, change};
      m.names.push_back(name);
    };
    add("icutter", "iCutter, the defaults", [](EvalMethod&) {});
    add("naive", "naive field: all T_f = 1, all T_b = 0 in one solve (paper 3.2.1)",
        [](EvalMethod& x) { x.field = FieldMethod::Naive; });
    add("cross-boundary", "iCutter's field, Cross-Boundary Brushes' isoline choice (centerness x length concaveness)",
        [](EvalMethod& x) { x.cut.selection = IsolineSelection::CrossBoundary; });
    add("cross-boundary-separates",
        "Cross-Boundary Brushes' isoline choice, candidates only where most pairs are separated (SeparatesMostPairs)",
        [](EvalMethod& x) {
          x.cut.selection = IsolineSelection::CrossBoundary;
          x.cut.region_rule = RegionRule::SeparatesMostPairs;
        });
    add("uniform", "uniform edge weights", [](EvalMethod& x) { x.weights = WeightScheme::Uniform; });
    add("cotangent", "cotangent edge weights", [](EvalMethod& x) { x.weights = WeightScheme::Cotangent; });
    add("weights-paper", "[choice] the paper's geometry-aware weights, without the cotangent factor",
        [](EvalMethod& x) { x.weights = WeightScheme::GeometryAware; });
    add("region-most-foreground", "[choice] region rule MostForeground",
        [](EvalMethod& x) { x.cut.region_rule = RegionRule::MostForeground; });
    add("region-separates-pairs", "[choice] region rule SeparatesMostPairs",
        [](EvalMethod& x) { x.cut.region_rule = RegionRule::SeparatesMostPairs; });
    add("feature-min-curvature", "[choice] the paper's feature point: argmin kmin over the window, mu_i from it",
        [](EvalMethod& x) { x.sampling.feature_rule = FeaturePointRule::MinCurvature; });
    add("feature-weight-only", "[choice] the feature point sets mu_i only; the pair stays at S_i +- m d_NR",
        [](EvalMethod& x) { x.sampling.feature_rule = FeaturePointRule::WeightOnly; });
    add("sides-whole-boundary", "[choice] the cut is every loop of the region's boundary (ALGORITHM.md's)",
        [](EvalMethod& x) { x.cut.sides = CutSides::WholeBoundary; });
    add("selection-paper",
        "the paper's Omega_i = Phi_i Gamma_i (k_gamma 5, no nearness or part size factor), the isoline is the cut",
        [](EvalMethod& x) {
          x.cut.refine_band = 0;
          x.cut.near_stroke = false;
          x.cut.part_power = 0;
          x.cut.k_gamma = 5;
        });
    add("selection-stop9",
        "stop 9's Omega_i: Phi_i Gamma_i (k_gamma 5) x near (radius 1, power 1), the isoline is the cut",
        [](EvalMethod& x) {
          x.cut.refine_band = 0;
          x.cut.part_power = 0;
          x.cut.k_gamma = 5;
          x.cut.near_radius = 1;
          x.cut.near_power = 1;
        });
    add("k-gamma-paper", "[choice] the paper's k_gamma = 5", [](EvalMethod& x) { x.cut.k_gamma = 5; });
    add("no-stroke-coverage", "[choice] no stroke coverage factor in Omega_i (stop 14's)",
        [](EvalMethod& x) { x.cut.coverage_power = 0; });
    add("averaged-only",
        "[choice] the averaged field's candidates alone, without the naive field's competing (stop 19's)",
        [](EvalMethod& x) { x.cut.naive_candidates = false; });
    add("score-whole-boundary",
        "[choice] each candidate scored on its region's whole boundary, not on the lines its cut keeps (stop 15's)",
        [](EvalMethod& x) { x.cut.score_kept_lines = false; });
    add("no-part-size", "[choice] no part size factor in Omega_i", [](EvalMethod& x) { x.cut.part_power = 0; });
    add("near-linear", "[choice] nearness factor to the power 1, radius 1", [](EvalMethod& x) {
      x.cut.near_power = 1;
      x.cut.near_radius = 1;
    });
    add("isovalues-unit", "[choice] the paper's literal isovalues i / (N + 1), not spread over the field's range",
        [](EvalMethod& x) { x.cut.isovalue_range = IsovalueRange::Unit; });
    add("concavity-mean", "[choice] concave vertex: H < 0 (ALGORITHM.md's default)",
        [](EvalMethod& x) { x.concavity = ConcavityRule::MeanCurvature; });
    add("concavity-kmin", "[choice] concave vertex: kmin < 0 (stop 9's default)",
        [](EvalMethod& x) { x.concavity = ConcavityRule::MinCurvature; });
    add("isoline-cut", "[choice] the chosen isoline is the cut, not moved to the creases near it (the paper's)",
        [](EvalMethod& x) { x.cut.refine_band = 0; });
    add("refine-band-1", "[choice] the cut moves within one isoline spacing, not five",
        [](EvalMethod& x) { x.cut.refine_band = 1; });
    add("refine-band-2", "[choice] the cut moves within two isoline spacings, not five",
        [](EvalMethod& x) { x.cut.refine_band = 2; });
    add("refine-band-3", "[choice] the cut moves within three isoline spacings, not five (stop 11's)",
        [](EvalMethod& x) { x.cut.refine_band = 3; });
    add("refine-stroke-points",
        "[choice] the pull is toward the used samples' points, not the stroke's lines (stop 11's)",
        [](EvalMethod& x) { x.cut.refine_stroke_gap = 0; });
    add("refine-stop11", "stop 11's refined cut: band 3, the pull toward the used samples' points",
        [](EvalMethod& x) { x.cut.refine_band = 3, x.cut.refine_stroke_gap = 0; });
    add("refine-no-stroke-pull", "[choice] the moved cut is not drawn to the stroke",
        [](EvalMethod& x) { x.cut.refine_stroke_pull = 0; });
    add("refine-crease-linear",
        "[choice] Katz and Tal's crease cost length / (1 + d / mean d) (stop 12's), not to the power 0.25",
        [](EvalMethod& x) { x.cut.refine_crease_power = 1; });
    add("refine-reach-uniform",
        "[choice] the cut moves at most half a pair distance everywhere, never made again with the far reach "
        "(stop 13's)",
        [](EvalMethod& x) { x.cut.refine_far_reach = 0; });
    add("refine-no-plane", "[choice] no pull to the plane of the drawn cut behind the part (stop 14's)",
        [](EvalMethod& x) { x.cut.refine_plane_pull = 0; });
    add("stop14", "stop 14's defaults: no stroke coverage factor, no pull to the drawn cut's plane", [](EvalMethod& x) {
      x.cut.coverage_power = 0;
      x.cut.refine_plane_pull = 0;
    });
    add("refine-no-balloon", "[choice] no balloon force on the part in the refined cut (stop 21's)",
        [](EvalMethod& x) { x.cut.refine_balloon = 0; });
    add("no-rerank", "[choice] the best score alone makes the cut, not the best of 4 refined candidates (stop 22's)",
        [](EvalMethod& x) { x.cut.rerank_count = 1; });
    add("rerank-stop29", "[choice] the refined candidates ranked by score x cost^-3 alone (stop 29's choice)",
        [](EvalMethod& x) {
          x.cut.rerank_power = 3;
          x.cut.rerank_plane_weight = 0;
        });
    add("rerank-no-plane", "[choice] no factor for how far the refined cut runs out of a plane",
        [](EvalMethod& x) { x.cut.rerank_plane_weight = 0; });
    add("refine-convex-0.2", "[choice] Katz and Tal's convex edges at 0.2 of concave ones, not 0",
        [](EvalMethod& x) { x.cut.refine_convex = 0.2; });
    add("refine-no-sharp-convex", "[choice] no convex edge counts as a crease (stop 25's refined cut)",
        [](EvalMethod& x) { x.cut.refine_sharp_convex_deg = 0; });
    // Before stop 29: the refined cut reached no farther toward the plane, whose pull was 0.3.
    const auto no_plane_walk = [](EvalMethod& x) {
      x.cut.refine_plane_walk = false;
      x.cut.refine_plane_pull = 0.3;
    };
    add("plane-into-rest",
        "[choice] the drawn cut's plane always faces into the rest, its pull the same everywhere (stop 27's)",
        [no_plane_walk](EvalMethod& x) {  // a copy: the table outlives this initializer
          no_plane_walk(x);
          x.cut.refine_plane_normal = CutPlaneNormal::IntoRest;
          x.cut.refine_plane_straight_pull = 0;
        });
    add("plane-no-straight-pull", "[choice] the drawn cut's plane pulls alike whether its side runs straight or not",
        [](EvalMethod& x) { x.cut.refine_plane_straight_pull = 0; });
    add("plane-no-walk",
        "[choice] the refined cut reaches no farther toward the drawn cut's plane, whose pull is 0.3 (stop 28's)",
        no_plane_walk);
    add("plane-across-pairs", "[choice] the drawn cut's plane faces along the pairs' T_b -> T_f (stop 26's)",
        [](EvalMethod& x) { x.cut.refine_plane_normal = CutPlaneNormal::AcrossPairs; });
    add("no-retreat", "[choice] a stroke whose pairs all miss is not sampled again with its missing points moved in",
        [](EvalMethod& x) { x.sampling.retreat_steps = 0; });
    add("no-across-outline",
        "[choice] a stroke right along the outline takes no missing point over the surface",
        [](EvalMethod& x) { x.sampling.across_outline = false; });
    add("part-foreground", "[choice] the part is the side holding the T_f, not the smaller one",
        [](EvalMethod& x) { x.part_holds_foreground = true; });
    return m;
  }();
  return all;
}

}  // namespace

const std::vector<std::string>& eval_method_names() {
  return methods().names;
}

EvalMethod eval_method(const std::string& name) {
  // "a+b": the changes of a, then those of b.
  EvalMethod method;
  method.name = name;
  std::size_t start = 0;
  for (;;) {
    const std::size_t plus = name.find('+', start);
    const std::string part = name.substr(start, plus == std::string::npos ? std::string::npos : plus - start);
    auto it = methods().by_name.find(part);
    if (it == methods().by_name.end()) {
      std::string known;
      for (const std::string& n : eval_method_names()) known += (known.empty() ? "" : ", ") + n;
      throw Error(Status::InvalidCutFile,
                  "unknown method '" + part + "' (known: " + known + ", or several joined by '+')");
    }
    it->second.change(method);
    method.description += (method.description.empty() ? "" : "; ") + it->second.description;
    if (plus == std::string::npos) break;
    start = plus + 1;
  }
  return method;
}

}  // namespace icutter
