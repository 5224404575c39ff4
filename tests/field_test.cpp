#include "icutter/field.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "icutter/status.h"

namespace icutter {
namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

// A graph Laplacian from weighted edges.
Eigen::SparseMatrix<double> graph_laplacian(int n, const std::vector<std::tuple<int, int, double>>& edges) {
  Triplets t;
  for (auto [i, j, w] : edges) {
    t.emplace_back(i, j, -w);
    t.emplace_back(j, i, -w);
    t.emplace_back(i, i, w);
    t.emplace_back(j, j, w);
  }
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  return L;
}

std::vector<std::tuple<int, int, double>> chain(int first, int count, double w) {
  std::vector<std::tuple<int, int, double>> e;
  for (int i = first; i + 1 < first + count; ++i) e.emplace_back(i, i + 1, w);
  return e;
}

// An n by n grid with random positive weights (a mesh-like graph with diagonals).
std::vector<std::tuple<int, int, double>> random_grid(int n, int offset, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> w(0.05, 1.0);
  std::vector<std::tuple<int, int, double>> e;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int v = offset + y * n + x;
      if (x + 1 < n) e.emplace_back(v, v + 1, w(rng));
      if (y + 1 < n) e.emplace_back(v, v + n, w(rng));
      if (x + 1 < n && y + 1 < n) e.emplace_back(v, v + n + 1, w(rng));
    }
  return e;
}

TEST(HarmonicSolver, ChainFieldIsLinearAndResistanceIsSeriesSum) {
  const int n = 11;
  auto L = graph_laplacian(n, chain(0, n, 2.0));
  HarmonicSolver solver(L);
  EXPECT_NEAR(solver.effective_resistance(0, n - 1), (n - 1) / 2.0, 1e-12);
  EXPECT_NEAR(solver.effective_resistance(3, 5), 1.0, 1e-12);
  Eigen::VectorXd F = solver.averaged_field({{n - 1, 0, 1.0}});
  for (int i = 0; i < n; ++i) EXPECT_NEAR(F[i], i / double(n - 1), 1e-12);
}

