#include "icutter/cut.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <unordered_map>

#include "grid_cell.h"
#include "point_spread.h"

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

// How an isoline lies along the stroke points T_i (mesh vertices): the fraction of its
// length whose segments have their midpoint within `radius` of a point (near_stroke), and
// the fraction of the points within `radius` of a segment midpoint (stroke_coverage). The
// points sit in a hash grid of cells `radius` wide, so that each midpoint looks at the
// points of 27 cells: O(segments x points nearby) instead of O(segments x points).
class StrokeNearness {
 public:
  StrokeNearness(const Mesh& mesh, const std::vector<int>& points, double radius) : radius_(radius) {
    if (!(radius > 0)) return;
    for (int v : points) {
      const Eigen::Vector3d p = mesh.V.row(v).transpose();
      if (!p.allFinite()) continue;
      cells_[detail::grid_key(detail::grid_cell(p, radius))].push_back(static_cast<int>(points_.size()));
      points_.push_back(p);
    }
    total_points_ = points.size();
    covered_.assign(points_.size(), 0);
  }
  // {near_stroke, stroke_coverage} of the lines; {0, 0} without points.
  std::pair<double, double> measure(const std::vector<Polyline>& lines) {
    if (points_.empty()) return {0.0, 0.0};
    ++stamp_;
    double near = 0, total = 0;
    int covered = 0;
    for (const Polyline& line : lines) {
      const std::size_t n = line.points.size();
      for (std::size_t k = 0; k + 1 < n + (line.closed && n > 2 ? 1 : 0); ++k) {
        const Eigen::Vector3d a = line.points[k].position, b = line.points[(k + 1) % n].position;
        const Eigen::Vector3d mid = (a + b) / 2;
        const double length = (b - a).norm();
        total += length;
        if (!mid.allFinite()) continue;
        bool is_near = false;
        const Eigen::Vector3i c = detail::grid_cell(mid, radius_);
        for (int i = -1; i <= 1; ++i)
          for (int j = -1; j <= 1; ++j)
            for (int l = -1; l <= 1; ++l) {
              const auto it = cells_.find(detail::grid_key(c + Eigen::Vector3i(i, j, l)));
              if (it == cells_.end()) continue;
              for (int q : it->second)
                if ((points_[q] - mid).squaredNorm() <= radius_ * radius_) {
                  is_near = true;
                  if (covered_[q] != stamp_) covered_[q] = stamp_, ++covered;
                }
            }
        if (is_near) near += length;
      }
    }
    return {total > 0 ? near / total : 0.0, double(covered) / total_points_};
  }

 private:
  double radius_;
  std::vector<Eigen::Vector3d> points_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
  std::size_t total_points_ = 0;
  std::vector<int> covered_;  // per point: the stamp of the last measure that covered it
  int stamp_ = 0;
};

// Face f has a vertex at or above the value: it is in a region of {F >= value}.
bool reaches(const Mesh& mesh, const Eigen::VectorXd& field, int f, double value) {
  return field[mesh.F(f, 0)] >= value || field[mesh.F(f, 1)] >= value || field[mesh.F(f, 2)] >= value;
}

// The pieces of a candidate's rest (the segment's faces outside its region) that its boundary
// lines bound, as keep_background_piece cuts them: which piece each line bounds, which one
// holds most T_b, and how many faces joining the others to the region adds.
struct RestPieces {
  std::vector<int> line_piece;   // per boundary line: its piece (the smallest root line of its floods)
  int kept = -1;                 // the piece keep_background_piece keeps; -1: it does nothing
  bool kept_whole = false;       // the kept piece was flooded whole: everything else of the rest joins
  std::vector<int> explored;     // the faces flooded, each labelled with the line its flood started from
  std::vector<int> piece_faces;  // per piece: its faces flooded (all of them for a whole piece)
  // The faces keep_background_piece adds to the region, of rest_faces outside it (0 when kept < 0).
  int absorbed_faces(int rest_faces) const {
    if (kept < 0) return 0;
    if (kept_whole) return rest_faces - piece_faces[kept];
    int sum = 0;
    for (std::size_t l = 0; l < line_piece.size(); ++l)
      if (line_piece[l] == static_cast<int>(l) && static_cast<int>(l) != kept) sum += piece_faces[l];
    return sum;
  }
};

