// A hash grid's cell of a point and that cell's key, for the stroke grids of the isoline
// score (cut.cpp) and of the refined cut (refine.cpp).
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace icutter::detail {

// Clamped so that far or huge coordinates (1e7 at a millimetre cell) stay in int range.
inline Eigen::Vector3i grid_cell(const Eigen::Vector3d& p, double cell_size) {
  return (p / cell_size).array().floor().cwiseMax(-1e6).cwiseMin(1e6).cast<int>();
}

// 21 bits a coordinate: cells 2^21 apart share a key (their points are then only tested,
// never wrongly accepted).
inline std::uint64_t grid_key(const Eigen::Vector3i& c) {
  return (std::uint64_t(std::uint32_t(c.x()) & 0x1fffff) << 42) |
         (std::uint64_t(std::uint32_t(c.y()) & 0x1fffff) << 21) | (std::uint64_t(std::uint32_t(c.z()) & 0x1fffff));
}

}  // namespace icutter::detail
