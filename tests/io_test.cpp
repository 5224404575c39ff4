// Tests of the mesh I/O stage: every reader on files the test writes itself, CGAL's quirks,
// each error status, the writers, and the real data under ICUTTER_DATA.
#include "icutter/io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "icutter/status.h"
#include "support/test_support.h"

namespace icutter {
namespace {

namespace fs = std::filesystem;
using Points = std::vector<std::array<double, 3>>;
using Polygons = std::vector<std::vector<std::size_t>>;

// ---------------------------------------------------------------------------------------
// Fixture writers (the test's own files, in a temporary folder)

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

template <typename T>
void put(std::string& out, T value, bool big_endian = false) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

std::string to_obj(const Points& points, const Polygons& polygons) {
  std::string s = "# test fixture\n";
  for (const auto& p : points) s += "v " + num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + "\n";
  for (const auto& f : polygons) {
    s += "f";
    for (std::size_t i : f) s += " " + std::to_string(i + 1);
    s += "\n";
  }
  return s;
}

std::string to_off(const Points& points, const Polygons& polygons, bool colours = false) {
  std::string s = colours ? "COFF\n" : "OFF\n";
  s += "# a comment line\n" + std::to_string(points.size()) + " " + std::to_string(polygons.size()) + " 0\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    s += num(p[0]) + " " + num(p[1]) + " " + num(p[2]);
    if (colours) s += " " + std::to_string(i % 256) + " 128 64 255";
    s += "\n";
  }
  for (const auto& f : polygons) {
    s += std::to_string(f.size());
    for (std::size_t i : f) s += " " + std::to_string(i);
    s += "\n";
  }
  return s;
}

// Geomview binary OFF (big-endian), each face followed by 0, 1 or 2 colour components.
std::string to_off_binary(const Points& points, const Polygons& polygons) {
  std::string s = "OFF BINARY\n";
  put<std::int32_t>(s, static_cast<std::int32_t>(points.size()), true);
  put<std::int32_t>(s, static_cast<std::int32_t>(polygons.size()), true);
  put<std::int32_t>(s, 0, true);
  for (const auto& p : points)
    for (int k = 0; k < 3; ++k) put<float>(s, static_cast<float>(p[k]), true);
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    put<std::int32_t>(s, static_cast<std::int32_t>(polygons[f].size()), true);
    for (std::size_t i : polygons[f]) put<std::int32_t>(s, static_cast<std::int32_t>(i), true);
    const int colours = static_cast<int>(f % 3);
    put<std::int32_t>(s, colours, true);
    for (int c = 0; c < colours; ++c) put<float>(s, 0.5f, true);
  }
  return s;
}

std::string ply_header(const char* format, std::size_t nv, std::size_t nf) {
  return std::string("ply\nformat ") + format + " 1.0\ncomment test fixture\nelement vertex " + std::to_string(nv) +
         "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
         "property uchar blue\nelement face " +
         std::to_string(nf) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string to_ply_ascii(const Points& points, const Polygons& polygons) {
  std::string s = ply_header("ascii", points.size(), polygons.size());
  for (const auto& p : points) s += num(float(p[0])) + " " + num(float(p[1])) + " " + num(float(p[2])) + " 10 20 30\n";
  for (const auto& f : polygons) {
    s += std::to_string(f.size());
    for (std::size_t i : f) s += " " + std::to_string(i);
    s += "\n";
  }
  return s;
}

std::string to_ply_binary(const Points& points, const Polygons& polygons, bool big_endian) {
  std::string s = ply_header(big_endian ? "binary_big_endian" : "binary_little_endian", points.size(), polygons.size());
  for (const auto& p : points) {
    for (int k = 0; k < 3; ++k) put<float>(s, static_cast<float>(p[k]), big_endian);
    s += std::string("\x0a\x14\x1e", 3);
  }
  for (const auto& f : polygons) {
    s += static_cast<char>(f.size());
    for (std::size_t i : f) put<std::int32_t>(s, static_cast<std::int32_t>(i), big_endian);
  }
  return s;
}

std::string to_stl_ascii(const Points& points, const Polygons& triangles) {
  std::string s = "solid fixture\n";
  for (const auto& t : triangles) {
    s += "  facet normal 0 0 1\n    outer loop\n";
    for (std::size_t i : t)
      s += "      vertex " + num(float(points[i][0])) + " " + num(float(points[i][1])) + " " +
           num(float(points[i][2])) + "\n";
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid fixture\n";
}

std::string to_stl_binary(const Points& points, const Polygons& triangles, const std::string& header = "binary") {
  std::string s = header;
  s.resize(80, ' ');
  put<std::uint32_t>(s, static_cast<std::uint32_t>(triangles.size()));
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) put<float>(s, k == 2 ? 1.0f : 0.0f);
    for (std::size_t i : t)
      for (int k = 0; k < 3; ++k) put<float>(s, static_cast<float>(points[i][k]));
    s += std::string(2, '\0');
  }
  return s;
}

// A W x H grid of unit quads in the plane z = 0, listed in a scrambled order: quad q of
// the file is grid cell order[q]. Coordinates are small integers (exact in float).
struct Grid {
  Points points;
  Polygons quads;         // in file order
  Polygons triangles;     // each quad split in two, in file order (2q, 2q + 1)
  std::vector<int> cell;  // file quad -> grid cell
  int width = 0;
};

Grid make_grid(int width, int height, unsigned seed = 7) {
  Grid g;
  g.width = width;
  for (int y = 0; y <= height; ++y)
    for (int x = 0; x <= width; ++x) g.points.push_back({double(x), double(y), 0.0});
  g.cell.resize(width * height);
  std::iota(g.cell.begin(), g.cell.end(), 0);
  std::shuffle(g.cell.begin(), g.cell.end(), std::mt19937(seed));
  for (int c : g.cell) {
    const std::size_t x = c % width, y = c / width, w = width + 1;
    const std::size_t a = y * w + x, b = a + 1, d = a + w, e = d + 1;
    g.quads.push_back({a, b, e, d});
    g.triangles.push_back({a, b, e});
    g.triangles.push_back({a, e, d});
  }
  return g;
}

// The centre of the grid cell that a triangle of `mesh` lies in.
int cell_of_triangle(const Mesh& mesh, int t, int width) {
  Eigen::RowVector3d c = (mesh.V.row(mesh.F(t, 0)) + mesh.V.row(mesh.F(t, 1)) + mesh.V.row(mesh.F(t, 2))) / 3.0;
  return static_cast<int>(std::floor(c.y())) * width + static_cast<int>(std::floor(c.x()));
}

// Every triangle lies in the grid cell of its input face, and triangles come in face order.
void expect_grid_order(const Mesh& mesh, const Grid& g, bool per_triangle) {
  const int faces = static_cast<int>(per_triangle ? g.triangles.size() : g.quads.size());
  ASSERT_EQ(mesh.input_face_count, faces);
  ASSERT_EQ(mesh.face_count(), static_cast<int>(g.triangles.size()));
  ASSERT_EQ(mesh.input_face.size(), static_cast<std::size_t>(mesh.face_count()));
  EXPECT_TRUE(std::is_sorted(mesh.input_face.begin(), mesh.input_face.end()));
  for (int t = 0; t < mesh.face_count(); ++t) {
    const int face = mesh.input_face[t];
    const int quad = per_triangle ? face / 2 : face;
    ASSERT_EQ(cell_of_triangle(mesh, t, g.width), g.cell[quad]) << "triangle " << t << " of input face " << face;
    // Winding kept: the grid faces all look up (+z).
    const Eigen::Vector3d a = mesh.V.row(mesh.F(t, 0)), b = mesh.V.row(mesh.F(t, 1)), c = mesh.V.row(mesh.F(t, 2));
    EXPECT_GT((b - a).cross(c - a).z(), 0) << "triangle " << t;
  }
}

