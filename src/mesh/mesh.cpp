#include "icutter/mesh.h"

#include <Eigen/Geometry>
#include <map>

namespace icutter {

std::vector<int> input_face_labels(const Mesh& mesh, const std::vector<int>& triangle_labels) {
  std::vector<int> labels(mesh.input_face_count, -1);
  // Triangles of one input face are consecutive: sum the area per label within the run.
  const int nf = mesh.face_count();
  for (int begin = 0; begin < nf;) {
    const int face = mesh.input_face[begin];
    int end = begin + 1;
    while (end < nf && mesh.input_face[end] == face) ++end;
    if (end == begin + 1) {  // a triangle in the input: nothing to weigh
      labels[face] = triangle_labels[begin];
      begin = end;
      continue;
    }
    std::map<int, double> area_of_label;
    for (int t = begin; t < end; ++t) {
      const Eigen::Vector3d a = mesh.V.row(mesh.F(t, 0)), b = mesh.V.row(mesh.F(t, 1)), c = mesh.V.row(mesh.F(t, 2));
      // A tiny floor keeps zero-area triangles voting when a face has nothing else.
      area_of_label[triangle_labels[t]] += (b - a).cross(c - a).norm() + 1e-300;
    }
    int best = triangle_labels[begin];
    double best_area = -1;
    for (const auto& [label, area] : area_of_label)
      if (area > best_area) best = label, best_area = area;
    labels[face] = best;
    begin = end;
  }
  if (!mesh.dropped_faces.empty()) {
    std::vector<int> triangle_of_vertex(mesh.vertex_count(), -1);
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) triangle_of_vertex[mesh.F(f, k)] = f;
    for (const auto& [face, vertex] : mesh.dropped_faces) {
      const int triangle = vertex >= 0 ? triangle_of_vertex[vertex] : -1;
      labels[face] = triangle >= 0 ? triangle_labels[triangle] : 0;
    }
  }
  for (int& label : labels)
    if (label < 0) label = 0;
  return labels;
}

}  // namespace icutter
