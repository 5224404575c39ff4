// Differential geometry (icutter/geometry.h): topology, normals, curvatures, concavity.
// Property tests over meshes whose geometry is known; tolerances are stated per test.
#include "icutter/geometry.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "icutter/shapes.h"
#include "support/test_support.h"

namespace icutter {
namespace {

constexpr double kPi = std::numbers::pi;

Mesh flipped(Mesh mesh) {
  mesh.F.col(1).swap(mesh.F.col(2));
  return mesh;
}

// Minimal OBJ reader for the data test (v and f lines; polygons as fans; 1-based or negative).
bool read_obj(const std::filesystem::path& path, Mesh& mesh) {
  std::ifstream in(path);
  if (!in) return false;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      Eigen::Vector3d p;
      s >> p.x() >> p.y() >> p.z();
      vertices.push_back(p);
    } else if (tag == "f") {
      std::vector<int> polygon;
      std::string token;
      while (s >> token) {
        const int index = std::stoi(token.substr(0, token.find('/')));
        polygon.push_back(index > 0 ? index - 1 : static_cast<int>(vertices.size()) + index);
      }
      for (size_t k = 2; k < polygon.size(); ++k) faces.emplace_back(polygon[0], polygon[k - 1], polygon[k]);
    }
  }
  mesh.V.resize(vertices.size(), 3);
  for (size_t i = 0; i < vertices.size(); ++i) mesh.V.row(i) = vertices[i];
  mesh.F.resize(faces.size(), 3);
  for (size_t i = 0; i < faces.size(); ++i) mesh.F.row(i) = faces[i];
  return !faces.empty();
}

bool all_finite(const MeshGeometry& g) {
  return g.normals.allFinite() && g.curvatures.kmin.allFinite() && g.curvatures.kmax.allFinite();
}

// ---------------------------------------------------------------- topology

TEST(Components, TwoSpheresInOrderOfFirstVertex) {
  const Mesh a = icosphere(1.0, 2);
  Mesh b = icosphere(0.5, 1);
  b.V.rowwise() += Eigen::RowVector3d(5, 0, 0);
  const Mesh both = merge_meshes(a, b);
  const Components c = connected_components(both);
  ASSERT_EQ(c.count, 2);
  for (int v = 0; v < both.vertex_count(); ++v) ASSERT_EQ(c.of_vertex[v], v < a.vertex_count() ? 0 : 1);
  for (int f = 0; f < both.face_count(); ++f) ASSERT_EQ(c.of_face[f], f < a.face_count() ? 0 : 1);

  // Interleave: the small sphere's faces first, but ids still follow the first vertex.
  const Mesh swapped = merge_meshes(b, a);
  const Components d = connected_components(swapped);
  ASSERT_EQ(d.count, 2);
  EXPECT_EQ(d.of_vertex[0], 0);
  EXPECT_EQ(d.of_vertex[swapped.vertex_count() - 1], 1);
}

TEST(Components, SharedVertexJoinsAndIsolatedVertexIsItsOwn) {
  Mesh mesh;
  mesh.V.resize(6, 3);
  mesh.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0, 9, 9, 9;
  mesh.F.resize(2, 3);
  mesh.F << 3, 4, 0, 0, 1, 2;  // a bow tie through vertex 0; vertex 5 unused
  const Components c = connected_components(mesh);
  EXPECT_EQ(c.count, 2);
  EXPECT_EQ(c.of_vertex, (std::vector<int>{0, 0, 0, 0, 0, 1}));
}

