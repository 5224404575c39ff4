// Edge weights and the graph Laplacian (paper section 3.2).
#include "icutter/laplacian.h"

#include <algorithm>
#include <cmath>

#include "geometry_internal.h"

namespace icutter {

namespace {

Eigen::VectorXd geometry_aware_weights(const MeshGeometry& geometry) {
  const auto& edges = geometry.topology.edges;
  const Eigen::Index ne = edges.rows();
  Eigen::VectorXd alpha(ne);
  for (Eigen::Index e = 0; e < ne; ++e) {
    const double dot = geometry.normals.row(edges(e, 0)).dot(geometry.normals.row(edges(e, 1)));
    alpha[e] = std::isfinite(dot) ? std::acos(std::clamp(dot, -1.0, 1.0)) : 0.0;
  }
  const double mean_alpha = ne > 0 ? alpha.mean() : 0.0;
  const bool have_concave = !geometry.concave.empty();
  Eigen::VectorXd weights(ne);
  for (Eigen::Index e = 0; e < ne; ++e) {
    const double ratio = mean_alpha > 0 ? alpha[e] / mean_alpha : 0.0;
    const bool concave = have_concave && (geometry.concave[edges(e, 0)] || geometry.concave[edges(e, 1)]);
    weights[e] = (concave ? 0.1 : 1.0) / (1.0 + ratio);
  }
  return weights;
}

Eigen::VectorXd cotangent_weights(const Mesh& mesh, const MeshGeometry& geometry) {
  const Eigen::Index ne = geometry.topology.edges.rows();
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(ne);
  for (int f = 0; f < mesh.face_count(); ++f) {
    if (detail::degenerate_face(mesh, f)) continue;
    for (int k = 0; k < 3; ++k) {
      // Edge k joins corners k and k+1; its opposite angle is at corner k+2.
      const Eigen::Vector3d o = mesh.V.row(mesh.F(f, (k + 2) % 3));
      const Eigen::Vector3d a = Eigen::Vector3d(mesh.V.row(mesh.F(f, k))) - o;
      const Eigen::Vector3d b = Eigen::Vector3d(mesh.V.row(mesh.F(f, (k + 1) % 3))) - o;
      const double cot = a.dot(b) / a.cross(b).norm();
      if (std::isfinite(cot)) weights[geometry.topology.face_edges(f, k)] += 0.5 * cot;
    }
  }
  double positive_sum = 0;
  Eigen::Index positive_count = 0;
  for (Eigen::Index e = 0; e < ne; ++e)
    if (weights[e] > 0) positive_sum += weights[e], ++positive_count;
  const double floor = 1e-8 * (positive_count > 0 ? positive_sum / positive_count : 1.0);
  for (Eigen::Index e = 0; e < ne; ++e) weights[e] = std::max(weights[e], floor);
  return weights;
}

}  // namespace

Eigen::VectorXd edge_weights(const Mesh& mesh, const MeshGeometry& geometry, WeightScheme scheme) {
  switch (scheme) {
    case WeightScheme::GeometryAwareCotangent: {
      Eigen::VectorXd weights = geometry_aware_weights(geometry);
      const Eigen::VectorXd cotangent = cotangent_weights(mesh, geometry);
      if (cotangent.size() > 0) weights.array() *= cotangent.array() / cotangent.mean();
      return weights;
    }
    case WeightScheme::GeometryAware:
      return geometry_aware_weights(geometry);
    case WeightScheme::Uniform:
      return Eigen::VectorXd::Ones(geometry.topology.edges.rows());
    case WeightScheme::Cotangent:
      return cotangent_weights(mesh, geometry);
  }
  return Eigen::VectorXd::Ones(geometry.topology.edges.rows());
}

Eigen::SparseMatrix<double> laplacian(int vertex_count,
                                      const Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>& edges,
                                      const Eigen::VectorXd& weights, const std::vector<char>* edge_used) {
  const Eigen::Index ne = edges.rows();
  auto used = [&](Eigen::Index e) { return !edge_used || (*edge_used)[e]; };
  // Fast path for the usual input (edge_topology's edges: i < j, sorted, unique): fill the
  // compressed columns directly. Column c holds the rows r < c of edges (r, c), then the
  // diagonal, then the rows j > c of edges (c, j), each run increasing with the edge order.
  bool sorted = true;
  for (Eigen::Index e = 0; e < ne && sorted; ++e) {
    sorted = edges(e, 0) < edges(e, 1) && edges(e, 0) >= 0 && edges(e, 1) < vertex_count;
    if (sorted && e > 0)
      sorted = edges(e - 1, 0) < edges(e, 0) || (edges(e - 1, 0) == edges(e, 0) && edges(e - 1, 1) < edges(e, 1));
  }
  if (sorted) {
    std::vector<int> lower(vertex_count, 0), upper(vertex_count, 0);
    Eigen::Index used_count = 0;
    for (Eigen::Index e = 0; e < ne; ++e)
      if (used(e)) ++lower[edges(e, 1)], ++upper[edges(e, 0)], ++used_count;
    Eigen::SparseMatrix<double> L(vertex_count, vertex_count);
    L.resizeNonZeros(vertex_count + 2 * used_count);
    int* outer = L.outerIndexPtr();
    int* inner = L.innerIndexPtr();
    double* value = L.valuePtr();
    std::vector<int> next_lower(vertex_count), next_upper(vertex_count);
    outer[0] = 0;
    for (int c = 0; c < vertex_count; ++c) {
      outer[c + 1] = outer[c] + lower[c] + 1 + upper[c];
      next_lower[c] = outer[c];
      next_upper[c] = outer[c] + lower[c] + 1;
      inner[outer[c] + lower[c]] = c;
      value[outer[c] + lower[c]] = 0;
    }
    for (Eigen::Index e = 0; e < ne; ++e) {
      if (!used(e)) continue;
      const int i = edges(e, 0), j = edges(e, 1);
      const double w = weights[e];
      inner[next_lower[j]] = i;  // column j, row i < j
      value[next_lower[j]++] = -w;
      inner[next_upper[i]] = j;  // column i, row j > i
      value[next_upper[i]++] = -w;
      value[outer[i] + lower[i]] += w;
      value[outer[j] + lower[j]] += w;
    }
    return L;
  }
  // General input (any order, duplicates summed).
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(4 * ne);
  for (Eigen::Index e = 0; e < ne; ++e) {
    if (!used(e)) continue;
    const int i = edges(e, 0), j = edges(e, 1);
    const double w = weights[e];
    triplets.emplace_back(i, j, -w);
    triplets.emplace_back(j, i, -w);
    triplets.emplace_back(i, i, w);
    triplets.emplace_back(j, j, w);
  }
  Eigen::SparseMatrix<double> L(vertex_count, vertex_count);
  L.setFromTriplets(triplets.begin(), triplets.end());
  L.makeCompressed();
  return L;
}

}  // namespace icutter
