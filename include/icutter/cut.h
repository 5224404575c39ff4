// The cutting boundary, paper section 3.3: candidate isolines, their centerness and
// concaveness, the choice, and the part it cuts out.
#pragma once

#include <algorithm>
#include <utility>
#include <vector>

#include "icutter/field.h"
#include "icutter/isoline.h"

namespace icutter {

enum class IsolineSelection {
  ICutter,        // the paper's: centerness * curvature concaveness (eq. 5, 6)
  CrossBoundary,  // Cross-Boundary Brushes: centerness * length-based concaveness (baseline)
};

enum class RegionRule {
  // Each picks the region of {F >= c} holding most foreground vertices T_f; they differ in
  // which isolines may be candidates at all. Measured on the first 2,000 strokes of
  // `icutter eval` with the other defaults (docs/benchmark-history.md):
  MostForeground,      // [choice] every isoline with such a region: 86.2% of cuts with IoU >= 0.9
  MajorityForeground,  // [choice, default] only when the region holds at least half of the T_f, so
                       // that tiny loops around a few T_f are no cut: 86.4%
  SeparatesMostPairs,  // [choice] only when at least half of the pairs have T_f inside and T_b
                       // outside: 86.4% (one stroke more), but fragile where the field is flat
                       // near the T_b
};

// Where the N isovalues lie. The paper takes i / (N + 1), which assumes the field spans
// [0, 1]. The averaged field does not: each pair's field is a dipole that is near 1 and 0
// only close to its two vertices, so most of the mesh lies in a narrow band around 0.5
// and most of the 15 isolines are small loops around the T_f or the T_b (measured on the
// benchmark, docs/benchmark-history.md).
enum class IsovalueRange {
  Unit,        // [choice] the paper's literal i / (N + 1)
  FieldRange,  // [choice, default] i / (N + 1) of the field's range over the segment, with
               // range_trim of the area cut off at each end (the spikes at the pair vertices)
};

// Which loops of the chosen region's boundary make the cut.
enum class CutSides {
  WholeBoundary,   // [choice] ALGORITHM.md's: every loop; the part is the smaller of the region
                   // and all of the rest
  BackgroundSide,  // [choice, default] only the loops around the rest's piece (connected
                   // part of the segment outside the region) that holds most T_b; the other
                   // pieces stay with the region. A band around a tube, or a body with
                   // several limbs outside it, then cuts where the stroke is only.
};

// Which way the plane of the drawn cut (stroke_plane) faces: its normal is the mean unit
// step of these, less its part along the stroke. [choice]
enum class CutPlaneNormal {
  // From each used stroke point T_i to its pair's point on the rest's side (T_b, or T_f when
  // the part is the T_b side), per candidate. At a rim the rest's surface runs on across
  // the cut (down a bearing's cylinder from its cap's edge), while the step into the part
  // runs over the part's face; T_b -> T_f leans halfway between the two. Measured
  // (docs/benchmark-history.md, stop 27): +38 strokes on seed 1 (+38 and +58 on seeds 2, 3) against
  // AcrossPairs; the step into the part gains nothing. Eval method plane-into-rest.
  IntoRest,
  // [default] Into the rest as IntoRest, unless the part's side is clearly the straighter
  // one (its steps' step_bend under CutOptions::refine_plane_bend_share of the rest's):
  // then from each T_i to its pair's point on the part's side. The plane is a cross-section
  // of the side that runs straight on across the cut: a bearing's cylinder below its cap's
  // rim (the rest), but a fin standing on a fuselage (the part: the steps into the rest run
  // round the fuselage, along the cut, not across it). Measured (docs/benchmark-history.md,
  // stop 28): +14, +5, +9 strokes on seeds 1-3 against IntoRest, median IoU up on each.
  IntoStraighterSide,
  AcrossPairs,  // T_b -> T_f of each pair (stop 26's; eval method plane-across-pairs)
};

struct CutOptions {
  int isoline_count = 15;  // N
  IsovalueRange isovalue_range = IsovalueRange::FieldRange;
  double range_trim = 0.01;  // area fraction; 0: the field's minimum and maximum
  CutSides sides = CutSides::BackgroundSide;
  // With BackgroundSide: each candidate is scored (nearness, coverage, concaveness, part
  // size, below) on the lines its cut keeps, those round the rest's piece holding most T_b
  // (keep_background_piece), not on loops of its region's boundary round other limbs.
  // false: on the whole boundary (stop 15's). [choice]
  bool score_kept_lines = true;
  // Ours, not the paper's: Omega_i is also multiplied by near^near_power, near being the
  // fraction of the isoline's length that passes within near_radius times the pairs' median
  // T_f-T_b distance of a stroke point T_i, so that a concave loop around a limb beside the
  // stroke loses to the loop along the stroke. false: the paper's Omega_i = Phi_i Gamma_i.
  bool near_stroke = true;
  double near_radius = 0.5;
  double near_power = 2;
  // Ours: Omega_i is also multiplied by coverage^coverage_power, coverage being the fraction of
  // the stroke points T_i within near_radius of the isoline: nearness alone favours a short
  // loop beside part of the stroke over the loop along all of it. 0: no such factor. [choice]
  double coverage_power = 2;
  // Ours: Omega_i is also multiplied by p^part_power, p the smaller side's share of the
  // segment's triangles, so that a small loop around a few pair vertices is no cut.
  // 0: no such factor (the paper's).
  double part_power = 0.5;
  // The paper's k_gamma is 5: one very concave loop (often one that wanders into a crease
  // away from the stroke) then crushes every other candidate's Gamma_i. [choice]
  double k_gamma = 0.5;
  // Ours: the candidates of the naive field (section 3.2.1, the same pairs as hard
  // constraints) compete with the averaged field's, and the field whose best candidate
  // scores higher makes the cut. The averaged field is the surer one where the stroke is
  // rough, but its pairs' dipoles leave the mesh far from the stroke nearly flat; the
  // naive field's constraints pull the whole part to one side and the rest to the other
  // (docs/benchmark-history.md, stop 20: +55 strokes of 19,746). false: the averaged field
  // alone (the paper's). [choice]
  bool naive_candidates = true;
  // The naive field's best candidate must score this many times the averaged field's to
  // win. Its cuts are a little rougher where both succeed, so a tie goes to the averaged
  // field: 1.5 keeps the gain in success (+55 strokes against +62 with 1) and raises the
  // median IoU (0.97724 against 0.97696; the averaged field alone 0.97718). [choice]
  double naive_margin = 1.5;
  // Only cuts with at most this many pairs (a long scribble has up to 2,000): the naive
  // field's dense system grows as the cube of its fixed vertices.
  int naive_max_pairs = 256;
  IsolineSelection selection = IsolineSelection::ICutter;
  RegionRule region_rule = RegionRule::MajorityForeground;
  double sample_spacing = 0;  // along isolines for concaveness; 0: the mesh's mean edge length
  // Ours, not the paper's: the chosen isoline's cut then moves to the cheapest cut nearby
  // (refine_part), anywhere within refine_band isoline spacings of field value on either
  // side of it; the cut then runs along mesh edges. 0: the isoline itself is the cut (the
  // paper's). [choice]
  double refine_band = 5;
  double refine_convex = 0;  // RefineCosts::convex_weight
  // RefineCosts::sharp_convex, as the dihedral angle in degrees (0: none). Measured on the
  // benchmark (docs/benchmark-history.md, stop 26): Mech's cuts ran a ring of slivers off
  // the rim the people cut along. Below about 40 degrees the facets of a coarse cylinder
  // count too, and Bearing's cuts follow them. [choice]
  double refine_sharp_convex_deg = 60;
  double refine_crease_power = 0.25;   // RefineCosts::crease_power [choice]
  double refine_stroke_pull = 0.9;     // RefineCosts::stroke_pull
  double refine_stroke_radius = 0.25;  // x the pairs' median T_f-T_b distance: RefineCosts::stroke_radius
  double refine_reach = 0.5;           // x the same distance: RefineCosts::max_distance
  double refine_far_reach = 1;         // x the same distance: RefineCosts::far_distance (0: none)
  // Behind the part: the pull to the plane of the drawn cut (stroke_plane) and its radius (x
  // the same distance): RefineCosts::plane_pull, plane_radius. 0: no such pull. With the
  // walk (refine_plane_walk) 0.25 instead of stop 28's 0.3: as many strokes, median IoU
  // 0.97828 against 0.97814 (seed 1). [choice]
  double refine_plane_pull = 0.25;
  double refine_plane_radius = 1;
  CutPlaneNormal refine_plane_normal = CutPlaneNormal::IntoStraighterSide;
  // IntoStraighterSide: the plane faces into the part only where the part's steps bend less
  // than this share of the rest's (1: whichever bends less; +13, +13, -14 strokes on seeds
  // 1-3, against +14, +5, +9 with 0.5). [choice]
  double refine_plane_bend_share = 0.5;
  // Where the plane's side runs straight on across the cut (its steps' step_bend b under
  // refine_plane_straight_bend: a cross-section of a clean cylinder or plate), the plane is
  // surer: its pull grows by refine_plane_straight_pull x (1 - b / that), to at most 1.
  // Measured (stop 28): +18, +7, +11 strokes on seeds 1-3, median IoU up on each (a bend
  // of up to 0.1 or 0.2 gained more strokes and lost median). 0: none. [choice]
  double refine_plane_straight_pull = 0.5;
  double refine_plane_straight_bend = 0.05;
  // RefineCosts::plane_walk: the refined cut may walk toward the plane past its reach.
  // Measured (stop 29, with the pull 0.25): +22, +16, +24 strokes on seeds 1-3, median IoU
  // up on each. Freeing also the faces within a quarter of the plane radius gained as much
  // but a lower median; walking out of the band too lost 98. false: the reach alone
  // (stop 28's). [choice]
  bool refine_plane_walk = true;
  // A balloon force on the part (RefineCosts::balloon = this / the same distance): a minimum
  // cut is biased to the shortest loop, which on a part that tapers away from the body lies
  // toward its tip, and the cuts' misses were mostly too small (docs/benchmark-history.md, stop
  // 22: +35, +25, +26 strokes on three seeds). 0: no balloon. [choice]
  double refine_balloon = 0.05;
  // The pull's stroke lines: consecutive stroke samples whose rays hit the mesh, joined while
  // their vertices lie closer than this x the same distance (a jump over a gap or a
  // silhouette starts a new line). 0: the used samples' vertices as lone points (stop 11's
  // pull, weak between samples a pull radius or more apart). [choice]
  double refine_stroke_gap = 0.5;
  // Ours: the rerank_count best candidates by score are each cut and refined, and the one
  // with the largest score x (its refined cut's mean cost per length, RefinedCutCost)^-
  // rerank_power makes the cut. The isoline score sees the isoline; the refined cut's cost
  // sees where the cut would really run: along creases and the stroke it is cheaper, so a
  // candidate whose band holds a crease near the stroke wins over one that only scores a
  // little higher (docs/benchmark-history.md, stop 23). 1 (or refine_band 0): the best score
  // alone, one refine per stroke. The power: 3 until stop 30, 4 since (+4, +3, +8 strokes on
  // three seeds). [choice]
  int rerank_count = 4;
  double rerank_power = 4;
  // And x exp(-this x off_plane_ratio of the refined cut): of cuts alike in score and cost,
  // the one that runs round the part in a plane, as a person cuts a limb or a head off,
  // rather than up and down it (docs/benchmark-history.md, stop 30). 0: none. [choice]
  double rerank_plane_weight = 10;
  // Only for segments of at most this many triangles: each trial is a refine, and at 2.5M
  // triangles four of them took 4.4 s a stroke instead of 0.7 (docs/performance-history.md, stop
  // 23); the PSB's largest mesh has about 56k. Larger segments: the best score alone.
  int rerank_max_triangles = 250000;
};

struct IsolineCandidate {
  int index = 0;  // 1..N
  double value = 0;
  bool valid = false;         // false when no region of {F >= value} exists in the segment
  double centerness = 0;      // Phi_i
  double mean_curvature = 0;  // gamma_i: mean of min(kmin, 0) along the boundary
  double concaveness = 0;     // Gamma_i
  double score = 0;           // Omega_i
  int foreground_in_region = 0;
  int pairs_separated = 0;     // pairs with T_f in the region and T_b outside it
  double near_stroke = 1;      // fraction of the boundary's length near the stroke (CutOptions)
  double stroke_coverage = 1;  // fraction of the stroke points near the boundary (CutOptions)
  double part_fraction = 1;    // the smaller side's share of the segment's triangles
  // The chosen region of {F >= value} (region rule): boundary, length, face_count and
  // first_face; its face list only after fill_region_faces.
  LevelRegion region;
};

// The values the isolines are spread over: [0, 1] for Unit; for FieldRange the field
// values with range_trim of the segment's area (faces by their mean value) below and
// above, found with a 4096-bin area histogram (so to 1/4096 of the field's span). A field
// that is constant over the segment gives [0, 1]. O(#F).
std::pair<double, double> isovalue_range(const Mesh& mesh, const MeshGeometry& geometry, const Eigen::VectorXd& field,
                                         const std::vector<char>& segment_faces, const CutOptions& options);

// Builds the N candidates on `field` restricted to the segment's faces (#F mask), in one
// sweep over the faces. pairs: the used foreground/background pairs (T_f, T_b).
// stroke_vertices: the stroke's points on the mesh (T_i), for CutOptions::near_stroke.
// workspace: scratch buffers to reuse between strokes (optional).
std::vector<IsolineCandidate> isoline_candidates(const Mesh& mesh, const MeshGeometry& geometry,
                                                 const Eigen::VectorXd& field, const std::vector<char>& segment_faces,
                                                 const std::vector<VertexPair>& pairs, const CutOptions& options = {},
                                                 SweepWorkspace* workspace = nullptr,
                                                 const std::vector<int>& stroke_vertices = {});

// Lists the triangles of a candidate's region in candidate.region.faces (sorted). O(region).
void fill_region_faces(const Mesh& mesh, const EdgeTopology& topology, const Eigen::VectorXd& field,
                       const std::vector<char>& segment_faces, IsolineCandidate& candidate);

// CutSides::BackgroundSide for the chosen candidate (its region's faces filled): when the
// rest of the segment outside the region falls into several pieces, raises the field to
// the candidate's value on every piece but the one holding most T_b, and recomputes the
// candidate's region on the changed field, so that its boundary is the loops around that
// piece only. Returns false (and changes nothing) when the rest is one piece, or no T_b
// lies outside the region. O(#F) when it acts; O(1) when the region has one boundary line.
bool keep_background_piece(const Mesh& mesh, const EdgeTopology& topology, Eigen::VectorXd& field,
                           const std::vector<char>& segment_faces, const std::vector<VertexPair>& pairs,
                           IsolineCandidate& candidate);

// What cutting across a mesh edge costs in refine_part.
struct RefineCosts {
  // d = eta (1 - cos of the dihedral angle), eta 1 where the edge is concave and this where
  // it is convex (Katz and Tal 2003 take 0.1 to 0.2).
  double convex_weight = 0;
  // A convex edge whose 1 - cos of the dihedral angle exceeds this counts as a concave one
  // (eta 1): a sharp feature edge, such as a machined part's rim or chamfer, is where people
  // cut it. 0 or less (or not finite): no edge is sharp.
  double sharp_convex = 0;
  // The crease's share: cost = length / (1 + (d / mean d)^crease_power). Katz and Tal's is
  // 1; a smaller power makes any crease cheap to cut along, but a deep one no cheaper than a
  // mild one, so that the stroke's pull and the cut's length decide between creases. 0: every
  // edge with d > 0 costs half its length (the crease's depth does not matter at all).
  double crease_power = 1;
  // Cutting at distance r from the nearest stroke line costs a factor 1 - stroke_pull
  // exp(-r^2 / stroke_radius^2) less: the stroke follows the wanted cut. 0: no pull. Each
  // line is a polyline on the surface; a line of one point is that point. Non-finite
  // points are skipped with the segments they end; a segment longer than 768
  // stroke_radius (256 grid cells: no stroke's, whose samples are pixels apart) counts as
  // its two ends.
  std::vector<std::vector<Eigen::Vector3d>> stroke_lines;
  double stroke_radius = 0;
  double stroke_pull = 0;  // in [0, 1]
  // Only faces within this distance of the first cut may move (0: the whole band): the
  // field is flat over much of a mesh, so its band alone can hold most of it.
  double max_distance = 0;
  // When the cheapest cut within max_distance runs against that limit (it moved onto a face
  // next to a band face the reach left out: it would have gone on), the cut is made again
  // with the reach blended from max_distance under the stroke lines to far_distance away
  // from them, by 1 - the nearness above at the cut face a face was reached from. There,
  // behind the part where the user drew nothing, the field's isoline is least sure (a dead
  // end takes the value at its mouth and tilts it). 0 (or up to max_distance): one pass,
  // max_distance everywhere.
  double far_distance = 0;
  // Away from the stroke lines (by 1 - their nearness), cutting at distance r from this
  // plane costs a factor 1 - plane_pull exp(-r^2 / plane_radius^2) less (where the stroke's
  // pull gives more, that instead): behind the part, where no stroke runs, the cut goes on
  // in the plane of the cut the user drew (stroke_plane) rather than sliding to where the
  // part is thinner. plane_normal not of unit length, or plane_pull 0: no such pull.
  Eigen::Vector3d plane_point = Eigen::Vector3d::Zero(), plane_normal = Eigen::Vector3d::Zero();
  double plane_radius = 0;
  double plane_pull = 0;  // in [0, 1]
  // Where the plane pulls (a stroke line's nearness under a half), a face may also be free
  // beyond max_distance (and far_distance) when it lies nearer the plane, by a hundredth of
  // plane_radius or more, than the free face it was reached from: behind the part the first
  // cut can run further from the plane than the reach (round a box's bottom face seen from
  // a corner: Mech 327_3_2_2, IoU 0 before, 1 now), and the plane could not pull it back.
  // Faces stay within the band. false: the reach alone.
  bool plane_walk = false;
  // A free face left on the rest's side costs balloon x its area (per unit of area, in cost
  // per length: a cut that moves a distance s toward the rest on a tube of circumference c
  // gains balloon c s), so that the part does not shrink toward a shorter cut for nothing.
  // 0 (or negative, or not finite): none.
  double balloon = 0;
};

// The plane of the drawn cut, for RefineCosts: through the stroke lines' centroid, holding
// their main direction (the points' principal axis), with the normal the steps' mean unit
// direction less its part along that axis (the way across the cut: along a limb's axis).
// steps: (from, to) vertex indices, such as a stroke point and its pair's point on one side
// (CutPlaneNormal); out-of-range indices and zero steps are skipped. The steps fix the plane
// where the lines alone do not (a straight stroke). Where the steps mostly cancel out (a
// loop round a flat underside: they point inward from all round) and the lines span a
// plane, the lines' own plane is taken, on the steps' side. Returns false (and sets nothing) for
// fewer than two distinct finite points, or when the steps cancel out or run along the
// stroke.
bool stroke_plane(const Mesh& mesh, const std::vector<std::vector<Eigen::Vector3d>>& stroke_lines,
                  const std::vector<std::pair<int, int>>& steps, Eigen::Vector3d& point, Eigen::Vector3d& normal);

// How much the surface turns along steps (from, to) of vertex indices, such as each stroke
// point and its pair's point on one side of the cut: the mean over the steps of
// |n(to) . unit(to - from)|, n the unit vertex normals (#V by 3). 0 where the surface runs
// straight on from each step's start (a cylinder along its axis, a flat plate), up to 1
// where it has turned to face the step (a cap's face beyond its chamfer). Out-of-range
// indices, zero and non-finite steps are skipped; none left: NaN.
double step_bend(const Mesh& mesh, const RowMatrixX3d& normals, const std::vector<std::pair<int, int>>& steps);

// Which side's steps the plane of the drawn cut faces along (CutOptions::refine_plane_normal
// IntoRest or IntoStraighterSide), and how hard it pulls: pull, the base plane_pull, raised
// where that side runs straight on (refine_plane_straight_pull, _bend), to at most 1.
// part_bend, rest_bend: the step_bend of the steps into the part and into the rest. A NaN
// bend (no steps) neither wins the side nor raises the pull.
struct PlaneSide {
  bool into_part = false;
  double pull = 0;
};
PlaneSide plane_side(double part_bend, double rest_bend, double pull, const CutOptions& options);

// What a refined cut costs: the sum of RefineCosts' cost over the mesh edges it runs along
// between faces of the band (and from them to fixed faces), and their length (both with
// the tie bias: up to 1% longer toward the band's ends).
struct RefinedCutCost {
  double cost = 0, length = 0;
  // Cost per length: 1 for a cut on plain faces away from the stroke and its plane, less
  // along creases, the stroke and (behind the part) the plane of the drawn cut; 1 when the
  // cut has no length (nothing was refined). Cut edges between two fixed faces (outside
  // the band or the reach) are not counted.
  double mean() const { return length > 0 ? std::max(cost / length, 1e-9) : 1.0; }
};

// The part (#F mask over the segment's faces) moved to the cheapest cut nearby: a minimum
// cut of the triangles' dual graph (Boykov-Kolmogorov max-flow, Boost.Graph) over the
// segment faces whose mean field value lies in (lo, hi) and that are reached through such
// faces from the part's boundary; the other faces keep their side. Cutting across an edge
// costs its length / (1 + (d / mean d)^crease_power) (RefineCosts, the mean over the band's
// edges), so the cut runs along creases and stays short; RefineCosts::balloon keeps it from
// shrinking the part toward a shorter loop for nothing. Returns `part` unchanged when the band holds no
// face on the cut or every face of one side. near_cut (optional): faces that hold every
// face on the first cut (e.g. those its isoline crosses), so that no O(#F) scan looks for
// them. moved_faces (optional): the faces that were free to move. cut_cost (optional): the
// returned cut's cost (zero when `part` comes back unchanged: no band face on the cut,
// or no group of free faces that touches both sides).
// O(#F) memory (a map per face); max-flow time on the band.
std::vector<char> refine_part(const Mesh& mesh, const MeshGeometry& geometry, const Eigen::VectorXd& field,
                              const std::vector<char>& segment_faces, const std::vector<char>& part, double lo,
                              double hi, const RefineCosts& costs, const std::vector<int>* near_cut = nullptr,
                              std::vector<int>* moved_faces = nullptr, RefinedCutCost* cut_cost = nullptr);

// The cut between the part's faces and the rest of the segment (#F masks) along mesh
// edges: closed loops, and open lines that end at the mesh's border or a non-manifold
// spot. Each point is a mesh vertex (v0 == v1, edge -1, t 0). faces (optional): faces that
// hold every face of the part on the cut (O(their count) instead of O(#F + #E)).
std::vector<Polyline> part_cut_lines(const Mesh& mesh, const EdgeTopology& topology,
                                     const std::vector<char>& segment_faces, const std::vector<char>& part,
                                     const std::vector<int>* faces = nullptr);

// The median T_f-T_b distance of the pairs (the upper median for an even count); 0 for no
// pairs. The nearness radius and the refined cut's distances are multiples of it.
double median_pair_distance(const Mesh& mesh, const std::vector<VertexPair>& pairs);

// How far a cut runs out of a plane: sqrt(least / middle principal variance) of all its
// lines' points, 0 for a cut in one plane (a loop round a limb) up to 1 for one spread
// evenly in three directions. 0 for fewer than three points, or when the points lie on one
// line (no middle variance).
double off_plane_ratio(const std::vector<Polyline>& cut);

// The 1-based index of the candidate with the largest score; 0 when none is valid.
int choose_isoline(const std::vector<IsolineCandidate>& candidates);

}  // namespace icutter
