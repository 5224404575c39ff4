#include "icutter/render.h"

#include <png.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "icutter/status.h"

namespace icutter {

Image::Image(int w, int h, Rgb background)
    : width(w),
      height(h),
      rgb(std::size_t(w) * h * 3),
      depth(std::size_t(w) * h, std::numeric_limits<float>::infinity()) {
  for (std::size_t p = 0; p < std::size_t(w) * h; ++p) std::copy(background.begin(), background.end(), &rgb[3 * p]);
}

Rgb Image::at(int x, int y) const {
  const std::uint8_t* p = &rgb[3 * (std::size_t(y) * width + x)];
  return {p[0], p[1], p[2]};
}

void Image::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  std::copy(c.begin(), c.end(), &rgb[3 * (std::size_t(y) * width + x)]);
}

namespace {

struct Projected {
  Eigen::Vector2d pixel;
  double depth = 0;  // along the view axis
  bool visible = false;
};

Projected project(const Camera& camera, const Eigen::Vector3d& p) {
  Projected out;
  const Eigen::Vector4d view = camera.view() * p.homogeneous();
  const Eigen::Vector4d clip = camera.projection() * view;
  if (clip.w() <= 1e-12) return out;
  out.pixel = {(clip.x() / clip.w() + 1) / 2 * camera.width(), (1 - clip.y() / clip.w()) / 2 * camera.height()};
  out.depth = -view.z();
  out.visible = std::isfinite(out.pixel.x()) && std::isfinite(out.pixel.y());
  return out;
}

// The eye: the origin of view space, in world coordinates.
Eigen::Vector3d eye_of(const Camera& camera) {
  return (camera.view().inverse() * Eigen::Vector4d(0, 0, 0, 1)).head<3>();
}

double edge(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

void disc(Image& image, const Eigen::Vector2d& centre, double radius, Rgb colour) {
  const int x0 = static_cast<int>(std::floor(centre.x() - radius)),
            x1 = static_cast<int>(std::ceil(centre.x() + radius));
  const int y0 = static_cast<int>(std::floor(centre.y() - radius)),
            y1 = static_cast<int>(std::ceil(centre.y() + radius));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      if ((Eigen::Vector2d(x + 0.5, y + 0.5) - centre).squaredNorm() <= radius * radius) image.set(x, y, colour);
}

}  // namespace

Image render_mesh(const Mesh& mesh, const Camera& camera, const std::vector<Rgb>& face_colors, Rgb background,
                  double near_depth) {
  Image image(camera.width(), camera.height(), background);
  const Eigen::Vector3d eye = eye_of(camera);
  std::vector<Projected> p(mesh.vertex_count());
  for (int v = 0; v < mesh.vertex_count(); ++v) p[v] = project(camera, mesh.V.row(v).transpose());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const Projected &a = p[mesh.F(f, 0)], &b = p[mesh.F(f, 1)], &c = p[mesh.F(f, 2)];
    if (!a.visible || !b.visible || !c.visible) continue;
    if (std::min({a.depth, b.depth, c.depth}) < near_depth) continue;
    const double area = edge(a.pixel, b.pixel, c.pixel);
    if (std::abs(area) < 1e-12) continue;
    const Eigen::Vector3d va = mesh.V.row(mesh.F(f, 0)), vb = mesh.V.row(mesh.F(f, 1)), vc = mesh.V.row(mesh.F(f, 2));
    const Eigen::Vector3d normal = (vb - va).cross(vc - va).normalized();
    const double light = 0.3 + 0.7 * std::abs(normal.dot((eye - (va + vb + vc) / 3).normalized()));
    const Rgb base = face_colors.empty() ? Rgb{200, 200, 200} : face_colors[f];
    const Rgb shaded = {static_cast<std::uint8_t>(base[0] * light), static_cast<std::uint8_t>(base[1] * light),
                        static_cast<std::uint8_t>(base[2] * light)};
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.pixel.x(), b.pixel.x(), c.pixel.x()}))));
    const int x1 =
        std::min(image.width - 1, static_cast<int>(std::ceil(std::max({a.pixel.x(), b.pixel.x(), c.pixel.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.pixel.y(), b.pixel.y(), c.pixel.y()}))));
    const int y1 =
        std::min(image.height - 1, static_cast<int>(std::ceil(std::max({a.pixel.y(), b.pixel.y(), c.pixel.y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        const double wa = edge(b.pixel, c.pixel, q) / area, wb = edge(c.pixel, a.pixel, q) / area, wc = 1 - wa - wb;
        if (wa < 0 || wb < 0 || wc < 0) continue;
        const float d = static_cast<float>(wa * a.depth + wb * b.depth + wc * c.depth);
        float& z = image.depth[std::size_t(y) * image.width + x];
        if (d >= z) continue;
        z = d;
        image.set(x, y, shaded);
      }
  }
  return image;
}

void draw_polyline(Image& image, const std::vector<Eigen::Vector2d>& points, Rgb colour, double width) {
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    const Eigen::Vector2d a = points[k], b = points[k + 1];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() * 2)));
    for (int s = 0; s <= steps; ++s) disc(image, a + (b - a) * (double(s) / steps), width / 2, colour);
  }
  if (points.size() == 1) disc(image, points[0], width / 2, colour);
}

void draw_segments(Image& image, const Camera& camera, const std::vector<std::array<Eigen::Vector3d, 2>>& segments,
                   Rgb colour, double width, double tolerance) {
  for (const auto& [a3, b3] : segments) {
    const Projected a = project(camera, a3), b = project(camera, b3);
    if (!a.visible || !b.visible) continue;
    const int steps = std::max(1, static_cast<int>(std::ceil((b.pixel - a.pixel).norm() * 2)));
    for (int s = 0; s <= steps; ++s) {
      const double t = double(s) / steps;
      const Eigen::Vector2d q = a.pixel + (b.pixel - a.pixel) * t;
      const int x = static_cast<int>(q.x()), y = static_cast<int>(q.y());
      if (x < 0 || y < 0 || x >= image.width || y >= image.height) continue;
      if (a.depth + (b.depth - a.depth) * t > image.depth[std::size_t(y) * image.width + x] + tolerance) continue;
      disc(image, q, width / 2, colour);
    }
  }
}

void write_png(const std::string& path, const Image& image) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&png, path.c_str(), 0, image.rgb.data(), image.width * 3, nullptr))
    throw Error(Status::IoError, "cannot write " + path + ": " + png.message);
}

}  // namespace icutter
