// The chosen cut snapped to the mesh's creases near it: a minimum cut of the triangles'
// dual graph in a band of the field around the chosen isoline (cut.h, refine_part).
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <unordered_map>
// Boost's max-flow trips GCC 12's -Wmaybe-uninitialized inside its own iterators.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <tbb/parallel_for.h>

#include <boost/graph/boykov_kolmogorov_max_flow.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#pragma GCC diagnostic pop
#include <vector>

#include "grid_cell.h"
#include "icutter/cut.h"
#include "point_spread.h"

namespace icutter {

namespace {

// The flow graph in compressed sparse rows: built in one pass from the arcs laid out by
// source, it builds and walks faster than an adjacency list of small vectors (refine at
// 1.25M vertices: docs/performance-history.md).
using ArcIndex = std::uint32_t;
// The arc descriptor does not depend on the properties; a bare graph names it.
using ArcDescriptor = boost::graph_traits<
    boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, boost::no_property, boost::no_property,
                                       std::uint32_t, ArcIndex>>::edge_descriptor;
struct NodeData {
  boost::default_color_type color{};
  long distance = 0;
  ArcDescriptor predecessor;
};
struct ArcData {
  double capacity = 0, residual = 0;
  ArcDescriptor reverse;
};
using FlowGraph = boost::compressed_sparse_row_graph<boost::directedS, NodeData, ArcData, boost::no_property,
                                                     std::uint32_t, ArcIndex>;

// Arcs added in pairs (a -> b and b -> a, each the other's reverse), then laid out by source
// in the order they were added.
class FlowArcs {
 public:
  explicit FlowArcs(int nodes) : out_count_(nodes + 1, 0) {}
  void add_pair(int a, int b, double forward, double backward) {
    ends_.emplace_back(a, b), ends_.emplace_back(b, a);
    capacity_.push_back(forward), capacity_.push_back(backward);
    ++out_count_[a + 1], ++out_count_[b + 1];
  }
  FlowGraph build() const {
    const std::size_t arcs = ends_.size();
    std::vector<ArcIndex> next(out_count_.size() - 1, 0);  // per source, its next arc's slot
    for (std::size_t v = 1; v < next.size(); ++v) next[v] = next[v - 1] + out_count_[v];
    std::vector<ArcIndex> slot(arcs);
    for (std::size_t k = 0; k < arcs; ++k) slot[k] = next[ends_[k].first]++;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> sorted(arcs);
    std::vector<ArcData> data(arcs);
    for (std::size_t k = 0; k < arcs; ++k) {
      sorted[slot[k]] = ends_[k];
      data[slot[k]].capacity = capacity_[k];
      data[slot[k]].reverse = ArcDescriptor(ends_[k].second, slot[k ^ 1]);  // pairs are 2j, 2j + 1
    }
    return FlowGraph(boost::edges_are_sorted, sorted.begin(), sorted.end(), data.begin(), out_count_.size() - 1);
  }

