// Adaptive stroke sampling, paper section 3.1: from pixel strokes to foreground and
// background vertex pairs with reliability weights.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "icutter/camera.h"
#include "icutter/field.h"
#include "icutter/geometry.h"
#include "icutter/mesh.h"
#include "icutter/raycast.h"

namespace icutter {

using Stroke = std::vector<Eigen::Vector2d>;  // pixel positions, in drawing order

enum class FeaturePointRule {
  // Measured on the benchmark (docs/benchmark-history.md): without the search, more cuts succeed
  // and they vary less between strokes; the paper's mu_i trusts the few samples whose
  // stroke point is the window's most concave about 50 times more than the others.
  MinCurvature,  // [choice] the paper's: argmin kmin over the window; k = 0 if none is negative
  None,          // [choice, default] k = 0 always (no feature point search)
  WeightOnly,    // [choice] k as MinCurvature sets mu_i, but the pair stays at S_i +- m d_NR
};

struct SamplingOptions {
  double d_st = 5;          // px between stroke samples
  double d_nr_concave = 3;  // px between window samples when T_i is concave
  double d_nr_convex = 5;
  int m = 5;  // window half-size
  // At most about this many samples for all strokes of a cut: when they are longer in all
  // than max_samples * d_st (a scribble of 100,000 points), they are sampled every
  // total length / (max_samples - #strokes) px instead. More strokes than this: TooLarge.
  int max_samples = 2000;
  FeaturePointRule feature_rule = FeaturePointRule::None;
  // A stroke none of whose samples gives a pair (drawn along a silhouette, or round a box's
  // top face seen edge-on, so that the points on one side all miss the mesh) is sampled
  // again, each pair point whose ray misses moved toward its stroke point to k / (this + 1)
  // of its distance, k = this .. 1, until the ray hits. Only such strokes: moving every
  // missing point so made 44 (2 steps) and 84 (4 steps) fewer of the benchmark's cuts
  // succeed (pairs close to a silhouette mislead; docs/benchmark-history.md, stop 28),
  // while this way 35 of the 44 strokes that gave no cut now give one. 0: never. [choice]
  int retreat_steps = 4;
  // Where even the retreat leaves a stroke without a pair (its points on one side still
  // miss: the stroke runs right along the outline, as round a cylinder's bottom seen
  // edge-on), the missing point is taken over the surface instead: across the stroke point
  // from the point that hits, the vertex farthest from that one within as far of the stroke
  // point (across_outline). Needs SamplingContext::mesh and topology. Only such strokes, as
  // the retreat: on the benchmark 7 of the 9 strokes that still gave no cut give one, 5 of
  // them at IoU 0.998 or more (docs/benchmark-history.md, stop 30). [choice]
  bool across_outline = true;
};

// One sample S_i of a stroke and what it produced.
struct StrokeSample {
  int stroke = 0;
  Eigen::Vector2d pixel;   // S_i
  Eigen::Vector2d normal;  // N_i (unit, image plane)
  int vertex = -1;         // T_i, -1 when the ray misses
  int face = -1;           // the face T_i's ray hit
  int k = 0;               // feature offset
  double d_nr = 0;
  Eigen::Vector2d foreground_pixel, background_pixel;  // S_f, S_b
  VertexPair pair;                                     // T_f, T_b, mu
  bool used = false;
  std::string dropped_because;  // empty when used
};

// What the sampler needs of the mesh.
struct SamplingContext {
  const Camera* camera = nullptr;
  const RayCaster* raycaster = nullptr;
  const Eigen::VectorXd* kmin = nullptr;                  // #V
  const std::vector<char>* concave = nullptr;             // #V
  const std::vector<int>* component_of_vertex = nullptr;  // #V
  // Empty or null: every stroke was drawn in `camera`. Else one per stroke, the view each
  // was drawn in (a refining stroke from another side); a count that differs from the
  // strokes' throws Error(InvalidCutFile).
  const std::vector<Camera>* stroke_cameras = nullptr;
  // For SamplingOptions::across_outline; null: no such fallback.
  const Mesh* mesh = nullptr;
  const EdgeTopology* topology = nullptr;
};

// Stroke pixels with a coordinate beyond this (ten times the largest camera) are skipped
// like non-finite ones: no ray through them is usable, and their distances overflow.
constexpr double kMaxStrokePixel = 1e6;

// Resamples a polyline every `spacing` pixels by arc length (first point kept; repeated,
// non-finite and beyond-kMaxStrokePixel points skipped). A stroke of one point, or of zero
// length, gives that one point; an empty stroke gives none. spacing <= 0: the kept points.
std::vector<Eigen::Vector2d> resample_polyline(const Stroke& stroke, double spacing);

// The vertex across the surface point `centre` (on face `face`) from vertex `present`: of
// the vertices of the faces reached over edges from `face` that lie within |centre -
// present| of `centre` (or, on faces larger than that, of the faces next to `face`), the one
// farthest from `present`, if farther from it than `centre` is; else -1. Over a box's edge
// seen edge-on it lies on the face turned away; bounded to a few thousand faces.
int across_outline(const Mesh& mesh, const EdgeTopology& topology, int face, const Eigen::Vector3d& centre,
                   int present);

// Samples every stroke; the returned samples include the dropped ones with their reason.
// Throws Error(TooLarge) for more than options.max_samples strokes.
std::vector<StrokeSample> sample_strokes(const std::vector<Stroke>& strokes, const SamplingContext& context,
                                         const SamplingOptions& options = {});

// The pairs of the used samples.
std::vector<VertexPair> used_pairs(const std::vector<StrokeSample>& samples);

// The strokes on the surface: polylines through the vertices T_i of consecutive samples
// whose rays hit (used for a pair or not), in sample order. A miss, the next stroke, or a
// step longer than max_gap (a jump over a silhouette) starts a new line; a line may be one
// point. Samples with a vertex outside the mesh are treated as misses. No lines for no
// samples; max_gap <= 0 or NaN: every hit is its own line.
std::vector<std::vector<Eigen::Vector3d>> stroke_surface_lines(const Mesh& mesh,
                                                               const std::vector<StrokeSample>& samples,
                                                               double max_gap);

// Makes every stroke's foreground the same side of the cut. A sample's T_f lies on the
// side its stroke's normal points to, which is set by the direction the stroke was drawn
// in, so a refining stroke drawn the other way round (or from another view) would put its
// T_f where the first stroke has its T_b, and its pairs would cancel the first stroke's in
// the averaged field. The reference is the first stroke with used pairs; every other
// stroke whose used pairs lean the other way in the reference's averaged field (F(T_f) <
// F(T_b) for at least 3/4 of them, weighted by mu) is turned: T_f and T_b, their pixels
// and the normals of all its samples swap sides. A stroke that leans neither way clearly
// (far from the reference, where its field is nearly flat; another component) is left as
// drawn. When two or more strokes have pairs: the reference's field at the other strokes'
// pair vertices (HarmonicSolver::averaged_field_at, forward solves only); else nothing.
// Returns the strokes turned, in increasing order.
std::vector<int> orient_strokes_alike(std::vector<StrokeSample>& samples, const HarmonicSolver& solver);

// Drops the used pairs with a vertex outside `vertex_allowed` (#V), with that reason.
void restrict_pairs(std::vector<StrokeSample>& samples, const std::vector<char>& vertex_allowed,
                    const std::string& reason);

}  // namespace icutter
