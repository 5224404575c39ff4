// Camera: look-at and matrix forms, pixel <-> ray conventions, JSON, degenerate cameras.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "icutter/camera.h"
#include "icutter/status.h"

namespace icutter {
namespace {

using nlohmann::json;

// Distance from a point to the line of a ray, and its parameter along the ray.
double distance_to_ray(const Ray& ray, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - ray.origin;
  return (d - d.dot(ray.direction) * ray.direction).norm();
}

json look_at_json() {
  return {{"width", 1024},   {"height", 768},  {"eye", {0.0, 0.2, 2.5}}, {"target", {0.0, 0.0, 0.0}},
          {"up", {0, 1, 0}}, {"fov_y_deg", 40}};
}

// A three.js OrthographicCamera(left, right, top, bottom, near, far) projectionMatrix.
Eigen::Matrix4d orthographic(double l, double r, double t, double b, double n, double f) {
  Eigen::Matrix4d p = Eigen::Matrix4d::Identity();
  p(0, 0) = 2 / (r - l);
  p(1, 1) = 2 / (t - b);
  p(2, 2) = -2 / (f - n);
  p(0, 3) = -(r + l) / (r - l);
  p(1, 3) = -(t + b) / (t - b);
  p(2, 3) = -(f + n) / (f - n);
  return p;
}

// A three.js PerspectiveCamera(fov, aspect, near, far) projectionMatrix.
Eigen::Matrix4d perspective(double fov_deg, double aspect, double n, double f) {
  const double t = 1 / std::tan(fov_deg * std::numbers::pi / 360);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = -(f + n) / (f - n);
  p(2, 3) = -2 * f * n / (f - n);
  p(3, 2) = -1;
  return p;
}

// A rigid view matrix: camera at `eye`, rotated by `rotation` (camera to world).
Eigen::Matrix4d rigid_view(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& eye) {
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();
  world.topLeftCorner<3, 3>() = rotation;
  world.topRightCorner<3, 1>() = eye;
  return world.inverse();
}

std::vector<Eigen::Vector3d> world_points() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1, 1);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 200; ++i) points.emplace_back(uniform(rng), uniform(rng), uniform(rng));
  return points;
}

// Every point in front of the camera projects to a pixel whose ray passes through it.
void expect_round_trip(const Camera& camera, double scene_scale) {
  int projected = 0;
  for (const Eigen::Vector3d& p : world_points()) {
    const std::optional<Eigen::Vector2d> pixel = camera.project(p);
    if (!pixel) continue;
    ++projected;
    const Ray ray = camera.ray(pixel->x(), pixel->y());
    EXPECT_NEAR(ray.direction.norm(), 1, 1e-14);
    EXPECT_LE(distance_to_ray(ray, p), 1e-9 * scene_scale) << "pixel " << pixel->transpose();
    EXPECT_GT((p - ray.origin).dot(ray.direction), 0) << "the point lies behind the ray origin";
  }
  EXPECT_GT(projected, 100);
}

void expect_matrix_near(const Eigen::Matrix4d& actual, const Eigen::Matrix4d& expected, double tolerance) {
  EXPECT_LE((actual - expected).cwiseAbs().maxCoeff(), tolerance) << "actual\n" << actual << "\nexpected\n" << expected;
}

void expect_status(const std::function<void()>& f, Status status, const std::string& fragment = "") {
  try {
    f();
    ADD_FAILURE() << "no error thrown, expected " << status_name(status);
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), status) << status_name(e.status()) << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
        << "message '" << e.what() << "' does not mention '" << fragment << "'";
  }
}

TEST(Camera, LookAtRoundTrip) {
  const Camera camera = Camera::look_at(1024, 768, {0.3, 0.2, 4}, {0.1, -0.1, 0}, {0, 1, 0}, 40);
  expect_round_trip(camera, 4);
}

TEST(Camera, LookAtFarFromOriginRoundTrip) {
  // The scene sits near the origin, the eye far away with a narrow field of view.
  const Camera camera = Camera::look_at(800, 600, {300, -200, 1000}, {0, 0, 0}, {0, 0, 1}, 0.5);
  expect_round_trip(camera, 1000);
}

TEST(Camera, MatricesRoundTrip) {
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  const Camera camera =
      Camera::from_matrices(640, 480, rigid_view(rotation, {1.5, 0.5, 5}), perspective(50, 640.0 / 480, 0.1, 2000));
  expect_round_trip(camera, 5);
}

