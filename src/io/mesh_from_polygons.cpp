// Polygon soup to Mesh: validation, welding, triangulation, compaction.
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "icutter/io.h"
#include "icutter/status.h"

namespace icutter {
namespace {

using Point = std::array<double, 3>;
using Triangle = std::array<int, 3>;

// Ear clipping of one simple polygon in the plane of its Newell normal, so a non-convex
// polygon gives triangles inside it (a fan from the first corner does not). Convex
// polygons come out as the fan from their first corner. When no ear can be found (the
// polygon self-intersects, or is degenerate: collinear, or no well-defined plane), the rest
// is triangulated as a fan. Triangles keep the polygon's winding.
class EarClipper {
 public:
  void triangulate(const std::vector<int>& poly, const std::vector<Point>& points, std::vector<Triangle>& out) {
    const int n = static_cast<int>(poly.size());
    // Newell normal, relative to the first corner for precision.
    const Point& o = points[poly[0]];
    double normal[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
      const Point& p = points[poly[i]];
      const Point& q = points[poly[(i + 1) % n]];
      const double a[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
      const double b[3] = {q[0] - o[0], q[1] - o[1], q[2] - o[2]};
      normal[0] += (a[1] - b[1]) * (a[2] + b[2]);
      normal[1] += (a[2] - b[2]) * (a[0] + b[0]);
      normal[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    const double length = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (!(length > 0) || !std::isfinite(length)) return fan(poly, 0, out);
    for (double& c : normal) c /= length;
    // Basis (u, v) of the plane with u x v = normal, so the projection of a polygon that
    // winds counter-clockwise around the normal is counter-clockwise in 2D.
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::fabs(normal[k]) < std::fabs(normal[axis])) axis = k;
    double e[3] = {0, 0, 0};
    e[axis] = 1;
    double u[3] = {normal[1] * e[2] - normal[2] * e[1], normal[2] * e[0] - normal[0] * e[2],
                   normal[0] * e[1] - normal[1] * e[0]};
    const double ul = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (double& c : u) c /= ul;
    const double v[3] = {normal[1] * u[2] - normal[2] * u[1], normal[2] * u[0] - normal[0] * u[2],
                         normal[0] * u[1] - normal[1] * u[0]};
    xy_.resize(n);
    for (int i = 0; i < n; ++i) {
      const Point& p = points[poly[i]];
      const double d[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
      xy_[i] = {d[0] * u[0] + d[1] * u[1] + d[2] * u[2], d[0] * v[0] + d[1] * v[1] + d[2] * v[2]};
    }

    prev_.resize(n);
    next_.resize(n);
    removed_.assign(n, 0);
    reflex_.assign(n, 0);
    reflex_list_.clear();
    for (int i = 0; i < n; ++i) {
      prev_[i] = (i + n - 1) % n;
      next_[i] = (i + 1) % n;
    }
    for (int i = 0; i < n; ++i) update_reflex(i);

    int remaining = n;
    int i = 1 % n;  // starting at corner 1 makes a convex polygon come out as the fan from corner 0
    int since_last_ear = 0;
    while (remaining > 3) {
      if (since_last_ear > remaining) return fan_remaining(poly, i, out);
      const int a = prev_[i], c = next_[i];
      if (is_ear(a, i, c)) {
        out.push_back({poly[a], poly[i], poly[c]});
        removed_[i] = 1;
        next_[a] = c;
        prev_[c] = a;
        --remaining;
        update_reflex(a);
        update_reflex(c);
        since_last_ear = 0;
        i = c;
      } else {
        i = next_[i];
        ++since_last_ear;
      }
    }
    out.push_back({poly[prev_[i]], poly[i], poly[next_[i]]});
  }

 private:
  using P2 = std::array<double, 2>;

  static double orient(const P2& a, const P2& b, const P2& c) {
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
  }

  // A corner is reflex (or flat) when it does not turn left; only such corners can lie
  // inside a candidate ear.
  void update_reflex(int i) {
    const bool r = orient(xy_[prev_[i]], xy_[i], xy_[next_[i]]) <= 0;
    if (r && !reflex_[i]) reflex_list_.push_back(i);
    reflex_[i] = r;
  }

  bool is_ear(int a, int b, int c) const {
    const P2 &pa = xy_[a], &pb = xy_[b], &pc = xy_[c];
    if (!(orient(pa, pb, pc) > 0)) return false;
    for (int r : reflex_list_) {
      if (removed_[r] || !reflex_[r] || r == a || r == b || r == c) continue;
      const P2& p = xy_[r];
      if (p == pa || p == pb || p == pc) continue;  // a repeated corner touching the ear
      if (orient(pa, pb, p) >= 0 && orient(pb, pc, p) >= 0 && orient(pc, pa, p) >= 0) return false;
    }
    return true;
  }

  static void fan(const std::vector<int>& poly, int start, std::vector<Triangle>& out) {
    const int n = static_cast<int>(poly.size());
    for (int k = 1; k + 1 < n; ++k) out.push_back({poly[start], poly[(start + k) % n], poly[(start + k + 1) % n]});
  }

  void fan_remaining(const std::vector<int>& poly, int start, std::vector<Triangle>& out) const {
    for (int j = next_[start]; next_[j] != start; j = next_[j]) out.push_back({poly[start], poly[j], poly[next_[j]]});
  }

  std::vector<P2> xy_;
  std::vector<int> prev_, next_, reflex_list_;
  std::vector<char> removed_, reflex_;
};

std::string point_text(const Point& p) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "(%g, %g, %g)", p[0], p[1], p[2]);
  return buffer;
}

}  // namespace

Mesh mesh_from_polygons(const std::vector<std::array<double, 3>>& points,
                        const std::vector<std::vector<std::size_t>>& polygons, bool weld, LoadReport* report) {
  const std::size_t np = points.size(), nf = polygons.size();
  if (np == 0) throw Error(Status::EmptyMesh, "the mesh has no vertices");
  if (nf == 0) throw Error(Status::EmptyMesh, "the mesh has no faces");
  if (np > static_cast<std::size_t>(INT_MAX))
    throw Error(Status::TooLarge, "the mesh has " + std::to_string(np) + " vertices, more than a mesh can index");
  if (nf > static_cast<std::size_t>(INT_MAX))
    throw Error(Status::TooLarge, "the mesh has " + std::to_string(nf) + " faces, more than a mesh can index");
  for (std::size_t i = 0; i < np; ++i)
    if (!std::isfinite(points[i][0]) || !std::isfinite(points[i][1]) || !std::isfinite(points[i][2]))
      throw Error(Status::NonFiniteVertex,
                  "vertex " + std::to_string(i) + " has a non-finite coordinate " + point_text(points[i]));
  std::size_t triangle_bound = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    for (std::size_t index : polygons[f])
      if (index >= np) {
        // A negative index read as a size_t (PLY int lists) shows as the negative number.
        const std::string shown = index > static_cast<std::size_t>(LLONG_MAX)
                                      ? std::to_string(static_cast<long long>(index))
                                      : std::to_string(index);
        throw Error(Status::IndexOutOfRange, "face " + std::to_string(f) + " refers to vertex " + shown +
                                                 " but the file has " + std::to_string(np) + " vertices");
      }
    triangle_bound += polygons[f].size() > 2 ? polygons[f].size() - 2 : 0;
  }
  if (triangle_bound > static_cast<std::size_t>(INT_MAX))
    throw Error(Status::TooLarge, "the faces triangulate into more triangles than a mesh can index");

