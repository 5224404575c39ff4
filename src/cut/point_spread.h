// The centroid and principal spread of a set of points, for the plane of the drawn cut
// (stroke_plane, refine.cpp) and how far a cut runs out of a plane (off_plane_ratio,
// cut.cpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace icutter::detail {

struct PointSpread {
  int count = 0;  // finite points
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();  // sum of (p - centre)(p - centre)^T
};

// for_each(visit) calls visit(p) on every point; non-finite points are skipped. Two passes
// (the centre, then the scatter about it), in the points' order.
template <class ForEach>
PointSpread point_spread(const ForEach& for_each) {
  PointSpread s;
  for_each([&](const Eigen::Vector3d& p) {
    if (p.allFinite()) s.centre += p, ++s.count;
  });
  if (s.count == 0) return s;
  s.centre /= s.count;
  for_each([&](const Eigen::Vector3d& p) {
    if (p.allFinite()) s.scatter += (p - s.centre) * (p - s.centre).transpose();
  });
  return s;
}

}  // namespace icutter::detail