// A flood of the rest's faces (through edges) from each boundary line: from the faces of the
// rest next to the faces its points cross; floods that meet are one piece, and a flood with
// nothing left to grow into is a whole piece. 64 faces of every growing flood in turn, until
// a whole piece holds more than half of the T_b below the value (it is kept), or at most one
// flood still grows (it is the rest of the rest). Work: about the size of the smaller pieces,
// not of the whole rest. Each T_b votes for the piece of the first flooded face that holds
// it, else for the piece left growing. in_region(f): f (a segment face) is the region's.
// label: #F scratch, all -1 (or empty: it is then sized), left as the floods labelled it
// (the faces of `explored` with their first line; the caller resets them).
template <class InRegion>
RestPieces rest_pieces(const Mesh& mesh, const EdgeTopology& topology, const Eigen::VectorXd& field,
                       const std::vector<char>& segment_faces, const std::vector<VertexPair>& pairs,
                       const LevelRegion& region, double value, InRegion&& in_region, std::vector<int>& label) {
  RestPieces out;
  const int lines = static_cast<int>(region.boundary.size());
  if (lines < 2) return out;
  if (label.size() != static_cast<std::size_t>(mesh.face_count())) label.assign(mesh.face_count(), -1);
  auto in_rest = [&](int f) { return segment_faces[f] && !in_region(f); };
  // The T_b below the value (vertex, line of the flood that first reached it, or -1), by vertex.
  std::vector<std::pair<int, int>> background;
  for (const VertexPair& p : pairs)
    if (field[p.background] < value) background.push_back({p.background, -1});
  std::sort(background.begin(), background.end());
  const int total_votes = static_cast<int>(background.size());
  // A 1024-bit filter of their vertices, so that most flooded faces skip the search.
  std::array<std::uint64_t, 16> filter{};
  auto bit = [](int v) { return (static_cast<std::uint32_t>(v) * 2654435761u) >> 22; };
  for (const auto& [vertex, line] : background) filter[bit(vertex) >> 6] |= std::uint64_t{1} << (bit(vertex) & 63);
  std::vector<int>& parent = out.line_piece;
  parent.resize(lines);
  // Each flood grows best first towards the nearest other line (its centre), so that two
  // lines round one piece meet along a corridor rather than two whole wavefronts; a flood
  // with nothing left to grow is still a whole piece, whatever the order.
  std::vector<Eigen::Vector3d> centre(lines, Eigen::Vector3d::Zero());
  for (int l = 0; l < lines; ++l) {
    for (const EdgePoint& p : region.boundary[l].points) centre[l] += p.position;
    centre[l] /= std::max<std::size_t>(1, region.boundary[l].points.size());
  }
  std::vector<Eigen::Vector3d> target = centre;  // a lone line grows towards its own centre
  for (int l = 0; l < lines; ++l) {
    double nearest = std::numeric_limits<double>::infinity();
    for (int o = 0; o < lines; ++o)
      if (o != l && (centre[o] - centre[l]).squaredNorm() < nearest)
        nearest = (centre[o] - centre[l]).squaredNorm(), target[l] = centre[o];
  }
  using Entry = std::pair<double, int>;             // squared distance to the target, face
  std::vector<std::vector<Entry>> frontier(lines);  // min-heaps
  auto label_face = [&](int g, int l) {
    label[g] = l, out.explored.push_back(g);
    frontier[l].push_back({(mesh.V.row(mesh.F(g, 0)).transpose() - target[l]).squaredNorm(), g});
    std::push_heap(frontier[l].begin(), frontier[l].end(), std::greater<Entry>());
    for (int k = 0; k < 3; ++k) {
      if (!(filter[bit(mesh.F(g, k)) >> 6] >> (bit(mesh.F(g, k)) & 63) & 1)) continue;
      auto it = std::lower_bound(background.begin(), background.end(), std::pair{mesh.F(g, k), -1});
      for (; it != background.end() && it->first == mesh.F(g, k); ++it)
        if (it->second < 0) it->second = l;
    }
  };
  auto visit_neighbours = [&](int f, auto&& visit) {
    for (int k = 0; k < 3; ++k) {
      const int e = topology.face_edges(f, k);
      for (int j = topology.edge_face_start[e]; j < topology.edge_face_start[e + 1]; ++j) visit(topology.edge_faces[j]);
    }
  };
  for (int l = 0; l < lines; ++l) {
    parent[l] = l;
    for (const EdgePoint& p : region.boundary[l].points) {
      const int e = p.edge;
      if (e < 0) continue;
      for (int j = topology.edge_face_start[e]; j < topology.edge_face_start[e + 1]; ++j)
        visit_neighbours(topology.edge_faces[j], [&](int g) {
          if (label[g] < 0 && in_rest(g)) label_face(g, l);
        });
    }
  }
  auto find = [&](int l) {
    while (parent[l] != l) l = parent[l] = parent[parent[l]];
    return l;
  };
  auto votes_of = [&](int root) {
    int votes = 0;
    for (const auto& [vertex, line] : background) votes += line >= 0 && find(line) == root;
    return votes;
  };
  int big = -1;
  for (;;) {
    std::vector<int> growing;
    for (int l = 0; l < lines; ++l)
      if (find(l) == l) {
        if (!frontier[l].empty())
          growing.push_back(l);
        else if (out.kept < 0 && 2 * votes_of(l) > total_votes)
          out.kept = l, out.kept_whole = true;
      }
    if (out.kept >= 0) break;
    if (growing.size() <= 1) {
      big = growing.empty() ? -1 : growing[0];
      break;
    }
    constexpr int kFacesPerTurn = 64;
    for (int l : growing) {
      for (int turn = 0; turn < kFacesPerTurn && find(l) == l && !frontier[l].empty(); ++turn) {
        std::pop_heap(frontier[l].begin(), frontier[l].end(), std::greater<Entry>());
        const int f = frontier[l].back().second;
        frontier[l].pop_back();
        visit_neighbours(f, [&](int g) {
          if (label[g] < 0) {
            if (in_rest(g)) label_face(g, l);
          } else if (const int other = find(label[g]); other != l) {
            parent[other] = l;
            frontier[l].insert(frontier[l].end(), frontier[other].begin(), frontier[other].end());
            std::make_heap(frontier[l].begin(), frontier[l].end(), std::greater<Entry>());
            frontier[other].clear();
          }
        });
      }
    }
  }
  for (int l = 0; l < lines; ++l) parent[l] = find(l);
  out.piece_faces.assign(lines, 0);
  for (int f : out.explored) ++out.piece_faces[parent[label[f]]];
  if (out.kept >= 0) return out;
  int roots = 0;
  for (int l = 0; l < lines; ++l) roots += parent[l] == l;
  if (roots < 2) return out;
  std::vector<int> votes(lines, 0);
  for (const auto& [vertex, line] : background)
    if (const int piece = line >= 0 ? parent[line] : big; piece >= 0) ++votes[piece];
  const int kept = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
  if (votes[kept] == 0) return out;
  out.kept = kept;
  out.kept_whole = big >= 0 && big != kept;
  return out;
}

}  // namespace

