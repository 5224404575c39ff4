#include "icutter/cut.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace icutter {

namespace {

// Eq. (5): exp(-k (g - g_min)^2 / (2 (g_bar - g_min)^2)), 1 when g_bar == g_min.
void relative_concaveness(std::vector<IsolineCandidate>& candidates, const std::vector<double>& measure, double k) {
  double lowest = std::numeric_limits<double>::infinity(), mean = 0;
  int valid = 0;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (candidates[i].valid) lowest = std::min(lowest, measure[i]), mean += measure[i], ++valid;
  if (valid == 0) return;
  mean /= valid;
  const double spread = mean - lowest;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!candidates[i].valid) continue;
    const double d = measure[i] - lowest;
    candidates[i].concaveness = spread > 0 ? std::exp(-k * d * d / (2 * spread * spread)) : 1.0;
  }
}

}  // namespace

std::vector<IsolineCandidate> isoline_candidates(const Mesh& mesh, const MeshGeometry& geometry,
                                                 const Eigen::VectorXd& field, const std::vector<char>& segment_faces,
                                                 const std::vector<VertexPair>& pairs, const CutOptions& options) {
  const int N = options.isoline_count;
  const double t = N / 2.0;
  const double spacing = options.sample_spacing > 0 ? options.sample_spacing : geometry.mean_edge_length;
  // The segment's vertex with the largest field value: the fallback region holds it.
  int peak = -1;
  for (int f = 0; f < mesh.face_count(); ++f)
    if (segment_faces[f])
      for (int k = 0; k < 3; ++k)
        if (peak < 0 || field[mesh.F(f, k)] > field[peak]) peak = mesh.F(f, k);
  std::vector<int> region_of_vertex(mesh.vertex_count(), -1);
  int segment_face_count = 0;
  for (char in : segment_faces) segment_face_count += in != 0;

  std::vector<IsolineCandidate> candidates(N);
  std::vector<double> curvature_measure(N, 0), length_measure(N, 0);
  for (int i = 1; i <= N; ++i) {
    IsolineCandidate& c = candidates[i - 1];
    c.index = i;
    c.value = double(i) / (N + 1);
    c.centerness = std::exp(-(i - t) * (i - t) / (2 * t * t));
    std::vector<LevelRegion> regions = superlevel_regions(mesh, geometry.topology, field, c.value, segment_faces);
    if (regions.empty()) continue;
    // Region rule: most foreground vertices (at or above the value) inside.
    std::vector<int> votes(regions.size(), 0);
    for (std::size_t r = 0; r < regions.size(); ++r)
      for (int f : regions[r].faces)
        for (int k = 0; k < 3; ++k) region_of_vertex[mesh.F(f, k)] = static_cast<int>(r);
    auto region_holding = [&](int v) { return field[v] >= c.value ? region_of_vertex[v] : -1; };
    for (const VertexPair& p : pairs)
      if (region_holding(p.foreground) >= 0) ++votes[region_holding(p.foreground)];
    std::size_t best = 0;
    for (std::size_t r = 1; r < regions.size(); ++r)
      if (votes[r] > votes[best]) best = r;
    if (votes[best] == 0 && peak >= 0 && region_of_vertex[peak] >= 0) best = region_of_vertex[peak];
    for (const VertexPair& p : pairs)
      c.pairs_separated += region_holding(p.foreground) == static_cast<int>(best) &&
                           region_holding(p.background) != static_cast<int>(best);
    for (std::size_t r = 0; r < regions.size(); ++r)
      for (int f : regions[r].faces)
        for (int k = 0; k < 3; ++k) region_of_vertex[mesh.F(f, k)] = -1;
    c.foreground_in_region = votes[best];
    c.region = std::move(regions[best]);
    // A region without boundary, or that is the whole segment, splits nothing.
    c.valid = !c.region.boundary.empty() && static_cast<int>(c.region.faces.size()) < segment_face_count;
    const int required = static_cast<int>(pairs.size());
    if (options.region_rule == RegionRule::MajorityForeground && 2 * c.foreground_in_region < required) c.valid = false;
    if (options.region_rule == RegionRule::SeparatesMostPairs && 2 * c.pairs_separated < required) c.valid = false;
    if (!c.valid) continue;
    std::vector<double> samples = sample_along(c.region.boundary, geometry.curvatures.kmin, spacing);
    double sum = 0;
    for (double k : samples) sum += std::min(k, 0.0);
    c.mean_curvature = samples.empty() ? 0 : sum / samples.size();
    curvature_measure[i - 1] = c.mean_curvature;
    length_measure[i - 1] = c.region.length;
  }
  relative_concaveness(candidates, options.selection == IsolineSelection::ICutter ? curvature_measure : length_measure,
                       options.k_gamma);
  for (IsolineCandidate& c : candidates) c.score = c.valid ? c.centerness * c.concaveness : 0;
  return candidates;
}

int choose_isoline(const std::vector<IsolineCandidate>& candidates) {
  int best = 0;
  double best_score = -1;
  for (const IsolineCandidate& c : candidates)
    if (c.valid && c.score > best_score) best = c.index, best_score = c.score;
  return best;
}

}  // namespace icutter
