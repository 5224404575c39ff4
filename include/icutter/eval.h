// Cut quality on the Princeton Segmentation Benchmark with a simulated user (`icutter
// eval`). Every human segment that is a part (simulate.h: one closed boundary loop, 2-45%
// of the area) gets several roughened strokes drawn along its boundary from a camera that
// sees it from the side; each stroke is cut as `icutter cut` would (a FORMATS.md cut spec
// through CutSession) by every method, on the same strokes. A full-segmentation mode
// rebuilds each human segmentation with one cut per segment, smallest leaf parts first; a
// segment bounded by several loops (a cup's handle) gets a stroke along each, in one view.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "icutter/cutfile.h"
#include "icutter/metrics.h"
#include "icutter/psb.h"
#include "icutter/session.h"

namespace icutter {

// One way of cutting: the options a session is built with and those of each stroke.
struct EvalMethod {
  std::string name;
  std::string description;
  WeightScheme weights = WeightScheme::GeometryAwareCotangent;  // precomputed: one session per scheme
  ConcavityRule concavity = ConcavityRule::StrongMinCurvature;  // precomputed too
  FieldMethod field = FieldMethod::Fast;
  CutOptions cut;
  SamplingOptions sampling;
  bool part_holds_foreground = false;  // part side: the region holding the T_f, not the smaller side
};

// "icutter" (the defaults), "naive" (the naive field), "cross-boundary" (Cross-Boundary
// Brushes' isoline choice; "cross-boundary-separates" with the SeparatesMostPairs region
// rule), "uniform" and "cotangent" (weights), and the [choice]
// alternatives of ALGORITHM.md: "region-most-foreground", "region-separates-pairs",
// "concavity-kmin", "feature-none", "part-foreground".
const std::vector<std::string>& eval_method_names();
// Throws Error(InvalidCutFile) naming the known methods for an unknown name.
EvalMethod eval_method(const std::string& name);

struct EvalOptions {
  std::filesystem::path psb;        // off/, seg/ (see psb.h)
  std::filesystem::path seg_dir;    // the human segmentations; empty: psb_all_humans(psb)
  int limit = 0;                    // at most this many stroke cases (models in psb_models order); 0: all
  unsigned seed = 1;                // of the stroke roughening
  std::string category;             // only this category; "": all
  PsbSplit split = PsbSplit::All;   // only the models of one half (tune on one, judge on the other)
  std::vector<EvalMethod> methods;  // the first is the default method; empty: the five of the paper
  int variants = 3;                 // roughened strokes per part
  double offset_px = 4;             // each variant: offset uniform in [-offset, offset]
  double wobble_px = 4;             // wobble amplitude uniform in [wobble / 4, wobble]
  double end_change = 0.15;         // ends changed by a fraction uniform in [-end, end]
  double view_fill = 0.45;          // the simulated camera's zoom: the boundary loop's extent
                                    // as a fraction of the image height (StrokeSimulation::fill)
  bool diagnose = false;            // for each failure of the default method, the best isoline in hindsight
  // After a failure (IoU < 0.9), the user turns the model and draws a second stroke along
  // the part of the boundary the first view did not show (StrokeSimulation::turn_from,
  // roughened alike); the cut takes both strokes, each in its own view. Every method.
  bool second_stroke = false;
  // Cases the report renders besides the ones it picks, each "model_human_segment_variant"
  // (the names of the report's example images, e.g. 367_7_5_0); one that names no case is
  // listed as such.
  std::vector<std::string> show;
  bool full_segmentation = true;                     // also rebuild each human segmentation (default method)
  int threads = 0;                                   // models in parallel; 0: as many as TBB likes
  std::function<void(const std::string&)> progress;  // a line per model
};

struct MethodOutcome {
  double iou = 0;  // part against the true segment, by triangle counts
  // The true segment's triangles the part leaves out, and the others it takes, each as a
  // share of the segment's triangle count: which way a failure went (too small or too big).
  double missed = 0, extra = 0;
  double rand_error = 1;       // 1 - RI of {part, rest} against {segment, rest}
  double cut_discrepancy = 0;  // of the same two segmentations (paper form); NaN if undefined
  int chosen = 0;              // isoline
  bool naive_field = false;    // the naive field's candidates made the cut (CutOptions::naive_candidates)
  int best_isoline = 0;        // with diagnose, on a failure: the candidate with the best IoU (0: not run)
  double best_iou = 0;         // its IoU
  // With diagnose, on a failure: the IoU over the triangles the user's camera sees (whose
  // centroid is the first hit of its pixel's ray); -1 when not run or none is seen.
  double seen_iou = -1;
  // With diagnose, on a failure: the largest IoU of the part with any segment of the model's
  // other human segmentations (-1 when not run or the model has no other): at 0.9 or more
  // the cut is a segment another person made, though not the one followed.
  double other_human_iou = -1;
  std::string error;  // a cut that could not be made (status name: message)
  double ms = 0;      // session.cut
  // With second_stroke: the IoU after the second stroke (the first's when that succeeded,
  // or when no other view shows more of the boundary); -1 when not run.
  double iou_two_strokes = -1;
};

struct StrokeCase {
  int model = 0;
  std::string category;
  int human = 0;  // index of the segmentation among the model's
  int label = 0;  // the segment
  int variant = 0;
  double area_fraction = 0;
  double visible = 0;  // of the boundary loop, in the simulated view
  // With diagnose: the largest IoU of the segment followed with any segment of the model's
  // other human segmentations (-1 when not run or there is no other): how well another
  // person made the same part, the people's own agreement on it.
  double truth_other_iou = -1;
  CutSpec spec;                         // camera and stroke: what `icutter cut --strokes` would read
  std::optional<CutSpec> second_view;   // with second_stroke: the same cut with the second stroke added
  std::vector<MethodOutcome> outcomes;  // one per method
};

struct FullSegmentation {
  int model = 0;
  std::string category;
  int human = 0;
  int segments = 0;                  // in the human segmentation
  int planned = 0;                   // segments the simulated user cuts (one stroke each)
  int made = 0;                      // cuts that succeeded
  int flipped = 0;                   // cuts the user flipped to the other side
  SegmentationScores scores;         // against the segmentation it rebuilds
  double rand_error_all_humans = 0;  // mean 1 - RI against every human segmentation of the model
  double plan_rand_error = 0;        // 1 - RI if every planned cut were exact: what the plan leaves
  // Area fractions of the mesh in the segments the plan leaves uncut, besides the largest
  // (the last one left): under 0.2% of the mesh, bounded by more loops than the plan takes
  // or by open chains, with no view of every loop, or with no boundary left (a separate piece).
  double left_tiny = 0, left_several_loops = 0, left_without_view = 0, left_unbounded = 0;
  double ms = 0;
};

struct ModelInfo {
  int id = 0;
  std::string category;
  int vertices = 0, faces = 0, humans = 0;
  double human_rand_error = 0;  // mean 1 - RI over ordered pairs of its human segmentations
  double load_ms = 0, precompute_ms = 0;
  double humans_ms = 0;    // reading the segmentations and comparing them pairwise
  double simulate_ms = 0;  // finding parts and simulating strokes
  double cut_ms = 0;       // every method's cuts and their scores
  double full_ms = 0;      // the full-segmentation mode
};

struct EvalResults {
  std::vector<std::string> methods;
  std::vector<ModelInfo> models;
  std::vector<StrokeCase> cases;
  std::vector<FullSegmentation> full;
  int parts_without_view = 0;  // parts the simulated user finds no view of (left out)
  double seconds = 0;
};

// Runs the evaluation. Throws Error(FileNotFound) when the folder holds no PSB model.
EvalResults run_eval(const EvalOptions& options);

struct MethodSummary {
  std::string method;
  int cases = 0, successes = 0, errors = 0;
  double success = 0, median_iou = 0, mean_rand_error = 0, mean_cut_discrepancy = 0;
  std::vector<std::pair<std::string, std::pair<int, int>>> per_category;  // name, (successes, cases)
  // The mean of the per-category success rates: every kind of shape counts alike, not the
  // categories with the most parts.
  double balanced = 0;
  // Robustness over the variants of one part: mean of (max - min) IoU, and the share of
  // parts whose variants all succeed or all fail.
  double mean_iou_range = 0, parts_consistent = 0;
  int parts = 0;
  // With diagnose: failures where some candidate isoline reaches IoU 0.9 (the choice
  // failed), and where none does (the field has no good isoline).
  int choice_failures = 0, field_failures = 0;
  // With diagnose: failures right (IoU >= 0.9) on the triangles the user sees: the cut went
  // wrong on the side no stroke covers.
  int hidden_failures = 0;
  int other_human_failures = 0;  // failures whose part another person made (other_human_iou >= 0.9)
  // With second_stroke: strokes that reach IoU 0.9 with one stroke or two, -1 when not run;
  // failures with no second view.
  int successes_two_strokes = -1, without_second_view = 0;
  // Cuts the naive field's candidates made (CutOptions::naive_candidates), and how many of
  // them succeeded.
  int naive_cuts = 0, naive_successes = 0;
};

std::vector<MethodSummary> summarize(const EvalResults& results);

struct FullSummary {
  int segmentations = 0, planned = 0, made = 0, segments = 0;
  double rand_error = 0, cut_discrepancy = 0, hamming = 0, gce = 0, lce = 0, rand_error_all_humans = 0;
  double human_rand_error = 0;  // human-to-human, mean over the models
  double plan_rand_error = 0;   // the plan's floor: every planned cut exact
  // Means of FullSegmentation's uncut area fractions.
  double left_tiny = 0, left_several_loops = 0, left_without_view = 0, left_unbounded = 0;
};
// Over every full segmentation, or those of one category.
FullSummary summarize_full(const EvalResults& results, const std::string& category = "");

// The Markdown tables of the summary (methods side by side, per category, full mode).
std::string summary_markdown(const EvalResults& results);
// "psb: success=S medianIoU=M RIerr=R cases=N failures=F" for the default method.
std::string summary_line(const EvalResults& results);

// Writes DIR/README.md (the summary, plots, examples), DIR/*.svg plots, DIR/cases.tsv, DIR/full.tsv (with
// full segmentations) and
// DIR/examples/*.png with their cut files. Throws Error(IoError) when it cannot write.
void write_report(const EvalResults& results, const EvalOptions& options, const std::filesystem::path& dir);

}  // namespace icutter