  // Welding: every referenced point maps to the lowest-indexed referenced point at exactly
  // the same position (-0.0 and 0.0 compare equal, so they weld).
  std::vector<int> rep(np);
  std::iota(rep.begin(), rep.end(), 0);
  if (weld) {
    std::vector<char> referenced(np, 0);
    for (const auto& polygon : polygons)
      for (std::size_t index : polygon) referenced[index] = 1;
    std::vector<int> order;
    order.reserve(np);
    for (std::size_t i = 0; i < np; ++i)
      if (referenced[i]) order.push_back(static_cast<int>(i));
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const Point &p = points[a], &q = points[b];
      if (p[0] != q[0]) return p[0] < q[0];
      if (p[1] != q[1]) return p[1] < q[1];
      if (p[2] != q[2]) return p[2] < q[2];
      return a < b;
    });
    for (std::size_t begin = 0; begin < order.size();) {
      std::size_t end = begin + 1;
      while (end < order.size() && points[order[end]] == points[order[begin]]) rep[order[end++]] = order[begin];
      begin = end;
    }
  }

  // Faces: corners after welding, consecutive repeats removed; fewer than 3 distinct
  // corners: dropped. Triangles keep the input face order.
  std::vector<Triangle> triangles;
  triangles.reserve(nf);
  std::vector<int> triangle_face;
  triangle_face.reserve(nf);
  std::vector<int> dropped;
  int polygons_triangulated = 0;
  std::vector<int> corners, distinct;
  std::vector<Triangle> pieces;
  EarClipper clipper;
  for (std::size_t f = 0; f < nf; ++f) {
    corners.clear();
    for (std::size_t index : polygons[f]) {
      const int r = rep[index];
      if (corners.empty() || corners.back() != r) corners.push_back(r);
    }
    while (corners.size() > 1 && corners.front() == corners.back()) corners.pop_back();
    distinct = corners;
    std::sort(distinct.begin(), distinct.end());
    const std::size_t distinct_count = std::unique(distinct.begin(), distinct.end()) - distinct.begin();
    pieces.clear();
    if (distinct_count >= 3) {
      if (corners.size() == 3) {
        pieces.push_back({corners[0], corners[1], corners[2]});
      } else {
        clipper.triangulate(corners, points, pieces);
        // A polygon that visits a corner twice can give triangles with a repeated corner.
        pieces.erase(std::remove_if(pieces.begin(), pieces.end(),
                                    [](const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[2] == t[0]; }),
                     pieces.end());
        if (!pieces.empty()) ++polygons_triangulated;
      }
    }
    if (pieces.empty()) {
      dropped.push_back(static_cast<int>(f));
      continue;
    }
    for (const Triangle& t : pieces) {
      triangles.push_back(t);
      triangle_face.push_back(static_cast<int>(f));
    }
  }
  if (triangles.empty())
    throw Error(Status::EmptyMesh, "no usable triangle: all " + std::to_string(nf) + " faces are degenerate");

  // Compaction: keep the vertices that some triangle uses, in input order.
  std::vector<int> new_index(np, -1);
  for (const Triangle& t : triangles)
    for (int k = 0; k < 3; ++k) new_index[t[k]] = 0;
  Mesh mesh;
  int nv = 0;
  for (std::size_t i = 0; i < np; ++i)
    if (new_index[i] == 0) {
      new_index[i] = nv++;
      mesh.input_vertex.push_back(static_cast<int>(i));
    }
  mesh.V.resize(nv, 3);
  for (int i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) mesh.V(i, k) = points[mesh.input_vertex[i]][k];
  mesh.F.resize(static_cast<int>(triangles.size()), 3);
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) mesh.F(static_cast<int>(t), k) = new_index[triangles[t][k]];
  mesh.input_face = std::move(triangle_face);
  mesh.input_face_count = static_cast<int>(nf);
  for (int f : dropped) {
    int vertex = -1;
    for (std::size_t index : polygons[f])
      if (new_index[rep[index]] >= 0) {
        vertex = new_index[rep[index]];
        break;
      }
    mesh.dropped_faces.emplace_back(f, vertex);
  }

  if (report) {
    int welded = 0;
    for (std::size_t i = 0; i < np; ++i)
      if (rep[i] != static_cast<int>(i) && new_index[rep[i]] >= 0) ++welded;
    report->input_vertices = static_cast<int>(np);
    report->input_faces = static_cast<int>(nf);
    report->polygons_triangulated = polygons_triangulated;
    report->degenerate_faces_dropped = static_cast<int>(dropped.size());
    report->welded_vertices = welded;
    report->unreferenced_vertices = static_cast<int>(np) - nv - welded;
  }
  return mesh;
}

}  // namespace icutter
