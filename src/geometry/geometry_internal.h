// Helpers shared by the geometry stage's sources (not part of the public API).
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "icutter/mesh.h"

namespace icutter::detail {

// A face is degenerate when |cross| <= kDegenerateRatio * (longest edge)^2, i.e. when its
// height is below ~1e-12 of its longest edge (or its coordinates are not finite).
inline constexpr double kDegenerateRatio = 1e-12;

// (b - a) x (c - a) for face f: twice its area along its normal.
inline Eigen::Vector3d face_cross(const Mesh& mesh, int f) {
  const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
  return (b - a).cross(c - a);
}

bool degenerate_face(const Mesh& mesh, int f);

// Faces around each vertex (CSR): corner[start[v]..start[v+1]) are 3 * f + k with
// F(f, k) == v, in increasing face order.
struct VertexFaces {
  std::vector<int> start;
  std::vector<int> corner;
};
VertexFaces vertex_faces(const Mesh& mesh);

}  // namespace icutter::detail
