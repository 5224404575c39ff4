#include "icutter/isoline.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <numeric>

namespace icutter {

double Polyline::length() const {
  double total = 0;
  for (std::size_t k = 1; k < points.size(); ++k) total += (points[k].position - points[k - 1].position).norm();
  if (closed && points.size() > 1) total += (points.front().position - points.back().position).norm();
  return total;
}

namespace {

int find_root(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

// Joins two sets; the smaller face id stays the root, so a root is its region's first face.
// size[] (when given) counts faces per root.
void unite(std::vector<int>& parent, std::vector<int>* size, int a, int b) {
  a = find_root(parent, a), b = find_root(parent, b);
  if (a == b) return;
  if (a > b) std::swap(a, b);
  parent[b] = a;
  if (size) (*size)[a] += (*size)[b];
}

// The isoline through the faces of one superlevel set: its points (one per crossed edge),
// their regions, and the segments (point pairs) the crossed faces contribute, in face order.
struct Trace {
  std::vector<EdgePoint> points;
  std::vector<int> point_edge, point_region;
  std::vector<std::array<int, 2>> segments;

  // Adds face f's piece of the isoline F = value (its two crossing edges, if any) to
  // `region`; point_of_edge (#E, -1 = none) maps edges to points and is reset by clear().
  void add_face(const Mesh& mesh, const EdgeTopology& topology, const Eigen::VectorXd& field, double value, int f,
                int region, std::vector<int>& point_of_edge) {
    int crossing[2], count = 0;
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      if ((field[a] >= value) == (field[b] >= value)) continue;
      const int e = topology.face_edges(f, k);
      if (point_of_edge[e] < 0) {
        point_of_edge[e] = static_cast<int>(points.size());
        EdgePoint p;
        p.v0 = std::min(a, b);
        p.v1 = std::max(a, b);
        p.edge = e;
        p.t = (value - field[p.v0]) / (field[p.v1] - field[p.v0]);
        p.position = (1 - p.t) * mesh.V.row(p.v0).transpose() + p.t * mesh.V.row(p.v1).transpose();
        points.push_back(p);
        point_edge.push_back(e);
        point_region.push_back(region);
      }
      if (count < 2) crossing[count] = point_of_edge[e];
      ++count;
    }
    if (count == 2) segments.push_back({crossing[0], crossing[1]});
  }

  // Chains the segments into polylines through shared points and hands each to the region
  // of its points: open lines first, from the points with an odd number of segments (by
  // edge id), then closed loops from the first unused segment. Each region's lines come
  // out in that order.
  void chain_into(std::vector<LevelRegion>& regions) const {
    const int n = static_cast<int>(points.size());
    std::vector<int> start(n + 1, 0), next_unused(n), at_point(2 * segments.size());
    for (const auto& s : segments) ++start[s[0] + 1], ++start[s[1] + 1];
    for (int p = 0; p < n; ++p) start[p + 1] += start[p];
    for (int p = 0; p < n; ++p) next_unused[p] = start[p];
    {
      std::vector<int> fill(start.begin(), start.end() - 1);
      for (int s = 0; s < static_cast<int>(segments.size()); ++s)
        for (int p : segments[s]) at_point[fill[p]++] = s;
    }
    std::vector<char> used(segments.size(), 0);
    auto emit = [&](int first) {
      std::vector<int> chain{first};
      for (int p = first;;) {
        int& cursor = next_unused[p];
        while (cursor < start[p + 1] && used[at_point[cursor]]) ++cursor;
        if (cursor == start[p + 1]) break;
        const int s = at_point[cursor];
        used[s] = 1;
        p = segments[s][0] == p ? segments[s][1] : segments[s][0];
        chain.push_back(p);
      }
      if (chain.size() < 2) return;
      Polyline line;
      line.closed = chain.front() == chain.back() && chain.size() > 2;
      if (line.closed) chain.pop_back();
      line.points.reserve(chain.size());
      for (int p : chain) line.points.push_back(points[p]);
      LevelRegion& region = regions[point_region[first]];
      region.length += line.length();
      region.boundary.push_back(std::move(line));
    };
    std::vector<int> odd;
    for (int p = 0; p < n; ++p)
      if ((start[p + 1] - start[p]) % 2 == 1) odd.push_back(p);
    std::sort(odd.begin(), odd.end(), [&](int a, int b) { return point_edge[a] < point_edge[b]; });
    for (int p : odd) emit(p);
    for (int s = 0; s < static_cast<int>(segments.size()); ++s)
      if (!used[s]) emit(segments[s][0]);
  }

  void clear(std::vector<int>& point_of_edge) {
    for (int e : point_edge) point_of_edge[e] = -1;
    points.clear();
    point_edge.clear();
    point_region.clear();
    segments.clear();
  }
};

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
  std::vector<int> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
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
        unite(parent, nullptr, first_face[e], f);
    }
  }
  std::vector<int> region_of_root(nf, -1);
  std::vector<int> point_of_edge(topology.edges.rows(), -1);
  std::vector<LevelRegion> regions;
  Trace trace;
  for (int f = 0; f < nf; ++f) {
    if (!face_above[f]) continue;
    const int root = find_root(parent, f);
    if (region_of_root[root] < 0) {
      region_of_root[root] = static_cast<int>(regions.size());
      regions.emplace_back().first_face = f;
    }
    const int r = region_of_root[root];
    regions[r].faces.push_back(f);
    ++regions[r].face_count;
    trace.add_face(mesh, topology, field, value, f, r, point_of_edge);
  }
  trace.chain_into(regions);
  return regions;
}

