// CutSession: a mesh with everything precomputed once (geometry, weights, one Laplacian
// factorization, the ray-casting scene), answering strokes with cuts, and keeping the
// segmentation that accepted cuts build. One object per open mesh; each stroke only solves.
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "icutter/cut.h"
#include "icutter/field.h"
#include "icutter/laplacian.h"
#include "icutter/raycast.h"
#include "icutter/split.h"
#include "icutter/stroke.h"

namespace icutter {

struct SessionOptions {
  WeightScheme weights = WeightScheme::GeometryAwareCotangent;
  ConcavityRule concavity = ConcavityRule::StrongMinCurvature;
  SamplingOptions sampling;
  CutOptions cut;
  // Called during precomputation with a stage name and a fraction 0..1 of the whole.
  std::function<void(const std::string& stage, double fraction)> progress;
};

struct CutRequest {
  Camera camera = Camera::look_at(1, 1, {0, 0, 1}, {0, 0, 0}, {0, 1, 0}, 45);
  std::vector<Stroke> strokes;
  // Empty: every stroke was drawn in `camera`. Else one per stroke: the view it was drawn
  // in (the user turned the model between strokes to refine the cut from another side).
  std::vector<Camera> stroke_cameras;
  bool flip = false;  // take the other side as the part
  int isoline = 0;    // 1..N: the user's choice of isoline; 0: the best by score
  FieldMethod method = FieldMethod::Fast;
};

struct CutTimings {     // milliseconds
  double factor = 0;    // the segment's Laplacian and its factorization, when not cached
  double sampling = 0;  // RT1
  double field = 0;     // RT2: the request's field, and the naive field with it (CutOptions::naive_candidates)
  double isolines = 0;  // RT3, with the naive field's candidates beside
  double refine = 0;    // CutOptions::refine_band: the cut moved onto the creases (ours); with
                        // the rerank, every trial's part and refine (run in parallel)
  double total = 0;     // stroke in, labels out
};

struct CutResult {
  int segment = 0;  // the label the strokes lie on
  std::vector<StrokeSample> samples;
  std::vector<int> turned_strokes;  // drawn the other way round: foreground and background swapped
  std::vector<VertexPair> pairs;
  Eigen::VectorXd field;  // #V, 0 outside the segment
  // Naive when CutOptions::naive_candidates let the naive field's candidates win; else the
  // request's method.
  FieldMethod field_used = FieldMethod::Fast;
  std::vector<IsolineCandidate> candidates;
  int chosen = 0;  // 1-based candidate index
  bool flipped = false;
  std::vector<char> part_region;    // #F: the triangles of the chosen region of {F >= value}
  bool part_is_region = true;       // false: the part is the segment minus the region
  std::vector<int> part_triangles;  // triangles (majority area) that go to the part
  // true: CutOptions::refine_band moved the cut off the isoline, onto mesh edges; the part
  // is then part_triangles whole. false: the cut is the chosen isoline.
  bool refined = false;
  std::vector<Polyline> cut;  // the cut's lines: the isoline's loops, or the refined mesh-edge lines
  // The refine's RefinedCutCost::mean() (CutOptions::rerank_count chose by it); 1 when no
  // refine ran or the band could not move the cut.
  double cut_mean_cost = 1;
  double part_area = 0;
  double segment_area = 0;
  CutTimings timings;
};

struct PrecomputeTimings {  // milliseconds
  double geometry = 0;      // normals, curvature, concavity, topology
  double laplacian = 0;     // edge weights and the Laplacian
  double ordering = 0;      // CHOLMOD's symbolic analysis: the fill-reducing ordering
  double factor = 0;        // the numeric factorization (grounding, factor, conversion)
  double raycast = 0;       // built on its own thread during the ordering and factorization
  double total = 0;         // wall time: less than the sum of the stages
};

class CutSession {
 public:
  explicit CutSession(Mesh mesh, SessionOptions options = {});
  ~CutSession();
  // Not movable: the ray-casting scene refers to the session's own mesh (hold it in a
  // std::unique_ptr to pass it around).
  CutSession(CutSession&&) = delete;
  CutSession& operator=(CutSession&&) = delete;

