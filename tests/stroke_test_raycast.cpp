// RayCaster: first hits on generated meshes (cube, sphere, two components), threads.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include "icutter/raycast.h"
#include "icutter/shapes.h"
#include "icutter/status.h"

namespace icutter {
namespace detail {
void provoke_embree_error_for_testing();  // src/stroke/raycast.cpp
}  // namespace detail

namespace {

void finish(Mesh& mesh) {
  mesh = mesh_from_arrays(std::move(mesh.V), std::move(mesh.F));
}

// The cube [lo, hi]^3, two triangles per side, counter-clockwise seen from outside.
// Vertex i has coordinate bits (x = i & 1, y = i & 2, z = i & 4).
Mesh cube(const Eigen::Vector3d& lo = Eigen::Vector3d::Zero(), const Eigen::Vector3d& hi = Eigen::Vector3d::Ones()) {
  Mesh mesh;
  mesh.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    mesh.V.row(i) << (i & 1 ? hi.x() : lo.x()), (i & 2 ? hi.y() : lo.y()), (i & 4 ? hi.z() : lo.z());
  }
  mesh.F.resize(12, 3);
  mesh.F << 0, 2, 3, 0, 3, 1,  // z = lo (normal -z)
      4, 5, 7, 4, 7, 6,        // z = hi (+z)
      0, 1, 5, 0, 5, 4,        // y = lo (-y)
      2, 6, 7, 2, 7, 3,        // y = hi (+y)
      0, 4, 6, 0, 6, 2,        // x = lo (-x)
      1, 3, 7, 1, 7, 5;        // x = hi (+x)
  finish(mesh);
  return mesh;
}

// A UV sphere of radius r around c.
Mesh sphere(const Eigen::Vector3d& c, double r, int rings = 24, int segments = 48) {
  Mesh mesh;
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  v.push_back(c + Eigen::Vector3d(0, 0, r));
  for (int i = 1; i < rings; ++i) {
    const double theta = std::numbers::pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * std::numbers::pi * j / segments;
      v.push_back(
          c + r * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  }
  v.push_back(c + Eigen::Vector3d(0, 0, -r));
  const int south = static_cast<int>(v.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) f.emplace_back(0, ring(1, j), ring(1, j + 1));
  for (int i = 1; i + 1 < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      f.emplace_back(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
      f.emplace_back(ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
    }
  }
  for (int j = 0; j < segments; ++j) f.emplace_back(south, ring(rings - 1, j + 1), ring(rings - 1, j));
  mesh.V.resize(static_cast<int>(v.size()), 3);
  for (int i = 0; i < static_cast<int>(v.size()); ++i) mesh.V.row(i) = v[i].transpose();
  mesh.F.resize(static_cast<int>(f.size()), 3);
  for (int i = 0; i < static_cast<int>(f.size()); ++i) mesh.F.row(i) = f[i].transpose();
  finish(mesh);
  return mesh;
}

Ray make_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  return {origin, direction.normalized()};
}

Eigen::Vector3d corner(const Mesh& mesh, const Hit& hit, int k) {
  return mesh.V.row(mesh.F(hit.face, k)).transpose();
}

// Checks the invariants of a hit: the point is the barycentric combination, lies on the
// ray at `distance`, and nearest_vertex is the face's closest corner.
void expect_consistent(const Mesh& mesh, const Ray& ray, const Hit& hit) {
  ASSERT_GE(hit.face, 0);
  ASSERT_LT(hit.face, mesh.face_count());
  EXPECT_NEAR(hit.barycentric.sum(), 1, 1e-14);
  EXPECT_GE(hit.barycentric.minCoeff(), 0);
  const Eigen::Vector3d combination = hit.barycentric[0] * corner(mesh, hit, 0) +
                                      hit.barycentric[1] * corner(mesh, hit, 1) +
                                      hit.barycentric[2] * corner(mesh, hit, 2);
  EXPECT_LE((combination - hit.point).norm(), 1e-14 * (1 + hit.point.norm()));
  EXPECT_LE((ray.origin + hit.distance * ray.direction - hit.point).norm(), 1e-9 * (1 + hit.distance));
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) best = std::min(best, (corner(mesh, hit, k) - hit.point).norm());
  EXPECT_NEAR((mesh.V.row(hit.nearest_vertex).transpose() - hit.point).norm(), best, 1e-15);
  EXPECT_TRUE(hit.nearest_vertex == mesh.F(hit.face, 0) || hit.nearest_vertex == mesh.F(hit.face, 1) ||
              hit.nearest_vertex == mesh.F(hit.face, 2));
}

TEST(RayCaster, CubeFrontHit) {
  const Mesh mesh = cube();
  const RayCaster caster(mesh);
  // Down -z onto the top side z = 1 at (0.3, 0.6): triangle 4 7 6 (y > x there).
  const Ray ray = make_ray({0.3, 0.6, 5}, {0, 0, -1});
  const std::optional<Hit> hit = caster.first_hit(ray);
  ASSERT_TRUE(hit);
  expect_consistent(mesh, ray, *hit);
  EXPECT_EQ(hit->face, 3);
  EXPECT_LE((hit->point - Eigen::Vector3d(0.3, 0.6, 1)).norm(), 1e-15);
  EXPECT_NEAR(hit->distance, 4, 1e-15);
  // F(3) = 4 (0,0,1), 7 (1,1,1), 6 (0,1,1): point = 0.4 * v4 + 0.3 * v7 + 0.3 * v6.
  EXPECT_LE((hit->barycentric - Eigen::Vector3d(0.4, 0.3, 0.3)).norm(), 1e-15);
  EXPECT_EQ(hit->nearest_vertex, 6);  // (0, 1, 1) is nearest to (0.3, 0.6, 1)
}

TEST(RayCaster, CubeEveryFaceAndNearestVertex) {
  const Mesh mesh = cube({-1, -2, -3}, {2, 1, 0.5});
  const RayCaster caster(mesh);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.02, 0.98);
  const Eigen::Vector3d lo(-1, -2, -3), hi(2, 1, 0.5);
  for (int side = 0; side < 6; ++side) {
    const int axis = side / 2;
    const bool high = side % 2;
    for (int trial = 0; trial < 50; ++trial) {
      Eigen::Vector3d target;
      for (int k = 0; k < 3; ++k) target[k] = lo[k] + unit(rng) * (hi[k] - lo[k]);
      target[axis] = high ? hi[axis] : lo[axis];
      Eigen::Vector3d direction = Eigen::Vector3d::Zero();
      direction[axis] = high ? -1 : 1;
      direction += 0.3 * Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
      direction[axis] = high ? -1 : 1;
      const Ray ray = make_ray(target - 10 * direction, direction);
      const std::optional<Hit> hit = caster.first_hit(ray);
      ASSERT_TRUE(hit);
      expect_consistent(mesh, ray, *hit);
      EXPECT_LE((hit->point - target).norm(), 1e-12) << "side " << side;
      EXPECT_NEAR(hit->distance, (target - ray.origin).norm(), 1e-12);
      // The sides of this cube have two triangles each, stored in side order.
      EXPECT_EQ(hit->face / 2, (axis == 2 ? 0 : axis == 1 ? 2 : 4) + (high ? 1 : 0));
      // Nearest vertex among the face's corners = nearest cube corner on the hit triangle.
      double best = std::numeric_limits<double>::infinity();
      int best_vertex = -1;
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.F(hit->face, k);
        const double d = (mesh.V.row(v).transpose() - target).norm();
        if (d < best) best = d, best_vertex = v;
      }
      EXPECT_EQ(hit->nearest_vertex, best_vertex);
    }
  }
}

