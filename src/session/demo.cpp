// The built-in demo creature: a signed distance field (smooth union of an ellipsoid body,
// a head, four legs, two ears and a tail), meshed by marching tetrahedra, relaxed onto
// the surface, and labelled per face with the primitive it belongs to.
#include "icutter/demo.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "icutter/geometry.h"
#include "icutter/io.h"
#include "icutter/raycast.h"
#include "icutter/simulate.h"

namespace icutter {

namespace {

using Vec3 = Eigen::Vector3d;

struct Primitive {
  const char* name;
  Vec3 a, b;      // capsule axis (a == b: a sphere); for the body, the radii in a
  double radius;  // capsule radius
  bool ellipsoid = false;
};

double primitive_distance(const Primitive& p, const Vec3& x) {
  if (p.ellipsoid) {
    // A scaled-sphere approximation of the ellipsoid distance (good near the surface).
    const Vec3 q = x.cwiseQuotient(p.a);
    const double k0 = q.norm(), k1 = x.cwiseQuotient(p.a.cwiseProduct(p.a)).norm();
    return k1 > 0 ? k0 * (k0 - 1) / k1 : -p.a.minCoeff();
  }
  const Vec3 ab = p.b - p.a;
  const double t = ab.squaredNorm() > 0 ? std::clamp((x - p.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (x - (p.a + t * ab)).norm() - p.radius;
}

std::vector<Primitive> creature() {
  std::vector<Primitive> parts;
  parts.push_back({"body", Vec3(1.0, 0.55, 0.55), Vec3::Zero(), 0, true});
  parts.push_back({"head", Vec3(1.0, 0.38, 0), Vec3(1.0, 0.38, 0), 0.4});
  for (int side : {-1, 1}) {
    parts.push_back({side < 0 ? "front_left_leg" : "front_right_leg", Vec3(0.55, -0.25, 0.28 * side),
                     Vec3(0.6, -1.15, 0.34 * side), 0.17});
  }
  for (int side : {-1, 1}) {
    parts.push_back({side < 0 ? "back_left_leg" : "back_right_leg", Vec3(-0.55, -0.25, 0.28 * side),
                     Vec3(-0.62, -1.15, 0.34 * side), 0.17});
  }
  for (int side : {-1, 1}) {
    parts.push_back(
        {side < 0 ? "left_ear" : "right_ear", Vec3(0.97, 0.7, 0.17 * side), Vec3(0.9, 1.12, 0.27 * side), 0.12});
  }
  parts.push_back({"tail", Vec3(-0.85, 0.1, 0), Vec3(-1.75, 0.55, 0), 0.12});
  return parts;
}

// Polynomial smooth minimum: a concave fillet of width about k at each junction.
double smooth_min(double a, double b, double k) {
  const double h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
  return b + (a - b) * h - k * h * (1 - h);
}

double creature_distance(const std::vector<Primitive>& parts, const Vec3& x) {
  double d = primitive_distance(parts[0], x);
  for (std::size_t i = 1; i < parts.size(); ++i) d = smooth_min(d, primitive_distance(parts[i], x), 0.06);
  return d;
}

// Marching tetrahedra over a regular grid; triangles face toward positive distance.
Mesh march(const std::function<double(const Vec3&)>& sdf, const Vec3& lo, const Vec3& hi, double cell) {
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 1;
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 1;
  const int nz = static_cast<int>(std::ceil((hi.z() - lo.z()) / cell)) + 1;
  auto id = [&](int i, int j, int k) { return (static_cast<long long>(k) * ny + j) * nx + i; };
  auto pos = [&](long long g) {
    const int i = g % nx, j = (g / nx) % ny, k = static_cast<int>(g / (static_cast<long long>(nx) * ny));
    return Vec3(lo.x() + i * cell, lo.y() + j * cell, lo.z() + k * cell);
  };
  std::vector<double> value(static_cast<std::size_t>(nx) * ny * nz);
  for (long long g = 0; g < static_cast<long long>(value.size()); ++g) {
    double d = sdf(pos(g));
    if (std::abs(d) < 1e-4 * cell) d = 1e-4 * cell;  // no grid point exactly on the surface
    value[g] = d;
  }
  std::unordered_map<long long, int> vertex_of_edge;
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> faces;
  auto edge_vertex = [&](long long g0, long long g1) {
    if (g0 > g1) std::swap(g0, g1);
    const long long key = g0 * static_cast<long long>(value.size()) + g1;
    if (auto it = vertex_of_edge.find(key); it != vertex_of_edge.end()) return it->second;
    const double t = value[g0] / (value[g0] - value[g1]);
    vertices.push_back(pos(g0) + t * (pos(g1) - pos(g0)));
    vertex_of_edge.emplace(key, static_cast<int>(vertices.size()) - 1);
    return static_cast<int>(vertices.size()) - 1;
  };
  auto emit = [&](int a, int b, int c, const Vec3& outward) {
    const Vec3 n = (vertices[b] - vertices[a]).cross(vertices[c] - vertices[a]);
    if (n.dot(outward) < 0) std::swap(b, c);
    if (a != b && b != c && a != c) faces.push_back({a, b, c});
  };
  // The cube's corners and its six tetrahedra around the diagonal 0-6.
  static const int corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                   {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  static const int tets[6][4] = {{0, 5, 1, 6}, {0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6}, {0, 7, 4, 6}, {0, 4, 5, 6}};
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        long long g[8];
        for (int c = 0; c < 8; ++c) g[c] = id(i + corner[c][0], j + corner[c][1], k + corner[c][2]);
        for (const auto& tet : tets) {
          long long inside[4], outside[4];
          int ni = 0, no = 0;
          Vec3 ci = Vec3::Zero(), co = Vec3::Zero();
          for (int c : tet) {
            if (value[g[c]] < 0)
              inside[ni++] = g[c], ci += pos(g[c]);
            else
              outside[no++] = g[c], co += pos(g[c]);
          }
          if (ni == 0 || no == 0) continue;
          const Vec3 outward = co / no - ci / ni;
          if (ni == 1 || no == 1) {
            const long long lone = ni == 1 ? inside[0] : outside[0];
            const long long* rest = ni == 1 ? outside : inside;
            emit(edge_vertex(lone, rest[0]), edge_vertex(lone, rest[1]), edge_vertex(lone, rest[2]), outward);
          } else {
            const int a = edge_vertex(inside[0], outside[0]), b = edge_vertex(inside[0], outside[1]);
            const int c = edge_vertex(inside[1], outside[1]), d = edge_vertex(inside[1], outside[0]);
            emit(a, b, c, outward);
            emit(a, c, d, outward);
          }
        }
      }
  std::vector<std::array<double, 3>> points(vertices.size());
  for (std::size_t v = 0; v < vertices.size(); ++v) points[v] = {vertices[v].x(), vertices[v].y(), vertices[v].z()};
  std::vector<std::vector<std::size_t>> polygons(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    polygons[f] = {std::size_t(faces[f][0]), std::size_t(faces[f][1]), std::size_t(faces[f][2])};
  return mesh_from_polygons(points, polygons, /*weld=*/false);
}

// Umbrella smoothing pulled back onto the zero set: evens out marching-tetrahedra slivers.
void relax(Mesh& mesh, const std::function<double(const Vec3&)>& sdf, int iterations) {
  const int nv = mesh.vertex_count();
  std::vector<std::vector<int>> neighbours(nv);
  for (int f = 0; f < mesh.face_count(); ++f)
    for (int k = 0; k < 3; ++k) neighbours[mesh.F(f, k)].push_back(mesh.F(f, (k + 1) % 3));
  const double h = 1e-4;
  for (int it = 0; it < iterations; ++it) {
    RowMatrixX3d next = mesh.V;
    for (int v = 0; v < nv; ++v) {
      if (neighbours[v].empty()) continue;
      Vec3 mean = Vec3::Zero();
      for (int w : neighbours[v]) mean += mesh.V.row(w).transpose();
      Vec3 p = 0.5 * mesh.V.row(v).transpose() + 0.5 * mean / double(neighbours[v].size());
      for (int step = 0; step < 3; ++step) {
        const double d = sdf(p);
        const Vec3 grad((sdf(p + Vec3(h, 0, 0)) - d) / h, (sdf(p + Vec3(0, h, 0)) - d) / h,
                        (sdf(p + Vec3(0, 0, h)) - d) / h);
        if (grad.squaredNorm() > 1e-12) p -= d * grad / grad.squaredNorm();
      }
      next.row(v) = p.transpose();
    }
    mesh.V = next;
  }
}

}  // namespace

DemoShape demo_shape(int resolution) {
  const std::vector<Primitive> parts = creature();
  auto sdf = [&](const Vec3& x) { return creature_distance(parts, x); };
  const Vec3 lo(-2.0, -1.45, -0.75), hi(1.6, 1.4, 0.75);
  const double cell = (hi - lo).maxCoeff() / resolution;
  DemoShape demo;
  demo.mesh = march(sdf, lo, hi, cell);
  relax(demo.mesh, sdf, 4);
  for (const Primitive& p : parts) demo.part_names.push_back(p.name);
  demo.part_of_face.resize(demo.mesh.face_count());
  for (int f = 0; f < demo.mesh.face_count(); ++f) {
    const Vec3 c =
        (demo.mesh.V.row(demo.mesh.F(f, 0)) + demo.mesh.V.row(demo.mesh.F(f, 1)) + demo.mesh.V.row(demo.mesh.F(f, 2)))
            .transpose() /
        3.0;
    int best = 0;
    double best_d = primitive_distance(parts[0], c);
    for (std::size_t i = 1; i < parts.size(); ++i) {
      const double d = primitive_distance(parts[i], c);
      if (d < best_d) best = static_cast<int>(i), best_d = d;
    }
    demo.part_of_face[f] = best;
  }
  // Ears belong to the head part for its own cut; so the head's label set excludes them
  // and the ears are cut first. One cut per limb, ears first, the head last.
  const MeshGeometry geometry = compute_geometry(demo.mesh);
  const RayCaster raycaster(demo.mesh);
  const std::vector<std::string> order = {"left_ear",        "right_ear",     "tail",           "front_left_leg",
                                          "front_right_leg", "back_left_leg", "back_right_leg", "head"};
  for (const std::string& name : order) {
    const int id =
        static_cast<int>(std::find(demo.part_names.begin(), demo.part_names.end(), name) - demo.part_names.begin());
    std::vector<char> mask(demo.mesh.face_count(), 0);
    for (int f = 0; f < demo.mesh.face_count(); ++f) mask[f] = demo.part_of_face[f] == id;
    auto loops = part_boundary_loops(demo.mesh, geometry.topology, mask);
    if (loops.empty()) continue;
    auto longest = std::max_element(loops.begin(), loops.end(), [](auto& a, auto& b) { return a.size() < b.size(); });
    StrokeSimulation view;
    view.max_edge_px = 5;  // the demo is fine: zoomed to the part, the window spans many edges
    auto stroke = simulate_stroke(demo.mesh, raycaster, *longest, view);
    if (!stroke) continue;
    CutSpec spec;
    spec.camera = stroke->camera;
    spec.strokes = {stroke->stroke};
    demo.cuts.cuts.push_back(spec);
    demo.cut_part.push_back(id);
  }
  return demo;
}

}  // namespace icutter