TEST(Camera, OrthographicRoundTripAndParallelRays) {
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Camera camera =
      Camera::from_matrices(400, 300, rigid_view(rotation, {0, -1, 6}), orthographic(-2, 2, 1.5, -1.5, 0.1, 100));
  expect_round_trip(camera, 6);
  const Eigen::Vector3d axis = -rotation.col(2);  // the camera looks down its -Z
  for (const auto& [px, py] : std::vector<std::pair<double, double>>{{0, 0}, {400, 300}, {17.5, 250}, {200, 150}}) {
    const Ray ray = camera.ray(px, py);
    EXPECT_LE((ray.direction - axis).norm(), 1e-12) << px << ", " << py;
  }
  // Pixel offsets move the origin within the view plane: 4 world units across 400 px.
  const Ray a = camera.ray(100, 150), b = camera.ray(300, 150);
  EXPECT_NEAR((b.origin - a.origin).norm(), 2, 1e-12);
  EXPECT_LE(((b.origin - a.origin).normalized() - rotation.col(0)).norm(), 1e-12);
  // Orthographic cameras never see a point "behind" them: w is always 1.
  EXPECT_TRUE(camera.project(Eigen::Vector3d(0, -1, 100)).has_value());
}

TEST(Camera, LookAtEqualsHandBuiltMatrices) {
  // Eye on +X looking at the origin: right = -Z, up = +Y, back = +X.
  const Camera look = Camera::look_at(200, 100, {2, 0, 0}, {0, 0, 0}, {0, 1, 0}, 90);
  Eigen::Matrix4d view;
  view << 0, 0, -1, 0,  //
      0, 1, 0, 0,       //
      1, 0, 0, -2,      //
      0, 0, 0, 1;
  const double n = 2e-3, f = 2e3;
  Eigen::Matrix4d projection;
  projection << 0.5, 0, 0, 0,                        // cot(45 deg) / aspect 2
      0, 1, 0, 0,                                    //
      0, 0, (f + n) / (n - f), 2 * f * n / (n - f),  //
      0, 0, -1, 0;
  expect_matrix_near(look.view(), view, 1e-15);
  expect_matrix_near(look.projection(), projection, 1e-12);
  const Camera hand = Camera::from_matrices(200, 100, view, projection);
  for (double px : {0.0, 33.3, 100.0, 200.0}) {
    for (double py : {0.0, 50.0, 99.0}) {
      const Ray a = look.ray(px, py), b = hand.ray(px, py);
      EXPECT_LE((a.origin - b.origin).norm(), 1e-13);
      EXPECT_LE((a.direction - b.direction).norm(), 1e-13);
    }
  }
}

TEST(Camera, ThreeJsElements) {
  // three.js: camera at (0, 0, 5), lookAt(0, 0, 0), PerspectiveCamera(60, 4 / 3) with our
  // near 5e-3 and far 5e3. matrixWorldInverse.elements = translate(0, 0, -5), column-major.
  const Camera camera = Camera::look_at(800, 600, {0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 60);
  const json j = camera.to_json();
  const std::vector<double> view = j.at("view").get<std::vector<double>>();
  const std::vector<double> expected_view = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -5, 1};
  ASSERT_EQ(view.size(), 16u);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(view[i], expected_view[i], 1e-15) << "view[" << i << "]";

  const double t = std::sqrt(3.0);  // cot(30 deg)
  const double n = 5e-3, f = 5e3;
  const std::vector<double> expected_projection = {
      t * 3 / 4, 0, 0, 0, 0, t, 0, 0, 0, 0, -(f + n) / (f - n), -1, 0, 0, -2 * f * n / (f - n), 0};
  const std::vector<double> projection = j.at("projection").get<std::vector<double>>();
  ASSERT_EQ(projection.size(), 16u);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(projection[i], expected_projection[i], 1e-12) << "projection[" << i << "]";
  EXPECT_EQ(j.at("width"), 800);
  EXPECT_EQ(j.at("height"), 600);

  // The same camera from three.js's numbers.
  const Camera three = Camera::from_json(
      {{"width", 800}, {"height", 600}, {"view", expected_view}, {"projection", expected_projection}});
  expect_matrix_near(three.view(), camera.view(), 1e-15);
  expect_matrix_near(three.projection(), camera.projection(), 1e-12);
}