TEST(RayCaster, Misses) {
  const Mesh mesh = cube();
  const RayCaster caster(mesh);
  EXPECT_FALSE(caster.first_hit(make_ray({2, 0.5, 5}, {0, 0, -1})));       // beside the cube
  EXPECT_FALSE(caster.first_hit(make_ray({0.5, 0.5, 5}, {0, 0, 1})));      // pointing away
  EXPECT_FALSE(caster.first_hit(make_ray({0.5, 0.5, 5}, {1, 0, -0.01})));  // passing above
  EXPECT_FALSE(caster.first_hit(make_ray({-1, -1, -1}, {-1, -1, -1})));
  // Non-finite or zero rays miss instead of returning garbage.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(caster.first_hit(Ray{{nan, 0, 0}, {0, 0, -1}}));
  EXPECT_FALSE(caster.first_hit(Ray{{0.5, 0.5, 5}, {0, 0, nan}}));
  EXPECT_FALSE(caster.first_hit(Ray{{0.5, 0.5, 5}, {0, 0, 0}}));
}

TEST(RayCaster, BackFacesAndRaysFromInside) {
  const Mesh mesh = cube();
  const RayCaster caster(mesh);
  // From the centre, every ray hits the inside (the back) of a side.
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 200; ++trial) {
    const Ray ray = make_ray({0.5, 0.5, 0.5}, {normal(rng), normal(rng), normal(rng)});
    const std::optional<Hit> hit = caster.first_hit(ray);
    ASSERT_TRUE(hit);
    expect_consistent(mesh, ray, *hit);
    // The exit point: the first side the ray reaches.
    double t = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) t = std::min(t, 0.5 / std::abs(ray.direction[k]));
    EXPECT_NEAR(hit->distance, t, 1e-12);
    EXPECT_LE(hit->point.maxCoeff(), 1 + 1e-12);
    EXPECT_GE(hit->point.minCoeff(), -1e-12);
    // It is a back face: the face normal points along the ray.
    const Eigen::Vector3d n =
        (corner(mesh, *hit, 1) - corner(mesh, *hit, 0)).cross(corner(mesh, *hit, 2) - corner(mesh, *hit, 0));
    EXPECT_GT(n.dot(ray.direction), 0);
  }
  // A single triangle seen from behind.
  Mesh triangle;
  triangle.V.resize(3, 3);
  triangle.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;  // normal +z
  triangle.F.resize(1, 3);
  triangle.F << 0, 1, 2;
  finish(triangle);
  const RayCaster single(triangle);
  const std::optional<Hit> front = single.first_hit(make_ray({0.2, 0.2, 1}, {0, 0, -1}));
  const std::optional<Hit> back = single.first_hit(make_ray({0.2, 0.2, -1}, {0, 0, 1}));
  ASSERT_TRUE(front);
  ASSERT_TRUE(back);
  EXPECT_LE((back->point - Eigen::Vector3d(0.2, 0.2, 0)).norm(), 1e-15);
  EXPECT_NEAR(back->distance, 1, 1e-15);
  EXPECT_LE((back->barycentric - Eigen::Vector3d(0.6, 0.2, 0.2)).norm(), 1e-15);
  EXPECT_EQ(back->nearest_vertex, 0);
}