Status status_of(const std::function<void()>& f, std::string* message = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (message) *message = e.what();
    return e.status();
  }
  return Status::Ok;
}

// Loads and expects an Error with `status` whose one-line, lower-case message holds `part`.
void expect_load_error(const fs::path& path, Status status, const std::string& part = "",
                       const LoadOptions& options = {}) {
  std::string message;
  const Status got = status_of([&] { load_mesh(path.string(), options); }, &message);
  EXPECT_EQ(got, status) << path << ": got " << status_name(got) << " (" << message << ")";
  EXPECT_NE(message.find(part), std::string::npos) << "message: " << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  ASSERT_FALSE(message.empty());
  EXPECT_FALSE(std::isupper(static_cast<unsigned char>(message[0]))) << message;
}

int component_count(const Mesh& mesh) {
  std::vector<int> parent(mesh.vertex_count());
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int v) { return parent[v] == v ? v : parent[v] = find(parent[v]); };
  for (int t = 0; t < mesh.face_count(); ++t)
    for (int k = 0; k < 2; ++k) parent[find(mesh.F(t, k))] = find(mesh.F(t, k + 1));
  int n = 0;
  for (int v = 0; v < mesh.vertex_count(); ++v) n += find(v) == v;
  return n;
}

class IoTest : public ::testing::Test {
 protected:
  // One folder per test and process (others may run the same binary at the same time).
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = test::temp_dir(std::string("io_") + info->name() + "_" + std::to_string(::getpid()));
  }
  void TearDown() override {
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir_, ec);  // kept for a look when the test failed
  }
  fs::path file(const std::string& name, const std::string& contents) {
    const fs::path path = dir_ / name;
    write_bytes(path, contents);
    return path;
  }
  fs::path dir_;
};

// ---------------------------------------------------------------------------------------
// Face order and counts, every format

TEST_F(IoTest, FaceOrderIsKeptInEveryFormat) {
  const Grid g = make_grid(7, 5);
  struct Case {
    std::string name, contents;
    bool per_triangle;
  };
  const std::vector<Case> cases = {
      {"grid.obj", to_obj(g.points, g.quads), false},
      {"grid.off", to_off(g.points, g.quads), false},
      {"grid_colours.off", to_off(g.points, g.quads, true), false},
      {"grid_ascii.ply", to_ply_ascii(g.points, g.quads), false},
      {"grid_le.ply", to_ply_binary(g.points, g.quads, false), false},
      {"grid_be.ply", to_ply_binary(g.points, g.quads, true), false},
      {"grid_ascii.stl", to_stl_ascii(g.points, g.triangles), true},
      {"grid_binary.stl", to_stl_binary(g.points, g.triangles), true},
      {"grid_solid_header.stl", to_stl_binary(g.points, g.triangles, "solid written by a cad tool"), true},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    LoadReport report;
    const Mesh mesh = load_mesh(file(c.name, c.contents).string(), {}, &report);
    expect_grid_order(mesh, g, c.per_triangle);
    EXPECT_EQ(mesh.vertex_count(), static_cast<int>(g.points.size()));  // STL welded back to the grid
    EXPECT_EQ(report.input_faces, mesh.input_face_count);
    EXPECT_EQ(report.polygons_triangulated, c.per_triangle ? 0 : static_cast<int>(g.quads.size()));
    EXPECT_EQ(report.degenerate_faces_dropped, 0);
    if (!c.per_triangle) {
      EXPECT_EQ(report.input_vertices, static_cast<int>(g.points.size()));
      EXPECT_EQ(report.welded_vertices, 0);
      for (int v = 0; v < mesh.vertex_count(); ++v) EXPECT_EQ(mesh.input_vertex[v], v);
    } else {
      EXPECT_EQ(report.input_vertices, 3 * static_cast<int>(g.triangles.size()));
      EXPECT_EQ(report.welded_vertices, report.input_vertices - static_cast<int>(g.points.size()));
    }
  }
}

TEST_F(IoTest, MemoryLoadsAsTheFileDoesAndWritesNothing) {
  const Grid g = make_grid(4, 3);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"g.obj", to_obj(g.points, g.quads)},
      {"g.OFF", to_off(g.points, g.quads)},
      {"g.ply", to_ply_binary(g.points, g.quads, true)},
      {"g.stl", to_stl_binary(g.points, g.triangles, "solid header")},
  };
  for (const auto& [name, contents] : cases) {
    SCOPED_TRACE(name);
    const Mesh from_file = load_mesh(file(name, contents).string());
    const Mesh from_memory = load_mesh_from_memory(contents, name);
    EXPECT_EQ(from_memory.V, from_file.V);
    EXPECT_EQ(from_memory.F, from_file.F);
    EXPECT_EQ(from_memory.input_face, from_file.input_face);
  }
  EXPECT_EQ(status_of([] { load_mesh_from_memory("v 0 0 0\n", "x.xyz"); }), Status::UnsupportedFormat);
  EXPECT_EQ(status_of([] { load_mesh_from_memory("", "x.obj"); }), Status::EmptyMesh);
  EXPECT_EQ(status_of([] { load_mesh_from_memory("OFF\n3 1 0\n0 0 0\n", "x.off"); }), Status::ParseError);
  LoadOptions small;
  small.max_file_bytes = 10;
  EXPECT_EQ(status_of([&] { load_mesh_from_memory(std::string(11, ' '), "x.obj", small); }), Status::TooLarge);
  const Mesh mesh = load_mesh_from_memory(cases[0].second, "g.obj");
  EXPECT_EQ(mesh_file_bytes(".OBJ", mesh.V, mesh.F).rfind("# written by icutter", 0), 0u);
  EXPECT_EQ(status_of([&] { mesh_file_bytes("stl", mesh.V, mesh.F); }), Status::UnsupportedFormat);
  EXPECT_EQ(seg_file_bytes({0, 3, 1}), "0\n3\n1\n");
}

TEST_F(IoTest, ExtensionIsCaseInsensitive) {
  const Grid g = make_grid(2, 2);
  EXPECT_EQ(load_mesh(file("UPPER.OBJ", to_obj(g.points, g.quads)).string()).face_count(), 8);
  EXPECT_EQ(load_mesh(file("Mixed.Ply", to_ply_ascii(g.points, g.quads)).string()).face_count(), 8);
  EXPECT_EQ(load_mesh(file("x.StL", to_stl_ascii(g.points, g.triangles)).string()).face_count(), 8);
  EXPECT_EQ(load_mesh(file("x.oFF", to_off(g.points, g.quads)).string()).face_count(), 8);
}

// ---------------------------------------------------------------------------------------
// Polygons and triangulation

// The Newell normal (twice the vector area) of a polygon.
Eigen::Vector3d vector_area(const Points& p, const std::vector<std::size_t>& f) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Eigen::Vector3d a(p[f[i]].data()), b(p[f[(i + 1) % f.size()]].data());
    n += a.cross(b);
  }
  return n / 2;
}

