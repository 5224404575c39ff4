// Principal curvatures after Rusinkiewicz, "Estimating curvatures and their derivatives on
// triangle meshes" (3DPVT 2004), as in trimesh2's TriMesh_curvature.cc.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "geometry_internal.h"
#include "icutter/geometry.h"

namespace icutter {

namespace {

using Eigen::Vector3d;

// An orthonormal tangent frame (u, v) with u x v = n, from n alone (deterministic).
void tangent_frame(const Vector3d& n, Vector3d& u, Vector3d& v) {
  const Vector3d axis = std::abs(n.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  u = (axis - axis.dot(n) * n).normalized();
  v = n.cross(u);
}

// Rotates the frame (old_u, old_v) about old_u x old_v x new_norm so that its normal
// becomes new_norm (unit); the rotation that moves one normal to the other the least.
void rotate_frame(const Vector3d& old_u, const Vector3d& old_v, const Vector3d& new_norm, Vector3d& new_u,
                  Vector3d& new_v) {
  new_u = old_u;
  new_v = old_v;
  const Vector3d old_norm = old_u.cross(old_v);
  const double ndot = old_norm.dot(new_norm);
  if (ndot <= -1.0) {
    new_u = -new_u;
    new_v = -new_v;
    return;
  }
  const Vector3d perp_old = new_norm - ndot * old_norm;
  const Vector3d dperp = (old_norm + new_norm) / (1.0 + ndot);
  new_u -= dperp * new_u.dot(perp_old);
  new_v -= dperp * new_v.dot(perp_old);
}

// The tensor (ku, kuv, kv) in frame (old_u, old_v), re-expressed in frame (new_u, new_v).
void project_tensor(const Vector3d& old_u, const Vector3d& old_v, double old_ku, double old_kuv, double old_kv,
                    const Vector3d& new_u, const Vector3d& new_v, double& ku, double& kuv, double& kv) {
  Vector3d r_new_u, r_new_v;
  rotate_frame(new_u, new_v, old_u.cross(old_v), r_new_u, r_new_v);
  const double u1 = r_new_u.dot(old_u), v1 = r_new_u.dot(old_v);
  const double u2 = r_new_v.dot(old_u), v2 = r_new_v.dot(old_v);
  ku = old_ku * u1 * u1 + old_kuv * (2.0 * u1 * v1) + old_kv * v1 * v1;
  kuv = old_ku * u1 * u2 + old_kuv * (u1 * v2 + u2 * v1) + old_kv * v1 * v2;
  kv = old_ku * u2 * u2 + old_kuv * (2.0 * u2 * v2) + old_kv * v2 * v2;
}

// Per face: its frame, the fitted second fundamental form and the mixed (Meyer) area of
// each corner.
struct FaceTensor {
  Vector3d t, b;
  double ku = 0, kuv = 0, kv = 0;
  double corner_area[3] = {0, 0, 0};
  bool valid = false;
};

FaceTensor fit_face(const Mesh& mesh, const RowMatrixX3d& normals, int f) {
  FaceTensor result;
  if (detail::degenerate_face(mesh, f)) return result;
  const Vector3d p[3] = {mesh.V.row(mesh.F(f, 0)), mesh.V.row(mesh.F(f, 1)), mesh.V.row(mesh.F(f, 2))};
  const Vector3d n[3] = {normals.row(mesh.F(f, 0)), normals.row(mesh.F(f, 1)), normals.row(mesh.F(f, 2))};
  // Edge j is opposite corner j.
  const Vector3d e[3] = {p[2] - p[1], p[0] - p[2], p[1] - p[0]};

  // Mixed areas per corner (Meyer et al. 2003), as in trimesh2's need_pointareas.
  const double area = 0.5 * e[0].cross(e[1]).norm();
  const double l2[3] = {e[0].squaredNorm(), e[1].squaredNorm(), e[2].squaredNorm()};
  const double ew[3] = {l2[0] * (l2[1] + l2[2] - l2[0]), l2[1] * (l2[2] + l2[0] - l2[1]),
                        l2[2] * (l2[0] + l2[1] - l2[2])};
  double* corner = result.corner_area;
  if (ew[0] <= 0) {
    corner[1] = -0.25 * l2[2] * area / e[0].dot(e[2]);
    corner[2] = -0.25 * l2[1] * area / e[0].dot(e[1]);
    corner[0] = area - corner[1] - corner[2];
  } else if (ew[1] <= 0) {
    corner[2] = -0.25 * l2[0] * area / e[1].dot(e[0]);
    corner[0] = -0.25 * l2[2] * area / e[1].dot(e[2]);
    corner[1] = area - corner[2] - corner[0];
  } else if (ew[2] <= 0) {
    corner[0] = -0.25 * l2[1] * area / e[2].dot(e[1]);
    corner[1] = -0.25 * l2[0] * area / e[2].dot(e[0]);
    corner[2] = area - corner[0] - corner[1];
  } else {
    const double scale = 0.5 * area / (ew[0] + ew[1] + ew[2]);
    for (int j = 0; j < 3; ++j) corner[j] = scale * (ew[(j + 1) % 3] + ew[(j + 2) % 3]);
  }
  for (int j = 0; j < 3; ++j)
    if (!(std::isfinite(corner[j]) && corner[j] > 0)) corner[j] = 0;

  // Face frame.
  const Vector3d t = e[0].normalized();
  const Vector3d face_n = e[0].cross(e[1]).normalized();
  const Vector3d b = face_n.cross(t).normalized();

  // Least squares: II [u v]^T = [dn.t dn.b]^T along the three edges, unknowns (ku, kuv, kv).
  double m[3] = {0, 0, 0};
  double w00 = 0, w01 = 0, w22 = 0;
  for (int j = 0; j < 3; ++j) {
    const double u = e[j].dot(t), v = e[j].dot(b);
    w00 += u * u;
    w01 += u * v;
    w22 += v * v;
    const Vector3d dn = n[(j + 2) % 3] - n[(j + 1) % 3];  // along e[j] = p[j+2] - p[j+1]
    const double dnu = dn.dot(t), dnv = dn.dot(b);
    m[0] += dnu * u;
    m[1] += dnu * v + dnv * u;
    m[2] += dnv * v;
  }
  Eigen::Matrix3d w;
  w << w00, w01, 0, w01, w00 + w22, w01, 0, w01, w22;
  const Eigen::Vector3d x = w.ldlt().solve(Eigen::Vector3d(m[0], m[1], m[2]));
  if (!x.allFinite()) return result;
  result.t = t;
  result.b = b;
  result.ku = x[0];
  result.kuv = x[1];
  result.kv = x[2];
  result.valid = true;
  return result;
}

}  // namespace

PrincipalCurvatures principal_curvatures(const Mesh& mesh, const RowMatrixX3d& normals) {
  const int nv = mesh.vertex_count();
  const int nf = mesh.face_count();
  std::vector<FaceTensor> faces(nf);
  tbb::parallel_for(tbb::blocked_range<int>(0, nf), [&](const tbb::blocked_range<int>& range) {
    for (int f = range.begin(); f != range.end(); ++f) faces[f] = fit_face(mesh, normals, f);
  });

  const detail::VertexFaces adjacency = detail::vertex_faces(mesh);
  PrincipalCurvatures curvatures;
  curvatures.kmin = Eigen::VectorXd::Zero(nv);
  curvatures.kmax = Eigen::VectorXd::Zero(nv);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv), [&](const tbb::blocked_range<int>& range) {
    for (int vertex = range.begin(); vertex != range.end(); ++vertex) {
      Vector3d n = normals.row(vertex);
      const double length = n.norm();
      if (!(length > 0) || !std::isfinite(length)) continue;
      n /= length;
      Vector3d u, v;
      tangent_frame(n, u, v);
      // Gather from the incident faces in a fixed order, weighted by the corner's mixed area.
      double ku = 0, kuv = 0, kv = 0, weight = 0;
      for (int i = adjacency.start[vertex]; i < adjacency.start[vertex + 1]; ++i) {
        const FaceTensor& face = faces[adjacency.corner[i] / 3];
        const double area = face.corner_area[adjacency.corner[i] % 3];
        if (!face.valid || area <= 0) continue;
        double fku, fkuv, fkv;
        project_tensor(face.t, face.b, face.ku, face.kuv, face.kv, u, v, fku, fkuv, fkv);
        ku += area * fku;
        kuv += area * fkuv;
        kv += area * fkv;
        weight += area;
      }
      if (!(weight > 0)) continue;
      ku /= weight;
      kuv /= weight;
      kv /= weight;
      const double mean = 0.5 * (ku + kv);
      const double radius = std::hypot(0.5 * (ku - kv), kuv);
      const double kmin = mean - radius, kmax = mean + radius;
      if (std::isfinite(kmin) && std::isfinite(kmax)) {
        curvatures.kmin[vertex] = kmin;
        curvatures.kmax[vertex] = kmax;
      }
    }
  });
  return curvatures;
}

}  // namespace icutter