TEST(RayCaster, SphereHitsAndFirstOfTwo) {
  const Eigen::Vector3d c(0.5, -0.25, 2);
  const double r = 0.75;
  const Mesh mesh = sphere(c, r);
  const RayCaster caster(mesh);
  // A ray through the centre hits the front of the sphere, nowhere near the back.
  const Ray ray = make_ray(c + Eigen::Vector3d(0.1, 0.2, 10), {0, 0, -1});
  const std::optional<Hit> hit = caster.first_hit(ray);
  ASSERT_TRUE(hit);
  expect_consistent(mesh, ray, *hit);
  EXPECT_GT(hit->point.z(), c.z());
  EXPECT_NEAR((hit->point - c).norm(), r, 0.01 * r);  // the polygon is within 1% of the sphere
  // Random rays aimed at the centre: the hit is within the chord error of the sphere and
  // on the side facing the origin.
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d out = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const Ray in = make_ray(c + 5 * out, -out);
    const std::optional<Hit> h = caster.first_hit(in);
    ASSERT_TRUE(h);
    expect_consistent(mesh, in, *h);
    EXPECT_NEAR((h->point - c).norm(), r, 0.01 * r);
    EXPECT_GT((h->point - c).dot(out), 0.9 * r);
    EXPECT_NEAR(h->distance, 5 - r, 0.01 * r);
    // The nearest vertex is on the sphere and close to the hit.
    EXPECT_NEAR((mesh.V.row(h->nearest_vertex).transpose() - c).norm(), r, 1e-12);
    EXPECT_LT((mesh.V.row(h->nearest_vertex).transpose() - h->point).norm(), 0.15 * r);
  }
  // Rays from inside the sphere hit its inside.
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const Ray in = make_ray(c + 0.2 * r * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized(), d);
    const std::optional<Hit> h = caster.first_hit(in);
    ASSERT_TRUE(h);
    expect_consistent(mesh, in, *h);
    EXPECT_NEAR((h->point - c).norm(), r, 0.01 * r);
  }
  // Tangent-ish misses.
  EXPECT_FALSE(caster.first_hit(make_ray(c + Eigen::Vector3d(r * 1.01, 0, 10), {0, 0, -1})));
}