TEST(HarmonicSolver, ParallelResistorsAndTriangle) {
  // A triangle with unit weights: R between two corners = 1 || 2 = 2/3.
  auto L = graph_laplacian(3, {{0, 1, 1.0}, {1, 2, 1.0}, {0, 2, 1.0}});
  HarmonicSolver solver(L);
  EXPECT_NEAR(solver.effective_resistance(0, 1), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(solver.effective_resistance(2, 1), 2.0 / 3.0, 1e-12);
  EXPECT_EQ(solver.effective_resistance(1, 1), 0.0);
}

// Up to `count` pairs of random distinct vertices below vertex_count, mu in [0.1, 10).
std::vector<VertexPair> random_pairs(int vertex_count, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> vertex(0, vertex_count - 1);
  std::uniform_real_distribution<double> mu(0.1, 10.0);
  std::vector<VertexPair> pairs;
  for (int i = 0; i < count; ++i) {
    const int f = vertex(rng), b = vertex(rng);
    if (f != b) pairs.push_back({f, b, mu(rng)});
  }
  return pairs;
}

TEST(HarmonicSolver, FastFieldEqualsPerPairDirichletField) {
  const int n = 30;
  auto L = graph_laplacian(n * n, random_grid(n, 0, 7));
  HarmonicSolver solver(L);
  std::vector<VertexPair> pairs = random_pairs(n * n, 25, 3);
  pairs.push_back({0, 17, 1.0});  // the grounded vertex as a foreground
  pairs.push_back({40, 0, 2.0});  // and as a background
  Eigen::VectorXd fast = solver.averaged_field(pairs);
  Eigen::VectorXd slow = per_pair_field(L, pairs);
  EXPECT_LT((fast - slow).lpNorm<Eigen::Infinity>(), 1e-10);
}

// A larger grid: CHOLMOD factors it supernodally, then converts; long elimination-tree paths
// with many shared columns, and pairs near the root.
TEST(HarmonicSolver, LargerGridGivesThePerPairField) {
  const int n = 120;
  auto L = graph_laplacian(n * n, random_grid(n, 0, 11));
  HarmonicSolver solver(L);
  EXPECT_GT(solver.factor_nonzeros(), 10u * n * n);  // fill: the paths share dense columns
  EXPECT_GE(solver.factor_bytes(), solver.factor_nonzeros() * (sizeof(double) + sizeof(int)));
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> vertex(0, n * n - 1);
  std::vector<VertexPair> pairs;
  for (int i = 0; i < 6; ++i) pairs.push_back({vertex(rng), vertex(rng), 1.0 + i});
  pairs.push_back({n * n - 1, n * n - 2, 1.0});  // neighbours near the root of the tree
  const Eigen::VectorXd fast = solver.averaged_field(pairs);
  const Eigen::VectorXd slow = per_pair_field(L, pairs);
  EXPECT_LT((fast - slow).lpNorm<Eigen::Infinity>(), 1e-10);
  // R = 1 / (u^T L u) for the field u with u(T_f) = 1, u(T_b) = 0.
  const VertexPair& p = pairs.front();
  const Eigen::VectorXd u = per_pair_field(L, {p});
  EXPECT_NEAR(solver.effective_resistance(p.foreground, p.background), 1.0 / u.dot(L * u), 1e-9);
}

TEST(HarmonicSolver, SeveralComponentsAreGroundedOnceEach) {
  // Two grids and an isolated vertex.
  const int n = 12;
  auto edges = random_grid(n, 0, 1);
  auto second = random_grid(n, n * n, 2);
  edges.insert(edges.end(), second.begin(), second.end());
  const int total = 2 * n * n + 1;
  auto L = graph_laplacian(total, edges);
  HarmonicSolver solver(L);
  EXPECT_EQ(solver.component_count(), 3);
  EXPECT_NE(solver.component_of(0), solver.component_of(n * n));
  // Pairs only on the second component: the first stays 0.
  std::vector<VertexPair> pairs = {{n * n + 3, n * n + 100, 1.0}, {n * n + 50, n * n + 7, 0.5}};
  Eigen::VectorXd fast = solver.averaged_field(pairs);
  Eigen::VectorXd slow = per_pair_field(L, pairs);
  EXPECT_LT((fast - slow).lpNorm<Eigen::Infinity>(), 1e-10);
  for (int v = 0; v < n * n; ++v) EXPECT_EQ(fast[v], 0.0);
  EXPECT_EQ(fast[total - 1], 0.0);
  // Pairs on both components.
  pairs.push_back({5, 90, 3.0});
  fast = solver.averaged_field(pairs);
  slow = per_pair_field(L, pairs);
  EXPECT_LT((fast - slow).lpNorm<Eigen::Infinity>(), 1e-10);
  // A pair across components is refused.
  EXPECT_THROW(solver.averaged_field({{1, n * n + 1, 1.0}}), Error);
}

// Big enough that the backward half of the solve runs sibling subtrees in parallel (from
// 20,000 factor columns): two large grids, a small one and isolated vertices, so that the
// forest has large and small trees side by side; pairs on all but one of them.
TEST(HarmonicSolver, ParallelBackwardSolveGivesThePerPairField) {
  const int a = 160, b = 150, c = 20;
  auto edges = random_grid(a, 0, 21);
  const auto second = random_grid(b, a * a, 22), third = random_grid(c, a * a + b * b, 23);
  edges.insert(edges.end(), second.begin(), second.end());
  edges.insert(edges.end(), third.begin(), third.end());
  const int total = a * a + b * b + c * c + 3;
  auto L = graph_laplacian(total, edges);
  HarmonicSolver solver(L);
  EXPECT_EQ(solver.component_count(), 6);
  std::mt19937 rng(9);
  std::vector<VertexPair> pairs;
  auto add_pairs = [&](int first, int count, int how_many) {
    std::uniform_int_distribution<int> vertex(first, first + count - 1);
    for (int i = 0; i < how_many; ++i) pairs.push_back({vertex(rng), vertex(rng), 1.0 + i});
  };
  add_pairs(0, a * a, 5);
  add_pairs(a * a, b * b, 4);
  add_pairs(a * a + b * b, c * c, 2);
  const Eigen::VectorXd fast = solver.averaged_field(pairs);
  const Eigen::VectorXd slow = per_pair_field(L, pairs);
  EXPECT_LT((fast - slow).lpNorm<Eigen::Infinity>(), 1e-9);
  for (int v = a * a + b * b + c * c; v < total; ++v) EXPECT_EQ(fast[v], 0.0);
  // The same field again: the reused workspace gives the same numbers.
  EXPECT_EQ((solver.averaged_field(pairs) - fast).lpNorm<Eigen::Infinity>(), 0.0);
}

// A comb: a path of 60,000 vertices with a tail of 6 hanging from every 40th. Its
// elimination tree has long chains whose nodes have one large child and small siblings
// (the backward solve walks down the large child and hands the tails off, without
// recursing at every tooth).
TEST(HarmonicSolver, CombTreeGivesThePerPairField) {
  const int spine = 60000, every = 40, tail = 6;
  std::vector<std::tuple<int, int, double>> edges = chain(0, spine, 1.0);
  int next = spine;
  for (int v = 0; v < spine; v += every) {
    edges.emplace_back(v, next, 0.5);
    const auto t = chain(next, tail, 2.0);
    edges.insert(edges.end(), t.begin(), t.end());
    next += tail;
  }
  auto L = graph_laplacian(next, edges);
  HarmonicSolver solver(L);
  EXPECT_EQ(solver.component_count(), 1);
  const std::vector<VertexPair> pairs = {{10, 59990, 1.0}, {spine + 5, 30000, 2.0}, {next - 1, 12345, 0.5}};
  const Eigen::VectorXd fast = solver.averaged_field(pairs);
  const Eigen::VectorXd slow = per_pair_field(L, pairs);
  EXPECT_LT((fast - slow).lpNorm<Eigen::Infinity>(), 1e-9);
}

// The field at a few vertices from the forward solves alone equals the whole field there:
// on a grid, on two components (one without pairs: 0 there), at a grounded vertex, at a
// pair's own vertices and at a vertex asked twice.
TEST(HarmonicSolver, TheFieldAtAFewVerticesIsTheWholeFieldThere) {
  const int n = 40;
  auto edges = random_grid(n, 0, 31);
  const auto second = random_grid(n, n * n, 32);
  edges.insert(edges.end(), second.begin(), second.end());
  auto L = graph_laplacian(2 * n * n, edges);
  HarmonicSolver solver(L);
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> vertex(0, n * n - 1);
  std::vector<VertexPair> pairs;
  for (int i = 0; i < 8; ++i) pairs.push_back({vertex(rng), vertex(rng), 0.5 + i});
  std::vector<int> asked = {0, pairs[0].foreground, pairs[3].background, n * n + 5, n * n, 77, 77};
  for (int i = 0; i < 20; ++i) asked.push_back(vertex(rng));
  const Eigen::VectorXd whole = solver.averaged_field(pairs);
  const std::vector<double> some = solver.averaged_field_at(pairs, asked);
  ASSERT_EQ(some.size(), asked.size());
  for (std::size_t q = 0; q < asked.size(); ++q) EXPECT_NEAR(some[q], whole[asked[q]], 1e-10) << asked[q];
  EXPECT_EQ(some[3], 0.0);  // the component without pairs
  EXPECT_TRUE(solver.averaged_field_at({}, asked) == std::vector<double>(asked.size(), 0.0));
  // The whole field afterwards is unchanged by the workspace this used.
  EXPECT_EQ((solver.averaged_field(pairs) - whole).lpNorm<Eigen::Infinity>(), 0.0);
}

TEST(HarmonicSolver, NoPairsGiveZeroField) {
  auto L = graph_laplacian(5, chain(0, 5, 1.0));
  HarmonicSolver solver(L);
  EXPECT_EQ(solver.averaged_field({}).norm(), 0.0);
  EXPECT_EQ(solver.averaged_field({{2, 2, 1.0}}).norm(), 0.0);
}

TEST(DirichletField, NaiveFieldHonoursAllConstraints) {
  const int n = 9;
  auto L = graph_laplacian(n, chain(0, n, 1.0));
  // Foreground at 8 and 7, background at 0; vertex 4 both (left free).
  Eigen::VectorXd u = naive_field(L, {{8, 0, 1.0}, {7, 4, 1.0}, {4, 0, 1.0}});
  EXPECT_DOUBLE_EQ(u[8], 1.0);
  EXPECT_DOUBLE_EQ(u[7], 1.0);
  EXPECT_DOUBLE_EQ(u[0], 0.0);
  EXPECT_NEAR(u[4], 4.0 / 7.0, 1e-12);  // linear between 0 (at 0) and 1 (at 7)
}

// The Dirichlet field from the shared factor equals the one from a fresh factorization:
// two grid components (the first with its grounded vertex 0 fixed, the second with its
// grounded vertex free and a vertex listed twice) and a third without fixed vertices.
TEST(HarmonicSolver, TheDirichletFieldFromTheFactorIsTheFactoredOne) {
  const int a = 30, b = 12, c = 5;
  auto edges = random_grid(a, 0, 41);
  for (const auto& g : {random_grid(b, a * a, 42), random_grid(c, a * a + b * b, 43)})
    edges.insert(edges.end(), g.begin(), g.end());
  const int total = a * a + b * b + c * c;
  auto L = graph_laplacian(total, edges);
  HarmonicSolver solver(L);
  ASSERT_EQ(solver.component_count(), 3);
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> in_first(1, a * a - 1), in_second(a * a + 1, a * a + b * b - 1);
  std::uniform_real_distribution<double> value(0.0, 1.0);
  std::vector<int> fixed = {0};
  std::vector<double> values = {0.3};
  for (int i = 0; i < 40; ++i) fixed.push_back(in_first(rng)), values.push_back(value(rng));
  for (int i = 0; i < 6; ++i) fixed.push_back(in_second(rng)), values.push_back(value(rng));
  fixed.push_back(fixed.back()), values.push_back(0.9);  // listed twice: the last value counts
  std::vector<int> unique_fixed;
  std::vector<double> unique_values;
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    const auto it = std::find(unique_fixed.begin(), unique_fixed.end(), fixed[i]);
    if (it == unique_fixed.end())
      unique_fixed.push_back(fixed[i]), unique_values.push_back(values[i]);
    else
      unique_values[it - unique_fixed.begin()] = values[i];
  }
  const Eigen::VectorXd fast = solver.dirichlet_field(fixed, values);
  const Eigen::VectorXd slow = dirichlet_field(L, unique_fixed, unique_values);
  EXPECT_LT((fast - slow).lpNorm<Eigen::Infinity>(), 1e-9);
  for (std::size_t i = 0; i < unique_fixed.size(); ++i) EXPECT_NEAR(fast[unique_fixed[i]], unique_values[i], 1e-9);
  for (int v = a * a + b * b; v < total; ++v) EXPECT_EQ(fast[v], 0.0);
  // One fixed vertex makes its component constant; none, the zero field.
  const Eigen::VectorXd one = solver.dirichlet_field({a * a + 3}, {0.7});
  for (int v = a * a; v < a * a + b * b; ++v) EXPECT_NEAR(one[v], 0.7, 1e-12);
  EXPECT_EQ(solver.dirichlet_field({}, {}).norm(), 0.0);
  EXPECT_THROW(solver.dirichlet_field({total}, {1.0}), Error);
  EXPECT_THROW(solver.dirichlet_field({1, 2}, {1.0}), Error);
}