TEST_F(IoTest, ObjQuadsAndNonConvexPentagon) {
  // A non-convex pentagon (reflex corner 3) in a tilted plane: the fan from corner 0
  // would give a triangle outside it.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  const std::vector<Eigen::Vector3d> flat = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {1, 0.5, 0}, {0, 2, 0}};
  Points points = {{10, 0, 0}, {11, 0, 0}, {11, 1, 0}, {10, 1, 0}, {12, 0, 0}, {12, 1, 0}};  // two quads
  for (const auto& q : flat) {
    const Eigen::Vector3d r = R * q + Eigen::Vector3d(0.25, -1, 3);
    points.push_back({r.x(), r.y(), r.z()});
  }
  const Polygons polygons = {{0, 1, 2, 3}, {6, 7, 8, 9, 10}, {1, 4, 5, 2}, {0, 2, 3}};
  LoadReport report;
  const Mesh mesh = load_mesh(file("poly.obj", to_obj(points, polygons)).string(), {}, &report);
  EXPECT_EQ(mesh.input_face_count, 4);
  EXPECT_EQ(mesh.face_count(), 2 + 3 + 2 + 1);
  EXPECT_EQ(mesh.input_face, (std::vector<int>{0, 0, 1, 1, 1, 2, 2, 3}));
  EXPECT_EQ(report.polygons_triangulated, 3);
  EXPECT_EQ(mesh.vertex_count(), 11);

  // The pentagon's triangles: all facing the polygon's normal, areas summing to its area.
  const Eigen::Vector3d normal = vector_area(points, polygons[1]);
  EXPECT_NEAR(normal.norm(), 2.5, 1e-12);
  double area = 0;
  for (int t = 2; t < 5; ++t) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(t, 0)), b = mesh.V.row(mesh.F(t, 1)), c = mesh.V.row(mesh.F(t, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a) / 2;
    EXPECT_GT(n.dot(normal), 0) << "triangle " << t << " flips";
    area += n.norm();
  }
  EXPECT_NEAR(area, 2.5, 1e-12);
  // A convex quad comes out as the fan from its first corner.
  EXPECT_EQ(mesh.input_vertex[mesh.F(0, 0)], 0);
  EXPECT_EQ(mesh.input_vertex[mesh.F(1, 0)], 0);
}

TEST_F(IoTest, NonConvexPolygonsInEveryPolygonFormat) {
  // A comb: 9 corners, 3 reflex ones; fans from several corners would leave the polygon.
  const Points points = {{0, 0, 0}, {5, 0, 0}, {5, 2, 0}, {4, 2, 0}, {4, 1, 0},
                         {3, 1, 0}, {3, 2, 0}, {2, 2, 0}, {2, 1, 0}, {0, 1, 0}};
  const Polygons polygons = {{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}};
  const double expected = vector_area(points, polygons[0]).norm();
  for (const std::string& name : {"comb.obj", "comb.off", "comb.ply"}) {
    SCOPED_TRACE(name);
    const std::string contents = name == "comb.obj"   ? to_obj(points, polygons)
                                 : name == "comb.off" ? to_off(points, polygons)
                                                      : to_ply_binary(points, polygons, false);
    const Mesh mesh = load_mesh(file(name, contents).string());
    ASSERT_EQ(mesh.face_count(), 8);
    double area = 0;
    for (int t = 0; t < mesh.face_count(); ++t) {
      const Eigen::Vector3d a = mesh.V.row(mesh.F(t, 0)), b = mesh.V.row(mesh.F(t, 1)), c = mesh.V.row(mesh.F(t, 2));
      const double z = (b - a).cross(c - a).z() / 2;
      EXPECT_GT(z, 0);
      area += std::fabs(z);
    }
    EXPECT_NEAR(area, expected, 1e-12);
  }
}

TEST(MeshFromPolygons, SelfIntersectingPolygonFallsBackToAFan) {
  // A bow tie has no ear that contains no other corner... it still gives triangles.
  const Points points = {{0, 0, 0}, {2, 2, 0}, {2, 0, 0}, {0, 2, 0}, {1, 3, 0}};
  const Mesh mesh = mesh_from_polygons(points, {{0, 1, 2, 3, 4}}, false);
  EXPECT_EQ(mesh.face_count(), 3);
  EXPECT_EQ(mesh.input_face, (std::vector<int>{0, 0, 0}));
}

TEST(MeshFromPolygons, CollinearPolygonIsKept) {
  // All corners on a line: no plane, fan; the triangles have zero area but are not dropped.
  const Points points = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  LoadReport report;
  const Mesh mesh = mesh_from_polygons(points, {{0, 1, 2, 3}}, false, &report);
  EXPECT_EQ(mesh.face_count(), 2);
  EXPECT_EQ(report.degenerate_faces_dropped, 0);
}

// ---------------------------------------------------------------------------------------
// OBJ forms and CGAL's OBJ quirks

TEST_F(IoTest, ObjFaceForms) {
  const std::string obj =
      "# corners with texture and normal indices, relative indices, tabs\n"
      "mtllib x.mtl\no thing\ng group\ns 1\nusemtl red\n"
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nvp 0.5\n"
      "f 1/1/1 2/2/1 3/3/1\n"                                 // face 0
      "f 1//1 3//1 4//1\n"                                    // face 1
      "f 1/1 2/2 3/3 4/1\n"                                   // face 2 (quad)
      "f -4 -3 -2\n"                                          // face 3: 1 2 3
      "f\t1\t3\t4\n"                                          // face 4: tabs (CGAL would lose two corners)
      "l 1 2 3\n"                                             // a polyline (CGAL would reject the file)
      "f -4/-3/-1  -2/-1/-1   -1/-2/-1 # trailing comment\n"  // face 5: 1 3 4
      "v 2 0 0\n"
      "f 2 5 3 \\\n"  // face 6, continued on the next line
      "  \r\n"
      "f -1 -4 -3\r\n";  // face 7: 5 2 3, CRLF
  const Mesh mesh = load_mesh(file("forms.obj", obj).string());
  ASSERT_EQ(mesh.input_face_count, 8);
  ASSERT_EQ(mesh.face_count(), 9);
  const std::vector<std::array<int, 3>> expected = {{0, 1, 2}, {0, 2, 3}, {0, 1, 2}, {0, 2, 3}, {0, 1, 2},
                                                    {0, 2, 3}, {0, 2, 3}, {1, 4, 2}, {4, 1, 2}};
  EXPECT_EQ(mesh.input_face, (std::vector<int>{0, 1, 2, 2, 3, 4, 5, 6, 7}));
  for (int t = 0; t < mesh.face_count(); ++t)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(mesh.input_vertex[mesh.F(t, k)], expected[t][k]) << "triangle " << t << " corner " << k;
}

TEST_F(IoTest, ObjIndexErrors) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
  // Index 0 (CGAL takes it as "the next vertex").
  expect_load_error(file("zero.obj", v + "f 1 2 3\nf 1 2 0\nv 5 5 5\n"), Status::ParseError,
                    "face 1 (line 6) uses vertex index 0");
  // A relative index before the first vertex (CGAL: a huge size_t when later vertices follow).
  expect_load_error(file("relative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 -2 -1\nv 1 1 0\nv 1 1 0\n"),
                    Status::IndexOutOfRange, "face 0 (line 4) uses relative index -4 but only 3 vertices precede it");
  // One past the last vertex (CGAL's own check is off by one and lets it through).
  expect_load_error(file("past_end.obj", v + "f 1 2 3\nf 2 3 5\n"), Status::IndexOutOfRange,
                    "face 1 (line 6) refers to vertex 4 but the file has 4 vertices");
  // Forward references that do resolve are fine.
  EXPECT_EQ(load_mesh(file("forward.obj", "f 1 2 3\n" + v).string()).face_count(), 1);
  expect_load_error(file("bad_corner.obj", v + "f 1 2 x\n"), Status::ParseError, "unreadable corner 'x'");
  expect_load_error(file("short_vertex.obj", "v 0 0\nf 1 1 1\n"), Status::ParseError,
                    "vertex 0 (line 1) has fewer than 3 coordinates");
}

// ---------------------------------------------------------------------------------------
// OFF variants and CGAL's OFF quirks