TEST(RayCaster, TwoComponents) {
  const Mesh a = cube();
  const Mesh b = sphere({0.5, 0.5, -3}, 0.5);
  const Mesh mesh = merge_meshes(a, b);
  const RayCaster caster(mesh);
  // From above, down -z through both: the cube comes first.
  const Ray down = make_ray({0.5, 0.5, 5}, {0, 0, -1});
  const std::optional<Hit> top = caster.first_hit(down);
  ASSERT_TRUE(top);
  expect_consistent(mesh, down, *top);
  EXPECT_LT(top->face, a.face_count());
  EXPECT_NEAR(top->distance, 4, 1e-12);
  EXPECT_LT(top->nearest_vertex, a.vertex_count());
  // From below, up +z: the sphere first.
  const Ray up = make_ray({0.5, 0.5, -10}, {0, 0, 1});
  const std::optional<Hit> bottom = caster.first_hit(up);
  ASSERT_TRUE(bottom);
  expect_consistent(mesh, up, *bottom);
  EXPECT_GE(bottom->face, a.face_count());
  EXPECT_GE(bottom->nearest_vertex, a.vertex_count());
  EXPECT_NEAR(bottom->point.z(), -3.5, 1e-12);  // the sphere's south pole
  EXPECT_EQ(bottom->nearest_vertex, a.vertex_count() + b.vertex_count() - 1);
  // Between the two, looking sideways: only the gap, a miss.
  EXPECT_FALSE(caster.first_hit(make_ray({-5, 0.5, -1}, {1, 0, 0})));
  // From between them, up hits the cube's bottom side from outside; down the sphere.
  const std::optional<Hit> from_gap = caster.first_hit(make_ray({0.5, 0.5, -1}, {0, 0, 1}));
  ASSERT_TRUE(from_gap);
  EXPECT_NEAR(from_gap->distance, 1, 1e-12);
  EXPECT_LT(from_gap->face, 2);
}

