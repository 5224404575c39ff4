// Edge weights and the graph Laplacian of paper section 3.2.
#pragma once

#include <Eigen/Sparse>

#include "icutter/geometry.h"

namespace icutter {

enum class WeightScheme {
  // Ours, the default: the paper's geometry-aware factor times the cotangent weight over
  // its mean. The paper's weights are a graph Laplacian's (one per edge, whatever its
  // triangles' shapes), so its isolines bend with the triangulation; the cotangent weights
  // make the field the surface's own. Whole PSB folder: 17,625 strokes of 19,746, median
  // IoU 0.97800, against the paper's weights' 17,571, 0.97783 (docs/benchmark-history.md,
  // stop 25). [choice]
  GeometryAwareCotangent,
  GeometryAware,  // the paper's: w_ij = gamma (1 + alpha_ij / avg alpha)^-1, gamma = 0.1 at concave
  Uniform,        // w_ij = 1 (ablation)
  Cotangent,      // (cot a + cot b) / 2, clamped at a small positive value (ablation)
};

// One weight per edge of geometry.topology.edges (#E). All weights are finite and positive.
// GeometryAware: alpha_ij = acos(clamped n_i . n_j) from geometry.normals, avg over all
// unique edges, gamma = 0.1 when geometry.concave marks either end. Degenerate input: when
// all normals agree (avg alpha = 0) every alpha term is 0.
// Cotangent: (cot a + cot b) / 2 over the non-degenerate faces sharing the edge (one term
// on a boundary), then raised to at least 1e-8 * (mean of the positive weights).
// GeometryAwareCotangent: GeometryAware's weight times Cotangent's over the mean of all
// Cotangent's (so a weight keeps about the paper's scale on a mesh of even triangles).
Eigen::VectorXd edge_weights(const Mesh& mesh, const MeshGeometry& geometry,
                             WeightScheme scheme = WeightScheme::GeometryAwareCotangent);

// L_ij = -w_ij for edges, L_ii = sum_j w_ij; #V by #V, symmetric positive semi-definite
// with one zero eigenvalue per connected component.
// edge_used (optional, #E): only edges with a non-zero entry enter L (a segment's submesh).
Eigen::SparseMatrix<double> laplacian(int vertex_count,
                                      const Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>& edges,
                                      const Eigen::VectorXd& weights, const std::vector<char>* edge_used = nullptr);

}  // namespace icutter