std::pair<double, double> isovalue_range(const Mesh& mesh, const MeshGeometry& geometry, const Eigen::VectorXd& field,
                                         const std::vector<char>& segment_faces, const CutOptions& options) {
  if (options.isovalue_range == IsovalueRange::Unit) return {0.0, 1.0};
  auto face_value = [&](int f) { return (field[mesh.F(f, 0)] + field[mesh.F(f, 1)] + field[mesh.F(f, 2)]) / 3; };
  // Two passes over the faces, each in parallel chunks: the extremes, then the histogram.
  struct Extremes {
    double lowest = std::numeric_limits<double>::infinity(), highest = -lowest, total = 0;
  };
  const tbb::blocked_range<int> faces(0, mesh.face_count(), 16384);
  const Extremes e = tbb::parallel_reduce(
      faces, Extremes{},
      [&](const tbb::blocked_range<int>& r, Extremes x) {
        for (int f = r.begin(); f < r.end(); ++f)
          if (segment_faces[f]) {
            const double v = face_value(f);
            x.lowest = std::min(x.lowest, v), x.highest = std::max(x.highest, v), x.total += geometry.face_area[f];
          }
        return x;
      },
      [](Extremes a, const Extremes& b) {
        return Extremes{std::min(a.lowest, b.lowest), std::max(a.highest, b.highest), a.total + b.total};
      });
  const double lowest = e.lowest, highest = e.highest, total = e.total;
  if (!(highest - lowest > 1e-12 * std::max(1.0, std::abs(highest)))) return {0.0, 1.0};
  const double trim = std::clamp(options.range_trim, 0.0, 0.49);
  if (trim == 0 || !(total > 0)) return {lowest, highest};
  constexpr int bins = 4096;
  const double scale = bins / (highest - lowest);
  using Histogram = std::vector<double>;
  const Histogram area = tbb::parallel_reduce(
      faces, Histogram(bins, 0.0),
      [&](const tbb::blocked_range<int>& r, Histogram h) {
        for (int f = r.begin(); f < r.end(); ++f)
          if (segment_faces[f])
            h[std::min(bins - 1, static_cast<int>((face_value(f) - lowest) * scale))] += geometry.face_area[f];
        return h;
      },
      [](Histogram a, const Histogram& b) {
        for (int i = 0; i < bins; ++i) a[i] += b[i];
        return a;
      });
  // lo: the top of the bin where trim of the area is reached from below; hi: likewise from above.
  int lo_bin = 0, hi_bin = bins - 1;
  for (double sum = 0; lo_bin < bins - 1 && (sum += area[lo_bin]) < trim * total;) ++lo_bin;
  for (double sum = 0; hi_bin > 0 && (sum += area[hi_bin]) < trim * total;) --hi_bin;
  const double lo = lowest + (lo_bin + 1) / scale, hi = lowest + hi_bin / scale;
  if (!(hi > lo)) return {lowest, highest};
  return {lo, hi};
}