TEST(EdgeTopology, ClosedMeshesHaveThreeHalvesFEdgesAndFaceEdgesMatch) {
  for (const Mesh& mesh : {icosphere(2.0, 3), cylinder(1, 2, 16, 5, true), torus(2, 0.5, 24, 12)}) {
    const EdgeTopology t = edge_topology(mesh);
    ASSERT_EQ(2 * t.edges.rows(), 3 * static_cast<Eigen::Index>(mesh.face_count()));
    for (Eigen::Index e = 0; e < t.edges.rows(); ++e) {
      ASSERT_LT(t.edges(e, 0), t.edges(e, 1));
      if (e > 0) {
        const bool increasing = t.edges(e - 1, 0) < t.edges(e, 0) ||
                                (t.edges(e - 1, 0) == t.edges(e, 0) && t.edges(e - 1, 1) < t.edges(e, 1));
        ASSERT_TRUE(increasing) << "edge " << e;
      }
    }
    for (int f = 0; f < mesh.face_count(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int e = t.face_edges(f, k);
        const int a = std::min(mesh.F(f, k), mesh.F(f, (k + 1) % 3)),
                  b = std::max(mesh.F(f, k), mesh.F(f, (k + 1) % 3));
        ASSERT_EQ(t.edges(e, 0), a);
        ASSERT_EQ(t.edges(e, 1), b);
        // The edge lists the face among its faces; closed meshes have two per edge.
        const auto begin = t.edge_faces.begin() + t.edge_face_start[e],
                   end = t.edge_faces.begin() + t.edge_face_start[e + 1];
        ASSERT_EQ(end - begin, 2);
        ASSERT_TRUE(std::find(begin, end, f) != end);
        ASSERT_TRUE(std::is_sorted(begin, end));
      }
  }
  // Euler characteristic: sphere 2, torus 0.
  const Mesh sphere = icosphere(1.0, 3), ring = torus(2, 0.5, 24, 12);
  EXPECT_EQ(sphere.vertex_count() - edge_topology(sphere).edges.rows() + sphere.face_count(), 2);
  EXPECT_EQ(ring.vertex_count() - edge_topology(ring).edges.rows() + ring.face_count(), 0);
  // Open grid: 3 (n-1)^2 + 2 (n-1) edges.
  const int n = 9;
  EXPECT_EQ(edge_topology(grid_surface(n, 1.0, nullptr)).edges.rows(), 3 * (n - 1) * (n - 1) + 2 * (n - 1));
}

TEST(EdgeTopology, EdgeFacesAtBoundaryAndNonManifoldEdges) {
  // Three triangles around edge (0, 1) (a non-manifold fan) and one more at the far end.
  Mesh mesh = mesh_from_arrays((RowMatrixX3d(6, 3) << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 2, 0, 0).finished(),
                               (RowMatrixX3i(4, 3) << 0, 1, 2, 1, 0, 3, 0, 1, 4, 1, 5, 2).finished());
  const EdgeTopology t = edge_topology(mesh);
  ASSERT_EQ(static_cast<Eigen::Index>(t.edge_face_start.size()), t.edges.rows() + 1);
  ASSERT_EQ(t.edge_faces.size(), 12u);
  const int e01 = t.face_edges(0, 0);
  EXPECT_EQ(std::vector<int>(t.edge_faces.begin() + t.edge_face_start[e01],
                             t.edge_faces.begin() + t.edge_face_start[e01 + 1]),
            (std::vector<int>{0, 1, 2}));
  const int e12 = t.face_edges(0, 1);  // shared by faces 0 and 3
  EXPECT_EQ(t.edge_face_start[e12 + 1] - t.edge_face_start[e12], 2);
  const int e02 = t.face_edges(0, 2);  // a boundary edge
  EXPECT_EQ(t.edge_face_start[e02 + 1] - t.edge_face_start[e02], 1);
}

TEST(FaceAreas, SumToTheSurfaceArea) {
  EXPECT_NEAR(face_areas(grid_surface(7, 3.0, nullptr)).sum(), 9.0, 1e-12);
  // Icosphere r = 2, s = 5: within 0.2% of 4 pi r^2 (inscribed, from below).
  const double area = face_areas(icosphere(2.0, 5)).sum(), exact = 4 * kPi * 4;
  EXPECT_LT(area, exact);
  EXPECT_NEAR(area / exact, 1.0, 2e-3);
}

// ---------------------------------------------------------------- normals

// Sphere r = 2: normal vs position / r. Angle-weighted normals are first-order accurate
// on an icosphere's irregular stars, so the worst error halves with each subdivision
// (measured: 1.04e-2, 5.2e-3, 2.6e-3, 1.30e-3, 6.5e-4 for s = 2..6). Tolerance on the
// worst vertex: 1.5e-3 * 2^(5 - s), i.e. 1e-3 is met from s = 6 (40,962 vertices); the
// mean is within 1e-3 from s = 4 (measured 7.5e-4, 2.2e-4, 6.0e-5 for s = 4, 5, 6).
TEST(VertexNormals, SphereNormalsArePositionOverRadius) {
  for (int s = 2; s <= 6; ++s) {
    const Mesh mesh = icosphere(2.0, s);
    const RowMatrixX3d n = vertex_normals(mesh, connected_components(mesh).of_vertex);
    double worst = 0, mean = 0;
    for (int v = 0; v < mesh.vertex_count(); ++v) {
      ASSERT_NEAR(n.row(v).norm(), 1.0, 1e-12);
      const double error = (n.row(v) - mesh.V.row(v) / 2.0).norm();
      worst = std::max(worst, error);
      mean += error / mesh.vertex_count();
    }
    std::printf("[ measure ] sphere r=2 s=%d: |n - p/r| max %.2e, mean %.2e\n", s, worst, mean);
    EXPECT_LT(worst, 1.5e-3 * std::pow(2.0, 5 - s)) << "s = " << s;
    if (s >= 4) {
      EXPECT_LT(mean, 1e-3) << "s = " << s;
    }
    if (s >= 6) {
      EXPECT_LT(worst, 1e-3) << "s = " << s;
    }
  }
}

TEST(VertexNormals, InvertedSphereStillPointsOutward) {
  const Mesh mesh = icosphere(2.0, 4);
  const Mesh inverted = flipped(mesh);
  const RowMatrixX3d n = vertex_normals(mesh, connected_components(mesh).of_vertex);
  const RowMatrixX3d m = vertex_normals(inverted, connected_components(inverted).of_vertex);
  // The same normals as the well-oriented sphere (up to rounding), hence outward.
  EXPECT_LT((n - m).cwiseAbs().maxCoeff(), 1e-15);
  for (int v = 0; v < mesh.vertex_count(); ++v) ASSERT_GT(m.row(v).dot(mesh.V.row(v)), 0.99 * 2.0);
}

TEST(VertexNormals, EachComponentIsOrientedOnItsOwn) {
  // One sphere the right way, the other inverted: both outward.
  const Mesh a = icosphere(1.0, 3);
  Mesh b = flipped(icosphere(1.0, 3));
  b.V.rowwise() += Eigen::RowVector3d(4, 0, 0);
  const Mesh both = merge_meshes(a, b);
  const RowMatrixX3d n = vertex_normals(both, connected_components(both).of_vertex);
  for (int v = 0; v < both.vertex_count(); ++v) {
    const Eigen::RowVector3d centre = v < a.vertex_count() ? Eigen::RowVector3d(0, 0, 0) : Eigen::RowVector3d(4, 0, 0);
    ASSERT_LT((n.row(v) - (both.V.row(v) - centre)).norm(), 1e-2) << "vertex " << v;
  }
}

TEST(VertexNormals, OpenHeightFieldKeepsItsOrientation) {
  // A bowl z = x^2 + y^2 has negative signed volume about its centroid; being open, it
  // keeps the +z normals its faces give it.
  const Mesh bowl = grid_surface(21, 2.0, [](double x, double y) { return x * x + y * y; });
  const RowMatrixX3d n = vertex_normals(bowl, connected_components(bowl).of_vertex);
  for (int v = 0; v < bowl.vertex_count(); ++v) ASSERT_GT(n(v, 2), 0);
  const Mesh cap = grid_surface(21, 2.0, [](double x, double y) { return -(x * x + y * y); });
  const RowMatrixX3d m = vertex_normals(cap, connected_components(cap).of_vertex);
  for (int v = 0; v < cap.vertex_count(); ++v) ASSERT_GT(m(v, 2), 0);
}

// ---------------------------------------------------------------- curvature

struct Range {
  double min = INFINITY, max = -INFINITY;
  void add(double x) { min = std::min(min, x), max = std::max(max, x); }
};

// Sphere r = 2: kmin = kmax = +0.5. Tolerance on the relative error max |k - 0.5| / 0.5:
// 3% at s = 5 (the stated requirement), and looser on coarse ones, measured.
TEST(PrincipalCurvatures, SphereIsPositiveOneOverRadius) {
  const double tolerance[] = {0, 0, 0.15, 0.08, 0.04, 0.03};
  for (int s = 2; s <= 5; ++s) {
    const Mesh mesh = icosphere(2.0, s);
    const MeshGeometry g = compute_geometry(mesh);
    double worst = 0;
    for (int v = 0; v < mesh.vertex_count(); ++v) {
      ASSERT_LE(g.curvatures.kmin[v], g.curvatures.kmax[v]);
      worst = std::max({worst, std::abs(g.curvatures.kmin[v] - 0.5) / 0.5, std::abs(g.curvatures.kmax[v] - 0.5) / 0.5});
    }
    std::printf("[ measure ] sphere r=2 s=%d (%d v): max relative curvature error %.3f%%\n", s, mesh.vertex_count(),
                100 * worst);
    EXPECT_LT(worst, tolerance[s]) << "s = " << s;
    EXPECT_TRUE(std::none_of(g.concave.begin(), g.concave.end(), [](char c) { return c; }));
  }
}

TEST(PrincipalCurvatures, InvertedSphereIsStillConvex) {
  const Mesh mesh = flipped(icosphere(2.0, 5));
  const MeshGeometry g = compute_geometry(mesh);
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    ASSERT_NEAR(g.curvatures.kmin[v], 0.5, 0.03 * 0.5);
    ASSERT_NEAR(g.curvatures.kmax[v], 0.5, 0.03 * 0.5);
  }
}

