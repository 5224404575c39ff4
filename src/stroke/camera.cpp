// The FORMATS.md camera: look-at or explicit OpenGL matrices, pixel <-> ray.
#include "icutter/camera.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "icutter/status.h"

namespace icutter {
namespace {

constexpr int kMaxImageSize = 100000;  // pixels per side; anything larger is surely a mistake
// A matrix is singular when |det| <= kSingularRatio * (product of its column norms).
// The ratio lies in [0, 1] (Hadamard's inequality) and does not change when a column is
// scaled, so it ignores the units of the columns (a perspective matrix mixes a unitless
// depth column with one in scene units).
constexpr double kSingularRatio = 1e-12;

[[noreturn]] void invalid_camera(const std::string& message) {
  throw Error(Status::InvalidCamera, message);
}
[[noreturn]] void invalid_cut_file(const std::string& message) {
  throw Error(Status::InvalidCutFile, message);
}

void check_size(int width, int height) {
  if (width <= 0 || height <= 0) {
    invalid_camera("camera size " + std::to_string(width) + " x " + std::to_string(height) + " is not positive");
  }
  if (width > kMaxImageSize || height > kMaxImageSize) {
    invalid_camera("camera size " + std::to_string(width) + " x " + std::to_string(height) + " exceeds " +
                   std::to_string(kMaxImageSize) + " pixels per side");
  }
}

// |det| / product of column norms: 0 for a singular matrix, 1 for orthogonal columns.
template <typename Matrix>
double hadamard_ratio(const Matrix& m) {
  double norms = 1;
  for (int c = 0; c < m.cols(); ++c) norms *= m.col(c).norm();
  if (!(norms > 0) || !std::isfinite(norms)) return 0;
  const double ratio = std::abs(m.determinant()) / norms;
  return std::isfinite(ratio) ? ratio : 0;
}

void check_invertible(const Eigen::Matrix4d& m, const char* name) {
  if (!m.allFinite()) invalid_camera(std::string("camera ") + name + " matrix has a non-finite entry");
  // An affine matrix (three.js views always are) is judged by its linear 3x3 part: the
  // translation column is in scene units and may be arbitrarily large.
  const bool affine = m(3, 0) == 0 && m(3, 1) == 0 && m(3, 2) == 0 && m(3, 3) != 0;
  const double ratio = affine ? hadamard_ratio(Eigen::Matrix3d(m.topLeftCorner<3, 3>())) : hadamard_ratio(m);
  if (!(ratio > kSingularRatio)) invalid_camera(std::string("camera ") + name + " matrix is singular");
}

// Homogeneous unprojection of NDC (x, y, z).
Eigen::Vector4d unproject(const Eigen::Matrix4d& inverse_view_projection, double x, double y, double z) {
  return inverse_view_projection * Eigen::Vector4d(x, y, z, 1);
}

// The world ray through NDC (x, y): from the near point (z = -1) towards the far point
// (z = 1). Works in homogeneous coordinates so that a far plane at infinity (w = 0) still
// gives the right direction. Returns false when no ray exists (near point at infinity).
bool ndc_ray(const Eigen::Matrix4d& inverse_view_projection, double x, double y, Ray& ray) {
  const Eigen::Vector4d h0 = unproject(inverse_view_projection, x, y, -1);
  const Eigen::Vector4d h1 = unproject(inverse_view_projection, x, y, 1);
  if (h0.w() == 0 || !h0.allFinite() || !h1.allFinite()) return false;
  ray.origin = h0.head<3>() / h0.w();
  // far - near = (h1 * w0 - h0 * w1) / (w0 * w1); only the sign of w0 * w1 matters.
  Eigen::Vector3d d = h1.head<3>() * h0.w() - h0.head<3>() * h1.w();
  if ((h0.w() < 0) != (h1.w() < 0)) d = -d;
  const double n = d.norm();
  if (!(n > 0) || !std::isfinite(n) || !ray.origin.allFinite()) return false;
  ray.direction = d / n;
  return true;
}

// ---- JSON ----

const nlohmann::json& required(const nlohmann::json& json, const char* key) {
  const auto it = json.find(key);
  if (it == json.end()) invalid_cut_file(std::string("camera.") + key + " is missing");
  return *it;
}

int image_size(const nlohmann::json& json, const char* key) {
  const nlohmann::json& value = required(json, key);
  // Integral floats (1024.0) are accepted: JavaScript does not tell them apart.
  if (!value.is_number() || (value.is_number_float() && std::trunc(value.get<double>()) != value.get<double>())) {
    invalid_cut_file(std::string("camera.") + key + " must be a positive integer");
  }
  const double v = value.get<double>();
  if (v <= 0 || v > kMaxImageSize) {
    invalid_camera(std::string("camera.") + key + " = " + value.dump() + " is out of range (1.." +
                   std::to_string(kMaxImageSize) + ")");
  }
  return static_cast<int>(v);
}

double finite_number(const nlohmann::json& value, const std::string& key) {
  if (!value.is_number()) invalid_cut_file("camera." + key + " must be a number");
  const double v = value.get<double>();
  if (!std::isfinite(v)) invalid_camera("camera." + key + " is not finite");
  return v;
}

template <int N>
Eigen::Matrix<double, N, 1> number_array(const nlohmann::json& json, const char* key) {
  const nlohmann::json& value = required(json, key);
  if (!value.is_array() || value.size() != N) {
    invalid_cut_file(std::string("camera.") + key + " must be an array of " + std::to_string(N) + " numbers");
  }
  Eigen::Matrix<double, N, 1> result;
  for (int i = 0; i < N; ++i) result[i] = finite_number(value[i], std::string(key) + "[" + std::to_string(i) + "]");
  return result;
}

nlohmann::json matrix_json(const Eigen::Matrix4d& m) {
  nlohmann::json array = nlohmann::json::array();
  for (int i = 0; i < 16; ++i) array.push_back(m.data()[i]);  // Eigen's default storage is column-major
  return array;
}

}  // namespace

Camera::Camera(int width, int height, const Eigen::Matrix4d& view, const Eigen::Matrix4d& projection)
    : width_(width), height_(height), view_(view), projection_(projection) {
  check_size(width, height);
  check_invertible(view, "view");
  check_invertible(projection, "projection");
  // V^-1 P^-1 rather than (P V)^-1: each factor is well conditioned on its own, while
  // their product mixes scene units with the unitless clip space.
  inverse_view_projection_ = view.fullPivLu().inverse() * projection.fullPivLu().inverse();
  if (!inverse_view_projection_.allFinite()) invalid_camera("camera matrices cannot be inverted");
  // Every pixel must map to a ray; checking the corners and the centre catches
  // projections whose near plane passes through the eye or that collapse the image.
  for (const auto& [x, y] : std::array<std::array<double, 2>, 5>{{{-1, -1}, {1, -1}, {-1, 1}, {1, 1}, {0, 0}}}) {
    Ray ray;
    if (!ndc_ray(inverse_view_projection_, x, y, ray)) invalid_camera("camera maps some pixels to no ray");
  }
}

Camera Camera::look_at(int width, int height, const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                       const Eigen::Vector3d& up, double fov_y_deg) {
  check_size(width, height);
  if (!eye.allFinite() || !target.allFinite() || !up.allFinite() || !std::isfinite(fov_y_deg)) {
    invalid_camera("camera eye, target, up or fov_y_deg is not finite");
  }
  if (!(fov_y_deg > 0 && fov_y_deg < 180)) {
    invalid_camera("camera fov_y_deg = " + std::to_string(fov_y_deg) + " is outside (0, 180)");
  }
  const double dist = (target - eye).norm();
  if (!(dist > 1e-12 * std::max(eye.norm(), target.norm())) || !std::isfinite(dist)) {
    invalid_camera("camera eye and target coincide");
  }
  const Eigen::Vector3d f = (target - eye) / dist;  // the view direction
  const double up_norm = up.norm();
  if (!(up_norm > 0)) invalid_camera("camera up is the zero vector");
  Eigen::Vector3d s = f.cross(up / up_norm);  // right
  if (!(s.norm() > 1e-9)) invalid_camera("camera up is parallel to the view direction");
  s.normalize();
  const Eigen::Vector3d u = s.cross(f);  // true up

  // gluLookAt: rows s, u, -f; the eye goes to the origin.
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  view.block<1, 3>(0, 0) = s.transpose();
  view.block<1, 3>(1, 0) = u.transpose();
  view.block<1, 3>(2, 0) = -f.transpose();
  view(0, 3) = -s.dot(eye);
  view(1, 3) = -u.dot(eye);
  view(2, 3) = f.dot(eye);

  // gluPerspective. Ray casting does not depend on near and far (every ray starts on the
  // near plane, and first_hit searches from there to infinity); they only need to be
  // positive with near < far, and are scaled to the eye-target distance so that depth stays
  // well conditioned. Geometry closer to the eye than near (dist * 1e-3) is not seen.
  const double near = dist * 1e-3, far = dist * 1e3;
  const double aspect = static_cast<double>(width) / height;
  const double t = 1 / std::tan(fov_y_deg * std::numbers::pi / 360);  // cot(fov_y / 2)
  Eigen::Matrix4d projection = Eigen::Matrix4d::Zero();
  projection(0, 0) = t / aspect;
  projection(1, 1) = t;
  projection(2, 2) = (far + near) / (near - far);
  projection(2, 3) = 2 * far * near / (near - far);
  projection(3, 2) = -1;
  return Camera(width, height, view, projection);
}

Camera Camera::from_matrices(int width, int height, const Eigen::Matrix4d& view, const Eigen::Matrix4d& projection) {
  return Camera(width, height, view, projection);
}

Camera Camera::from_json(const nlohmann::json& json) {
  if (!json.is_object()) invalid_cut_file("camera must be an object");
  const int width = image_size(json, "width");
  const int height = image_size(json, "height");
  const bool matrices = json.contains("view") || json.contains("projection");
  const bool look =
      json.contains("eye") || json.contains("target") || json.contains("up") || json.contains("fov_y_deg");
  if (matrices && look) {
    invalid_cut_file("camera must hold either eye/target/up/fov_y_deg or view/projection, not both");
  }
  if (matrices) {
    const Eigen::Matrix<double, 16, 1> view = number_array<16>(json, "view");
    const Eigen::Matrix<double, 16, 1> projection = number_array<16>(json, "projection");
    return from_matrices(width, height, Eigen::Map<const Eigen::Matrix4d>(view.data()),
                         Eigen::Map<const Eigen::Matrix4d>(projection.data()));
  }
  if (!look) invalid_cut_file("camera.eye (or camera.view) is missing");
  const Eigen::Vector3d eye = number_array<3>(json, "eye");
  const Eigen::Vector3d target = number_array<3>(json, "target");
  const Eigen::Vector3d up = number_array<3>(json, "up");
  const double fov = finite_number(required(json, "fov_y_deg"), "fov_y_deg");
  return look_at(width, height, eye, target, up, fov);
}

nlohmann::json Camera::to_json() const {
  return {
      {"width", width_}, {"height", height_}, {"view", matrix_json(view_)}, {"projection", matrix_json(projection_)}};
}

Ray Camera::ray(double px, double py) const {
  Ray ray;
  // The constructor checked the image corners and centre, and the map is projective, so
  // this only fails for pixels far outside the image; then every component is NaN.
  if (!ndc_ray(inverse_view_projection_, 2 * px / width_ - 1, 1 - 2 * py / height_, ray)) {
    ray.origin.setConstant(std::numeric_limits<double>::quiet_NaN());
    ray.direction.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  return ray;
}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& world) const {
  const Eigen::Vector4d clip = projection_ * (view_ * world.homogeneous());
  if (!(clip.w() > 0) || !clip.allFinite()) return std::nullopt;  // behind the eye (or NaN)
  const double x = clip.x() / clip.w(), y = clip.y() / clip.w();
  return Eigen::Vector2d((x + 1) * width_ / 2, (1 - y) * height_ / 2);
}

}  // namespace icutter