std::vector<IsolineCandidate> isoline_candidates(const Mesh& mesh, const MeshGeometry& geometry,
                                                 const Eigen::VectorXd& field, const std::vector<char>& segment_faces,
                                                 const std::vector<VertexPair>& pairs, const CutOptions& options,
                                                 SweepWorkspace* workspace, const std::vector<int>& stroke_vertices) {
  const int N = options.isoline_count;
  const double t = N / 2.0;
  const double spacing = options.sample_spacing > 0 ? options.sample_spacing : geometry.mean_edge_length;
  // The segment's vertex with the largest field value: the fallback region holds it.
  // In parallel chunks; the join keeps the left chunk's vertex on ties (the first in face
  // order), as one serial pass would (for finite fields: a NaN compares false either way).
  struct Peak {
    int vertex = -1, faces = 0;
  };
  const Peak found = tbb::parallel_reduce(
      tbb::blocked_range<int>(0, mesh.face_count(), 16384), Peak{},
      [&](const tbb::blocked_range<int>& r, Peak x) {
        for (int f = r.begin(); f < r.end(); ++f)
          if (segment_faces[f]) {
            ++x.faces;
            for (int k = 0; k < 3; ++k)
              if (x.vertex < 0 || field[mesh.F(f, k)] > field[x.vertex]) x.vertex = mesh.F(f, k);
          }
        return x;
      },
      [&](Peak a, const Peak& b) {
        if (b.vertex >= 0 && (a.vertex < 0 || field[b.vertex] > field[a.vertex])) a.vertex = b.vertex;
        a.faces += b.faces;
        return a;
      });
  const int peak = found.vertex, segment_face_count = found.faces;
  // One sweep over all N values; queries: each pair's T_f and T_b, then the peak.
  std::vector<double> values(N);
  const auto [lo, hi] = isovalue_range(mesh, geometry, field, segment_faces, options);
  for (int i = 1; i <= N; ++i) values[i - 1] = lo + (hi - lo) * double(i) / (N + 1);
  std::vector<int> queries;
  queries.reserve(2 * pairs.size() + 1);
  for (const VertexPair& p : pairs) queries.push_back(p.foreground), queries.push_back(p.background);
  if (peak >= 0) queries.push_back(peak);
  SweepWorkspace local;
  SweepWorkspace& w = workspace ? *workspace : local;
  std::vector<SuperlevelSet> sets =
      superlevel_sweep(mesh, geometry.topology, field, values, segment_faces, queries, &w);

  // Near the stroke: within near_radius times the pairs' median T_f-T_b distance of a stroke point.
  double near_radius = 0;
  if (options.near_stroke && !stroke_vertices.empty() && !pairs.empty()) {
    near_radius = options.near_radius * median_pair_distance(mesh, pairs);
  }
  StrokeNearness stroke_nearness(mesh, stroke_vertices, near_radius);
  std::vector<IsolineCandidate> candidates(N);
  std::vector<double> curvature_measure(N, 0), length_measure(N, 0);
  for (int i = 1; i <= N; ++i) {
    IsolineCandidate& c = candidates[i - 1];
    SuperlevelSet& set = sets[i - 1];
    c.index = i;
    c.value = set.value;
    c.centerness = std::exp(-(i - t) * (i - t) / (2 * t * t));
    if (set.regions.empty()) continue;
    const std::size_t region_count = set.regions.size();
    // Region rule: most foreground vertices (at or above the value) inside; ties and no
    // votes at all go to the first region, then to the peak's.
    std::vector<int> votes(set.regions.size(), 0);
    for (std::size_t p = 0; p < pairs.size(); ++p)
      if (const int r = set.region_of_query[2 * p]; r >= 0) ++votes[r];
    std::size_t best = 0;
    for (std::size_t r = 1; r < set.regions.size(); ++r)
      if (votes[r] > votes[best]) best = r;
    if (votes[best] == 0 && peak >= 0 && set.region_of_query.back() >= 0) best = set.region_of_query.back();
    for (std::size_t p = 0; p < pairs.size(); ++p)
      c.pairs_separated += set.region_of_query[2 * p] == static_cast<int>(best) &&
                           set.region_of_query[2 * p + 1] != static_cast<int>(best);
    c.foreground_in_region = votes[best];
    c.region = std::move(set.regions[best]);
    // A region without boundary, or that is the whole segment, splits nothing.
    c.valid = !c.region.boundary.empty() && c.region.face_count < segment_face_count;
    const int required = static_cast<int>(pairs.size());
    if (options.region_rule == RegionRule::MajorityForeground && 2 * c.foreground_in_region < required) c.valid = false;
    if (options.region_rule == RegionRule::SeparatesMostPairs && 2 * c.pairs_separated < required) c.valid = false;
    if (!c.valid) continue;
    // Scored on the lines the cut keeps: with CutSides::BackgroundSide only those round the
    // rest's piece holding most T_b (keep_background_piece), not the loops round other limbs.
    const std::vector<Polyline>* lines = &c.region.boundary;
    std::vector<Polyline> kept_lines;
    int part_faces = c.region.face_count;
    length_measure[i - 1] = c.region.length;
    if (options.score_kept_lines && options.sides == CutSides::BackgroundSide && c.region.boundary.size() >= 2) {
      // The region is every segment face with a vertex at or above the value when it is the
      // only one of its value; else its faces are marked.
      const bool only_region = region_count == 1;
      if (!only_region) {
        fill_region_faces(mesh, geometry.topology, field, segment_faces, c);
        if (w.region_mark.size() != static_cast<std::size_t>(mesh.face_count()) ||
            w.region_stamp == std::numeric_limits<int>::max())
          w.region_mark.assign(mesh.face_count(), 0), w.region_stamp = 0;
        ++w.region_stamp;
        for (int f : c.region.faces) w.region_mark[f] = w.region_stamp;
        std::vector<int>().swap(c.region.faces);  // only the chosen one's are needed (fill_region_faces)
      }
      const double value = c.value;
      const RestPieces pieces = rest_pieces(
          mesh, geometry.topology, field, segment_faces, pairs, c.region, value,
          [&](int f) { return only_region ? reaches(mesh, field, f, value) : w.region_mark[f] == w.region_stamp; },
          w.piece_label);
      for (int f : pieces.explored) w.piece_label[f] = -1;
      if (pieces.kept >= 0) {
        part_faces += pieces.absorbed_faces(segment_face_count - c.region.face_count);
        length_measure[i - 1] = 0;
        for (std::size_t l = 0; l < c.region.boundary.size(); ++l)
          if (pieces.line_piece[l] == pieces.kept)
            kept_lines.push_back(c.region.boundary[l]), length_measure[i - 1] += kept_lines.back().length();
        lines = &kept_lines;
      }
    }
    if (near_radius > 0) {
      const auto [near, coverage] = stroke_nearness.measure(*lines);
      c.near_stroke = near;
      if (options.coverage_power > 0) c.stroke_coverage = coverage;
    }
    c.part_fraction = double(std::min(part_faces, segment_face_count - part_faces)) / segment_face_count;
    std::vector<double> samples = sample_along(*lines, geometry.curvatures.kmin, spacing);
    double sum = 0;
    for (double k : samples) sum += std::min(k, 0.0);
    c.mean_curvature = samples.empty() ? 0 : sum / samples.size();
    curvature_measure[i - 1] = c.mean_curvature;
  }
  relative_concaveness(candidates, options.selection == IsolineSelection::ICutter ? curvature_measure : length_measure,
                       options.k_gamma);
  for (IsolineCandidate& c : candidates) {
    if (!c.valid) continue;
    c.score = c.centerness * c.concaveness;
    if (near_radius > 0) c.score *= std::pow(c.near_stroke, options.near_power);
    if (near_radius > 0 && options.coverage_power > 0) c.score *= std::pow(c.stroke_coverage, options.coverage_power);
    if (options.part_power > 0) c.score *= std::pow(c.part_fraction, options.part_power);
  }
  return candidates;
}

