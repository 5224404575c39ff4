// The FORMATS.md camera: a look-at perspective camera or explicit OpenGL matrices.
// Pixels are continuous, (0, 0) the top-left corner, x right, y down:
// NDC x = 2 px / width - 1, NDC y = 1 - 2 py / height (clip space [-1, 1], camera looking
// down -Z). A Camera is immutable once built and safe to share between threads.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <optional>

namespace icutter {

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  // unit
};

class Camera {
 public:
  // Throws Error(InvalidCamera) when the camera cannot map pixels to rays: a size <= 0 or
  // > 100000, eye equal to target, up zero or parallel to the view direction, fov outside
  // (0, 180), non-finite numbers, or singular matrices.
  // look_at is gluLookAt + gluPerspective (aspect = width / height); near and far are
  // dist * 1e-3 and dist * 1e3 (dist = |target - eye|). Ray casting does not depend on them.
  static Camera look_at(int width, int height, const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                        const Eigen::Vector3d& up, double fov_y_deg);
  // view, projection: 4x4 (three.js matrixWorldInverse / projectionMatrix; their .elements
  // are column-major, as is Eigen's storage). Perspective or orthographic.
  static Camera from_matrices(int width, int height, const Eigen::Matrix4d& view, const Eigen::Matrix4d& projection);
  // Either form of FORMATS.md ("width", "height" and either "eye", "target", "up",
  // "fov_y_deg" or "view", "projection"; both forms at once is an error). Throws
  // Error(InvalidCutFile, "camera.<key> ...") for a missing key or a wrong type and
  // Error(InvalidCamera) for a degenerate camera.
  static Camera from_json(const nlohmann::json& json);
  nlohmann::json to_json() const;  // the matrix form; from_json(to_json()) gives the same camera

  int width() const { return width_; }
  int height() const { return height_; }
  const Eigen::Matrix4d& view() const { return view_; }
  const Eigen::Matrix4d& projection() const { return projection_; }

  // The ray through a pixel, from the near plane into the scene: NDC (x, y, -1) and
  // (x, y, 1) unprojected, origin the near point, direction towards the far point.
  // All NaN when the pixel has no ray (only possible far outside the image).
  Ray ray(double px, double py) const;
  // The pixel a world point projects to (possibly outside the image); nullopt behind the
  // camera (clip w <= 0; never for an orthographic camera).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& world) const;

 private:
  Camera(int width, int height, const Eigen::Matrix4d& view, const Eigen::Matrix4d& projection);
  int width_ = 0, height_ = 0;
  Eigen::Matrix4d view_, projection_, inverse_view_projection_;  // the last: (projection * view)^-1
};

}  // namespace icutter