// Cylinder radius 1: kmax = 1, kmin = 0 on the interior rings (2 rings from each end
// skipped), within 5% (|kmax - 1| < 0.05, |kmin| < 0.05), capped or not.
TEST(PrincipalCurvatures, CylinderInteriorRings) {
  const int around = 64, along = 25;
  for (bool capped : {false, true}) {
    const Mesh mesh = cylinder(1.0, 4.0, around, along, capped);
    // kmin is 0 there up to rounding, so only the mean-curvature rule says "not concave".
    const MeshGeometry g = compute_geometry(mesh, ConcavityRule::MeanCurvature);
    Range kmin, kmax;
    for (int k = 2; k < along - 2; ++k)
      for (int i = 0; i < around; ++i) {
        const int v = k * around + i;
        kmin.add(g.curvatures.kmin[v]);
        kmax.add(g.curvatures.kmax[v]);
        ASSERT_NEAR(g.curvatures.kmax[v], 1.0, 0.05);
        ASSERT_NEAR(g.curvatures.kmin[v], 0.0, 0.05);
        ASSERT_FALSE(g.concave[v]);
      }
    std::printf("[ measure ] cylinder r=1 %s: kmax in [%.4f, %.4f], kmin in [%.2e, %.2e]\n", capped ? "capped" : "open",
                kmax.min, kmax.max, kmin.min, kmin.max);
    EXPECT_TRUE(all_finite(g));
  }
}

