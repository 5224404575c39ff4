// First-hit ray casting against a mesh (Embree 3). Owns the Embree device and scene.
// Embree works in float; each hit is recomputed in double on the mesh itself.
#pragma once

#include <memory>
#include <optional>

#include "icutter/camera.h"
#include "icutter/mesh.h"

namespace icutter {

struct Hit {
  int face = -1;                // triangle index into Mesh::F
  Eigen::Vector3d point;        // world position, on the face: the barycentric combination
  Eigen::Vector3d barycentric;  // weights of F(face, 0..2), non-negative, summing to 1
  double distance = 0;          // along the ray, from its origin
  // The face's vertex nearest to the hit point (the paper's projected vertex).
  int nearest_vertex = -1;
};

class RayCaster {
 public:
  // Builds the scene; the mesh must outlive the caster. An empty mesh gives a caster whose
  // rays all miss. Throws Error(NumericalFailure) with Embree's message when Embree fails,
  // Error(IndexOutOfRange) for a face index outside V, Error(NonFiniteVertex) for a vertex
  // that is not finite as a float.
  explicit RayCaster(const Mesh& mesh);
  ~RayCaster();
  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // The nearest hit with distance in [0, inf); back faces count (no culling). nullopt when
  // the ray misses, is not finite, or the caster was moved from. Safe to call from several
  // threads at once.
  std::optional<Hit> first_hit(const Ray& ray) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace icutter