TEST_F(IoTest, OffVariants) {
  const Grid g = make_grid(3, 2);
  // NOFF: normals after the coordinates.
  std::string noff = "NOFF\n" + std::to_string(g.points.size()) + " " + std::to_string(g.quads.size()) + " 0\n";
  for (const auto& p : g.points) noff += num(p[0]) + " " + num(p[1]) + " 0 0 0 1\n";
  for (const auto& f : g.quads)
    noff += "4 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + " " +
            std::to_string(f[3]) + " 255 0 0\n";
  expect_grid_order(load_mesh(file("normals.off", noff).string()), g, false);

  // COFF with one colour-map index a vertex, beyond CGAL's 149-entry map.
  std::string coff = "COFF\n" + std::to_string(g.points.size()) + " " + std::to_string(g.quads.size()) + " 0\n";
  for (const auto& p : g.points) coff += num(p[0]) + " " + num(p[1]) + " 0 500\n";
  for (const auto& f : g.quads)
    coff += "4 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + " " +
            std::to_string(f[3]) + "\n";
  expect_grid_order(load_mesh(file("colour_index.off", coff).string()), g, false);

  // Counts on the keyword line, comments between lines, blank lines.
  std::string inline_counts = "OFF 4 2 0\n\n# vertices\n0 0 0\n1 0 0 # a comment\n1 1 0\n\n0 1 0\n3 0 1 2\n3 0 2 3\n";
  EXPECT_EQ(load_mesh(file("inline.off", inline_counts).string()).face_count(), 2);

  // 4OFF: homogeneous coordinates.
  const Mesh h = load_mesh(file("h.off", "4OFF\n3 1 0\n0 0 0 2\n2 0 0 2\n0 4 0 2\n3 0 1 2\n").string());
  EXPECT_EQ(h.V(2, 1), 2.0);
  expect_load_error(file("w0.off", "4OFF\n3 1 0\n0 0 0 2\n2 0 0 0\n0 4 0 2\n3 0 1 2\n"), Status::NonFiniteVertex,
                    "vertex 1");
}

TEST_F(IoTest, BinaryOff) {
  // CGAL's read_OFF ignores the colour count that ends every binary face, so it garbles
  // every face after the first; we read binary OFF ourselves.
  const Grid g = make_grid(3, 3);
  const std::string s = to_off_binary(g.points, g.quads);
  expect_grid_order(load_mesh(file("binary.off", s).string()), g, false);
  expect_load_error(file("binary_truncated.off", s.substr(0, s.size() - 9)), Status::ParseError, "truncated");
}

