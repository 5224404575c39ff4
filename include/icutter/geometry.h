// Per-mesh differential geometry, computed once at load: vertex normals, principal
// curvatures, concavity, connected components and the edge list.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "icutter/mesh.h"

namespace icutter {

// Unit vertex normals, #V by 3: the angle-weighted average of the incident face normals,
// oriented outward per connected component (a component whose signed volume is negative
// is flipped, so inverted meshes get outward normals too). The signed volume only decides
// for components that are closed or nearly so ((boundary length)^2 <= area, e.g. a sphere
// with a few holes); a clearly open one (a height field, a hemisphere) keeps the
// orientation its faces give. Degenerate faces (zero area, or height < 1e-12 of the
// longest edge) contribute nothing; a vertex whose faces are all degenerate gets the
// normal of a neighbour, or (0, 0, 1) if it has none. Never NaN. Parallel, deterministic.
RowMatrixX3d vertex_normals(const Mesh& mesh, const std::vector<int>& component_of_vertex);

struct PrincipalCurvatures {
  Eigen::VectorXd kmin;  // #V, kmin <= kmax; positive where convex (outward normals)
  Eigen::VectorXd kmax;  // #V
};

// Principal curvatures by Rusinkiewicz 2004 ("Estimating curvatures and their derivatives
// on triangle meshes"): a second fundamental form per face fitted to the normal
// differences along its edges, averaged into each vertex frame with Voronoi-area weights
// (mixed areas per corner, Meyer et al.). normals: the outward vertex normals above; a
// sphere of radius r then gives kmin = kmax = +1/r. Vertices with no non-degenerate face
// get 0; never NaN. Parallel (TBB) and deterministic: the same bits on every run.
PrincipalCurvatures principal_curvatures(const Mesh& mesh, const RowMatrixX3d& normals);

enum class ConcavityRule {
  // Measured on the benchmark (docs/benchmark-history.md).
  MeanCurvature,  // [choice] H = (kmin + kmax) / 2 < 0, ALGORITHM.md's default
  MinCurvature,   // [choice] kmin < 0 (any concave direction)
  // [choice, default] kmin < -2 m, m the median of |kmin| over the mesh's vertices: concave
  // beyond the curvature noise of flat and gently bent surface, the same on any scale or
  // resolution of the shape. Only the creases get the low weight gamma = 0.1. A mesh that
  // is flat at more than half of its vertices (median 0) gets kmin < 0. O(#V).
  StrongMinCurvature,
};

// Per vertex: is it concave under `rule`. Empty input gives an empty result.
std::vector<char> concave_vertices(const PrincipalCurvatures& curvatures,
                                   ConcavityRule rule = ConcavityRule::StrongMinCurvature);

struct Components {
  std::vector<int> of_vertex;  // #V component id, 0..count-1, in order of first vertex
  std::vector<int> of_face;    // #F component id
  int count = 0;
};

// Connected components through shared vertices.
Components connected_components(const Mesh& mesh);

// Unique undirected edges, #E by 2 with (i < j), sorted; for each face its three edge ids
// (edge k of face f joins F(f,k) and F(f,(k+1)%3)); and for each edge the faces that hold
// it, ascending (one at a boundary, more than two at a non-manifold edge). O(F).
struct EdgeTopology {
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> edges;
  RowMatrixX3i face_edges;
  std::vector<int> edge_face_start;  // #E + 1: edge e's faces are edge_faces[start[e], start[e + 1])
  std::vector<int> edge_faces;       // 3 #F face ids
};
EdgeTopology edge_topology(const Mesh& mesh);

// Triangle areas, #F.
Eigen::VectorXd face_areas(const Mesh& mesh);

// Everything above, computed once per mesh.
struct MeshGeometry {
  Components components;
  EdgeTopology topology;
  RowMatrixX3d normals;
  PrincipalCurvatures curvatures;
  std::vector<char> concave;
  Eigen::VectorXd face_area;
  double mean_edge_length = 0;  // over the unique edges
};

MeshGeometry compute_geometry(const Mesh& mesh, ConcavityRule rule = ConcavityRule::StrongMinCurvature);

}  // namespace icutter
