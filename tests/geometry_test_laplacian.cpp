// Edge weights and the Laplacian (icutter/laplacian.h, paper section 3.2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "icutter/laplacian.h"
#include "icutter/shapes.h"

namespace icutter {
namespace {

// Torus R = 1, r = 0.6 (inner equator concave by mean curvature), as in geometry_test.cpp.

void expect_positive_finite(const Eigen::VectorXd& w) {
  for (Eigen::Index e = 0; e < w.size(); ++e) {
    ASSERT_TRUE(std::isfinite(w[e])) << "edge " << e;
    ASSERT_GT(w[e], 0) << "edge " << e;
  }
}

// The n x n grid sheared into equilateral triangles (spacing 0.125 for n = 9), each vertex
// then moved by up to `jitter` in x and y: a flat mesh of uneven acute triangles.
Mesh jittered_equilateral_grid(int n, double jitter, unsigned seed) {
  Mesh mesh = grid_surface(n, 1.0, nullptr);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> offset(-jitter, jitter);
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const double x = mesh.V(v, 0), y = mesh.V(v, 1);
    mesh.V.row(v) = Eigen::RowVector3d(x - 0.5 * y + offset(rng), std::sqrt(3.0) / 2 * y + offset(rng), 0);
  }
  return mesh;
}

// max |(L f)_i| over the interior vertices of such a grid, f = 2x - 3y + 0.5 (linear).
double interior_linear_residual(const Mesh& mesh, const MeshGeometry& g, const Eigen::VectorXd& w, int n) {
  const Eigen::VectorXd f = 2.0 * mesh.V.col(0) - 3.0 * mesh.V.col(1) + Eigen::VectorXd::Constant(n * n, 0.5);
  const Eigen::VectorXd Lf = laplacian(mesh.vertex_count(), g.topology.edges, w) * f;
  double residual = 0;
  for (int j = 1; j + 1 < n; ++j)
    for (int i = 1; i + 1 < n; ++i) residual = std::max(residual, std::abs(Lf[j * n + i]));
  return residual;
}

TEST(EdgeWeights, GeometryAwareFollowsTheFormula) {
  const Mesh mesh = torus(1.0, 0.6, 96, 32);
  const MeshGeometry g = compute_geometry(mesh);
  const Eigen::VectorXd w = edge_weights(mesh, g, WeightScheme::GeometryAware);
  const auto& edges = g.topology.edges;
  ASSERT_EQ(w.size(), edges.rows());
  expect_positive_finite(w);
  Eigen::VectorXd alpha(edges.rows());
  for (Eigen::Index e = 0; e < edges.rows(); ++e)
    alpha[e] = std::acos(std::clamp(g.normals.row(edges(e, 0)).dot(g.normals.row(edges(e, 1))), -1.0, 1.0));
  const double mean = alpha.mean();
  int concave_edges = 0;
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    const bool concave = g.concave[edges(e, 0)] || g.concave[edges(e, 1)];
    concave_edges += concave;
    const double gamma = concave ? 0.1 : 1.0;
    ASSERT_NEAR(w[e], gamma / (1 + alpha[e] / mean), 1e-14) << "edge " << e;
    // gamma 0.1 at concave ends: such a weight is at most 0.1.
    if (concave) {
      ASSERT_LE(w[e], 0.1);
    } else {
      ASSERT_GT(w[e], 0.1);  // alpha / mean stays well below 9 on a smooth torus
    }
  }
  EXPECT_GT(concave_edges, 0);
  EXPECT_LT(concave_edges, edges.rows());
}

TEST(EdgeWeights, GeometryAwareOnAFlatGridIsOne) {
  // All normals agree: avg alpha = 0, every alpha term 0, nothing concave: w = 1.
  const Mesh mesh = grid_surface(6, 1.0, nullptr);
  const Eigen::VectorXd w = edge_weights(mesh, compute_geometry(mesh), WeightScheme::GeometryAware);
  EXPECT_EQ(w, Eigen::VectorXd::Ones(w.size()));
}