int nearest_vertex(const Mesh& mesh, const Eigen::RowVector3d& p) {
  int best = 0;
  for (int v = 1; v < mesh.vertex_count(); ++v)
    if ((mesh.V.row(v) - p).squaredNorm() < (mesh.V.row(best) - p).squaredNorm()) best = v;
  return best;
}

// Saddles with principal curvatures -1, +1 at the origin: within 5% there.
TEST(PrincipalCurvatures, SaddlesAtTheOrigin) {
  struct Case {
    const char* name;
    std::function<double(double, double)> height;
  };
  const Case cases[] = {{"z = (x^2 - y^2) / 2", [](double x, double y) { return 0.5 * (x * x - y * y); }},
                        {"z = x y", [](double x, double y) { return x * y; }}};
  for (const Case& c : cases) {
    const Mesh mesh = grid_surface(41, 1.0, c.height);
    const MeshGeometry g = compute_geometry(mesh);
    const int o = nearest_vertex(mesh, Eigen::RowVector3d(0, 0, 0));
    ASSERT_LT(mesh.V.row(o).norm(), 1e-12);
    EXPECT_LT((g.normals.row(o) - Eigen::RowVector3d(0, 0, 1)).norm(), 1e-9);
    std::printf("[ measure ] saddle %s (41x41 over [-0.5, 0.5]^2): kmin %.4f kmax %.4f at the origin\n", c.name,
                g.curvatures.kmin[o], g.curvatures.kmax[o]);
    EXPECT_NEAR(g.curvatures.kmin[o], -1.0, 0.05) << c.name;
    EXPECT_NEAR(g.curvatures.kmax[o], 1.0, 0.05) << c.name;
    EXPECT_TRUE(all_finite(g));
  }
}