void fill_region_faces(const Mesh& mesh, const EdgeTopology& topology, const Eigen::VectorXd& field,
                       const std::vector<char>& segment_faces, IsolineCandidate& candidate) {
  LevelRegion& region = candidate.region;
  if (region.first_face < 0 || !region.faces.empty()) return;
  // Most often the region is the only one of its superlevel set: then it is every segment
  // face with a vertex at or above the value, and a scan finds it. Else a walk.
  const double value = candidate.value;
  auto above = [&](int f) { return reaches(mesh, field, f, value); };
  // Chunks in parallel, each listing its faces, then joined in order.
  constexpr int kChunk = 65536;
  const int nf = mesh.face_count(), chunks = (nf + kChunk - 1) / kChunk;
  std::vector<std::vector<int>> listed(chunks);
  tbb::parallel_for(0, chunks, [&](int c) {
    for (int f = c * kChunk; f < std::min(nf, (c + 1) * kChunk); ++f)
      if (segment_faces[f] && above(f)) listed[c].push_back(f);
  });
  std::size_t above_count = 0;
  for (const std::vector<int>& l : listed) above_count += l.size();
  if (above_count != static_cast<std::size_t>(region.face_count)) {
    region.faces = superlevel_region_faces(mesh, topology, field, value, segment_faces, region.first_face);
    return;
  }
  region.faces.reserve(above_count);
  for (const std::vector<int>& l : listed) region.faces.insert(region.faces.end(), l.begin(), l.end());
}

