// First-hit ray casting against a mesh (Embree 3). Owns the Embree device and scene.
#pragma once

#include "icutter/camera.h"
#include "icutter/mesh.h"

#include <memory>
#include <optional>

namespace icutter {

struct Hit {
  int face = -1;              // triangle index into Mesh::F
  Eigen::Vector3d point;      // world position
  Eigen::Vector3d barycentric;  // weights of F(face, 0..2)
  double distance = 0;        // along the ray
  // The face's vertex nearest to the hit point (the paper's projected vertex).
  int nearest_vertex = -1;
};

class RayCaster {
 public:
  explicit RayCaster(const Mesh& mesh);  // builds the scene; the mesh must outlive it
  ~RayCaster();
  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  std::optional<Hit> first_hit(const Ray& ray) const;  // nullopt: the ray misses

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace icutter