// Torus, outward normals: around the tube k = 1/r; along the ring k = cos v / (R + r cos v).
// R = 2, r = 0.5: inner equator kmin = -1/1.5, kmax = 2, H = +0.667 > 0: concave under
// MinCurvature only. R = 1, r = 0.6: inner equator kmin = -2.5, kmax = 1.667, H = -0.417 < 0:
// concave under both rules. The outer equator is convex under both. Curvatures within 5%.
TEST(Concavity, TorusInnerEquator) {
  struct Case {
    double R, r;
    bool inner_concave_by_mean;
  };
  for (const Case c : {Case{2.0, 0.5, false}, Case{1.0, 0.6, true}}) {
    const int nu = 256, nv = 64;
    const Mesh mesh = torus(c.R, c.r, nu, nv);
    const MeshGeometry g = compute_geometry(mesh, ConcavityRule::MeanCurvature);
    const MeshGeometry h = compute_geometry(mesh, ConcavityRule::MinCurvature);
    const double inner_kmin = -1.0 / (c.R - c.r), outer_kmin = 1.0 / (c.R + c.r), tube = 1.0 / c.r;
    Range inner_min, inner_max;
    double worst = 0;
    for (int i = 0; i < nu; ++i) {
      const int inner = i * nv + nv / 2, outer = i * nv;
      inner_min.add(g.curvatures.kmin[inner]);
      inner_max.add(g.curvatures.kmax[inner]);
      worst = std::max(
          {worst, std::abs(g.curvatures.kmin[inner] / inner_kmin - 1), std::abs(g.curvatures.kmax[inner] / tube - 1),
           std::abs(g.curvatures.kmin[outer] / outer_kmin - 1), std::abs(g.curvatures.kmax[outer] / tube - 1)});
      EXPECT_NEAR(g.curvatures.kmin[inner], inner_kmin, 0.05 * std::abs(inner_kmin));
      EXPECT_NEAR(g.curvatures.kmax[inner], tube, 0.05 * tube);
      EXPECT_NEAR(g.curvatures.kmin[outer], outer_kmin, 0.05 * outer_kmin);
      EXPECT_NEAR(g.curvatures.kmax[outer], tube, 0.05 * tube);
      EXPECT_EQ(static_cast<bool>(g.concave[inner]), c.inner_concave_by_mean);
      EXPECT_TRUE(h.concave[inner]);
      EXPECT_FALSE(g.concave[outer]);
      EXPECT_FALSE(h.concave[outer]);
    }
    std::printf(
        "[ measure ] torus R=%.1f r=%.1f: inner kmin in [%.4f, %.4f] (exact %.4f), kmax in [%.4f, %.4f] "
        "(exact %.4f); max relative error on both equators %.2f%%\n",
        c.R, c.r, inner_min.min, inner_min.max, inner_kmin, inner_max.min, inner_max.max, tube, 100 * worst);
  }
}

TEST(Concavity, RulesOnGivenCurvatures) {
  PrincipalCurvatures k;
  k.kmin = Eigen::Vector4d(-2, -1, 0.5, -0.1);
  k.kmax = Eigen::Vector4d(1, 1, 1, 0.0);
  EXPECT_EQ(concave_vertices(k, ConcavityRule::MeanCurvature), (std::vector<char>{1, 0, 0, 1}));
  EXPECT_EQ(concave_vertices(k, ConcavityRule::MinCurvature), (std::vector<char>{1, 1, 0, 1}));
  // Median |kmin| (of 2, 1, 0.5, 0.1, the upper median) is 1: concave below -2.
  EXPECT_EQ(concave_vertices(k, ConcavityRule::StrongMinCurvature), (std::vector<char>{0, 0, 0, 0}));
  k.kmin[0] = -2.5;
  EXPECT_EQ(concave_vertices(k, ConcavityRule::StrongMinCurvature), (std::vector<char>{1, 0, 0, 0}));
  EXPECT_EQ(concave_vertices(k), concave_vertices(k, ConcavityRule::StrongMinCurvature));
  EXPECT_TRUE(concave_vertices(PrincipalCurvatures{}).empty());
}