TEST(Camera, PixelConvention) {
  const double fov = 40;
  const Camera camera = Camera::look_at(1024, 768, {1, 2, 3}, {1, 2, -1}, {0, 1, 0}, fov);
  // The image centre is the view axis.
  const Ray centre = camera.ray(512, 384);
  EXPECT_LE((centre.direction - Eigen::Vector3d(0, 0, -1)).norm(), 1e-14);
  EXPECT_LE(distance_to_ray(centre, {1, 2, 3}), 1e-12);
  EXPECT_NEAR(centre.origin.z(), 3 - 4e-3, 1e-12);  // on the near plane, dist * 1e-3 from the eye
  const Eigen::Vector2d target_pixel = *camera.project({1, 2, -1});
  EXPECT_NEAR(target_pixel.x(), 512, 1e-9);
  EXPECT_NEAR(target_pixel.y(), 384, 1e-9);

  // Pixel (0, 0) is the top-left corner of the frustum: left (-x), up (+y).
  const double tan_y = std::tan(fov * std::numbers::pi / 360), tan_x = tan_y * 1024 / 768;
  const Ray corner = camera.ray(0, 0);
  const Eigen::Vector3d expected = Eigen::Vector3d(-tan_x, tan_y, -1).normalized();
  EXPECT_LE((corner.direction - expected).norm(), 1e-13);
  const Ray bottom_right = camera.ray(1024, 768);
  EXPECT_LE((bottom_right.direction - Eigen::Vector3d(tan_x, -tan_y, -1).normalized()).norm(), 1e-13);
  // Points to the right and above the axis land right of and above the centre.
  const Eigen::Vector2d right_up = *camera.project({1.5, 2.5, 0});
  EXPECT_GT(right_up.x(), 512);
  EXPECT_LT(right_up.y(), 384);
  // Behind the eye: no pixel.
  EXPECT_FALSE(camera.project({1, 2, 4}).has_value());
  EXPECT_FALSE(camera.project({1, 2, 3}).has_value());
}

TEST(Camera, JsonLookAtForm) {
  const Camera camera = Camera::from_json(look_at_json());
  const Camera expected = Camera::look_at(1024, 768, {0, 0.2, 2.5}, {0, 0, 0}, {0, 1, 0}, 40);
  EXPECT_EQ(camera.width(), 1024);
  EXPECT_EQ(camera.height(), 768);
  expect_matrix_near(camera.view(), expected.view(), 0);
  expect_matrix_near(camera.projection(), expected.projection(), 0);
  // Integral floats are integers; unknown keys are ignored.
  json j = look_at_json();
  j["width"] = 1024.0;
  j["comment"] = "from the web client";
  EXPECT_EQ(Camera::from_json(j).width(), 1024);
}

TEST(Camera, ToJsonRoundTrip) {
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const std::vector<Camera> cameras = {
      Camera::from_json(look_at_json()),
      Camera::from_matrices(321, 123, rigid_view(rotation, {0.1, 0.2, 7}), perspective(33.3, 321.0 / 123, 0.01, 50)),
      Camera::from_matrices(64, 48, rigid_view(rotation, {3, 2, 1}), orthographic(-1, 3, 2, -1, 0.5, 20)),
  };
  for (const Camera& camera : cameras) {
    const json j = camera.to_json();
    const Camera again = Camera::from_json(json::parse(j.dump()));  // through text too
    EXPECT_EQ(again.width(), camera.width());
    EXPECT_EQ(again.height(), camera.height());
    EXPECT_EQ(again.view(), camera.view());
    EXPECT_EQ(again.projection(), camera.projection());
    EXPECT_EQ(again.to_json(), j);
    const Ray a = camera.ray(10.25, 20.5), b = again.ray(10.25, 20.5);
    EXPECT_EQ(a.origin, b.origin);
    EXPECT_EQ(a.direction, b.direction);
  }
}