// The naive field from the factor, with a vertex that is both a T_f and a T_b (left free).
TEST(HarmonicSolver, TheNaiveFieldFromTheFactorIsTheFactoredOne) {
  const int n = 25;
  auto L = graph_laplacian(n * n, random_grid(n, 0, 5));
  HarmonicSolver solver(L);
  std::vector<VertexPair> pairs = random_pairs(n * n, 30, 6);
  pairs.push_back({pairs[0].background, pairs[1].foreground, 1.0});
  const Eigen::VectorXd fast = solver.naive_field(pairs);
  EXPECT_LT((fast - naive_field(L, pairs)).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_GE(fast.minCoeff(), -1e-9);  // maximum principle
  EXPECT_LE(fast.maxCoeff(), 1 + 1e-9);
}

// Both fields at once share their solves and equal each made alone: two components, pairs
// on both, the grounded vertices among the pair vertices, a vertex both a T_f and a T_b.
TEST(HarmonicSolver, BothFieldsAtOnceEqualEachMadeAlone) {
  const int a = 25, b = 10;
  auto edges = random_grid(a, 0, 7);
  const auto second = random_grid(b, a * a, 8);
  edges.insert(edges.end(), second.begin(), second.end());
  auto L = graph_laplacian(a * a + b * b, edges);
  HarmonicSolver solver(L);
  ASSERT_EQ(solver.component_count(), 2);
  std::vector<VertexPair> pairs = random_pairs(a * a, 20, 12);
  pairs.push_back({0, pairs[0].foreground, 0.5});  // vertex 0 is grounded
  pairs.push_back({pairs[1].background, pairs[2].foreground, 1.0});
  pairs.push_back({a * a, a * a + b * b - 1, 2.0});
  pairs.push_back({a * a + 7, a * a + 33, 0.3});
  Eigen::VectorXd averaged, naive;
  solver.averaged_and_naive_field(pairs, averaged, naive);
  ASSERT_EQ(naive.size(), a * a + b * b);
  EXPECT_LT((averaged - solver.averaged_field(pairs)).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LT((naive - solver.naive_field(pairs)).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT((naive - naive_field(L, pairs)).lpNorm<Eigen::Infinity>(), 1e-9);
  // Pairs of one vertex only: no constraint at all, both fields 0.
  solver.averaged_and_naive_field({{5, 5, 1.0}}, averaged, naive);
  EXPECT_EQ(averaged.norm(), 0.0);
  EXPECT_EQ(naive.norm(), 0.0);
}

TEST(DirichletField, ValuesBetweenTheirBounds) {
  const int n = 20;
  auto L = graph_laplacian(n * n, random_grid(n, 0, 11));
  Eigen::VectorXd u = dirichlet_field(L, {0, n * n - 1, 37}, {0.0, 1.0, 0.25});
  EXPECT_GE(u.minCoeff(), -1e-12);  // maximum principle
  EXPECT_LE(u.maxCoeff(), 1.0 + 1e-12);
  // L u = 0 at free vertices.
  Eigen::VectorXd r = L * u;
  for (int v = 1; v < n * n - 1; ++v)
    if (v != 37) EXPECT_NEAR(r[v], 0.0, 1e-10);
}

}  // namespace
}  // namespace icutter
