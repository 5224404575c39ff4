// Isolines of a piecewise-linear vertex field, and the connected regions of a superlevel
// set, restricted to a set of faces (a segment).
#pragma once

#include <Eigen/Core>
#include <map>
#include <vector>

#include "icutter/geometry.h"

namespace icutter {

// A point of an isoline on mesh edge (v0, v1): position = (1 - t) V(v0) + t V(v1).
struct EdgePoint {
  int v0 = -1, v1 = -1;
  double t = 0;
  Eigen::Vector3d position;
};

struct Polyline {
  std::vector<EdgePoint> points;
  bool closed = false;  // the last point joins the first
  double length() const;
};

// A connected region of {F >= value} within the faces where face_mask is set. A face is in
// the region when some point of it has F >= value; two such faces are connected through a
// shared edge that has such a point.
struct LevelRegion {
  std::vector<int> faces;          // triangle ids, sorted
  std::vector<Polyline> boundary;  // the isoline F = value around it, as loops or open lines
  double length = 0;               // of the boundary
};

// All connected regions of {F >= value} in the masked faces (#F mask, 1 = inside).
std::vector<LevelRegion> superlevel_regions(const Mesh& mesh, const EdgeTopology& topology,
                                            const Eigen::VectorXd& field, double value,
                                            const std::vector<char>& face_mask);

// Points every `spacing` along the polylines by arc length (at least one per polyline),
// each with the linear interpolation of `vertex_values` along its edge. Returns the values.
std::vector<double> sample_along(const std::vector<Polyline>& lines, const Eigen::VectorXd& vertex_values,
                                 double spacing);

// Chains directed edges (from -> to vertex) into closed loops of at least three vertices;
// chains that do not close (open boundaries, non-manifold spots) are left out.
std::vector<std::vector<int>> closed_loops(std::multimap<int, int> next);

}  // namespace icutter