TEST(RayCaster, CameraRaysThroughPixels) {
  const Mesh mesh = cube({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5});
  const RayCaster caster(mesh);
  const Camera camera = Camera::look_at(200, 200, {0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 40);
  // The image centre sees the middle of the front side, 2.5 units away from the eye.
  const Ray centre = camera.ray(100, 100);
  const std::optional<Hit> hit = caster.first_hit(centre);
  ASSERT_TRUE(hit);
  EXPECT_LE((hit->point - Eigen::Vector3d(0, 0, 0.5)).norm(), 1e-12);
  EXPECT_NEAR(hit->distance, 2.5 - 3e-3, 1e-12);  // from the near plane
  // The corner pixel sees past the cube.
  EXPECT_FALSE(caster.first_hit(camera.ray(0, 0)));
  // Projecting a visible vertex and casting back finds it.
  const Eigen::Vector2d pixel = *camera.project({0.5, 0.5, 0.5});
  const Eigen::Vector2d inside = pixel + Eigen::Vector2d(-0.5, 0.5);  // a little towards the centre
  const std::optional<Hit> at_corner = caster.first_hit(camera.ray(inside.x(), inside.y()));
  ASSERT_TRUE(at_corner);
  EXPECT_EQ(mesh.V.row(at_corner->nearest_vertex), Eigen::RowVector3d(0.5, 0.5, 0.5));
}

TEST(RayCaster, EmptyMeshMissesEverything) {
  const Mesh empty;
  const RayCaster caster(empty);
  EXPECT_FALSE(caster.first_hit(make_ray({0, 0, 5}, {0, 0, -1})));
  Mesh no_faces;  // vertices but no triangles
  no_faces.V.setZero(3, 3);
  const RayCaster caster2(no_faces);
  EXPECT_FALSE(caster2.first_hit(make_ray({0, 0, 5}, {0, 0, -1})));
}

TEST(RayCaster, MoveKeepsTheScene) {
  const Mesh mesh = cube();
  RayCaster a(mesh);
  RayCaster b(std::move(a));
  const Ray ray = make_ray({0.5, 0.25, 5}, {0, 0, -1});
  ASSERT_TRUE(b.first_hit(ray));
  EXPECT_FALSE(a.first_hit(ray));  // NOLINT(bugprone-use-after-move): moved-from misses
  const Mesh other = sphere({0, 0, 0}, 1);
  RayCaster c(other);
  c = std::move(b);
  ASSERT_TRUE(c.first_hit(ray));
  EXPECT_NEAR(c.first_hit(ray)->distance, 4, 1e-12);
}

TEST(RayCaster, BadMeshes) {
  Mesh mesh = cube();
  mesh.F(5, 1) = 8;
  try {
    RayCaster caster(mesh);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::IndexOutOfRange) << e.what();
  }
  mesh = cube();
  mesh.F(0, 0) = -1;
  EXPECT_THROW(RayCaster{mesh}, Error);
  mesh = cube();
  mesh.V(3, 2) = 1e300;  // finite in double, not in float
  try {
    RayCaster caster(mesh);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::NonFiniteVertex) << e.what();
  }
}

TEST(RayCaster, EmbreeErrorsBecomeNumericalFailure) {
  try {
    detail::provoke_embree_error_for_testing();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::NumericalFailure);
    const std::string message = e.what();
    EXPECT_NE(message.find("Embree"), std::string::npos) << message;
    EXPECT_NE(message.find("RTC_ERROR_"), std::string::npos) << message;
    EXPECT_NE(message.find("invalid geometry type"), std::string::npos) << message;  // Embree's own words
  }
}

TEST(RayCaster, ThreadSafe) {
  const Mesh mesh = merge_meshes(sphere({0, 0, 0}, 1, 48, 96), cube({1.5, -0.5, -0.5}, {2.5, 0.5, 0.5}));
  const RayCaster caster(mesh);
  const Camera camera = Camera::look_at(64, 64, {1, 0.3, 4}, {1, 0, 0}, {0, 1, 0}, 60);
  std::vector<Ray> rays;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) rays.push_back(camera.ray(x + 0.5, y + 0.5));
  }
  std::vector<std::optional<Hit>> expected;
  for (const Ray& ray : rays) expected.push_back(caster.first_hit(ray));
  int hits = 0;
  for (const auto& h : expected) hits += h.has_value();
  EXPECT_GT(hits, 500);
  EXPECT_LT(hits, static_cast<int>(rays.size()));

  const int thread_count = 8;
  std::atomic<int> mismatches{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < thread_count; ++t) {
    threads.emplace_back([&, t] {
      for (int round = 0; round < 5; ++round) {
        for (size_t i = (t * 97) % rays.size(), n = 0; n < rays.size(); ++n, i = (i + 1) % rays.size()) {
          const std::optional<Hit> h = caster.first_hit(rays[i]);
          const std::optional<Hit>& e = expected[i];
          if (h.has_value() != e.has_value() ||
              (h && (h->face != e->face || h->point != e->point || h->barycentric != e->barycentric ||
                     h->distance != e->distance || h->nearest_vertex != e->nearest_vertex))) {
            ++mismatches;
          }
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(mismatches.load(), 0);
}

}  // namespace
}  // namespace icutter
