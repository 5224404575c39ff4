// Isolines of a piecewise-linear vertex field, and the connected regions of a superlevel
// set, restricted to a set of faces (a segment).
#pragma once

#include <Eigen/Core>
#include <array>
#include <map>
#include <vector>

#include "icutter/geometry.h"

namespace icutter {

// A point of an isoline on mesh edge (v0, v1): position = (1 - t) V(v0) + t V(v1).
struct EdgePoint {
  int v0 = -1, v1 = -1;
  int edge = -1;  // the edge's row in EdgeTopology::edges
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
  std::vector<int> faces;          // triangle ids, sorted (superlevel_sweep leaves it empty)
  int face_count = 0;              // of the region
  int first_face = -1;             // its smallest triangle id
  std::vector<Polyline> boundary;  // the isoline F = value around it, as loops or open lines
  double length = 0;               // of the boundary
};

// All connected regions of {F >= value} in the masked faces (#F mask, 1 = inside), in
// order of their first face. One pass over the faces per call.
std::vector<LevelRegion> superlevel_regions(const Mesh& mesh, const EdgeTopology& topology,
                                            const Eigen::VectorXd& field, double value,
                                            const std::vector<char>& face_mask);

// Scratch buffers of superlevel_sweep, kept between calls so that a stroke allocates
// nothing the size of the mesh. One per thread.
struct SweepWorkspace {
  std::vector<int> level, parent, size, region_of_root, point_of_edge, query_at;
  std::vector<std::array<int, 2>> query_faces;          // (query, masked face at it)
  std::vector<std::vector<int>> crossing;               // per value: the faces its isoline crosses
  std::vector<std::vector<std::array<int, 2>>> unions;  // per value: the face pairs that join there
  // isoline_candidates' floods of each candidate's rest: per face, its flood (-1 between
  // calls), and the candidate region a face is in (when a value has several regions).
  std::vector<int> piece_label, region_mark;
  int region_stamp = 0;
};

struct SuperlevelSet {
  double value = 0;
  // The regions of {F >= value} that the isoline bounds or a query vertex is assigned to, each
  // with boundary, face_count and first_face, but no face list; in order of first face.
  std::vector<LevelRegion> regions;
  // Per query vertex: its region, -1 when F < value. Where faces meet at the vertex without
  // an edge, it is the region (of those holding it) that comes last.
  std::vector<int> region_of_query;
};

// The regions of {F >= v} for every value in `values` (ascending), in one sweep over the
// masked faces from the highest value down: a union-find that only grows, and isolines
// traced through the faces they cross only. The regions equal those of superlevel_regions
// at each value. query_vertices: vertices whose region is wanted (they should lie on a
// masked face; one that does not gets -1).
std::vector<SuperlevelSet> superlevel_sweep(const Mesh& mesh, const EdgeTopology& topology,
                                            const Eigen::VectorXd& field, const std::vector<double>& values,
                                            const std::vector<char>& face_mask, const std::vector<int>& query_vertices,
                                            SweepWorkspace* workspace = nullptr);

// The triangles of the region of {F >= value} in the masked faces that holds `seed_face`
// (which must be masked and have a vertex with F >= value), sorted. O(region).
std::vector<int> superlevel_region_faces(const Mesh& mesh, const EdgeTopology& topology, const Eigen::VectorXd& field,
                                         double value, const std::vector<char>& face_mask, int seed_face);

// Points every `spacing` along the polylines by arc length (at least one per polyline),
// each with the linear interpolation of `vertex_values` along its edge. Returns the values.
std::vector<double> sample_along(const std::vector<Polyline>& lines, const Eigen::VectorXd& vertex_values,
                                 double spacing);

// A path of mesh vertices along mesh edges.
struct EdgeChain {
  std::vector<int> vertices;
  bool closed = false;  // the last vertex joins the first
};

// Chains directed edges (from -> to vertex) into paths: open chains first (each from a
// vertex that no edge leads to), then closed loops. Where several edges leave a vertex
// (non-manifold spots) the chain takes the first and the others start chains of their own.
std::vector<EdgeChain> chain_edges(std::multimap<int, int> next);

// Chains directed edges into closed loops of at least three vertices, each started at the
// smallest vertex left; chains that do not close (open boundaries, non-manifold spots) are
// left out.
std::vector<std::vector<int>> closed_loops(std::multimap<int, int> next);

// Per edge (#E), how many faces marked in part_faces (#F) use it, and how many other faces
// (marked in within, when given).
void part_edge_face_counts(const Mesh& mesh, const EdgeTopology& topology, const std::vector<char>& part_faces,
                           const std::vector<char>* within, std::vector<int>& in_part, std::vector<int>& outside);

// The directed edges (as the part's faces see them) between faces marked in part_faces
// (#F) and the other faces, from -> to. within (#F, optional): only edges to faces marked
// there count (the part's boundary with the rest of a region, e.g. what is left of a mesh
// after some parts were cut off). An edge that two part faces share is no boundary.
// faces (optional): only the edges of these faces are looked at (a boundary edge counts
// when either of its faces is listed), in O(their count), not O(#F + #E).
std::multimap<int, int> part_boundary_edges(const Mesh& mesh, const EdgeTopology& topology,
                                            const std::vector<char>& part_faces,
                                            const std::vector<char>* within = nullptr,
                                            const std::vector<int>* faces = nullptr);

// closed_loops of part_boundary_edges.
std::vector<std::vector<int>> part_boundary_loops(const Mesh& mesh, const EdgeTopology& topology,
                                                  const std::vector<char>& part_faces,
                                                  const std::vector<char>* within = nullptr);

}  // namespace icutter