TEST_F(IoTest, OffHeadersThatCgalTrusts) {
  // CGAL resize()s to the header counts before reading: these must fail fast, not allocate.
  expect_load_error(file("huge.off", "OFF\n40000000 90000000 0\n0 0 0\n"), Status::ParseError,
                    "declares 40000000 vertices and 90000000 faces but only 6 bytes follow (truncated?)");
  expect_load_error(file("huge_limit.off", "OFF\n2000000000 10 0\n0 0 0\n"), Status::TooLarge, "max_vertices");
  expect_load_error(file("negative.off", "OFF\n-3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), Status::ParseError,
                    "negative");
  // A face's corner count is trusted too (3e8 corners: 2.3 GB in CGAL), or throws if negative.
  expect_load_error(file("huge_face.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n300000000 0 1 2\n"), Status::ParseError,
                    "face 0 (line 6) declares 300000000 corners but lists 3 numbers");
  expect_load_error(file("negative_face.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n"), Status::ParseError,
                    "face 0");
  expect_load_error(file("short_colour.off", "COFF\n3 1 0\n0 0\n1 0 0 3 4 5\n0 1 0 2 4 5\n3 0 1 2\n"),
                    Status::ParseError, "vertex 0 (line 3) has fewer than 3 coordinates");
  expect_load_error(file("skel.off", "SKEL\n2 0\n0 0 0\n1 1 1\n"), Status::ParseError, "skel");
  expect_load_error(file("no_header.off", "3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), Status::ParseError, "off header");
}

// ---------------------------------------------------------------------------------------
// PLY variants and CGAL's PLY quirks

std::string small_ply(const std::string& vertex_type, const std::string& list, const std::string& extra = "") {
  return "ply\nformat ascii 1.0\nelement vertex 4\nproperty " + vertex_type + " x\nproperty " + vertex_type +
         " y\nproperty " + vertex_type + " z\n" + extra + "element face 2\nproperty list " + list +
         " vertex_indices\nend_header\n";
}

TEST_F(IoTest, PlyHeadersThatCrashCgal) {
  const std::string body = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
  // Integer coordinates: a null dereference inside CGAL (its assertion is compiled out).
  expect_load_error(file("int_coords.ply", small_ply("int", "uchar int") + body), Status::ParseError,
                    "not float or double");
  // A type CGAL does not know: it skips the property, binary data comes out misaligned.
  expect_load_error(file("int64.ply", small_ply("float", "uchar int", "property int64 id\n") + body),
                    Status::ParseError, "unknown type 'int64'");
  expect_load_error(file("ushort.ply", small_ply("float", "uchar ushort") + body), Status::ParseError,
                    "no int or uint list");
  expect_load_error(file("no_z.ply",
                         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                         "element face 0\nproperty list uchar int vertex_indices\nend_header\n0 0\n"),
                    Status::ParseError, "no 'z' property");
  EXPECT_EQ(load_mesh(file("uint.ply", small_ply("double", "int uint") + body).string()).face_count(), 2);

  // A list length CGAL would resize() to before noticing the file ends.
  std::string huge =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n";
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put<float>(huge, v);
  put<std::int32_t>(huge, 200000000);
  for (int i : {0, 1, 2}) put<std::int32_t>(huge, i);
  expect_load_error(file("huge_list.ply", huge), Status::ParseError, "truncated");
}

TEST_F(IoTest, HugeHeadersFailFast) {
  // Counts far beyond the data: refused from the header and file size, before any
  // allocation (CGAL's OFF reader would resize() to them; the others read until EOF).
  const auto start = std::chrono::steady_clock::now();
  expect_load_error(file("huge.ply",
                         "ply\nformat binary_little_endian 1.0\nelement vertex 40000000\nproperty float x\n"
                         "property float y\nproperty float z\nelement face 90000000\n"
                         "property list uchar int vertex_indices\nend_header\n0000"),
                    Status::ParseError, "truncated");
  expect_load_error(file("huge_limit.ply",
                         "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\n"
                         "property float y\nproperty float z\nelement face 1\n"
                         "property list uchar int vertex_indices\nend_header\n"),
                    Status::TooLarge, "max_vertices");
  std::string stl(80, ' ');
  put<std::uint32_t>(stl, 4000000000u);
  stl += std::string(50, '\0');
  expect_load_error(file("huge.stl", stl), Status::ParseError, "declares 4000000000 triangles");
  std::string off = "OFF BINARY\n";
  for (std::int32_t n : {40000000, 90000000, 0}) put<std::int32_t>(off, n, true);
  expect_load_error(file("huge_binary.off", off + std::string(64, '\0')), Status::ParseError, "truncated");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
}

TEST_F(IoTest, PlyTriangleStrips) {
  // CGAL ignores a "tristrips" element; we decode it (-1 restarts a strip).
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 6\nproperty float x\nproperty float y\n"
      "property float z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n";
  for (int i = 0; i < 6; ++i) {
    put<float>(s, static_cast<float>(i / 2));
    put<float>(s, static_cast<float>(i % 2));
    put<float>(s, 0.f);
  }
  // 0 1 2 3 4 5: 4 triangles; 5 5 0 0: stitching (no faces); 0 2 1: one more; -1 restarts:
  // 3 5 4: one more.
  const std::vector<std::int32_t> strip = {0, 1, 2, 3, 4, 5, 5, 0, 0, 2, 1, -1, 3, 5, 4};
  put<std::int32_t>(s, static_cast<std::int32_t>(strip.size()));
  for (std::int32_t i : strip) put<std::int32_t>(s, i);
  const Mesh mesh = load_mesh(file("strips.ply", s).string());
  EXPECT_EQ(mesh.input_face_count, 6);  // the stitching triangles (repeated corners) are no faces
  ASSERT_EQ(mesh.face_count(), 6);
  for (int t = 0; t < 4; ++t) {  // consistent winding along the strip
    const Eigen::Vector3d a = mesh.V.row(mesh.F(t, 0)), b = mesh.V.row(mesh.F(t, 1)), c = mesh.V.row(mesh.F(t, 2));
    EXPECT_LT((b - a).cross(c - a).z(), 0) << t;
  }
}

// ---------------------------------------------------------------------------------------
// STL: merging, welding modes, CGAL's quirks

TEST_F(IoTest, StlWeldingModes) {
  const Grid g = make_grid(4, 3);
  const fs::path ascii = file("w.stl", to_stl_ascii(g.points, g.triangles));
  const fs::path binary = file("b.stl", to_stl_binary(g.points, g.triangles));
  for (const fs::path& path : {ascii, binary}) {
    SCOPED_TRACE(path.filename().string());
    // CGAL merges equal points while reading; with welding off we still get the file's
    // own three corners a facet.
    LoadOptions off;
    off.weld = WeldMode::Off;
    LoadReport report;
    const Mesh unwelded = load_mesh(path.string(), off, &report);
    EXPECT_EQ(unwelded.vertex_count(), 3 * static_cast<int>(g.triangles.size()));
    EXPECT_EQ(report.welded_vertices, 0);
    for (int v = 0; v < unwelded.vertex_count(); ++v) EXPECT_EQ(unwelded.input_vertex[v], v);
    EXPECT_EQ(component_count(unwelded), static_cast<int>(g.triangles.size()));
    const Mesh welded = load_mesh(path.string());  // Auto: STL welds
    EXPECT_EQ(welded.vertex_count(), static_cast<int>(g.points.size()));
    EXPECT_EQ(component_count(welded), 1);
    expect_grid_order(welded, g, true);
  }
}

TEST_F(IoTest, StlErrors) {
  const Grid g = make_grid(2, 2);
  const std::string binary = to_stl_binary(g.points, g.triangles);
  expect_load_error(file("truncated.stl", binary.substr(0, binary.size() - 20)), Status::ParseError,
                    "declares 8 triangles");
  std::string nan = binary;
  const float value = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + 84 + 50 * 5 + 12 + 12 + 4, &value, 4);  // triangle 5, corner 1, y
  expect_load_error(file("nan.stl", nan), Status::NonFiniteVertex, "vertex 16 (triangle 5)");
  const std::string ascii = to_stl_ascii(g.points, g.triangles);
  expect_load_error(file("truncated_ascii.stl", ascii.substr(0, ascii.size() / 2)), Status::ParseError, "truncated");
  expect_load_error(file("short_ascii.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n"),
                    Status::ParseError, "truncated");
  expect_load_error(file("quad.stl",
                         "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
                         "vertex 0 1 0\nendloop\nendfacet\nendsolid x\n"),
                    Status::ParseError, "facet 0 has 4 vertices");
  expect_load_error(file("nan_ascii.stl",
                         "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 nan 0\nvertex 1 1 0\n"
                         "endloop\nendfacet\nendsolid x\n"),
                    Status::NonFiniteVertex, "vertex 1 (facet 0)");
  expect_load_error(file("tiny.stl", "abc"), Status::ParseError, "neither ascii");
  expect_load_error(file("empty_solid.stl", "solid x\nendsolid x\n"), Status::EmptyMesh);
}

// ---------------------------------------------------------------------------------------
// Components, welding, unreferenced vertices, degenerate faces

TEST_F(IoTest, SeveralComponents) {
  Points points;
  Polygons faces;
  for (int c = 0; c < 3; ++c) {  // three tetrahedra, far apart
    const std::size_t o = points.size();
    for (const auto& p : Points{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}})
      points.push_back({p[0] + 10 * c, p[1], p[2]});
    for (const auto& f : Polygons{{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}})
      faces.push_back({o + f[0], o + f[1], o + f[2]});
  }
  const Mesh mesh = load_mesh(file("three.obj", to_obj(points, faces)).string());
  EXPECT_EQ(mesh.vertex_count(), 12);
  EXPECT_EQ(mesh.face_count(), 12);
  EXPECT_EQ(component_count(mesh), 3);
}

TEST_F(IoTest, WeldingOnOffAuto) {
  const Grid g = make_grid(3, 3);
  // A triangle soup: every face has its own three vertices.
  Points soup_points;
  Polygons soup_faces;
  for (const auto& t : g.triangles) {
    soup_faces.push_back({soup_points.size(), soup_points.size() + 1, soup_points.size() + 2});
    for (std::size_t i : t) soup_points.push_back(g.points[i]);
  }
  const fs::path soup = file("soup.obj", to_obj(soup_points, soup_faces));
  LoadOptions on, off;
  on.weld = WeldMode::On;
  off.weld = WeldMode::Off;
  LoadReport report;
  const Mesh automatic = load_mesh(soup.string(), {}, &report);  // Auto: a soup welds
  EXPECT_EQ(automatic.vertex_count(), 16);
  EXPECT_EQ(report.welded_vertices, static_cast<int>(soup_points.size()) - 16);
  EXPECT_EQ(component_count(automatic), 1);
  for (int v = 0; v < automatic.vertex_count(); ++v)  // the first input vertex at that position
    EXPECT_EQ(automatic.V.row(v), Eigen::RowVector3d(soup_points[automatic.input_vertex[v]].data()));
  EXPECT_EQ(load_mesh(soup.string(), off).vertex_count(), static_cast<int>(soup_points.size()));
  EXPECT_EQ(load_mesh(soup.string(), on).vertex_count(), 16);

  // A mesh that shares vertices but has a seam (duplicated positions): Auto leaves it.
  // The grid is cut along x = 1: cells of columns 1 and 2 use copies of the points there.
  Points seam_points = g.points;
  std::vector<std::size_t> copy_of(g.points.size(), 0);
  for (std::size_t i = 0; i < g.points.size(); ++i)
    if (g.points[i][0] == 1) {
      copy_of[i] = seam_points.size();
      seam_points.push_back(g.points[i]);
    }
  Polygons seam_faces = g.quads;
  for (std::size_t q = 0; q < seam_faces.size(); ++q)
    if (g.cell[q] % g.width >= 1)
      for (std::size_t& i : seam_faces[q])
        if (g.points[i][0] == 1) i = copy_of[i];
  const fs::path seam = file("seam.obj", to_obj(seam_points, seam_faces));
  const Mesh kept = load_mesh(seam.string());
  EXPECT_EQ(kept.vertex_count(), static_cast<int>(seam_points.size()));
  EXPECT_EQ(component_count(kept), 2);
  LoadReport seam_report;
  const Mesh fused = load_mesh(seam.string(), on, &seam_report);
  EXPECT_EQ(fused.vertex_count(), 16);
  EXPECT_EQ(component_count(fused), 1);
  EXPECT_EQ(seam_report.welded_vertices, static_cast<int>(seam_points.size()) - 16);
}

TEST_F(IoTest, UnreferencedVerticesAreRemoved) {
  const Points points = {{9, 9, 9}, {0, 0, 0}, {8, 8, 8}, {1, 0, 0}, {0, 1, 0}, {7, 7, 7}, {1, 1, 0}};
  LoadReport report;
  const Mesh mesh = load_mesh(file("unref.obj", to_obj(points, {{1, 3, 4}, {3, 6, 4}})).string(), {}, &report);
  EXPECT_EQ(mesh.vertex_count(), 4);
  EXPECT_EQ(mesh.input_vertex, (std::vector<int>{1, 3, 4, 6}));
  EXPECT_EQ(report.unreferenced_vertices, 3);
  EXPECT_EQ(report.input_vertices, 7);
  for (int v = 0; v < 4; ++v) EXPECT_EQ(mesh.V.row(v), Eigen::RowVector3d(points[mesh.input_vertex[v]].data()));
  EXPECT_EQ(mesh.F.row(1), Eigen::RowVector3i(1, 3, 2));
}

TEST_F(IoTest, DegenerateFacesAreDroppedAndRecorded) {
  const Points points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}, {5, 5, 5}, {6, 5, 5}};
  const Polygons faces = {
      {0, 1, 2},     // 0
      {0, 0, 1},     // 1: repeated corner
      {1, 3},        // 2: two corners
      {1, 3, 2, 2},  // 3: quad with a repeated corner -> a triangle
      {0, 1, 4},     // 4: 4 welds onto 1 when welding
      {5, 6, 5},     // 5: touches nothing kept
      {}             // 6: empty
  };
  LoadReport report;
  const Mesh unwelded = mesh_from_polygons(points, faces, false, &report);
  EXPECT_EQ(unwelded.input_face, (std::vector<int>{0, 3, 4}));
  EXPECT_EQ(report.degenerate_faces_dropped, 4);
  ASSERT_EQ(unwelded.dropped_faces.size(), 4u);
  EXPECT_EQ(unwelded.dropped_faces[0], std::make_pair(1, 0));
  EXPECT_EQ(unwelded.dropped_faces[1], std::make_pair(2, 1));
  EXPECT_EQ(unwelded.dropped_faces[2], std::make_pair(5, -1));
  EXPECT_EQ(unwelded.dropped_faces[3], std::make_pair(6, -1));
  EXPECT_EQ(unwelded.input_face_count, 7);

  const Mesh welded = mesh_from_polygons(points, faces, true, &report);
  EXPECT_EQ(welded.input_face, (std::vector<int>{0, 3}));
  EXPECT_EQ(report.degenerate_faces_dropped, 5);
  EXPECT_EQ(report.welded_vertices, 1);        // 4 onto 1
  EXPECT_EQ(report.unreferenced_vertices, 2);  // 5, 6
  EXPECT_EQ(welded.vertex_count() + report.unreferenced_vertices + report.welded_vertices, 7);
  // Labels per input face (mesh.h): dropped faces take the label of a triangle at their
  // recorded vertex (face 2 touches vertex 1, whose last triangle is face 3's).
  const std::vector<int> labels = input_face_labels(welded, {3, 4});
  EXPECT_EQ(labels, (std::vector<int>{3, 3, 4, 4, 3, 0, 0}));

  // Through a file, with the face order intact.
  const Mesh loaded = load_mesh(file("degenerate.obj", to_obj(points, faces)).string());
  EXPECT_EQ(loaded.input_face, (std::vector<int>{0, 3, 4}));
  EXPECT_EQ(loaded.input_face_count, 7);
}