TEST(Camera, InvalidCameraLookAt) {
  const Eigen::Vector3d eye(0, 0, 5), target(0, 0, 0), up(0, 1, 0);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  auto look = [&](int w, int h, Eigen::Vector3d e, Eigen::Vector3d t, Eigen::Vector3d u, double fov) {
    return [=] { Camera::look_at(w, h, e, t, u, fov); };
  };
  expect_status(look(0, 100, eye, target, up, 45), Status::InvalidCamera, "size");
  expect_status(look(100, -1, eye, target, up, 45), Status::InvalidCamera, "size");
  expect_status(look(100001, 100, eye, target, up, 45), Status::InvalidCamera, "100000");
  expect_status(look(100, 100, eye, eye, up, 45), Status::InvalidCamera, "coincide");
  expect_status(look(100, 100, {1e9, 0, 0}, {1e9, 0, 0}, up, 45), Status::InvalidCamera, "coincide");
  expect_status(look(100, 100, eye, target, {0, 0, 2}, 45), Status::InvalidCamera, "parallel");
  expect_status(look(100, 100, eye, target, {0, 0, -1}, 45), Status::InvalidCamera, "parallel");
  expect_status(look(100, 100, eye, target, {0, 0, 0}, 45), Status::InvalidCamera, "up");
  expect_status(look(100, 100, eye, target, up, 0), Status::InvalidCamera, "fov");
  expect_status(look(100, 100, eye, target, up, -10), Status::InvalidCamera, "fov");
  expect_status(look(100, 100, eye, target, up, 180), Status::InvalidCamera, "fov");
  expect_status(look(100, 100, eye, target, up, 270), Status::InvalidCamera, "fov");
  expect_status(look(100, 100, eye, target, up, nan), Status::InvalidCamera, "finite");
  expect_status(look(100, 100, {0, 0, inf}, target, up, 45), Status::InvalidCamera, "finite");
  expect_status(look(100, 100, eye, {nan, 0, 0}, up, 45), Status::InvalidCamera, "finite");
  expect_status(look(100, 100, eye, target, {0, inf, 0}, 45), Status::InvalidCamera, "finite");
  // Fine: extreme but valid.
  EXPECT_NO_THROW(Camera::look_at(1, 100000, eye, target, up, 179.9));
  EXPECT_NO_THROW(Camera::look_at(100, 100, eye, target, up, 1e-6));
  EXPECT_NO_THROW(Camera::look_at(100, 100, {0, 0, 1e-9}, target, {3, 1, 0}, 45));
}

TEST(Camera, InvalidCameraMatrices) {
  const Eigen::Matrix4d view = rigid_view(Eigen::Matrix3d::Identity(), {0, 0, 5});
  const Eigen::Matrix4d projection = perspective(45, 1, 0.1, 100);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto from = [](int w, int h, Eigen::Matrix4d v, Eigen::Matrix4d p) {
    return [=] { Camera::from_matrices(w, h, v, p); };
  };
  expect_status(from(0, 10, view, projection), Status::InvalidCamera, "size");
  expect_status(from(10, 200000, view, projection), Status::InvalidCamera, "size");
  expect_status(from(10, 10, Eigen::Matrix4d::Zero(), projection), Status::InvalidCamera, "view");
  expect_status(from(10, 10, view, Eigen::Matrix4d::Zero()), Status::InvalidCamera, "projection");
  Eigen::Matrix4d flat = view;
  flat.row(2).setZero();  // collapses depth
  expect_status(from(10, 10, flat, projection), Status::InvalidCamera, "view");
  Eigen::Matrix4d nearly_flat = view;
  nearly_flat.row(2) = 1e-15 * nearly_flat.row(0) + nearly_flat.row(1);  // rank 2 up to rounding
  expect_status(from(10, 10, nearly_flat, projection), Status::InvalidCamera, "singular");
  Eigen::Matrix4d bad_projection = projection;
  bad_projection.row(3) = bad_projection.row(2);
  expect_status(from(10, 10, view, bad_projection), Status::InvalidCamera, "projection");
  Eigen::Matrix4d with_nan = view;
  with_nan(1, 3) = nan;
  expect_status(from(10, 10, with_nan, projection), Status::InvalidCamera, "finite");
  Eigen::Matrix4d p_nan = projection;
  p_nan(0, 0) = std::numeric_limits<double>::infinity();
  expect_status(from(10, 10, view, p_nan), Status::InvalidCamera, "finite");
  // Scaled and far-away views are not singular: only the shape of the matrix matters.
  Eigen::Matrix4d scaled = view;
  scaled.topRows<3>() *= 1e-6;
  EXPECT_NO_THROW(Camera::from_matrices(10, 10, scaled, projection));
  EXPECT_NO_THROW(Camera::from_matrices(10, 10, rigid_view(Eigen::Matrix3d::Identity(), {1e7, -1e7, 1e7}),
                                        perspective(45, 1, 1e-4, 1e8)));
}

