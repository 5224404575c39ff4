// The FORMATS.md camera: a look-at perspective camera or explicit OpenGL matrices.
// Pixels are continuous, (0, 0) the top-left corner, x right, y down.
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
  // Throws Error(InvalidCamera) when the camera cannot map pixels to rays: zero or negative
  // size, eye equal to target, up parallel to the view direction, fov outside (0, 180),
  // non-finite numbers, or singular matrices.
  static Camera look_at(int width, int height, const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                        const Eigen::Vector3d& up, double fov_y_deg);
  // view, projection: column-major 4x4 (three.js matrixWorldInverse / projectionMatrix).
  static Camera from_matrices(int width, int height, const Eigen::Matrix4d& view,
                              const Eigen::Matrix4d& projection);
  static Camera from_json(const nlohmann::json& json);  // throws InvalidCutFile / InvalidCamera
  nlohmann::json to_json() const;                       // the matrix form

  int width() const { return width_; }
  int height() const { return height_; }
  const Eigen::Matrix4d& view() const { return view_; }
  const Eigen::Matrix4d& projection() const { return projection_; }

  // The ray through a pixel, from the near plane into the scene.
  Ray ray(double px, double py) const;
  // The pixel a world point projects to; nullopt behind the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& world) const;

 private:
  Camera(int width, int height, const Eigen::Matrix4d& view, const Eigen::Matrix4d& projection);
  int width_ = 0, height_ = 0;
  Eigen::Matrix4d view_, projection_, inverse_view_projection_;
};

}  // namespace icutter
