// Concavity and the per-mesh bundle of geometry.
#include "icutter/geometry.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace icutter {

std::vector<char> concave_vertices(const PrincipalCurvatures& curvatures, ConcavityRule rule) {
  const Eigen::Index n = curvatures.kmin.size();
  std::vector<char> concave(n, 0);
  double noise = 0;  // StrongMinCurvature: 2 x the median |kmin|
  if (rule == ConcavityRule::StrongMinCurvature && n > 0) {
    std::vector<double> magnitude(n);
    for (Eigen::Index v = 0; v < n; ++v) magnitude[v] = std::abs(curvatures.kmin[v]);
    std::nth_element(magnitude.begin(), magnitude.begin() + n / 2, magnitude.end());
    noise = 2 * magnitude[n / 2];
  }
  for (Eigen::Index v = 0; v < n; ++v) {
    const double kmin = curvatures.kmin[v], kmax = curvatures.kmax[v];
    switch (rule) {
      case ConcavityRule::MeanCurvature:
        concave[v] = 0.5 * (kmin + kmax) < 0;
        break;
      case ConcavityRule::MinCurvature:
        concave[v] = kmin < 0;
        break;
      case ConcavityRule::StrongMinCurvature:
        concave[v] = kmin < -noise;
        break;
    }
  }
  return concave;
}

MeshGeometry compute_geometry(const Mesh& mesh, ConcavityRule rule) {
  MeshGeometry geometry;
  geometry.components = connected_components(mesh);
  geometry.topology = edge_topology(mesh);
  geometry.normals = vertex_normals(mesh, geometry.components.of_vertex);
  geometry.curvatures = principal_curvatures(mesh, geometry.normals);
  geometry.concave = concave_vertices(geometry.curvatures, rule);
  geometry.face_area = face_areas(mesh);
  const auto& edges = geometry.topology.edges;
  double total = 0;
  Eigen::Index counted = 0;
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    const double length = (mesh.V.row(edges(e, 0)) - mesh.V.row(edges(e, 1))).norm();
    if (!std::isfinite(length)) continue;
    total += length;
    ++counted;
  }
  geometry.mean_edge_length = counted > 0 ? total / counted : 0.0;
  return geometry;
}

}  // namespace icutter