// A gently waved sheet with a sharp valley along x = 0: the strong rule marks the valley
// (and little else), unlike kmin < 0, which marks half of every wave; and it marks the same
// vertices at 1000 times the size.
TEST(Concavity, StrongRuleFindsTheCreaseOnAnyScale) {
  Mesh mesh = grid_surface(80, 2.0, [](double x, double y) {
    return 0.01 * std::sin(4 * x) * std::sin(4 * y) - 0.2 * std::exp(-x * x / 0.005);
  });
  const MeshGeometry g = compute_geometry(mesh);
  const std::vector<char> by_sign = concave_vertices(g.curvatures, ConcavityRule::MinCurvature);
  long strong = 0, sign = 0, valley = 0, valley_strong = 0;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    strong += g.concave[v], sign += by_sign[v];
    if (std::abs(mesh.V(v, 0)) < 0.02 && std::abs(mesh.V(v, 1)) < 0.9) ++valley, valley_strong += g.concave[v];
    if (g.concave[v]) EXPECT_LT(g.curvatures.kmin[v], 0.0);
  }
  EXPECT_GT(valley, 0);
  EXPECT_EQ(valley_strong, valley);
  EXPECT_LT(strong, sign / 2);
  mesh.V *= 1000.0;
  EXPECT_EQ(compute_geometry(mesh).concave, g.concave);
  std::printf(
      "[ measure ] waved sheet with a valley: %ld concave vertices by kmin < -2 median |kmin|, %ld by kmin < 0\n",
      strong, sign);
}

// ---------------------------------------------------------------- robustness, determinism

Mesh noisy_sphere(int s, double amplitude, unsigned seed) {
  Mesh mesh = icosphere(1.0, s);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-amplitude, amplitude);
  for (int v = 0; v < mesh.vertex_count(); ++v) mesh.V.row(v) *= 1.0 + noise(rng);
  return mesh;
}

TEST(Geometry, DeterministicAcrossRunsAndThreadCounts) {
  const Mesh mesh = noisy_sphere(6, 0.02, 7);
  const MeshGeometry a = compute_geometry(mesh);
  const MeshGeometry b = compute_geometry(mesh);
  MeshGeometry c;
  {
    tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    c = compute_geometry(mesh);
  }
  for (const MeshGeometry* other : {&b, static_cast<const MeshGeometry*>(&c)}) {
    EXPECT_TRUE(a.normals == other->normals);  // bitwise
    EXPECT_TRUE(a.curvatures.kmin == other->curvatures.kmin);
    EXPECT_TRUE(a.curvatures.kmax == other->curvatures.kmax);
    EXPECT_EQ(a.concave, other->concave);
    EXPECT_EQ(a.mean_edge_length, other->mean_edge_length);
  }
  // The noise makes some vertices concave.
  EXPECT_GT(std::count(a.concave.begin(), a.concave.end(), 1), 0);
}

TEST(Geometry, ZeroAreaFacesGiveNoNaN) {
  Mesh mesh = icosphere(1.0, 2);
  const int nv = mesh.vertex_count(), nf = mesh.face_count();
  const int a = mesh.F(0, 0), b = mesh.F(0, 1);
  mesh.V.conservativeResize(nv + 3, 3);
  mesh.V.row(nv) = 0.5 * (mesh.V.row(a) + mesh.V.row(b));  // on edge ab: (a, b, m) has zero area
  mesh.V.row(nv + 1) = mesh.V.row(a);                      // a duplicate of a: (a, m, d) too
  mesh.V.row(nv + 2) = Eigen::RowVector3d(7, 7, 7);        // an island made of one zero-area face
  mesh.F.conservativeResize(nf + 4, 3);
  mesh.F.row(nf) << a, b, nv;
  mesh.F.row(nf + 1) << a, nv, nv + 1;
  mesh.F.row(nf + 2) << nv + 2, nv + 2, nv + 2;
  mesh.F.row(nf + 3) << a, a, b;
  const MeshGeometry g = compute_geometry(mesh);
  EXPECT_TRUE(all_finite(g));
  EXPECT_TRUE(g.face_area.allFinite());
  EXPECT_EQ(g.face_area[nf], 0.0);
  for (int v = 0; v < mesh.vertex_count(); ++v) ASSERT_NEAR(g.normals.row(v).norm(), 1.0, 1e-12);
  // Vertices only on degenerate faces take a neighbour's normal, or (0, 0, 1) when alone.
  EXPECT_TRUE(g.normals.row(nv) == g.normals.row(a) || g.normals.row(nv) == g.normals.row(b));
  EXPECT_EQ(g.normals.row(nv + 2), Eigen::RowVector3d(0, 0, 1));
  EXPECT_EQ(g.curvatures.kmin[nv], 0.0);
  EXPECT_EQ(g.curvatures.kmax[nv + 2], 0.0);
  // The rest of the sphere is unaffected: still convex, near 1.
  for (int v = 0; v < nv; ++v) EXPECT_GT(g.curvatures.kmin[v], 0.5);
  EXPECT_TRUE(std::isfinite(g.mean_edge_length));
}