TEST(EdgeWeights, TheDefaultIsTheGeometryAwareFactorTimesTheCotangentWeightOverItsMean) {
  const Mesh mesh = torus(1.0, 0.6, 96, 32);
  const MeshGeometry g = compute_geometry(mesh);
  const Eigen::VectorXd w = edge_weights(mesh, g);
  const Eigen::VectorXd paper = edge_weights(mesh, g, WeightScheme::GeometryAware);
  const Eigen::VectorXd cotangent = edge_weights(mesh, g, WeightScheme::Cotangent);
  ASSERT_EQ(w.size(), paper.size());
  expect_positive_finite(w);
  const double mean = cotangent.mean();
  for (Eigen::Index e = 0; e < w.size(); ++e)
    ASSERT_NEAR(w[e], paper[e] * cotangent[e] / mean, 1e-14 * w[e]) << "edge " << e;
  // The concave factor survives the product: the inner equator's edges stay the light ones.
  double concave_sum = 0, convex_sum = 0;
  int concave_count = 0, convex_count = 0;
  for (Eigen::Index e = 0; e < w.size(); ++e) {
    const bool concave = g.concave[g.topology.edges(e, 0)] || g.concave[g.topology.edges(e, 1)];
    (concave ? concave_sum : convex_sum) += w[e];
    ++(concave ? concave_count : convex_count);
  }
  ASSERT_GT(concave_count, 0);
  EXPECT_LT(concave_sum / concave_count, 0.3 * convex_sum / convex_count);
}

TEST(EdgeWeights, TheDefaultKeepsALinearFunctionHarmonicOnAnUnevenFlatMesh) {
  // On a flat mesh the geometry-aware factor is 1, so the default weights are the cotangent
  // ones over their mean: x and y stay harmonic however uneven the (acute) triangles, which
  // the paper's weights (one per edge) do not keep.
  const int n = 9;
  const Mesh mesh = jittered_equilateral_grid(n, 0.015, 5);
  const MeshGeometry g = compute_geometry(mesh);
  ASSERT_EQ(std::count(g.concave.begin(), g.concave.end(), 1), 0);
  EXPECT_LT(interior_linear_residual(mesh, g, edge_weights(mesh, g), n), 1e-12);
  EXPECT_GT(interior_linear_residual(mesh, g, edge_weights(mesh, g, WeightScheme::GeometryAware), n), 1e-3);
}

TEST(EdgeWeights, UniformIsOne) {
  const Mesh mesh = icosphere(1.0, 2);
  const MeshGeometry g = compute_geometry(mesh);
  const Eigen::VectorXd w = edge_weights(mesh, g, WeightScheme::Uniform);
  ASSERT_EQ(w.size(), g.topology.edges.rows());
  EXPECT_EQ(w, Eigen::VectorXd::Ones(w.size()));
}

// Flat regular grid (right isosceles triangles, diagonals from (i, j) to (i+1, j+1)):
// interior axis edges 1 (two 45 degree angles), boundary axis edges 1/2, diagonals 0 (two
// right angles), clamped to 1e-8 times the mean positive weight.
TEST(EdgeWeights, CotangentOnAFlatGrid) {
  const int n = 6;
  const Mesh mesh = grid_surface(n, 2.5, nullptr);
  const MeshGeometry g = compute_geometry(mesh);
  const Eigen::VectorXd w = edge_weights(mesh, g, WeightScheme::Cotangent);
  expect_positive_finite(w);
  const int axis_interior = 2 * (n - 1) * (n - 2), axis_boundary = 4 * (n - 1);
  const double floor = 1e-8 * (axis_interior * 1.0 + axis_boundary * 0.5) / (axis_interior + axis_boundary);
  const auto& edges = g.topology.edges;
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    const int a = edges(e, 0), b = edges(e, 1);
    const int ai = a % n, aj = a / n, bi = b % n, bj = b / n;
    if (ai != bi && aj != bj) {
      EXPECT_NEAR(w[e], floor, 1e-20) << "diagonal " << a << "-" << b;
    } else {
      const bool boundary = (aj == bj && (aj == 0 || aj == n - 1)) || (ai == bi && (ai == 0 || ai == n - 1));
      EXPECT_NEAR(w[e], boundary ? 0.5 : 1.0, 1e-14) << "edge " << a << "-" << b;
    }
  }
}

TEST(EdgeWeights, CotangentLaplacianIsExactOnLinearFunctions) {
  // Linear precision on a flat mesh with acute triangles (no weight clamped): (L f)_i = 0 at
  // interior vertices. The grid sheared into equilateral triangles, then jittered.
  const int n = 9;
  const Mesh mesh = jittered_equilateral_grid(n, 0.01, 3);
  const MeshGeometry g = compute_geometry(mesh);
  const Eigen::VectorXd w = edge_weights(mesh, g, WeightScheme::Cotangent);
  ASSERT_GT(w.minCoeff(), 0.1);  // cot(60 deg) / 2 = 0.29 on the boundary, less jitter: nothing clamped
  EXPECT_LT(interior_linear_residual(mesh, g, w, n), 1e-12);
}

