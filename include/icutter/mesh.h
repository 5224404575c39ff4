// The triangle mesh every other part works on, and how it maps back to the input file.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace icutter {

using RowMatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using RowMatrixX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct Mesh {
  RowMatrixX3d V;  // #V by 3 vertex positions (only vertices that some triangle uses)
  RowMatrixX3i F;  // #F by 3 triangles, counter-clockwise seen from outside when the input is
  // For each triangle, the index of the input face (polygon) it came from. Triangles keep
  // the input face order: input_face is non-decreasing.
  std::vector<int> input_face;
  int input_face_count = 0;  // faces in the input file, including ones that were dropped
  // For each vertex, its index in the input file (before welding and compaction).
  std::vector<int> input_vertex;
  // Input faces that gave no triangle (degenerate): (input face, a vertex of V it touches,
  // or -1 when none of its vertices is used by a triangle).
  std::vector<std::pair<int, int>> dropped_faces;

  int vertex_count() const { return static_cast<int>(V.rows()); }
  int face_count() const { return static_cast<int>(F.rows()); }
};

// Per-triangle labels to per-input-face labels: each input face takes the label that
// covers most of its area among its triangles. Input faces without a triangle
// (degenerate, dropped at load) take the label of a triangle sharing one of their
// vertices when there is one, else 0.
std::vector<int> input_face_labels(const Mesh& mesh, const std::vector<int>& triangle_labels);

}  // namespace icutter
