// Angle-weighted vertex normals, oriented outward per connected component.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "geometry_internal.h"
#include "icutter/geometry.h"

namespace icutter {

namespace {

// A component counts as closed enough for its signed volume to say which side is out
// when (boundary length)^2 <= kClosedRatio * area (a sphere with a hole of radius 0.5 r
// is closed enough, a height field or a hemisphere is not).
constexpr double kClosedRatio = 1.0;

}  // namespace

RowMatrixX3d vertex_normals(const Mesh& mesh, const std::vector<int>& component_of_vertex) {
  const int nv = mesh.vertex_count();
  const int nf = mesh.face_count();

  // Per face: unit normal and corner angles (0 for degenerate faces).
  RowMatrixX3d face_normal = RowMatrixX3d::Zero(nf, 3);
  RowMatrixX3d corner_angle = RowMatrixX3d::Zero(nf, 3);
  tbb::parallel_for(tbb::blocked_range<int>(0, nf), [&](const tbb::blocked_range<int>& range) {
    for (int f = range.begin(); f != range.end(); ++f) {
      if (detail::degenerate_face(mesh, f)) continue;
      const Eigen::Vector3d n = detail::face_cross(mesh, f);
      face_normal.row(f) = n.normalized();
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d p = mesh.V.row(mesh.F(f, k));
        const Eigen::Vector3d e1 = Eigen::Vector3d(mesh.V.row(mesh.F(f, (k + 1) % 3))) - p;
        const Eigen::Vector3d e2 = Eigen::Vector3d(mesh.V.row(mesh.F(f, (k + 2) % 3))) - p;
        corner_angle(f, k) = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      }
    }
  });

  // Per vertex: gather from the incident faces in a fixed order (deterministic).
  const detail::VertexFaces adjacency = detail::vertex_faces(mesh);
  RowMatrixX3d normal = RowMatrixX3d::Zero(nv, 3);
  std::vector<char> valid(nv, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv), [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v != range.end(); ++v) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double weight = 0;
      for (int i = adjacency.start[v]; i < adjacency.start[v + 1]; ++i) {
        const int f = adjacency.corner[i] / 3, k = adjacency.corner[i] % 3;
        sum += corner_angle(f, k) * face_normal.row(f).transpose();
        weight += corner_angle(f, k);
      }
      const double length = sum.norm();
      // Normals that cancel out (a fold) are as unusable as no face at all.
      if (weight > 0 && length > 1e-9 * weight && std::isfinite(length)) {
        normal.row(v) = sum / length;
        valid[v] = 1;
      }
    }
  });

  // Orientation per component: signed volume (about the component's centroid, which
  // keeps the sum well conditioned), used where the component is closed enough.
  int component_count = 0;
  for (int c : component_of_vertex) component_count = std::max(component_count, c + 1);
  if (component_count > 0 && static_cast<int>(component_of_vertex.size()) == nv) {
    std::vector<Eigen::Vector3d> centroid(component_count, Eigen::Vector3d::Zero());
    std::vector<int> vertices_in(component_count, 0);
    for (int v = 0; v < nv; ++v) {
      const Eigen::Vector3d p = mesh.V.row(v);
      if (!p.allFinite()) continue;
      centroid[component_of_vertex[v]] += p;
      ++vertices_in[component_of_vertex[v]];
    }
    for (int c = 0; c < component_count; ++c)
      if (vertices_in[c] > 0) centroid[c] /= vertices_in[c];
    std::vector<double> volume(component_count, 0.0), area(component_count, 0.0), boundary(component_count, 0.0);
    for (int f = 0; f < nf; ++f) {
      if (detail::degenerate_face(mesh, f)) continue;
      const int c = component_of_vertex[mesh.F(f, 0)];
      const Eigen::Vector3d a = Eigen::Vector3d(mesh.V.row(mesh.F(f, 0))) - centroid[c];
      const Eigen::Vector3d b = Eigen::Vector3d(mesh.V.row(mesh.F(f, 1))) - centroid[c];
      const Eigen::Vector3d d = Eigen::Vector3d(mesh.V.row(mesh.F(f, 2))) - centroid[c];
      volume[c] += a.dot(b.cross(d)) / 6.0;
      area[c] += 0.5 * (b - a).cross(d - a).norm();
    }
    // Boundary edges: face edges no other face shares (found in the star of one end).
    std::vector<double> face_boundary(nf, 0.0);
    tbb::parallel_for(tbb::blocked_range<int>(0, nf), [&](const tbb::blocked_range<int>& range) {
      for (int f = range.begin(); f != range.end(); ++f)
        for (int k = 0; k < 3; ++k) {
          const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
          bool shared = false;
          for (int i = adjacency.start[a]; i < adjacency.start[a + 1] && !shared; ++i) {
            const int g = adjacency.corner[i] / 3;
            shared = g != f && (mesh.F(g, 0) == b || mesh.F(g, 1) == b || mesh.F(g, 2) == b);
          }
          const double length = (mesh.V.row(a) - mesh.V.row(b)).norm();
          if (!shared && std::isfinite(length)) face_boundary[f] += length;
        }
    });
    for (int f = 0; f < nf; ++f) boundary[component_of_vertex[mesh.F(f, 0)]] += face_boundary[f];
    std::vector<char> flip(component_count, 0);
    for (int c = 0; c < component_count; ++c)
      flip[c] = volume[c] < 0 && boundary[c] * boundary[c] <= kClosedRatio * area[c];
    for (int v = 0; v < nv; ++v)
      if (flip[component_of_vertex[v]]) normal.row(v) = -normal.row(v);
  }

  // Vertices with no usable face: a neighbour's normal, spreading ring by ring.
  std::vector<int> pending;
  for (int v = 0; v < nv; ++v)
    if (!valid[v]) pending.push_back(v);
  while (!pending.empty()) {
    std::vector<int> filled, still;
    for (int v : pending) {
      int source = -1;
      for (int i = adjacency.start[v]; i < adjacency.start[v + 1] && source < 0; ++i) {
        const int f = adjacency.corner[i] / 3, k = adjacency.corner[i] % 3;
        for (int j = 1; j <= 2 && source < 0; ++j) {
          const int u = mesh.F(f, (k + j) % 3);
          if (valid[u]) source = u;
        }
      }
      if (source >= 0) {
        normal.row(v) = normal.row(source);
        filled.push_back(v);
      } else {
        still.push_back(v);
      }
    }
    if (filled.empty()) break;
    for (int v : filled) valid[v] = 1;  // after the pass, so the order of `pending` does not matter
    pending.swap(still);
  }
  for (int v : pending) normal.row(v) = Eigen::RowVector3d(0, 0, 1);
  return normal;
}

}  // namespace icutter