TEST(MeshFromPolygons, Errors) {
  std::string message;
  EXPECT_EQ(status_of([] { mesh_from_polygons({{0, 0, 0}}, {}, false); }), Status::EmptyMesh);
  EXPECT_EQ(status_of([] { mesh_from_polygons({}, {{0, 1, 2}}, false); }), Status::EmptyMesh);
  EXPECT_EQ(status_of(
                [] {
                  mesh_from_polygons({{0, 0, 0}, {1, 0, 0}}, {{0, 1, 1}}, false);
                },
                &message),
            Status::EmptyMesh);
  EXPECT_EQ(message, "no usable triangle: all 1 faces are degenerate");
  const Points three = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_EQ(status_of(
                [&] {
                  mesh_from_polygons(three, {{0, 1, 2}, {0, 1, 3}}, false);
                },
                &message),
            Status::IndexOutOfRange);
  EXPECT_EQ(message, "face 1 refers to vertex 3 but the file has 3 vertices");
  const Points inf = {{0, 0, 0}, {1, std::numeric_limits<double>::infinity(), 0}, {0, 1, 0}};
  EXPECT_EQ(status_of([&] { mesh_from_polygons(inf, {{0, 1, 2}}, false); }, &message), Status::NonFiniteVertex);
  EXPECT_EQ(message.rfind("vertex 1 has a non-finite coordinate", 0), 0u) << message;
}

// ---------------------------------------------------------------------------------------
// Error statuses through load_mesh

TEST_F(IoTest, MissingFileAndUnknownExtension) {
  const fs::path missing = dir_ / "missing.obj";
  expect_load_error(missing, Status::FileNotFound, missing.string());
  expect_load_error(dir_, Status::UnsupportedFormat);  // a folder without an extension
  fs::create_directory(dir_ / "folder.obj");
  expect_load_error(dir_ / "folder.obj", Status::FileNotFound, "directory");
  expect_load_error(file("mesh.xyz", "v 0 0 0\n"), Status::UnsupportedFormat, "'.xyz'");
  expect_load_error(file("noext", "v 0 0 0\n"), Status::UnsupportedFormat, "no extension");
}

TEST_F(IoTest, EmptyFiles) {
  for (const char* name : {"empty.obj", "empty.off", "empty.ply", "empty.stl"})
    expect_load_error(file(name, ""), Status::EmptyMesh, "empty");
  expect_load_error(file("comments.obj", "# nothing\n\n"), Status::EmptyMesh, "no vertices");
  expect_load_error(file("points.obj", "v 0 0 0\nv 1 0 0\n"), Status::EmptyMesh, "no faces");
  expect_load_error(file("zero.off", "OFF\n0 0 0\n"), Status::EmptyMesh, "no vertices");
  expect_load_error(file("no_faces.ply",
                         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                         "property float z\nend_header\n0 0 0\n"),
                    Status::EmptyMesh, "no faces");
  expect_load_error(file("spaces.stl", "   \n  "), Status::EmptyMesh);
}

