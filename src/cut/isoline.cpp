#include "icutter/isoline.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <unordered_map>

namespace icutter {

double Polyline::length() const {
  double total = 0;
  for (std::size_t k = 1; k < points.size(); ++k) total += (points[k].position - points[k - 1].position).norm();
  if (closed && points.size() > 1) total += (points.front().position - points.back().position).norm();
  return total;
}

namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Chains isoline segments (pairs of edge ids) into polylines through shared edges.
std::vector<Polyline> chain_segments(const std::vector<std::array<int, 2>>& segments,
                                     const std::unordered_map<int, EdgePoint>& point_of_edge) {
  std::unordered_map<int, std::vector<int>> segments_at_edge;
  for (int s = 0; s < static_cast<int>(segments.size()); ++s)
    for (int e : segments[s]) segments_at_edge[e].push_back(s);
  std::vector<char> used(segments.size(), 0);
  std::vector<Polyline> lines;
  // Walks from edge `e` through unused segments, appending points.
  auto walk = [&](int e, std::vector<int>& edges) {
    for (;;) {
      int next_segment = -1;
      for (int s : segments_at_edge[e])
        if (!used[s]) {
          next_segment = s;
          break;
        }
      if (next_segment < 0) return;
      used[next_segment] = 1;
      e = segments[next_segment][0] == e ? segments[next_segment][1] : segments[next_segment][0];
      edges.push_back(e);
    }
  };
  // Open lines start at an edge with an odd number of segments; then the closed loops.
  std::vector<int> starts;
  for (const auto& [e, list] : segments_at_edge)
    if (list.size() % 2 == 1) starts.push_back(e);
  std::sort(starts.begin(), starts.end());
  auto emit = [&](int start) {
    std::vector<int> edges{start};
    walk(start, edges);
    if (edges.size() < 2) return;
    Polyline line;
    line.closed = edges.front() == edges.back() && edges.size() > 2;
    if (line.closed) edges.pop_back();
    for (int e : edges) line.points.push_back(point_of_edge.at(e));
    lines.push_back(std::move(line));
  };
  for (int e : starts) emit(e);
  for (int s = 0; s < static_cast<int>(segments.size()); ++s)
    if (!used[s]) emit(segments[s][0]);
  return lines;
}

}  // namespace

std::vector<LevelRegion> superlevel_regions(const Mesh& mesh, const EdgeTopology& topology,
                                            const Eigen::VectorXd& field, double value,
                                            const std::vector<char>& face_mask) {
  const int nf = mesh.face_count();
  std::vector<char> face_above(nf, 0);
  for (int f = 0; f < nf; ++f) {
    if (!face_mask[f]) continue;
    face_above[f] = field[mesh.F(f, 0)] >= value || field[mesh.F(f, 1)] >= value || field[mesh.F(f, 2)] >= value;
  }
  // Union faces through edges that have a point with F >= value.
  UnionFind uf(nf);
  std::vector<int> first_face(topology.edges.rows(), -1);
  for (int f = 0; f < nf; ++f) {
    if (!face_above[f]) continue;
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      if (std::max(field[a], field[b]) < value) continue;
      const int e = topology.face_edges(f, k);
      if (first_face[e] < 0)
        first_face[e] = f;
      else
        uf.unite(first_face[e], f);
    }
  }
  std::vector<int> region_of_root(nf, -1);
  std::vector<LevelRegion> regions;
  std::vector<std::vector<std::array<int, 2>>> segments;
  std::vector<std::unordered_map<int, EdgePoint>> points;
  for (int f = 0; f < nf; ++f) {
    if (!face_above[f]) continue;
    const int root = uf.find(f);
    if (region_of_root[root] < 0) {
      region_of_root[root] = static_cast<int>(regions.size());
      regions.emplace_back();
      segments.emplace_back();
      points.emplace_back();
    }
    const int r = region_of_root[root];
    regions[r].faces.push_back(f);
    // The isoline crosses the edges with one end below and one at or above the value.
    int crossing[2], count = 0;
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      if ((field[a] >= value) == (field[b] >= value)) continue;
      const int e = topology.face_edges(f, k);
      if (count < 2) crossing[count] = e;
      ++count;
      if (!points[r].count(e)) {
        const int v0 = std::min(a, b), v1 = std::max(a, b);
        EdgePoint p;
        p.v0 = v0;
        p.v1 = v1;
        p.t = (value - field[v0]) / (field[v1] - field[v0]);
        p.position = (1 - p.t) * mesh.V.row(v0).transpose() + p.t * mesh.V.row(v1).transpose();
        points[r].emplace(e, p);
      }
    }
    if (count == 2) segments[r].push_back({crossing[0], crossing[1]});
  }
  for (std::size_t r = 0; r < regions.size(); ++r) {
    regions[r].boundary = chain_segments(segments[r], points[r]);
    for (const Polyline& line : regions[r].boundary) regions[r].length += line.length();
  }
  return regions;
}

std::vector<double> sample_along(const std::vector<Polyline>& lines, const Eigen::VectorXd& vertex_values,
                                 double spacing) {
  std::vector<double> samples;
  auto value_at = [&](const EdgePoint& p) { return (1 - p.t) * vertex_values[p.v0] + p.t * vertex_values[p.v1]; };
  for (const Polyline& line : lines) {
    const std::size_t n = line.points.size();
    if (n == 0) continue;
    const std::size_t segments = line.closed ? n : n - 1;
    const double length = line.length();
    if (segments == 0 || length <= 0 || spacing <= 0) {
      samples.push_back(value_at(line.points[0]));
      continue;
    }
    const int count = std::max(1, static_cast<int>(length / spacing));
    const double step = length / count;
    double next = step / 2, walked = 0;
    for (std::size_t s = 0; s < segments && next < length; ++s) {
      const EdgePoint& a = line.points[s];
      const EdgePoint& b = line.points[(s + 1) % n];
      const double seg = (b.position - a.position).norm();
      while (next < walked + seg && next < length) {
        const double u = seg > 0 ? (next - walked) / seg : 0;
        samples.push_back((1 - u) * value_at(a) + u * value_at(b));
        next += step;
      }
      walked += seg;
    }
  }
  return samples;
}

std::vector<std::vector<int>> closed_loops(std::multimap<int, int> next) {
  std::vector<std::vector<int>> loops;
  while (!next.empty()) {
    std::vector<int> loop{next.begin()->first};
    int at = next.begin()->second;
    next.erase(next.begin());
    while (at != loop.front()) {
      auto it = next.find(at);
      if (it == next.end()) break;
      loop.push_back(at);
      at = it->second;
      next.erase(it);
    }
    if (at == loop.front() && loop.size() >= 3) loops.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace icutter