std::vector<SuperlevelSet> superlevel_sweep(const Mesh& mesh, const EdgeTopology& topology,
                                            const Eigen::VectorXd& field, const std::vector<double>& values,
                                            const std::vector<char>& face_mask, const std::vector<int>& query_vertices,
                                            SweepWorkspace* workspace) {
  SweepWorkspace local;
  SweepWorkspace& w = workspace ? *workspace : local;
  const int nv = mesh.vertex_count(), nf = mesh.face_count(), ne = static_cast<int>(topology.edges.rows());
  const int n = static_cast<int>(values.size());
  // level[v]: how many values are <= F(v); the vertex is in {F >= values[j]} iff j < level[v].
  w.level.resize(nv);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 4096), [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v < range.end(); ++v)
      w.level[v] = static_cast<int>(std::upper_bound(values.begin(), values.end(), field[v]) - values.begin());
  });
  auto level_of = [&](int v) { return w.level[v]; };
  // Bucket, by value index, the faces an isoline crosses (min level <= j < max level) and
  // the edges whose faces join at j (the edge's max level - 1), both in id order; and find a
  // masked face at each query vertex.
  w.crossing.resize(n);
  w.unions.resize(n);
  for (int j = 0; j < n; ++j) w.crossing[j].clear(), w.unions[j].clear();
  w.query_faces.clear();
  w.query_at.resize(nv, -1);  // -1 everywhere between calls
  for (std::size_t q = 0; q < query_vertices.size(); ++q)
    if (w.query_at[query_vertices[q]] < 0) w.query_at[query_vertices[q]] = static_cast<int>(q);
  // The three passes write to different buffers: they run side by side.
  auto bucket_faces = [&] {
    for (int f = 0; f < nf; ++f) {
      if (!face_mask[f]) continue;
      const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
      const int l0 = level_of(a), l1 = level_of(b), l2 = level_of(c);
      const int lo = std::min({l0, l1, l2}), hi = std::max({l0, l1, l2});
      for (int j = lo; j < hi; ++j) w.crossing[j].push_back(f);
      for (int v : {a, b, c})
        if (const int q = w.query_at[v]; q >= 0) w.query_faces.push_back({q, f});
    }
  };
  auto bucket_edges = [&] {
    for (int e = 0; e < ne; ++e) {
      const int j = std::max(level_of(topology.edges(e, 0)), level_of(topology.edges(e, 1))) - 1;
      if (j < 0) continue;
      int previous = -1;
      for (int q = topology.edge_face_start[e]; q < topology.edge_face_start[e + 1]; ++q) {
        const int f = topology.edge_faces[q];
        if (!face_mask[f]) continue;
        if (previous >= 0) w.unions[j].push_back({previous, f});
        previous = f;
      }
    }
  };
  auto reset_sets = [&] {
    w.parent.resize(nf);
    std::iota(w.parent.begin(), w.parent.end(), 0);
    w.size.assign(nf, 1);
  };
  tbb::parallel_invoke(bucket_faces, bucket_edges, reset_sets);

  w.region_of_root.resize(nf, -1);  // -1 everywhere between calls, like point_of_edge
  w.point_of_edge.resize(ne, -1);
  std::vector<SuperlevelSet> sets(n);
  Trace trace;
  std::vector<int> roots;  // of the regions made at this value
  for (int j = n - 1; j >= 0; --j) {
    SuperlevelSet& set = sets[j];
    set.value = values[j];
    for (const auto& [f, g] : w.unions[j]) unite(w.parent, &w.size, f, g);
    auto region_of_face = [&](int f) {
      const int root = find_root(w.parent, f);
      if (w.region_of_root[root] < 0) {
        w.region_of_root[root] = static_cast<int>(roots.size());
        roots.push_back(root);
      }
      return w.region_of_root[root];
    };
    for (int f : w.crossing[j]) trace.add_face(mesh, topology, field, set.value, f, region_of_face(f), w.point_of_edge);
    set.region_of_query.assign(query_vertices.size(), -1);
    // A query vertex's region: of the regions holding its faces, the one with the largest
    // first face (they differ only at a vertex where faces meet without an edge).
    std::vector<int> best_root(query_vertices.size(), -1);
    for (const auto& [q, f] : w.query_faces)
      if (j < w.level[query_vertices[q]]) best_root[q] = std::max(best_root[q], find_root(w.parent, f));
    for (std::size_t q = 0; q < query_vertices.size(); ++q) {
      const int first = w.query_at[query_vertices[q]];  // a vertex asked twice: its first slot
      if (best_root[first] >= 0) set.region_of_query[q] = region_of_face(best_root[first]);
    }
    // Regions in order of first face, as superlevel_regions has them.
    std::vector<int> order(roots.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return roots[a] < roots[b]; });
    std::vector<int> rank(roots.size());
    for (std::size_t r = 0; r < order.size(); ++r) rank[order[r]] = static_cast<int>(r);
    set.regions.resize(roots.size());
    for (std::size_t r = 0; r < roots.size(); ++r) {
      set.regions[rank[r]].first_face = roots[r];
      set.regions[rank[r]].face_count = w.size[roots[r]];
    }
    for (int& r : trace.point_region) r = rank[r];
    for (int& r : set.region_of_query)
      if (r >= 0) r = rank[r];
    trace.chain_into(set.regions);
    trace.clear(w.point_of_edge);
    for (int root : roots) w.region_of_root[root] = -1;
    roots.clear();
  }
  for (int v : query_vertices) w.query_at[v] = -1;
  return sets;
}