TEST(Camera, InvalidCutFileKeys) {
  auto parse = [](json j) { return [=] { Camera::from_json(j); }; };
  auto without = [](json j, const char* key) {
    j.erase(key);
    return j;
  };
  auto with = [](json j, const char* key, json value) {
    j[key] = std::move(value);
    return j;
  };
  const json look = look_at_json();
  const json matrices = Camera::from_json(look).to_json();

  expect_status(parse(json::array()), Status::InvalidCutFile, "camera");
  expect_status(parse(42), Status::InvalidCutFile, "camera");
  for (const char* key : {"width", "height"}) {
    expect_status(parse(without(look, key)), Status::InvalidCutFile, std::string("camera.") + key);
    expect_status(parse(without(matrices, key)), Status::InvalidCutFile, std::string("camera.") + key);
    expect_status(parse(with(look, key, "1024")), Status::InvalidCutFile, std::string("camera.") + key);
    expect_status(parse(with(look, key, 10.5)), Status::InvalidCutFile, std::string("camera.") + key);
    expect_status(parse(with(look, key, true)), Status::InvalidCutFile, std::string("camera.") + key);
    expect_status(parse(with(look, key, nullptr)), Status::InvalidCutFile, std::string("camera.") + key);
    expect_status(parse(with(look, key, {1024})), Status::InvalidCutFile, std::string("camera.") + key);
    // Wrong values (not types) are degenerate cameras.
    expect_status(parse(with(look, key, 0)), Status::InvalidCamera, std::string("camera.") + key);
    expect_status(parse(with(look, key, -5)), Status::InvalidCamera, std::string("camera.") + key);
    expect_status(parse(with(look, key, 1e12)), Status::InvalidCamera, std::string("camera.") + key);
    expect_status(parse(with(look, key, 100001)), Status::InvalidCamera, std::string("camera.") + key);
  }
  for (const char* key : {"eye", "target", "up"}) {
    const std::string name = std::string("camera.") + key;
    expect_status(parse(without(look, key)), Status::InvalidCutFile, name);
    expect_status(parse(with(look, key, {0, 1})), Status::InvalidCutFile, name);
    expect_status(parse(with(look, key, {0, 1, 2, 3})), Status::InvalidCutFile, name);
    expect_status(parse(with(look, key, {0, "1", 2})), Status::InvalidCutFile, name + "[1]");
    expect_status(parse(with(look, key, {0, nullptr, 2})), Status::InvalidCutFile, name + "[1]");
    expect_status(parse(with(look, key, 3)), Status::InvalidCutFile, name);
    expect_status(parse(with(look, key, {{"x", 0}, {"y", 1}, {"z", 2}})), Status::InvalidCutFile, name);
    expect_status(parse(with(look, key, {0, std::numeric_limits<double>::quiet_NaN(), 2})), Status::InvalidCamera,
                  name + "[1]");
  }
  expect_status(parse(without(look, "fov_y_deg")), Status::InvalidCutFile, "camera.fov_y_deg");
  expect_status(parse(with(look, "fov_y_deg", "40")), Status::InvalidCutFile, "camera.fov_y_deg");
  expect_status(parse(with(look, "fov_y_deg", {40})), Status::InvalidCutFile, "camera.fov_y_deg");
  for (const char* key : {"view", "projection"}) {
    const std::string name = std::string("camera.") + key;
    expect_status(parse(without(matrices, key)), Status::InvalidCutFile, name);
    json short_array = matrices[key];
    short_array.erase(15);
    expect_status(parse(with(matrices, key, short_array)), Status::InvalidCutFile, name);
    json long_array = matrices[key];
    long_array.push_back(0);
    expect_status(parse(with(matrices, key, long_array)), Status::InvalidCutFile, name);
    json wrong_type = matrices[key];
    wrong_type[7] = "0";
    expect_status(parse(with(matrices, key, wrong_type)), Status::InvalidCutFile, name + "[7]");
    json nested = json::array();
    for (int c = 0; c < 4; ++c) nested.push_back({1, 0, 0, 0});
    expect_status(parse(with(matrices, key, nested)), Status::InvalidCutFile, name);
    json infinite = matrices[key];
    infinite[3] = std::numeric_limits<double>::infinity();
    expect_status(parse(with(matrices, key, infinite)), Status::InvalidCamera, name + "[3]");
  }
  // Neither form, or both at once.
  expect_status(parse(json{{"width", 10}, {"height", 10}}), Status::InvalidCutFile, "camera.eye");
  json both = look;
  both["view"] = matrices["view"];
  both["projection"] = matrices["projection"];
  expect_status(parse(both), Status::InvalidCutFile, "not both");
  // Degenerate values through JSON.
  expect_status(parse(with(look, "target", look["eye"])), Status::InvalidCamera, "coincide");
  expect_status(parse(with(look, "up", {0, 0.2, 2.5})), Status::InvalidCamera, "parallel");
  expect_status(parse(with(look, "fov_y_deg", 0)), Status::InvalidCamera, "fov");
  expect_status(parse(with(look, "fov_y_deg", 180)), Status::InvalidCamera, "fov");
  expect_status(parse(with(matrices, "view", std::vector<double>(16, 0.0))), Status::InvalidCamera, "view");
  expect_status(parse(with(matrices, "projection", std::vector<double>(16, 1.0))), Status::InvalidCamera, "projection");
}

}  // namespace
}  // namespace icutter