bool keep_background_piece(const Mesh& mesh, const EdgeTopology& topology, Eigen::VectorXd& field,
                           const std::vector<char>& segment_faces, const std::vector<VertexPair>& pairs,
                           IsolineCandidate& candidate) {
  LevelRegion& region = candidate.region;
  if (region.boundary.size() < 2 || region.faces.empty()) return false;
  const int nf = mesh.face_count();
  const double value = candidate.value;
  std::vector<char> in_region(nf, 0);
  for (int f : region.faces) in_region[f] = 1;
  std::vector<int> label;
  const RestPieces pieces = rest_pieces(
      mesh, topology, field, segment_faces, pairs, region, value, [&](int f) { return in_region[f] != 0; }, label);
  if (pieces.kept < 0) return false;
  // The boundary lines around the kept piece stay; the other pieces join the region, their
  // field raised to the value.
  std::vector<Polyline> kept_lines;
  double length = 0;
  for (std::size_t l = 0; l < region.boundary.size(); ++l)
    if (pieces.line_piece[l] == pieces.kept)
      length += region.boundary[l].length(), kept_lines.push_back(std::move(region.boundary[l]));
  auto absorb = [&](int f) {
    region.faces.push_back(f);
    for (int k = 0; k < 3; ++k) field[mesh.F(f, k)] = std::max(field[mesh.F(f, k)], value);
  };
  auto in_kept = [&](int f) { return label[f] >= 0 && pieces.line_piece[label[f]] == pieces.kept; };
  if (pieces.kept_whole) {  // the unflooded rest goes too: one pass over the faces
    for (int f = 0; f < nf; ++f)
      if (segment_faces[f] && !in_region[f] && !in_kept(f)) absorb(f);
  } else {
    for (int f : pieces.explored)
      if (!in_kept(f)) absorb(f);
  }
  std::sort(region.faces.begin(), region.faces.end());
  region.boundary = std::move(kept_lines);
  region.length = length;
  region.face_count = static_cast<int>(region.faces.size());
  region.first_face = region.faces.front();
  return true;
}

double median_pair_distance(const Mesh& mesh, const std::vector<VertexPair>& pairs) {
  if (pairs.empty()) return 0;
  std::vector<double> d;
  d.reserve(pairs.size());
  for (const VertexPair& p : pairs) d.push_back((mesh.V.row(p.foreground) - mesh.V.row(p.background)).norm());
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

double off_plane_ratio(const std::vector<Polyline>& cut) {
  const detail::PointSpread spread = detail::point_spread([&](const auto& visit) {
    for (const Polyline& line : cut)
      for (const EdgePoint& p : line.points) visit(p.position);
  });
  if (spread.count < 3) return 0;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(spread.scatter);
  const double least = std::max(0.0, eigen.eigenvalues()(0)), middle = eigen.eigenvalues()(1);
  if (!(middle > 0) || !std::isfinite(middle)) return 0;
  return std::sqrt(std::min(1.0, least / middle));
}

int choose_isoline(const std::vector<IsolineCandidate>& candidates) {
  int best = 0;
  double best_score = -1;
  for (const IsolineCandidate& c : candidates)
    if (c.valid && c.score > best_score) best = c.index, best_score = c.score;
  return best;
}

}  // namespace icutter