std::vector<int> superlevel_region_faces(const Mesh& mesh, const EdgeTopology& topology, const Eigen::VectorXd& field,
                                         double value, const std::vector<char>& face_mask, int seed_face) {
  const int nf = mesh.face_count();
  std::vector<int> faces{seed_face};
  std::vector<char> seen(nf, 0);
  seen[seed_face] = 1;
  for (std::size_t next = 0; next < faces.size(); ++next) {
    const int f = faces[next];
    for (int k = 0; k < 3; ++k) {
      if (std::max(field[mesh.F(f, k)], field[mesh.F(f, (k + 1) % 3)]) < value) continue;
      const int e = topology.face_edges(f, k);
      for (int q = topology.edge_face_start[e]; q < topology.edge_face_start[e + 1]; ++q) {
        const int g = topology.edge_faces[q];
        if (!seen[g] && face_mask[g]) seen[g] = 1, faces.push_back(g);
      }
    }
  }
  // Sorted: by a scan of the marks when the region is large, else by sorting.
  if (faces.size() > static_cast<std::size_t>(nf / 16)) {
    faces.clear();
    for (int f = 0; f < nf; ++f)
      if (seen[f]) faces.push_back(f);
  } else {
    std::sort(faces.begin(), faces.end());
  }
  return faces;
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

std::vector<EdgeChain> chain_edges(std::multimap<int, int> next) {
  std::vector<EdgeChain> chains;
  auto follow = [&](std::multimap<int, int>::iterator first) {
    EdgeChain chain;
    chain.vertices.push_back(first->first);
    int at = first->second;
    next.erase(first);
    for (;;) {
      if (at == chain.vertices.front()) {
        chain.closed = true;
        break;
      }
      chain.vertices.push_back(at);
      auto it = next.find(at);
      if (it == next.end()) break;
      at = it->second;
      next.erase(it);
    }
    chains.push_back(std::move(chain));
  };
  // Open chains start where no edge arrives.
  std::map<int, int> arriving;
  for (const auto& [from, to] : next) ++arriving[to];
  std::vector<int> starts;
  for (const auto& [from, to] : next)
    if (!arriving.count(from)) starts.push_back(from);
  for (int start : starts)
    if (auto it = next.find(start); it != next.end()) follow(it);
  while (!next.empty()) follow(next.begin());
  return chains;
}

std::vector<std::vector<int>> closed_loops(std::multimap<int, int> next) {
  // Begin-first, not chain_edges' open-chains-first: a loop that a dangling chain runs into
  // at a pinch vertex stays a loop here.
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

void part_edge_face_counts(const Mesh& mesh, const EdgeTopology& topology, const std::vector<char>& part_faces,
                           const std::vector<char>* within, std::vector<int>& in_part, std::vector<int>& outside) {
  const int ne = static_cast<int>(topology.edges.rows());
  in_part.assign(ne, 0);
  outside.assign(ne, 0);
  for (int f = 0; f < mesh.face_count(); ++f) {
    if (!part_faces[f] && within && !(*within)[f]) continue;
    for (int k = 0; k < 3; ++k) (part_faces[f] ? in_part : outside)[topology.face_edges(f, k)]++;
  }
}

std::multimap<int, int> part_boundary_edges(const Mesh& mesh, const EdgeTopology& topology,
                                            const std::vector<char>& part_faces, const std::vector<char>* within,
                                            const std::vector<int>* faces) {
  std::multimap<int, int> next;
  if (faces) {  // only the edges of these faces (on either side), each counted where it is met
    std::vector<int> edges;
    for (int f : *faces)
      for (int k = 0; k < 3; ++k) edges.push_back(topology.face_edges(f, k));
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    for (int e : edges) {
      int in_part = 0, outside = 0, part_face = -1;
      for (int j = topology.edge_face_start[e]; j < topology.edge_face_start[e + 1]; ++j) {
        const int g = topology.edge_faces[j];
        if (part_faces[g])
          ++in_part, part_face = g;
        else if (!within || (*within)[g])
          ++outside;
      }
      if (in_part != 1 || outside < 1) continue;
      for (int k = 0; k < 3; ++k)  // the edge as its part face sees it
        if (topology.face_edges(part_face, k) == e) next.emplace(mesh.F(part_face, k), mesh.F(part_face, (k + 1) % 3));
    }
    return next;
  }
  std::vector<int> in_part, outside;
  part_edge_face_counts(mesh, topology, part_faces, within, in_part, outside);
  for (int f = 0; f < mesh.face_count(); ++f) {
    if (!part_faces[f]) continue;
    for (int k = 0; k < 3; ++k) {
      const int e = topology.face_edges(f, k);
      if (in_part[e] == 1 && outside[e] >= 1) next.emplace(mesh.F(f, k), mesh.F(f, (k + 1) % 3));
    }
  }
  return next;
}

std::vector<std::vector<int>> part_boundary_loops(const Mesh& mesh, const EdgeTopology& topology,
                                                  const std::vector<char>& part_faces,
                                                  const std::vector<char>* within) {
  return closed_loops(part_boundary_edges(mesh, topology, part_faces, within));
}

}  // namespace icutter
