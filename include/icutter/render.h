// A small software renderer for pictures of cuts (the evaluation report): a z-buffered,
// flat-shaded mesh seen through a FORMATS.md camera, lines on top, written as PNG.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "icutter/camera.h"
#include "icutter/mesh.h"

namespace icutter {

using Rgb = std::array<std::uint8_t, 3>;

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3, rows from the top
  std::vector<float> depth;       // width * height: distance along the view axis, +inf where empty
  Image(int w, int h, Rgb background);
  Rgb at(int x, int y) const;
  void set(int x, int y, Rgb c);
};

// The mesh from the camera's view, one colour per triangle (#F), shaded by the angle to
// the view direction (a headlight); triangles behind the camera are left out, and so are
// those with a corner nearer than near_depth along the view axis (a near clipping plane:
// a view of a small part from behind the body would otherwise show the body's inside).
Image render_mesh(const Mesh& mesh, const Camera& camera, const std::vector<Rgb>& face_colors,
                  Rgb background = {255, 255, 255}, double near_depth = 0);

// A polyline in pixels, `width` pixels wide, over everything.
void draw_polyline(Image& image, const std::vector<Eigen::Vector2d>& points, Rgb colour, double width);

// 3D segments (pairs of points), drawn where the mesh does not hide them (depth test with
// a tolerance of `tolerance` world units).
void draw_segments(Image& image, const Camera& camera, const std::vector<std::array<Eigen::Vector3d, 2>>& segments,
                   Rgb colour, double width, double tolerance);

// Throws Error(IoError) when the file cannot be written.
void write_png(const std::string& path, const Image& image);

}  // namespace icutter