 private:
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ends_;
  std::vector<double> capacity_;
  std::vector<ArcIndex> out_count_;  // out_count_[v + 1]: arcs leaving v
};

// exp(-d^2 / radius^2), d the distance to the nearest stroke line (a lone point is a line of
// one point), from a hash grid of cells 3 radius wide (farther lines add less than exp(-9)).
// Each cell lists the segments that pass within one cell of it, so that a query looks up one.
class StrokeGrid {
 public:
  StrokeGrid(const std::vector<std::vector<Eigen::Vector3d>>& lines, double radius) : radius_(radius) {
    if (!(radius > 0)) return;
    for (const std::vector<Eigen::Vector3d>& line : lines) {
      if (line.size() == 1 && line[0].allFinite()) add_piece(line[0], line[0]);
      for (std::size_t i = 0; i + 1 < line.size(); ++i)
        if (line[i].allFinite() && line[i + 1].allFinite()) add_segment(line[i], line[i + 1]);
    }
  }
  double nearness(const Eigen::Vector3d& x) const {
    if (cells_.empty() || !x.allFinite()) return 0;
    const auto it = cells_.find(key(cell(x)));
    if (it == cells_.end()) return 0;
    double best = std::numeric_limits<double>::infinity();
    for (int s : it->second) {
      const Eigen::Vector3d& a = segments_[s].first;
      const Eigen::Vector3d ab = segments_[s].second - a;
      const double length2 = ab.squaredNorm();
      const double t = length2 > 0 ? std::clamp((x - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
      best = std::min(best, (a + t * ab - x).squaredNorm());
    }
    return std::exp(-best / (radius_ * radius_));
  }

 private:
  // Every cell within one cell of the segment, in pieces at most a cell long (a few cells
  // each). A segment longer than kMaxPieces cells (no stroke's: its samples are pixels apart)
  // is its two ends alone.
  void add_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    constexpr int kMaxPieces = 256;
    const double cells = (b - a).norm() / (3 * radius_);
    if (!(cells <= kMaxPieces)) {
      add_piece(a, a), add_piece(b, b);
      return;
    }
    const int pieces = std::max(1, static_cast<int>(std::ceil(cells)));
    for (int k = 0; k < pieces; ++k)
      add_piece(a + (b - a) * (double(k) / pieces), a + (b - a) * (double(k + 1) / pieces));
  }
  void add_piece(const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    const int s = static_cast<int>(segments_.size());
    segments_.emplace_back(p, q);
    const Eigen::Vector3i lo = cell(p.cwiseMin(q)), hi = cell(p.cwiseMax(q));
    for (int i = lo.x() - 1; i <= hi.x() + 1; ++i)
      for (int j = lo.y() - 1; j <= hi.y() + 1; ++j)
        for (int l = lo.z() - 1; l <= hi.z() + 1; ++l) cells_[key(Eigen::Vector3i(i, j, l))].push_back(s);
  }
  Eigen::Vector3i cell(const Eigen::Vector3d& p) const { return detail::grid_cell(p, 3 * radius_); }
  static std::uint64_t key(const Eigen::Vector3i& c) { return detail::grid_key(c); }
  double radius_;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segments_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

// The unit normal of triangle f, turned to the side of its vertices' normals (which the
// geometry turns outward per closed component), so that an inverted or inconsistently
// wound mesh still tells concave from convex.
Eigen::Vector3d face_normal(const Mesh& mesh, const MeshGeometry& geometry, int f) {
  const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
  Eigen::Vector3d n = (b - a).cross(c - a);
  const double length = n.norm();
  if (!(length > 0)) return Eigen::Vector3d::Zero();
  n /= length;
  if (geometry.normals.rows() == mesh.vertex_count()) {
    const Eigen::Vector3d outward =
        (geometry.normals.row(mesh.F(f, 0)) + geometry.normals.row(mesh.F(f, 1)) + geometry.normals.row(mesh.F(f, 2)))
            .transpose();
    if (n.dot(outward) < 0) n = -n;
  }
  return n;
}

// A link of the flow graph: two faces across a mesh edge, at least one of them free.
struct Link {
  int f, g;                       // g < 0: a fixed face, -1 on the part's side, -2 on the rest's
  double length, d, near, plane;  // plane: nearness to RefineCosts' plane
  bool wall = false;              // g is fixed only because the reach left it out
};

// Most of the balloon's flow runs from each free face straight to the rest's side, each a
// path of its own for Boykov-Kolmogorov (one augmentation per face: at 2.5M triangles the
// search took 2.1 times as long). So it is routed first, along a breadth-first forest from
// the faces next to the rest's fixed faces, as much as each arc on the way takes, and the
// max-flow starts from that flow (its arcs' capacities are the residuals). In exact
// arithmetic the cut is the one without the routing: the set the source reaches in the
// residual of a maximum flow is the same for every maximum flow. In doubles the two differ
// only between cuts whose costs agree to rounding (the tie bias parts most of those); the
// whole PSB folder gives the same 19,746 IoUs either way. node: per face, its free node
// or -1; balloon_left: per node, its balloon arc's capacity, left as the residual;
// link_flow: per link, the routed flow from f to g (free links only); sink_flow: per node,
// the flow routed into the sink.
void route_balloon(const std::vector<int>& node, const std::vector<Link>& links, const std::vector<double>& link_cost,
                   std::vector<double>& balloon_left, std::vector<double>& link_flow, std::vector<double>& sink_flow) {
  const int n = static_cast<int>(balloon_left.size());
  constexpr int unreached = -2, root = -1;  // parent values besides a node
  constexpr double kRoundingShare = 1e-12;
  std::vector<double> to_sink(n, 0);
  std::vector<int> adjacency_start(n + 1, 0);
  for (std::size_t k = 0; k < links.size(); ++k) {
    const Link& l = links[k];
    if (l.g >= 0) ++adjacency_start[node[l.f] + 1], ++adjacency_start[node[l.g] + 1];
    if (l.g == -2) to_sink[node[l.f]] += link_cost[k];
  }
  for (int i = 0; i < n; ++i) adjacency_start[i + 1] += adjacency_start[i];
  std::vector<int> adjacency(adjacency_start[n]);  // per node, its free links
  {
    std::vector<int> next(adjacency_start.begin(), adjacency_start.end() - 1);
    for (std::size_t k = 0; k < links.size(); ++k)
      if (links[k].g >= 0) adjacency[next[node[links[k].f]]++] = k, adjacency[next[node[links[k].g]]++] = k;
  }
  auto other_end = [&](int k, int i) { return node[links[k].f] == i ? node[links[k].g] : node[links[k].f]; };
  std::vector<int> parent(n, unreached), parent_link(n, -1), order;
  order.reserve(n);
  for (int i = 0; i < n; ++i)
    if (to_sink[i] > 0) parent[i] = root, order.push_back(i);
  for (std::size_t q = 0; q < order.size(); ++q) {
    const int i = order[q];
    for (int j = adjacency_start[i]; j < adjacency_start[i + 1]; ++j) {
      const int k = adjacency[j], other = other_end(k, i);
      if (parent[other] != unreached || !(link_cost[k] > 0)) continue;
      parent[other] = i, parent_link[other] = k, order.push_back(other);
    }
  }
  // Up the forest (children first): what each node's subtree can send through its arc.
  std::vector<double> up(balloon_left), send(n, 0);
  for (std::size_t q = order.size(); q-- > 0;) {
    const int i = order[q];
    send[i] = std::min(up[i], parent[i] >= 0 ? link_cost[parent_link[i]] : to_sink[i]);
    if (parent[i] >= 0) up[parent[i]] += send[i];
  }
  // Down (parents first): a node's flow out comes from its own balloon first, the rest from
  // its children, each sending as much as it can of what is left.
  std::vector<double> out(n, 0), left(n, 0);
  for (const int i : order) {
    if (parent[i] == root) {
      out[i] = sink_flow[i] = send[i];
    } else {
      out[i] = std::min(send[i], left[parent[i]]);
      left[parent[i]] -= out[i];
      const int k = parent_link[i];
      link_flow[k] += node[links[k].f] == i ? out[i] : -out[i];
    }
    const double own = std::min(balloon_left[i], out[i]);
    balloon_left[i] -= own;
    // What rounding leaves of a balloon the forest carried whole would be a source arc of
    // about 1e-18 for the max-flow to search (on a tenth of the free faces on some cuts).
    if (balloon_left[i] <= kRoundingShare * own) balloon_left[i] = 0;
    left[i] = out[i] - own;
  }
}

// One minimum cut. far: the reach blends to costs.far_distance away from the stroke (else
// it is max_distance everywhere). pressed (optional): set when the cut runs along a face in
// the band that the reach left out, i.e. it would have gone on farther. stroke: the grid of
// costs.stroke_lines at costs.stroke_radius, made once for both passes.
std::vector<char> refine_pass(const Mesh& mesh, const MeshGeometry& geometry, const Eigen::VectorXd& field,
                              const std::vector<char>& segment_faces, const std::vector<char>& part, double lo,
                              double hi, const RefineCosts& costs, const StrokeGrid& stroke,
                              const std::vector<int>* near_cut, std::vector<int>* moved_faces, bool far, bool* pressed,
                              RefinedCutCost* cut_cost) {
  if (cut_cost) *cut_cost = {};
  const double convex_weight = costs.convex_weight, stroke_pull = std::clamp(costs.stroke_pull, 0.0, 1.0);
  const double sharp_convex =
      costs.sharp_convex > 0 && std::isfinite(costs.sharp_convex) ? costs.sharp_convex : 2.0;  // 2: none
  const bool has_plane = costs.plane_normal.allFinite() && std::abs(costs.plane_normal.norm() - 1) < 1e-6 &&
                         costs.plane_point.allFinite() && costs.plane_radius > 0;
  const double plane_pull = has_plane ? std::clamp(costs.plane_pull, 0.0, 1.0) : 0.0;
  const EdgeTopology& topology = geometry.topology;
  const int nf = mesh.face_count();
  auto value = [&](int f) { return (field[mesh.F(f, 0)] + field[mesh.F(f, 1)] + field[mesh.F(f, 2)]) / 3; };
  auto in_band = [&](int f) {
    if (!segment_faces[f]) return false;
    const double v = value(f);
    return v > lo && v < hi;
  };
  // The other segment faces across each edge of f.
  auto for_each_neighbour = [&](int f, auto&& visit) {
    for (int k = 0; k < 3; ++k) {
      const int e = topology.face_edges(f, k);
      for (int j = topology.edge_face_start[e]; j < topology.edge_face_start[e + 1]; ++j)
        if (const int g = topology.edge_faces[j]; g != f && segment_faces[g]) visit(g, e);
    }
  };
  // Free faces: band faces reached through band faces from the band faces on the cut, at
  // most max_distance from the one each was reached from (a multi-source flood).
  auto centroid = [&](int f) -> Eigen::Vector3d {
    return (mesh.V.row(mesh.F(f, 0)) + mesh.V.row(mesh.F(f, 1)) + mesh.V.row(mesh.F(f, 2))).transpose() / 3;
  };
  const double reach2 =
      costs.max_distance > 0 ? costs.max_distance * costs.max_distance : std::numeric_limits<double>::infinity();
  const double far_ratio = far && costs.max_distance > 0 ? std::max(1.0, costs.far_distance / costs.max_distance) : 1.0;
  std::vector<char> beyond(pressed ? nf : 0, 0);  // in the band, left out by the reach
  std::vector<int> node(nf, -1), free_faces;
  std::vector<Eigen::Vector3d> free_centroid;  // per free face
  std::vector<Eigen::Vector3d> origin;         // per free face: the centroid of the cut face it was reached from
  std::vector<double> origin_reach2;           // and the squared reach there (RefineCosts::far_distance)
  auto add_seed = [&](int f) {
    if (node[f] >= 0 || !in_band(f)) return;
    bool on_cut = false;
    for_each_neighbour(f, [&](int g, int) { on_cut |= part[g] != part[f]; });
    if (!on_cut) return;
    node[f] = static_cast<int>(free_faces.size()), free_faces.push_back(f), free_centroid.push_back(centroid(f));
    origin.push_back(free_centroid.back());
    const double scale = far_ratio > 1 ? 1 + (far_ratio - 1) * (1 - stroke.nearness(origin.back())) : 1.0;
    origin_reach2.push_back(reach2 * scale * scale);
  };
  // RefineCosts::plane_walk: from a free face at `at` to one at `to`, away from the stroke
  // lines and a hundredth of the plane radius nearer the plane at least.
  constexpr double walk_below_nearness = 0.5, walk_step_share = 0.01;
  const bool plane_walk = plane_pull > 0 && costs.plane_walk;
  auto toward_plane = [&](const Eigen::Vector3d& at, const Eigen::Vector3d& to) {
    if (!plane_walk || stroke.nearness(to) >= walk_below_nearness) return false;
    return std::abs((to - costs.plane_point).dot(costs.plane_normal)) <
           std::abs((at - costs.plane_point).dot(costs.plane_normal)) - walk_step_share * costs.plane_radius;
  };
  if (near_cut) {
    for (int f : *near_cut) add_seed(f);
  } else {
    for (int f = 0; f < nf; ++f) add_seed(f);
  }
  for (std::size_t q = 0; q < free_faces.size(); ++q)
    for_each_neighbour(free_faces[q], [&](int g, int) {
      if (node[g] >= 0 || !in_band(g)) return;
      const Eigen::Vector3d from = origin[q];
      const double from_reach2 = origin_reach2[q];
      const Eigen::Vector3d centre = centroid(g);
      if ((centre - from).squaredNorm() > from_reach2 && !toward_plane(free_centroid[q], centre)) {
        if (pressed) beyond[g] = 1;
        return;
      }
      node[g] = static_cast<int>(free_faces.size()), free_faces.push_back(g), free_centroid.push_back(centre);
      origin.push_back(from);
      origin_reach2.push_back(from_reach2);
    });
  if (free_faces.empty()) return part;

  // Katz and Tal's (2003) cost of cutting across an edge: its length / (1 + d / mean d) (to the
  // power RefineCosts::crease_power), with
  // d = eta (1 - cos dihedral angle), eta 1 on concave and sharp convex edges and convex_weight
  // on the other convex ones;
  // times 1 + tie_bias x the edge's field distance from the first cut (as a share of the
  // band's half-width), so that among equal cuts (a flat tube) the nearest to it wins.
  constexpr double tie_bias = 0.01;
  const double middle = (lo + hi) / 2, half_width = (hi - lo) / 2;
  // Two parallel passes over the free faces: how many links each has, then the links in
  // place (the order and so the sums are those of one serial pass).
  const int free_count = static_cast<int>(free_faces.size());
  auto counts_as_link = [&](int f, int g) { return node[g] < 0 || g > f; };  // each free pair once
  std::vector<int> link_start(free_count + 1, 0);
  // Each free face's normal, made once (its centroid came with the flood): a face is in up to
  // three links.
  std::vector<Eigen::Vector3d> free_normal(free_count);
  tbb::parallel_for(0, free_count, [&](int i) {
    const int f = free_faces[i];
    free_normal[i] = face_normal(mesh, geometry, f);
    for_each_neighbour(f, [&](int g, int) { link_start[i + 1] += counts_as_link(f, g); });
  });
  for (int i = 0; i < free_count; ++i) link_start[i + 1] += link_start[i];
  std::vector<Link> links(link_start[free_count]);
  tbb::parallel_for(0, free_count, [&](int i) {
    const int f = free_faces[i];
    const Eigen::Vector3d& nf_ = free_normal[i];
    const Eigen::Vector3d& cf = free_centroid[i];
    int slot = link_start[i];
    for_each_neighbour(f, [&](int g, int e) {
      if (!counts_as_link(f, g)) return;
      const bool free_g = node[g] >= 0;
      const Eigen::Vector3d ng = free_g ? free_normal[node[g]] : face_normal(mesh, geometry, g);
      const bool concave = ((free_g ? free_centroid[node[g]] : centroid(g)) - cf).dot(nf_) > 0;
      // 1 - cos of an angle under about 0.003 degrees is rounding, not a crease: on a tilted
      // plane it would be divided by a mean of rounding and make random edges cheap.
      const double bend = 1 - std::clamp(nf_.dot(ng), -1.0, 1.0);
      const double d = bend < 1e-9 ? 0.0 : (concave || bend > sharp_convex ? 1.0 : convex_weight) * bend;
      const Eigen::Vector3d a = mesh.V.row(topology.edges(e, 0)), b = mesh.V.row(topology.edges(e, 1));
      const double length = (a - b).norm();
      const double near = stroke_pull > 0 || plane_pull > 0 ? stroke.nearness((a + b) / 2) : 0;
      double plane = 0;
      if (plane_pull > 0) {
        const double r = (a + b - 2 * costs.plane_point).dot(costs.plane_normal) / 2;
        plane = std::exp(-r * r / (costs.plane_radius * costs.plane_radius));
      }
      const double off = half_width > 0 ? std::min(1.0, std::abs((value(f) + value(g)) / 2 - middle) / half_width) : 0;
      links[slot++] = {f,     node[g] >= 0 ? g : (part[g] ? -1 : -2), length * (1 + tie_bias * off), d, near,
                       plane, node[g] < 0 && pressed && beyond[g]};
    });
  });
  double d_sum = 0;
  for (const Link& l : links) d_sum += l.d;
  const double d_mean = links.empty() ? 0 : d_sum / links.size();

  // Each connected group of free faces moves only when it touches fixed faces of both
  // sides; a group that touches one side only (the band holds a whole side there) or none
  // keeps its faces' sides, whatever the other groups do.
  const int n = static_cast<int>(free_faces.size());
  std::vector<int> group(n);
  for (int i = 0; i < n; ++i) group[i] = i;
  auto find = [&](int i) {
    while (group[i] != i) i = group[i] = group[group[i]];
    return i;
  };
  for (const Link& l : links)
    if (l.g >= 0) group[find(node[l.f])] = find(node[l.g]);
  std::vector<char> touches(n, 0);  // per group root: 1 the part's side, 2 the rest's
  for (const Link& l : links)
    if (l.g < 0) touches[find(node[l.f])] |= l.g == -1 ? 1 : 2;
  bool any_moves = false;
  for (int i = 0; i < n; ++i) any_moves |= find(i) == i && touches[i] == 3;
  if (!any_moves) return part;

  const int source = n, sink = n + 1;  // source: the part's side
  std::vector<double> link_cost(links.size());
  for (std::size_t k = 0; k < links.size(); ++k) {
    const Link& l = links[k];
    const double crease = d_mean > 0 && l.d > 0 ? std::pow(l.d / d_mean, costs.crease_power) : 0;
    const double discount = std::max(stroke_pull * l.near, plane_pull * (1 - l.near) * l.plane);
    link_cost[k] = (1 - discount) * l.length / (1 + crease);
  }
  // The balloon: leaving a free face on the rest's side cuts its arc from the source.
  const double balloon = costs.balloon > 0 && std::isfinite(costs.balloon) ? costs.balloon : 0.0;
  std::vector<double> balloon_left(balloon > 0 ? n : 0), link_flow(links.size(), 0), sink_flow(n, 0);
  for (std::size_t i = 0; i < balloon_left.size(); ++i) balloon_left[i] = balloon * geometry.face_area[free_faces[i]];
  if (balloon > 0) route_balloon(node, links, link_cost, balloon_left, link_flow, sink_flow);
  FlowArcs arcs(n + 2);
  for (std::size_t k = 0; k < links.size(); ++k) {
    const Link& l = links[k];
    const double capacity = link_cost[k];
    if (l.g >= 0) {
      arcs.add_pair(node[l.f], node[l.g], capacity - link_flow[k], capacity + link_flow[k]);
    } else if (l.g == -1) {
      arcs.add_pair(source, node[l.f], capacity, 0);
    } else {
      const double routed = std::min(capacity, sink_flow[node[l.f]]);
      sink_flow[node[l.f]] -= routed;
      arcs.add_pair(node[l.f], sink, capacity - routed, 0);
    }
  }
  for (std::size_t i = 0; i < balloon_left.size(); ++i) arcs.add_pair(source, i, balloon_left[i], 0);
  FlowGraph g = arcs.build();
  boost::boykov_kolmogorov_max_flow(g, boost::get(&ArcData::capacity, g), boost::get(&ArcData::residual, g),
                                    boost::get(&ArcData::reverse, g), boost::get(&NodeData::predecessor, g),
                                    boost::get(&NodeData::color, g), boost::get(&NodeData::distance, g),
                                    boost::get(boost::vertex_index, g), source, sink);
  std::vector<char> refined = part;
  for (int i = 0; i < n; ++i)  // black: in the source's tree
    if (touches[find(i)] == 3) refined[free_faces[i]] = g[i].color == boost::black_color;
  if (cut_cost) {
    for (std::size_t k = 0; k < links.size(); ++k) {
      const Link& l = links[k];
      if (refined[l.f] != (l.g >= 0 ? refined[l.g] : l.g == -1))
        cut_cost->cost += link_cost[k], cut_cost->length += l.length;
    }
  }
  if (pressed)
    for (const Link& l : links)
      if (l.wall && refined[l.f] != (l.g == -1) && part[l.f] == (l.g == -1)) *pressed = true;  // moved to it
  if (moved_faces) *moved_faces = std::move(free_faces);
  return refined;
}

// The unit direction of the step from vertex `from` to `to`, for stroke_plane and
// step_bend; nullopt for an index outside the mesh or a zero or non-finite step.
std::optional<Eigen::Vector3d> unit_step(const Mesh& mesh, int from, int to) {
  if (from < 0 || to < 0 || from >= mesh.vertex_count() || to >= mesh.vertex_count()) return std::nullopt;
  const Eigen::Vector3d d = (mesh.V.row(to) - mesh.V.row(from)).transpose();
  const double length = d.norm();
  if (!(length > 0) || !std::isfinite(length)) return std::nullopt;
  return d / length;
}

}  // namespace

// stroke_plane: the stroke spans a plane of its own where its middle spread (variance) is
// at least this many times its least, and at least this share of its main one (a tenth
// of it as a standard deviation); the steps agree where their mean unit direction across
// the stroke is this long. Measured on the benchmark (stop 30): +2 strokes on seed 1,
// and the chair's loop from 0.006 to 0.99; with every stroke that spans a plane taking
// its own, 38 to 75 fewer strokes succeed (limbs are cut across their axis, not along a
// stroke drawn askew).
namespace {
constexpr double kPlaneSpreadShare = 4, kLineSpreadShare = 0.01, kStepsAgreeBelow = 0.3;
}  // namespace

bool stroke_plane(const Mesh& mesh, const std::vector<std::vector<Eigen::Vector3d>>& stroke_lines,
                  const std::vector<std::pair<int, int>>& steps, Eigen::Vector3d& point, Eigen::Vector3d& normal) {
  const detail::PointSpread spread_of_lines = detail::point_spread([&](const auto& visit) {
    for (const std::vector<Eigen::Vector3d>& line : stroke_lines)
      for (const Eigen::Vector3d& p : line) visit(p);
  });
  const Eigen::Vector3d& centre = spread_of_lines.centre;
  const Eigen::Matrix3d& scatter = spread_of_lines.scatter;
  if (spread_of_lines.count < 2) return false;
  if (!(scatter.trace() > 0) || !scatter.allFinite()) return false;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  const Eigen::Vector3d along = eigen.eigenvectors().col(2);  // the largest eigenvalue's
  Eigen::Vector3d across = Eigen::Vector3d::Zero();
  for (const auto& [from, to] : steps)
    if (const std::optional<Eigen::Vector3d> d = unit_step(mesh, from, to)) across += *d;
  across -= across.dot(along) * along;
  // Where the steps mostly cancel out (a loop round a chair seat's underside: they point
  // into the seat from all round) but the stroke itself spans a plane (its middle spread is
  // well above its least, and not nothing beside its main one), that plane is the drawn
  // cut's: the normal loses its part along the middle axis too, keeping the steps' sign.
  // Else the steps' mean runs across the seat and the cut with it (PSB chair 101, stop 30).
  const Eigen::Vector3d spread = eigen.eigenvalues().cwiseMax(0.0);  // least first
  const bool spans_plane = spread(1) >= kPlaneSpreadShare * spread(0) && spread(1) >= kLineSpreadShare * spread(2);
  if (spans_plane && across.norm() < kStepsAgreeBelow * std::max<std::size_t>(1, steps.size())) {
    const Eigen::Vector3d middle = eigen.eigenvectors().col(1);
    across -= across.dot(middle) * middle;
  }
  // Cancelled out: less than a thousandth of the steps' directions agree across the stroke.
  if (!(across.norm() > 1e-3 * std::max<std::size_t>(1, steps.size()))) return false;
  point = centre;
  normal = across.normalized();
  return true;
}

double step_bend(const Mesh& mesh, const RowMatrixX3d& normals, const std::vector<std::pair<int, int>>& steps) {
  double sum = 0;
  int count = 0;
  for (const auto& [from, to] : steps) {
    const std::optional<Eigen::Vector3d> d = to < normals.rows() ? unit_step(mesh, from, to) : std::nullopt;
    if (!d) continue;
    const double bend = std::abs(normals.row(to).dot(*d));
    if (std::isfinite(bend)) sum += std::min(bend, 1.0), ++count;
  }
  return count > 0 ? sum / count : std::nan("");
}

PlaneSide plane_side(double part_bend, double rest_bend, double pull, const CutOptions& options) {
  PlaneSide side;
  side.into_part = options.refine_plane_normal == CutPlaneNormal::IntoStraighterSide &&
                   part_bend < options.refine_plane_bend_share * rest_bend;  // false for a NaN
  const double bend = side.into_part ? part_bend : rest_bend;
  const double straight = options.refine_plane_straight_bend;
  side.pull = pull;
  if (straight > 0 && bend < straight)
    side.pull =
        std::min(1.0, pull + std::max(0.0, options.refine_plane_straight_pull) * (1 - std::max(0.0, bend) / straight));
  return side;
}

std::vector<char> refine_part(const Mesh& mesh, const MeshGeometry& geometry, const Eigen::VectorXd& field,
                              const std::vector<char>& segment_faces, const std::vector<char>& part, double lo,
                              double hi, const RefineCosts& costs, const std::vector<int>* near_cut,
                              std::vector<int>* moved_faces, RefinedCutCost* cut_cost) {
  const bool two_passes = costs.max_distance > 0 && costs.far_distance > costs.max_distance;
  const StrokeGrid stroke(costs.stroke_lines, costs.stroke_radius);
  bool pressed = false;
  std::vector<char> refined = refine_pass(mesh, geometry, field, segment_faces, part, lo, hi, costs, stroke, near_cut,
                                          moved_faces, false, two_passes ? &pressed : nullptr, cut_cost);
  if (!pressed) return refined;
  return refine_pass(mesh, geometry, field, segment_faces, part, lo, hi, costs, stroke, near_cut, moved_faces, true,
                     nullptr, cut_cost);
}

std::vector<Polyline> part_cut_lines(const Mesh& mesh, const EdgeTopology& topology,
                                     const std::vector<char>& segment_faces, const std::vector<char>& part,
                                     const std::vector<int>* faces) {
  std::vector<Polyline> lines;
  for (const EdgeChain& chain : chain_edges(part_boundary_edges(mesh, topology, part, &segment_faces, faces))) {
    Polyline line;
    line.closed = chain.closed;
    for (int v : chain.vertices) {
      EdgePoint point;
      point.v0 = point.v1 = v;
      point.position = mesh.V.row(v).transpose();
      line.points.push_back(point);
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

}  // namespace icutter