  const Mesh& mesh() const { return mesh_; }
  const MeshGeometry& geometry() const { return geometry_; }
  const SessionOptions& options() const { return options_; }
  // Options that no precomputation depends on, changed for the next strokes (evaluation
  // compares isoline choices and sampling rules on one precomputed mesh).
  void set_cut_options(const CutOptions& cut) { options_.cut = cut; }
  void set_sampling_options(const SamplingOptions& sampling) { options_.sampling = sampling; }
  const PrecomputeTimings& precompute_timings() const { return precompute_; }
  const RayCaster& raycaster() const { return *raycaster_; }

  // Computes the cut the strokes ask for on the segment they lie on, without changing
  // the segmentation. Throws Error(StrokeMissesMesh) when no pair survives sampling and
  // Error(NoUsableIsoline) when no isoline splits the segment.
  CutResult cut(const CutRequest& request);

  // Accepts a cut: its part gets the next label. Returns that label.
  int apply(const CutResult& result);

  int label_count() const { return label_count_; }
  const std::vector<int>& triangle_labels() const { return triangle_labels_; }
  std::vector<int> input_face_labels() const;
  const SplitMesh& split_mesh() const { return split_; }

  // Back to one segment (label 0), keeping the precomputation.
  void reset();

 private:
  struct Segment;
  const Segment& segment(int label);
  // From result's candidates (and the request's isoline, flip): the chosen region, the part
  // and, with costs (CutOptions::refine_band), its refined cut. Throws
  // NoUsableIsoline when no candidate splits the segment or the part holds no whole
  // triangle (or all of them).
  void cut_part(CutResult& result, const CutRequest& request, const Segment& seg, const RefineCosts* costs,
                std::chrono::steady_clock::time_point isolines_start) const;
  // cut_part for the request's isoline, or else for each of the CutOptions::rerank_count
  // best candidates by score (in parallel, each on its own copy of result), keeping the one
  // of largest merit. A candidate that leaves no whole triangle on a side drops out (before
  // the rerank the other field was tried instead); when all do, the best score's error is
  // thrown. costs: refine_costs (null: no refine, and so no rerank).
  void cut_best(CutResult& result, const CutRequest& request, const Segment& seg, const RefineCosts* costs,
                std::chrono::steady_clock::time_point isolines_start) const;
  // What the refined cut costs for this stroke and these pairs (RefineCosts from CutOptions);
  // stroke_vertices: the used samples' vertices (T_i). The plane of the drawn cut only for
  // CutPlaneNormal::AcrossPairs: the one into the rest depends on the candidate.
  RefineCosts refine_costs(const CutResult& result, const std::vector<int>& stroke_vertices) const;
  // CutOptions::refine_band: the part moved to the cheapest cut near the chosen isoline
  // (with CutPlaneNormal::IntoRest, the plane made for this candidate's rest).
  void refine(CutResult& result, const Segment& seg, const RefineCosts& costs) const;

  Mesh mesh_;
  SessionOptions options_;
  MeshGeometry geometry_;
  Eigen::VectorXd weights_;
  std::unique_ptr<RayCaster> raycaster_;
  PrecomputeTimings precompute_;
  std::vector<int> triangle_labels_;
  int label_count_ = 1;
  SplitMesh split_;
  std::map<int, std::unique_ptr<Segment>> segments_;  // cached factorization per label
  std::unique_ptr<SweepWorkspace> sweep_;             // isoline scratch buffers, reused per stroke
  std::unique_ptr<SweepWorkspace> naive_sweep_;       // the same for the naive field's candidates
};

}  // namespace icutter
