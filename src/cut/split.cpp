#include "icutter/split.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <unordered_map>

#include "icutter/isoline.h"

namespace icutter {

SplitMesh::SplitMesh(const Mesh& mesh) : input_triangles_(mesh.face_count()) {
  vertices_.resize(mesh.vertex_count());
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    vertices_[v].position = mesh.V.row(v).transpose();
    vertices_[v].source = {v, -1, -1};
    vertices_[v].weight = {1, 0, 0};
  }
  pieces_.reserve(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) pieces_.push_back({{mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)}, f, 0});
}

void SplitMesh::split(const Eigen::VectorXd& field, double value, int segment_label,
                      const std::vector<char>& segment_faces, const std::vector<char>& region_faces, int above_label,
                      int below_label) {
  auto field_at = [&](int v) {
    const Vertex& x = vertices_[v];
    double f = 0;
    for (int k = 0; k < 3; ++k)
      if (x.source[k] >= 0) f += x.weight[k] * field[x.source[k]];
    return f;
  };
  std::unordered_map<std::uint64_t, int> cut_vertex;  // refined edge -> new vertex
  auto point_on = [&](int p, int q, double fp, double fq) {
    const std::uint64_t key = (std::uint64_t(std::min(p, q)) << 32) | std::uint32_t(std::max(p, q));
    if (auto it = cut_vertex.find(key); it != cut_vertex.end()) return it->second;
    if (p > q) std::swap(p, q), std::swap(fp, fq);  // the same point from both sides
    const double t = (value - fp) / (fq - fp);
    Vertex x;
    x.position = (1 - t) * vertices_[p].position + t * vertices_[q].position;
    std::map<int, double> weights;
    for (int k = 0; k < 3; ++k) {
      if (vertices_[p].source[k] >= 0) weights[vertices_[p].source[k]] += (1 - t) * vertices_[p].weight[k];
      if (vertices_[q].source[k] >= 0) weights[vertices_[q].source[k]] += t * vertices_[q].weight[k];
    }
    int k = 0;
    for (const auto& [source, w] : weights)
      if (k < 3) x.source[k] = source, x.weight[k] = w, ++k;
    x.on_cut = true;
    vertices_.push_back(x);
    const int id = static_cast<int>(vertices_.size()) - 1;
    cut_vertex.emplace(key, id);
    return id;
  };

  const std::size_t count = pieces_.size();
  for (std::size_t i = 0; i < count; ++i) {
    Piece piece = pieces_[i];
    if (piece.label != segment_label || !segment_faces[piece.triangle]) continue;
    if (!region_faces[piece.triangle]) {
      pieces_[i].label = below_label;
      continue;
    }
    double f[3];
    bool up[3];
    for (int k = 0; k < 3; ++k) f[k] = field_at(piece.v[k]), up[k] = f[k] >= value;
    if (up[0] == up[1] && up[1] == up[2]) {
      pieces_[i].label = up[0] ? above_label : below_label;
      continue;
    }
    // The corner alone on its side is a; b, c follow in the piece's order.
    int a = 0;
    while (up[a] == up[(a + 1) % 3] || up[a] == up[(a + 2) % 3]) ++a;
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int k = 0; k < 3; ++k)
      if (f[k] == value) vertices_[piece.v[k]].on_cut = true;
    const int x = point_on(piece.v[a], piece.v[b], f[a], f[b]);
    const int y = point_on(piece.v[a], piece.v[c], f[a], f[c]);
    const int lone_label = up[a] ? above_label : below_label;
    const int other_label = up[a] ? below_label : above_label;
    pieces_[i] = {{piece.v[a], x, y}, piece.triangle, lone_label};
    pieces_.push_back({{x, piece.v[b], piece.v[c]}, piece.triangle, other_label});
    pieces_.push_back({{x, piece.v[c], y}, piece.triangle, other_label});
  }
}

void SplitMesh::assign(int segment_label, const std::vector<char>& part_faces, int part_label) {
  // 1: used by a piece left in the segment, 2: by a moved one.
  std::vector<char> use(vertices_.size(), 0);
  for (Piece& piece : pieces_) {
    if (piece.label != segment_label) continue;
    const bool moved = part_faces[piece.triangle];
    if (moved) piece.label = part_label;
    for (int v : piece.v) use[v] |= moved ? 2 : 1;
  }
  for (std::size_t v = 0; v < vertices_.size(); ++v)
    if (use[v] == 3) vertices_[v].on_cut = true;
}

namespace {
double piece_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}
}  // namespace

std::vector<double> SplitMesh::label_areas() const {
  std::vector<double> areas;
  for (const Piece& p : pieces_) {
    if (p.label >= static_cast<int>(areas.size())) areas.resize(p.label + 1, 0.0);
    areas[p.label] += piece_area(vertices_[p.v[0]].position, vertices_[p.v[1]].position, vertices_[p.v[2]].position);
  }
  return areas;
}

void SplitMesh::part(int label, bool cap, RowMatrixX3d& V, RowMatrixX3i& F) const {
  std::vector<int> index(vertices_.size(), -1);
  std::vector<std::array<int, 3>> faces;
  std::vector<Eigen::Vector3d> positions;
  std::vector<char> on_cut;
  for (const Piece& p : pieces_) {
    if (p.label != label) continue;
    std::array<int, 3> f;
    for (int k = 0; k < 3; ++k) {
      int& id = index[p.v[k]];
      if (id < 0) {
        id = static_cast<int>(positions.size());
        positions.push_back(vertices_[p.v[k]].position);
        on_cut.push_back(vertices_[p.v[k]].on_cut);
      }
      f[k] = id;
    }
    faces.push_back(f);
  }
  if (cap) {
    // Boundary half-edges (no twin); loops of them made only of cut vertices get a fan.
    std::map<std::pair<int, int>, int> directed;
    for (const auto& f : faces)
      for (int k = 0; k < 3; ++k) ++directed[{f[k], f[(k + 1) % 3]}];
    std::multimap<int, int> next;
    for (const auto& [e, n] : directed)
      if (!directed.count({e.second, e.first}) && on_cut[e.first] && on_cut[e.second]) next.emplace(e.first, e.second);
    for (const std::vector<int>& loop : closed_loops(std::move(next))) {
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (int v : loop) centre += positions[v];
      centre /= static_cast<double>(loop.size());
      const int c = static_cast<int>(positions.size());
      positions.push_back(centre);
      on_cut.push_back(0);
      for (std::size_t k = 0; k < loop.size(); ++k) faces.push_back({loop[(k + 1) % loop.size()], loop[k], c});
    }
  }
  V.resize(static_cast<Eigen::Index>(positions.size()), 3);
  for (std::size_t v = 0; v < positions.size(); ++v) V.row(v) = positions[v].transpose();
  F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) F.row(f) << faces[f][0], faces[f][1], faces[f][2];
}

}  // namespace icutter
