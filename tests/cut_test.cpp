#include "icutter/cut.h"

#include <gtest/gtest.h>

#include <cmath>

#include "icutter/isoline.h"
#include "icutter/shapes.h"
#include "icutter/split.h"

namespace icutter {
namespace {

// A unit sphere with the field z (height): the isoline at value c is the circle
// z = c of radius sqrt(1 - c^2).
struct SphereField {
  Mesh mesh = icosphere(1.0, 4);
  EdgeTopology topology = edge_topology(mesh);
  Eigen::VectorXd field = mesh.V.col(2);
  std::vector<char> all = std::vector<char>(mesh.face_count(), 1);
};

TEST(Isolines, CircleOfKnownRadiusOnASphere) {
  SphereField s;
  for (double c : {-0.5, 0.0, 0.3, 0.8}) {
    auto regions = superlevel_regions(s.mesh, s.topology, s.field, c, s.all);
    ASSERT_EQ(regions.size(), 1u) << c;
    ASSERT_EQ(regions[0].boundary.size(), 1u);
    const Polyline& loop = regions[0].boundary[0];
    EXPECT_TRUE(loop.closed);
    for (const EdgePoint& p : loop.points) {
      EXPECT_NEAR(p.position.z(), c, 1e-12);  // exactly on the level: z is linear on edges
      EXPECT_GE(p.t, 0.0);
      EXPECT_LE(p.t, 1.0);
    }
    const double r = std::sqrt(1 - c * c);
    EXPECT_NEAR(loop.length(), 2 * M_PI * r, 0.02 * 2 * M_PI * r);
  }
}

TEST(Isolines, TwoCapsAreTwoRegions) {
  SphereField s;
  Eigen::VectorXd f = s.field.cwiseAbs();  // |z| >= 0.5: a north and a south cap
  auto regions = superlevel_regions(s.mesh, s.topology, f, 0.5, s.all);
  ASSERT_EQ(regions.size(), 2u);
  for (const auto& r : regions) EXPECT_EQ(r.boundary.size(), 1u);
}

TEST(Isolines, MaskRestrictsTheRegion) {
  SphereField s;
  std::vector<char> north(s.mesh.face_count(), 0);
  for (int f = 0; f < s.mesh.face_count(); ++f) north[f] = s.mesh.V(s.mesh.F(f, 0), 2) > 0;
  auto regions = superlevel_regions(s.mesh, s.topology, -s.field, 0.5, north);  // z <= -0.5: outside the mask
  EXPECT_TRUE(regions.empty());
}

TEST(Isolines, SamplesInterpolateAlongEdges) {
  SphereField s;
  auto regions = superlevel_regions(s.mesh, s.topology, s.field, 0.2, s.all);
  Eigen::VectorXd x = s.mesh.V.col(0);
  // x on the circle z = 0.2 averages to about 0; z samples are exactly 0.2.
  auto zs = sample_along(regions[0].boundary, s.field, 0.05);
  EXPECT_GT(zs.size(), 50u);
  for (double z : zs) EXPECT_NEAR(z, 0.2, 1e-12);
  auto xs = sample_along(regions[0].boundary, x, 0.05);
  double mean = 0;
  for (double v : xs) mean += v / xs.size();
  EXPECT_NEAR(mean, 0.0, 0.02);
}

TEST(Candidates, CentrednessAndConcavenessFollowTheFormulas) {
  SphereField s;
  MeshGeometry g = compute_geometry(s.mesh);
  Eigen::VectorXd f = (s.field.array() + 1) / 2;  // 0..1
  // Pairs from the north pole's vertices to the south pole's.
  std::vector<VertexPair> pairs;
  int south = 0;
  for (int v = 0; v < s.mesh.vertex_count(); ++v) south = s.mesh.V(v, 2) < s.mesh.V(south, 2) ? v : south;
  for (int v = 0; v < s.mesh.vertex_count(); ++v)
    if (s.mesh.V(v, 2) > 0.99) pairs.push_back({v, south, 1.0});
  auto candidates = isoline_candidates(s.mesh, g, f, s.all, pairs);
  ASSERT_EQ(candidates.size(), 15u);
  for (const auto& c : candidates) {
    EXPECT_TRUE(c.valid);
    EXPECT_NEAR(c.value, c.index / 16.0, 1e-15);
    EXPECT_NEAR(c.centerness, std::exp(-(c.index - 7.5) * (c.index - 7.5) / (2 * 7.5 * 7.5)), 1e-15);
    EXPECT_LE(c.mean_curvature, 0.0);
  }
  // A sphere has no concave point: every gamma_i is 0, so Gamma_i = 1 and the centre wins.
  for (const auto& c : candidates) EXPECT_DOUBLE_EQ(c.concaveness, 1.0);
  const int chosen = choose_isoline(candidates);
  EXPECT_TRUE(chosen == 7 || chosen == 8);
}

TEST(Split, PiecesCoverTheAreaAndShareCutVertices) {
  SphereField s;
  SplitMesh split(s.mesh);
  std::vector<char> region(s.mesh.face_count(), 1);
  split.split(s.field, 0.25, 0, s.all, region, 1, 0);
  auto areas = split.label_areas();
  ASSERT_EQ(areas.size(), 2u);
  const double total = face_areas(s.mesh).sum();
  EXPECT_NEAR(areas[0] + areas[1], total, 1e-9 * total);
  // The cap z >= 0.25 of a unit sphere has area 2 pi (1 - 0.25), less polyhedral error.
  EXPECT_NEAR(areas[1], 2 * M_PI * 0.75, 0.02 * 2 * M_PI * 0.75);
  RowMatrixX3d V0, V1;
  RowMatrixX3i F0, F1;
  split.part(0, false, V0, F0);
  split.part(1, false, V1, F1);
  // Every vertex of the cap's boundary is on z = 0.25 exactly and appears in both parts.
  for (int v = 0; v < V1.rows(); ++v) EXPECT_GE(V1(v, 2), 0.25 - 1e-12);
  for (int v = 0; v < V0.rows(); ++v) EXPECT_LE(V0(v, 2), 0.25 + 1e-12);
  // Capped, each part is closed: every edge has two faces (Euler characteristic 2).
  split.part(1, true, V1, F1);
  Mesh capped;
  capped.V = V1;
  capped.F = F1;
  EdgeTopology t = edge_topology(capped);
  EXPECT_EQ(V1.rows() - t.edges.rows() + F1.rows(), 2);
  EXPECT_EQ(2 * t.edges.rows(), 3 * F1.rows());
}

}  // namespace
}  // namespace icutter