TEST_F(IoTest, NonFiniteVertices) {
  expect_load_error(file("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), Status::NonFiniteVertex,
                    "vertex 1 (line 2) has a non-finite coordinate 'nan'");
  expect_load_error(file("inf.obj", "v 0 0 0\nv 0 1e999 0\nv 0 1 0\nf 1 2 3\n"), Status::NonFiniteVertex,
                    "vertex 1 (line 2)");
  expect_load_error(file("inf.off", "OFF\n3 1 0\n0 0 0\n1 0 -inf\n0 1 0\n3 0 1 2\n"), Status::NonFiniteVertex,
                    "vertex 1 (line 4)");
  expect_load_error(file("nan_ascii.ply", small_ply("float", "uchar int") + "0 0 0\n1 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"
                                                                            "3 0 2 3\n"),
                    Status::NonFiniteVertex, "vertex 2");
  const Grid g = make_grid(2, 1);
  Points points = g.points;
  points[4][2] = std::numeric_limits<double>::quiet_NaN();
  expect_load_error(file("nan_binary.ply", to_ply_binary(points, g.quads, false)), Status::NonFiniteVertex, "vertex 4");
  // Tiny values are not overflow.
  EXPECT_EQ(load_mesh(file("tiny.obj", "v 0 0 1e-320\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").string()).V(0, 2), 1e-320);
}

TEST_F(IoTest, IndexOutOfRange) {
  expect_load_error(file("range.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 7 3\n"),
                    Status::IndexOutOfRange, "face 1 refers to vertex 7 but the file has 4 vertices");
  expect_load_error(
      file("range.ply", small_ply("float", "uchar int") + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 4 3\n"),
      Status::IndexOutOfRange, "face 1 refers to vertex 4 but the file has 4 vertices");
  expect_load_error(file("negative.ply", small_ply("float", "uchar int") + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n"
                                                                           "3 0 -1 3\n"),
                    Status::IndexOutOfRange, "face 1 refers to vertex -1 but the file has 4 vertices");
}

TEST_F(IoTest, TruncatedFiles) {
  const Grid g = make_grid(3, 3);
  const std::string off = to_off(g.points, g.quads);
  expect_load_error(file("cut.off", off.substr(0, off.size() * 2 / 3)), Status::ParseError, "truncated");
  const std::string ply = to_ply_binary(g.points, g.quads, false);
  expect_load_error(file("cut.ply", ply.substr(0, ply.size() - 7)), Status::ParseError, "truncated");
  expect_load_error(file("cut_vertices.ply", ply.substr(0, ply.find("end_header") + 40)), Status::ParseError,
                    "truncated");
  const std::string ascii_ply = to_ply_ascii(g.points, g.quads);
  expect_load_error(file("cut_ascii.ply", ascii_ply.substr(0, ascii_ply.size() - 12)), Status::ParseError, "truncated");
  expect_load_error(file("header_only.ply", ply.substr(0, 60)), Status::ParseError, "end_header");
  expect_load_error(file("ends_at_header.ply", ply.substr(0, ply.find("end_header") + 10)), Status::ParseError,
                    "truncated");
  const std::string stl = to_stl_binary(g.points, g.triangles);
  expect_load_error(file("cut.stl", stl.substr(0, 100)), Status::ParseError, "truncated");
}

TEST_F(IoTest, TooLarge) {
  const Grid g = make_grid(4, 4);
  const fs::path path = file("big.obj", to_obj(g.points, g.quads));
  LoadOptions small;
  small.max_file_bytes = 100;
  expect_load_error(path, Status::TooLarge, "max_file_bytes", small);
  small.max_file_bytes = fs::file_size(path);
  EXPECT_NO_THROW(load_mesh(path.string(), small));
  LoadOptions few;
  few.max_vertices = 10;
  expect_load_error(path, Status::TooLarge, "max_vertices", few);
  for (const auto& [name, contents] : std::vector<std::pair<std::string, std::string>>{
           {"big.ply", to_ply_binary(g.points, g.quads, false)}, {"big.stl", to_stl_binary(g.points, g.triangles)}}) {
    LoadOptions faces;
    faces.max_faces = 5;
    expect_load_error(file(name, contents), Status::TooLarge, "max_faces", faces);
  }
}

// ---------------------------------------------------------------------------------------
// Robustness: mutated files load or throw icutter::Error, nothing else (run this under
// -DICUTTER_SANITIZE=ON to catch memory errors too).

TEST_F(IoTest, MutatedFilesNeverCrash) {
  const Grid g = make_grid(3, 2);
  const std::vector<std::pair<std::string, std::string>> seeds = {
      {"m.obj", to_obj(g.points, g.quads)},
      {"m.off", to_off(g.points, g.quads, true)},
      {"a.ply", to_ply_ascii(g.points, g.quads)},
      {"b.ply", to_ply_binary(g.points, g.quads, false)},
      {"be.ply", to_ply_binary(g.points, g.quads, true)},
      {"b.off", to_off_binary(g.points, g.quads)},
      {"a.stl", to_stl_ascii(g.points, g.triangles)},
      {"b.stl", to_stl_binary(g.points, g.triangles)},
  };
  // ICUTTER_IO_FUZZ_ROUNDS=20000 (and ICUTTER_IO_FUZZ_SEED) for a longer run.
  const char* rounds_env = std::getenv("ICUTTER_IO_FUZZ_ROUNDS");
  const char* seed_env = std::getenv("ICUTTER_IO_FUZZ_SEED");
  const int rounds = rounds_env ? std::atoi(rounds_env) : 400;
  std::mt19937 rng(seed_env ? static_cast<unsigned>(std::atoi(seed_env)) : 12345u);
  static const char kAlphabet[] = "0123456789 -+.e\n\t/#fvnaiOFPLY\xff\x00";
  const std::string alphabet(kAlphabet, sizeof kAlphabet - 1);  // with the NUL
  int loaded = 0, refused = 0;
  for (const auto& [name, seed] : seeds) {
    for (int round = 0; round < rounds; ++round) {
      std::string data = seed;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits && !data.empty(); ++e) {
        const std::size_t at = rng() % data.size();
        switch (rng() % 5) {
          case 0:
            data[at] = alphabet[rng() % alphabet.size()];
            break;  // replace a byte
          case 1:
            data.insert(at, 1, alphabet[rng() % alphabet.size()]);
            break;  // insert one
          case 2:
            data.erase(at, 1 + rng() % 16);
            break;  // delete a run
          case 3:
            data.resize(at);
            break;  // truncate
          case 4:
            data.insert(at, data.substr(at / 2, 1 + rng() % 32));
            break;  // duplicate a run
        }
      }
      const fs::path path = file(name, data);
      try {
        const Mesh mesh = load_mesh(path.string());
        ++loaded;
        ASSERT_GT(mesh.face_count(), 0);
        for (int t = 0; t < mesh.face_count(); ++t)
          for (int k = 0; k < 3; ++k) ASSERT_TRUE(mesh.F(t, k) >= 0 && mesh.F(t, k) < mesh.vertex_count());
        ASSERT_TRUE(mesh.V.allFinite());
        ASSERT_TRUE(std::is_sorted(mesh.input_face.begin(), mesh.input_face.end()));
      } catch (const Error& e) {
        ++refused;
        const std::string message = e.what();
        ASSERT_FALSE(message.empty());
        ASSERT_EQ(message.find('\n'), std::string::npos) << message;
      } catch (const std::exception& e) {
        FAIL() << name << " round " << round << ": not an icutter::Error: " << e.what();
      }
    }
  }
  std::cout << "[mutated] " << loaded << " loaded, " << refused << " refused\n";
}

// ---------------------------------------------------------------------------------------
// Writers

TEST_F(IoTest, WriteObjAndPlyRoundTrip) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-1, 1);
  RowMatrixX3d V(50, 3);
  for (int i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) V(i, k) = uniform(rng) * std::pow(10.0, (i % 7) - 3);
  V.row(0) << 0.1, 1.0 / 3.0, -0.0;
  V.row(1) << 1e-300, -1e300, 4.9406564584124654e-324;
  V.row(2) << std::nextafter(1.0, 2.0), 123456789.123456789, -2.5;
  RowMatrixX3i F(48, 3);
  for (int t = 0; t < 48; ++t) F.row(t) << t, t + 1, t + 2;
  for (const std::string name : {"round.obj", "round.ply", "ROUND.OBJ"}) {
    SCOPED_TRACE(name);
    const fs::path path = dir_ / name;
    write_mesh(path.string(), V, F);
    LoadOptions off;
    off.weld = WeldMode::Off;
    const Mesh mesh = load_mesh(path.string(), off);
    ASSERT_EQ(mesh.vertex_count(), V.rows());
    ASSERT_EQ(mesh.face_count(), F.rows());
    for (int i = 0; i < V.rows(); ++i)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(mesh.V(i, k), V(i, k)) << "vertex " << i << " coordinate " << k;
    EXPECT_TRUE(mesh.F == F);
    EXPECT_EQ(mesh.input_face_count, 48);
  }
  write_obj((dir_ / "explicit.obj").string(), V, F);
  write_ply((dir_ / "explicit.ply").string(), V, F);
  EXPECT_EQ(read_bytes(dir_ / "explicit.ply").substr(0, 36), "ply\nformat binary_little_endian 1.0\n");
  EXPECT_EQ(load_mesh((dir_ / "explicit.obj").string()).face_count(), 48);
  // A minimal OBJ line holds the full precision.
  EXPECT_NE(read_bytes(dir_ / "explicit.obj").find("v 0.1 0.3333333333333333 -0\n"), std::string::npos);
}

TEST_F(IoTest, WriterErrors) {
  RowMatrixX3d V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  RowMatrixX3i F(1, 3);
  F << 0, 1, 2;
  std::string message;
  EXPECT_EQ(status_of([&] { write_mesh((dir_ / "x.stl").string(), V, F); }, &message), Status::UnsupportedFormat);
  const std::string no_dir = (dir_ / "no" / "such" / "dir" / "x.obj").string();
  EXPECT_EQ(status_of([&] { write_obj(no_dir, V, F); }, &message), Status::IoError);
  EXPECT_NE(message.find(no_dir), std::string::npos) << message;
  EXPECT_EQ(status_of([&] { write_seg(no_dir + ".seg", {1, 2}); }), Status::IoError);
  RowMatrixX3i bad(1, 3);
  bad << 0, 1, 3;
  EXPECT_EQ(status_of([&] { write_ply((dir_ / "bad.ply").string(), V, bad); }), Status::IndexOutOfRange);
  V(1, 1) = std::nan("");
  EXPECT_EQ(status_of([&] { write_obj((dir_ / "nan.obj").string(), V, F); }), Status::NonFiniteVertex);
}