TEST(Laplacian, SymmetricRowsSumToZeroDiagonalIsTheWeightSum) {
  const Mesh mesh = torus(1.0, 0.6, 48, 16);
  const MeshGeometry g = compute_geometry(mesh);
  for (WeightScheme scheme : {WeightScheme::GeometryAwareCotangent, WeightScheme::GeometryAware, WeightScheme::Uniform,
                              WeightScheme::Cotangent}) {
    const Eigen::VectorXd w = edge_weights(mesh, g, scheme);
    expect_positive_finite(w);
    const Eigen::SparseMatrix<double> L = laplacian(mesh.vertex_count(), g.topology.edges, w);
    ASSERT_EQ(L.rows(), mesh.vertex_count());
    ASSERT_EQ(L.cols(), mesh.vertex_count());
    const Eigen::SparseMatrix<double> T = L.transpose();
    EXPECT_EQ((L - T).norm(), 0.0);
    const Eigen::VectorXd row_sums = L * Eigen::VectorXd::Ones(mesh.vertex_count());
    EXPECT_LT(row_sums.cwiseAbs().maxCoeff(), 1e-14 * w.maxCoeff() * 8);
    Eigen::VectorXd degree = Eigen::VectorXd::Zero(mesh.vertex_count());
    for (Eigen::Index e = 0; e < g.topology.edges.rows(); ++e) {
      EXPECT_EQ(L.coeff(g.topology.edges(e, 0), g.topology.edges(e, 1)), -w[e]);
      degree[g.topology.edges(e, 0)] += w[e];
      degree[g.topology.edges(e, 1)] += w[e];
    }
    for (int v = 0; v < mesh.vertex_count(); ++v) EXPECT_NEAR(L.coeff(v, v), degree[v], 1e-14 * degree[v]);
    // Entries: one per edge each way plus the diagonal.
    EXPECT_EQ(L.nonZeros(), 2 * g.topology.edges.rows() + mesh.vertex_count());
  }
}

TEST(Laplacian, EdgeMaskKeepsOnlyTheUsedEdges) {
  const Mesh mesh = grid_surface(5, 1.0, nullptr);
  const MeshGeometry g = compute_geometry(mesh);
  const Eigen::VectorXd w = edge_weights(mesh, g, WeightScheme::Uniform);
  const auto& edges = g.topology.edges;
  // Keep the edges of the left half (x index <= 2).
  std::vector<char> used(edges.rows());
  for (Eigen::Index e = 0; e < edges.rows(); ++e) used[e] = edges(e, 0) % 5 <= 2 && edges(e, 1) % 5 <= 2;
  const Eigen::SparseMatrix<double> L = laplacian(mesh.vertex_count(), edges, w, &used);
  const Eigen::VectorXd row_sums = L * Eigen::VectorXd::Ones(mesh.vertex_count());
  EXPECT_LT(row_sums.cwiseAbs().maxCoeff(), 1e-14);
  for (Eigen::Index e = 0; e < edges.rows(); ++e) EXPECT_EQ(L.coeff(edges(e, 0), edges(e, 1)), used[e] ? -1.0 : 0.0);
  for (int v = 0; v < 25; ++v) {
    if (v % 5 > 2) {
      EXPECT_EQ(L.coeff(v, v), 0.0);
    }
  }
  EXPECT_EQ(L.coeff(0, 0), 3.0);  // corner (0, 0): right, up and the diagonal
}

TEST(Laplacian, AnyEdgeOrderGivesTheSameMatrix) {
  // Edges in another order and with swapped ends (the general path) against the sorted
  // topology edges (the direct path), masked and not.
  const Mesh mesh = torus(2.0, 0.5, 24, 12);
  const MeshGeometry g = compute_geometry(mesh);
  const Eigen::VectorXd w = edge_weights(mesh, g);
  const auto& edges = g.topology.edges;
  const Eigen::Index ne = edges.rows();
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> shuffled(ne, 2);
  Eigen::VectorXd shuffled_w(ne);
  std::vector<char> used(ne), shuffled_used(ne);
  for (Eigen::Index e = 0; e < ne; ++e) {
    const Eigen::Index from = ne - 1 - e;
    shuffled.row(e) << edges(from, 1), edges(from, 0);
    shuffled_w[e] = w[from];
    used[from] = shuffled_used[e] = (from % 3) != 0;
  }
  const int nv = mesh.vertex_count();
  const Eigen::MatrixXd a = Eigen::MatrixXd(laplacian(nv, edges, w)),
                        b = Eigen::MatrixXd(laplacian(nv, shuffled, shuffled_w));
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-15);
  const Eigen::MatrixXd c = Eigen::MatrixXd(laplacian(nv, edges, w, &used));
  const Eigen::MatrixXd d = Eigen::MatrixXd(laplacian(nv, shuffled, shuffled_w, &shuffled_used));
  EXPECT_LT((c - d).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_GT((a - c).cwiseAbs().maxCoeff(), 0.01);
}

}  // namespace
}  // namespace icutter