TEST(Geometry, MeanEdgeLengthOfAFlatGrid) {
  // Unit spacing: axis edges 1, diagonals sqrt 2; n = 5: 40 axis edges, 16 diagonals.
  const MeshGeometry g = compute_geometry(grid_surface(5, 4.0, nullptr));
  EXPECT_NEAR(g.mean_edge_length, (40 + 16 * std::sqrt(2.0)) / 56, 1e-14);
  for (int v = 0; v < 25; ++v) {
    EXPECT_EQ(g.curvatures.kmin[v], 0.0);
    EXPECT_EQ(g.curvatures.kmax[v], 0.0);
    EXPECT_FALSE(g.concave[v]);
  }
}

// ---------------------------------------------------------------- real data

TEST(Geometry, FelineFinishesWithFiniteValues) {
  ICUTTER_REQUIRE_DATA(path, "models/feline_49864v.obj");
  Mesh mesh;
  ASSERT_TRUE(read_obj(path, mesh)) << path;
  const auto t0 = std::chrono::steady_clock::now();
  const MeshGeometry g = compute_geometry(mesh);
  const auto t1 = std::chrono::steady_clock::now();
  const RowMatrixX3d normals = vertex_normals(mesh, g.components.of_vertex);
  const auto t2 = std::chrono::steady_clock::now();
  const PrincipalCurvatures k = principal_curvatures(mesh, normals);
  const auto t3 = std::chrono::steady_clock::now();
  EXPECT_TRUE(all_finite(g));
  const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
  const long strong = std::count(g.concave.begin(), g.concave.end(), 1);
  const std::vector<char> by_sign = concave_vertices(k, ConcavityRule::MinCurvature);
  const long concave = std::count(by_sign.begin(), by_sign.end(), 1);
  const std::vector<char> by_mean = concave_vertices(k, ConcavityRule::MeanCurvature);
  const long concave_by_mean = std::count(by_mean.begin(), by_mean.end(), 1);
  std::printf(
      "[ timing ] feline %d v, %d f, %d component(s): compute_geometry %.1f ms (vertex_normals %.1f ms, "
      "principal_curvatures %.1f ms); %.1f%% concave (kmin < -2 median |kmin|, the default), %.1f%% (kmin < 0), "
      "%.1f%% (H < 0)\n",
      mesh.vertex_count(), mesh.face_count(), g.components.count, ms(t1 - t0), ms(t2 - t1), ms(t3 - t2),
      100.0 * strong / mesh.vertex_count(), 100.0 * concave / mesh.vertex_count(),
      100.0 * concave_by_mean / mesh.vertex_count());
  EXPECT_EQ(mesh.vertex_count(), 49864);
  // Every H < 0 vertex has kmin < 0, and so has every strongly concave one; a closed surface
  // is mostly convex by mean curvature.
  EXPECT_GT(concave_by_mean, 0);
  EXPECT_LT(concave_by_mean, mesh.vertex_count() / 2);
  EXPECT_GT(strong, 0);
  EXPECT_LT(strong, concave);
  EXPECT_GE(concave, concave_by_mean);
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    if (by_mean[v]) ASSERT_TRUE(by_sign[v]) << v;
    if (g.concave[v]) ASSERT_TRUE(by_sign[v]) << v;
  }
}

}  // namespace
}  // namespace icutter