TEST_F(IoTest, WriteFileAtomic) {
  const fs::path path = dir_ / "data.txt";
  write_file_atomic(path.string(), "first");
  EXPECT_EQ(read_bytes(path), "first");
  write_file_atomic(path.string(), std::string("second\0with a nul", 17));
  EXPECT_EQ(read_bytes(path), std::string("second\0with a nul", 17));
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "data.txt");
  }
  EXPECT_EQ(files, 1);  // no temporary left behind
  std::string message;
  fs::create_directory(dir_ / "a_folder");
  EXPECT_EQ(status_of([&] { write_file_atomic((dir_ / "a_folder").string(), "x"); }, &message), Status::IoError);
  EXPECT_NE(message.find("a_folder"), std::string::npos);
  EXPECT_EQ(status_of([&] { write_file_atomic((dir_ / "missing" / "f.txt").string(), "x"); }), Status::IoError);
  // Relative paths work too (temporary in the current folder).
  const fs::path cwd = fs::current_path();
  fs::current_path(dir_);
  write_file_atomic("relative.txt", "r");
  fs::current_path(cwd);
  EXPECT_EQ(read_bytes(dir_ / "relative.txt"), "r");
}

TEST_F(IoTest, SegRoundTrip) {
  const std::vector<int> labels = {0, 3, 3, 1, -2, 2147483647, 0};
  const fs::path path = dir_ / "labels.seg";
  write_seg(path.string(), labels);
  EXPECT_EQ(read_bytes(path), "0\n3\n3\n1\n-2\n2147483647\n0\n");
  EXPECT_EQ(read_seg(path.string()), labels);
  EXPECT_EQ(read_seg(file("crlf.seg", "1\r\n2\r\n 3 \r\n\r\n").string()), (std::vector<int>{1, 2, 3}));
  EXPECT_TRUE(read_seg(file("empty.seg", "").string()).empty());
  std::string message;
  EXPECT_EQ(status_of([&] { read_seg(file("bad.seg", "1\n2\nthree\n").string()); }, &message), Status::ParseError);
  EXPECT_EQ(message, "line 3 of the seg file is not an integer label: 'three'");
  EXPECT_EQ(status_of([&] { read_seg(file("frac.seg", "1.5\n").string()); }), Status::ParseError);
  EXPECT_EQ(status_of([&] { read_seg(file("big.seg", "99999999999\n").string()); }), Status::ParseError);
  EXPECT_EQ(status_of([&] { read_seg((dir_ / "missing.seg").string()); }), Status::FileNotFound);
}

// ---------------------------------------------------------------------------------------
// Real data (ICUTTER_DATA, default ../shared/data beside the repository); skipped when absent

std::size_t line_count(const fs::path& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n;
}

TEST(IoData, PsbModelMatchesTableAndSegmentation) {
  ICUTTER_REQUIRE_DATA(off, "psb/off/1.off");
  ICUTTER_REQUIRE_DATA(table, "psb/models.tsv");
  ICUTTER_REQUIRE_DATA(seg, "psb/seg/1/1_0.seg");
  long long nv = -1, nf = -1;
  std::ifstream in(table);
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string id;
    fields >> id;
    if (id == "1") fields >> nv >> nf;
  }
  ASSERT_GT(nf, 0) << "no row for model 1 in " << table;
  LoadReport report;
  const Mesh mesh = load_mesh(off.string(), {}, &report);
  EXPECT_EQ(mesh.input_face_count, nf);
  EXPECT_EQ(mesh.face_count(), nf);  // all triangles
  EXPECT_EQ(mesh.vertex_count(), nv);
  EXPECT_EQ(report.welded_vertices, 0);
  EXPECT_EQ(line_count(seg), static_cast<std::size_t>(nf));
  const std::vector<int> labels = read_seg(seg.string());
  EXPECT_EQ(labels.size(), static_cast<std::size_t>(mesh.input_face_count));
  EXPECT_EQ(input_face_labels(mesh, labels), labels);  // one triangle a face: labels map 1:1
}

TEST(IoData, ClassicModels) {
  {
    ICUTTER_REQUIRE_DATA(path, "models/feline_49864v.obj");
    const Mesh mesh = load_mesh(path.string());
    EXPECT_EQ(mesh.vertex_count(), 49864);
    EXPECT_EQ(mesh.face_count(), mesh.input_face_count);
  }
  {
    ICUTTER_REQUIRE_DATA(path, "models/horse.ply");  // binary little endian, float, normals
    LoadReport report;
    const Mesh mesh = load_mesh(path.string(), {}, &report);
    EXPECT_EQ(report.input_vertices, 48485);
    EXPECT_EQ(mesh.input_face_count, 96966);
    EXPECT_EQ(mesh.face_count(), 96966);
    EXPECT_TRUE(mesh.V.allFinite());
    EXPECT_EQ(component_count(mesh), 1);
  }
  {
    ICUTTER_REQUIRE_DATA(path, "models/bunny_34834v_COFF_holes.off");  // COFF with RGBA per vertex
    LoadReport report;
    const Mesh mesh = load_mesh(path.string(), {}, &report);
    EXPECT_EQ(report.input_vertices, 34834);
    EXPECT_EQ(mesh.input_face_count, 69451);
    EXPECT_EQ(mesh.vertex_count() + report.unreferenced_vertices + report.welded_vertices, 34834);
  }
}

TEST(IoData, MessyFilesLoadOrFailCleanly) {
  ICUTTER_REQUIRE_DATA(messy, "messy/ORIGIN.txt");
  const fs::path root = messy.parent_path();
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(root))
    if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 30u);
  int loaded = 0, refused = 0;
  for (const fs::path& path : files) {
    const std::string name = fs::relative(path, root).string();
    try {
      LoadReport report;
      const Mesh mesh = load_mesh(path.string(), {}, &report);
      ++loaded;
      std::cout << "[messy] loaded  " << name << ": " << mesh.vertex_count() << " vertices, " << mesh.face_count()
                << " triangles of " << mesh.input_face_count << " faces, " << component_count(mesh)
                << " components, dropped " << report.degenerate_faces_dropped << ", welded " << report.welded_vertices
                << ", unreferenced " << report.unreferenced_vertices << "\n";
      EXPECT_GT(mesh.face_count(), 0);
      EXPECT_TRUE(std::is_sorted(mesh.input_face.begin(), mesh.input_face.end()));
      EXPECT_EQ(mesh.vertex_count() + report.unreferenced_vertices + report.welded_vertices, report.input_vertices);
      if (name == "common-3d/stanford-bunny.obj") EXPECT_EQ(report.unreferenced_vertices, 1113);
      if (name == "thingi10k/43149.off") EXPECT_GT(report.welded_vertices, 40000);  // a soup: Auto welds
      if (name == "libigl/truck.obj") EXPECT_EQ(component_count(mesh), 50);
    } catch (const Error& e) {
      ++refused;
      std::cout << "[messy] refused " << name << ": " << status_name(e.status()) << ": " << e.what() << "\n";
      const bool mesh_file = path.extension() == ".obj" || path.extension() == ".off" || path.extension() == ".ply";
      if (!mesh_file) EXPECT_EQ(e.status(), Status::UnsupportedFormat) << name;
    }
  }
  std::cout << "[messy] " << loaded << " loaded, " << refused << " refused\n";
  EXPECT_GE(loaded, 30);
}

}  // namespace
}  // namespace icutter
