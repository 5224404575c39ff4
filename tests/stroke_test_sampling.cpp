// Stroke sampling (paper 3.1) on a shape with a known concave crease.
#include <gtest/gtest.h>

#include <cmath>

#include "icutter/field.h"
#include "icutter/geometry.h"
#include "icutter/laplacian.h"
#include "icutter/raycast.h"
#include "icutter/shapes.h"
#include "icutter/stroke.h"

namespace icutter {
namespace {

// A valley z = 0.3 * sqrt(x^2 + 0.01) - ... seen from above: concave along x = 0.
struct Valley {
  Mesh mesh = grid_surface(121, 2.0, [](double x, double) { return 0.4 * std::sqrt(x * x + 0.003); });
  MeshGeometry geometry = compute_geometry(mesh);
  RayCaster raycaster{mesh};
  // Looking straight down at the valley: x to the right in the image, y up the image.
  Camera camera = Camera::look_at(400, 400, {0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 40);
  SamplingContext context() const {
    return {&camera, &raycaster, &geometry.curvatures.kmin, &geometry.concave, &geometry.components.of_vertex};
  }
  double pixel_of_x(double x) const { return camera.project({x, 0, 0.4 * std::sqrt(x * x + 0.003)})->x(); }
};

// Stop 12: the stroke's lines on the surface for the refined cut's pull.
TEST(StrokeSurfaceLines, BreakAtMissesStrokesAndJumps) {
  Mesh mesh;
  mesh.V.resize(6, 3);
  mesh.V << 0, 0, 0, 0.1, 0, 0, 0.2, 0, 0, 5, 0, 0, 5.1, 0, 0, 0.3, 0, 0;
  auto sample = [](int stroke, int vertex) {
    StrokeSample s;
    s.stroke = stroke, s.vertex = vertex;
    return s;
  };
  // 0 1 | miss | 2 | jump | 3 4 | next stroke | 5 | a vertex out of range | 5
  const std::vector<StrokeSample> samples = {sample(0, 0), sample(0, 1), sample(0, -1), sample(0, 2), sample(0, 3),
                                             sample(0, 4), sample(1, 5), sample(1, 99), sample(1, 5)};
  const auto lines = stroke_surface_lines(mesh, samples, 0.5);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0].size(), 2u);
  EXPECT_EQ(lines[1].size(), 1u);
  EXPECT_EQ(lines[2].size(), 2u);
  EXPECT_DOUBLE_EQ(lines[2][1].x(), 5.1);
  EXPECT_EQ(lines[3].size(), 1u);
  EXPECT_DOUBLE_EQ(lines[3][0].x(), 0.3);
  EXPECT_EQ(lines[4].size(), 1u);
  // No gap allowed: every hit alone; no samples: no lines.
  EXPECT_EQ(stroke_surface_lines(mesh, samples, 0).size(), 7u);
  EXPECT_EQ(stroke_surface_lines(mesh, samples, std::nan("")).size(), 7u);
  EXPECT_TRUE(stroke_surface_lines(mesh, {}, 1).empty());
}

TEST(Sampling, ResamplesEveryFivePixels) {
  auto points = resample_polyline({{0, 0}, {12, 0}, {12, 13}}, 5);
  ASSERT_EQ(points.size(), 6u);  // arc length 25: 0, 5, 10, 15, 20, 25
  EXPECT_NEAR(points[2].x(), 10, 1e-12);
  EXPECT_NEAR(points[3].x(), 12, 1e-12);
  EXPECT_NEAR(points[3].y(), 3, 1e-12);
  EXPECT_NEAR(points[5].y(), 13, 1e-12);
  EXPECT_EQ(resample_polyline({{1, 1}, {1, 1}}, 5).size(), 1u);
  EXPECT_TRUE(resample_polyline({}, 5).empty());
  EXPECT_EQ(resample_polyline({{0, 0}, {NAN, 1}, {10, 0}}, 5).size(), 3u);
}

TEST(Sampling, TheValleyIsConcave) {
  Valley v;
  int concave_on_crease = 0, crease = 0;
  for (int i = 0; i < v.mesh.vertex_count(); ++i) {
    const double x = v.mesh.V(i, 0), y = v.mesh.V(i, 1);
    if (std::abs(x) < 1e-9 && std::abs(y) < 0.8) {
      ++crease;
      concave_on_crease += v.geometry.concave[i];
      EXPECT_LT(v.geometry.curvatures.kmin[i], 0);
    }
  }
  EXPECT_EQ(concave_on_crease, crease);
}

TEST(Sampling, FeaturePointMovesOntoTheCrease) {
  Valley v;
  // A vertical stroke 8 px right of the crease (the image's x = crease + 8).
  const double crease_px = v.pixel_of_x(0);
  Stroke stroke;
  for (double py = 120; py <= 280; py += 2) stroke.emplace_back(crease_px + 8, py);
  SamplingOptions paper;
  paper.feature_rule = FeaturePointRule::MinCurvature;
  auto samples = sample_strokes({stroke}, v.context(), paper);
  ASSERT_GT(samples.size(), 25u);
  int on_crease = 0, used = 0;
  for (const StrokeSample& s : samples) {
    ASSERT_TRUE(s.used) << s.dropped_because;
    ++used;
    // The window point S_k lies on the crease (within one window step).
    const double feature_x = s.pixel.x() + s.k * s.d_nr * s.normal.x();
    on_crease += std::abs(feature_x - crease_px) <= s.d_nr;
    EXPECT_NE(s.k, 0);
    EXPECT_DOUBLE_EQ(s.pair.mu, 1.0 / (std::abs(s.k) * s.d_nr + 0.1));
    // Foreground and background fall on opposite sides of the crease, (m + |k|) d_nr away.
    const double xf = v.mesh.V(s.pair.foreground, 0), xb = v.mesh.V(s.pair.background, 0);
    EXPECT_LT(xf * xb, 0) << "xf " << xf << " xb " << xb;
    EXPECT_NEAR((s.foreground_pixel - s.background_pixel).norm(), 2 * (5 + std::abs(s.k)) * s.d_nr, 1e-9);
  }
  EXPECT_GE(on_crease, used * 9 / 10);
}

TEST(Sampling, NoFeatureRuleKeepsTheStrokePoint) {
  Valley v;
  Stroke stroke;
  for (double py = 150; py <= 250; py += 5) stroke.emplace_back(v.pixel_of_x(0) + 8, py);
  SamplingOptions options;
  EXPECT_EQ(options.feature_rule, FeaturePointRule::None);  // the default, measured best
  for (const StrokeSample& s : sample_strokes({stroke}, v.context(), options)) {
    EXPECT_EQ(s.k, 0);
    EXPECT_DOUBLE_EQ(s.pair.mu, 10.0);
  }
}

TEST(Sampling, AStrokeThatTurnsBackKeepsTheForegroundOnOneSide) {
  Valley v;
  // Down and up again along the same line, three times: every normal points the same way.
  Stroke scribble;
  for (int pass = 0; pass < 3; ++pass)
    for (double t = 0; t <= 100; t += 4) scribble.emplace_back(v.pixel_of_x(0) + 8, pass % 2 ? 250 - t : 150 + t);
  const auto samples = sample_strokes({scribble}, v.context());
  ASSERT_GT(samples.size(), 40u);
  int right = 0, left = 0;
  for (const StrokeSample& s : samples) (s.normal.x() > 0 ? right : left)++;
  EXPECT_TRUE(right == 0 || left == 0) << right << " right, " << left << " left";
  // A U-turn drawn as a smooth arc keeps the paper's rule: the normal turns with it.
  Stroke arc;
  for (int k = 0; k <= 40; ++k)
    arc.emplace_back(400 + 60 * std::cos(M_PI * k / 40.0), 200 + 60 * std::sin(M_PI * k / 40.0));
  const auto turned = sample_strokes({arc}, v.context());
  EXPECT_LT(turned.front().normal.dot(turned.back().normal), -0.9);
}

TEST(Sampling, PairsOffTheMeshAreDroppedWithAReason) {
  Valley v;
  // A stroke along the mesh's right border: the foreground side misses.
  const double border_px = v.camera.project({1.0, 0, 0.4})->x();
  Stroke stroke;
  for (double py = 150; py <= 250; py += 5) stroke.emplace_back(border_px - 2, py);
  auto samples = sample_strokes({stroke}, v.context());
  int dropped = 0;
  for (const StrokeSample& s : samples)
    dropped += !s.used && s.dropped_because.find("misses the mesh") != std::string::npos;
  EXPECT_EQ(dropped, static_cast<int>(samples.size()));
  // A single point has no direction.
  auto one = sample_strokes({{{200, 200}}}, v.context());
  ASSERT_EQ(one.size(), 1u);
  EXPECT_FALSE(one[0].used);
}

// Stop 28: a stroke drawn 12 px inside the mesh's right border, where every pair's
// foreground point (25 px out) misses, is sampled again with the missing points moved in;
// a stroke whose pairs hit is sampled as before.
TEST(Sampling, AStrokeWhosePairsAllMissIsSampledAgainWithThePointsMovedIn) {
  Valley v;
  const double border_px = v.camera.project({1.0, 0, 0.4})->x();
  Stroke stroke;
  for (double py = 150; py <= 250; py += 5) stroke.emplace_back(border_px - 12, py);
  SamplingOptions never;
  never.retreat_steps = 0;
  for (const StrokeSample& s : sample_strokes({stroke}, v.context(), never)) ASSERT_FALSE(s.used);
  const SamplingOptions options;
  ASSERT_EQ(options.retreat_steps, 4);
  const auto samples = sample_strokes({stroke}, v.context(), options);
  int used = 0;
  for (const StrokeSample& s : samples) {
    if (!s.used) continue;
    ++used;
    // The point on the border's side moved in to 2/5 or 1/5 of its distance (10 or 5 px,
    // the border being 12 px away); the other stays where it was.
    const bool foreground_out = s.foreground_pixel.x() > s.background_pixel.x();
    const Eigen::Vector2d out = foreground_out ? s.foreground_pixel : s.background_pixel;
    const Eigen::Vector2d in = foreground_out ? s.background_pixel : s.foreground_pixel;
    const double d_fb = 5 * s.d_nr;
    EXPECT_LT((out - s.pixel).norm(), 0.5 * d_fb);
    EXPECT_GT((out - s.pixel).norm(), 0.1 * d_fb);
    EXPECT_LT(out.x(), border_px);
    EXPECT_NEAR((in - s.pixel).norm(), d_fb, 1e-9);
  }
  EXPECT_EQ(used, static_cast<int>(samples.size()));
  // Away from the border every pair hits: the same samples either way.
  Stroke inside;
  for (double py = 150; py <= 250; py += 5) inside.emplace_back(v.pixel_of_x(0.3), py);
  const auto first = sample_strokes({inside}, v.context(), never), second = sample_strokes({inside}, v.context());
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_TRUE(first[i].used);
    EXPECT_EQ(first[i].pair.foreground, second[i].pair.foreground);
    EXPECT_EQ(first[i].pair.background, second[i].pair.background);
  }
}

// Stop 30: a stroke right along the outline of a capped cylinder's top, the cap seen
// exactly edge-on: every point above misses, moved in or not. Across the outline, the
// missing point is taken over the surface: a vertex of the cap, while the other stays on
// the wall below. Without the fallback (or without the mesh) no sample gives a pair.
TEST(Sampling, AStrokeAlongTheOutlineTakesTheMissingPointsOverTheSurface) {
  const Mesh mesh = cylinder(0.5, 1.0, 48, 12, true);
  const MeshGeometry geometry = compute_geometry(mesh);
  const RayCaster raycaster(mesh);
  const Camera camera = Camera::look_at(400, 400, {0, -5, 0.5}, {0, 0, 0.5}, {0, 0, 1}, 40);
  SamplingContext context{&camera, &raycaster, &geometry.curvatures.kmin, &geometry.concave,
                          &geometry.components.of_vertex};
  Stroke stroke;
  for (double x = -0.3; x <= 0.3; x += 0.02) {
    const double y = -std::sqrt(0.25 - x * x);  // the front of the wall
    stroke.push_back(*camera.project({x, y, 0.49}));
  }
  for (const StrokeSample& s : sample_strokes({stroke}, context)) ASSERT_FALSE(s.used);  // no mesh given
  context.mesh = &mesh;
  context.topology = &geometry.topology;
  SamplingOptions off;
  off.across_outline = false;
  for (const StrokeSample& s : sample_strokes({stroke}, context, off)) ASSERT_FALSE(s.used);
  const auto samples = sample_strokes({stroke}, context);
  int used = 0;
  for (const StrokeSample& s : samples) {
    if (!s.used) continue;
    ++used;
    const double zf = mesh.V(s.pair.foreground, 2), zb = mesh.V(s.pair.background, 2);
    // One point on the cap (z = 0.5), the other on the wall below it.
    EXPECT_NEAR(std::max(zf, zb), 0.5, 1e-12);
    EXPECT_LT(std::min(zf, zb), 0.45);
    EXPECT_TRUE(s.dropped_because.empty());
  }
  EXPECT_GE(used, static_cast<int>(samples.size()) - 2);  // the ends may miss
  EXPECT_GT(used, 10);
}

// Strokes of one cut drawn either way round, on a tube with rings of 16 vertices: pairs
// across ring 10 (T_f on ring 11, T_b on ring 9) are the reference; a stroke whose pairs
// all cross it the other way is turned; one whose pairs cross it half each way is left as
// drawn (it leans neither way), and so is a stroke on another component.
TEST(OrientStrokes, AStrokeThatClearlyLeansTheOtherWayIsTurned) {
  const int around = 16, rings = 21;
  const Mesh tube = merge_meshes(cylinder(1, 4, around, rings, true), icosphere(0.5, 1));
  const MeshGeometry geometry = compute_geometry(tube);
  const HarmonicSolver solver(
      laplacian(tube.vertex_count(), geometry.topology.edges, edge_weights(tube, geometry, WeightScheme::Uniform)));
  auto at = [&](int ring, int i) { return ring * around + i % around; };
  std::vector<StrokeSample> samples;
  auto add = [&](int stroke, int foreground, int background) {
    StrokeSample s;
    s.stroke = stroke;
    s.used = true;
    s.normal = {0, 1};
    s.foreground_pixel = {0, 1};
    s.background_pixel = {0, -1};
    s.pair = {foreground, background, 1.0};
    samples.push_back(s);
  };
  for (int i = 0; i < 6; ++i) add(0, at(11, i), at(9, i));                                   // the reference
  for (int i = 6; i < 12; ++i) add(1, at(9, i), at(11, i));                                  // the other way
  for (int i = 0; i < 8; ++i) add(2, at(i % 2 ? 9 : 11, i + 3), at(i % 2 ? 11 : 9, i + 3));  // half each way
  const int ball = cylinder(1, 4, around, rings, true).vertex_count();
  add(3, ball + 1, ball + 2);  // on the ball: the reference's field is 0 there
  StrokeSample unused;
  unused.stroke = 4;
  samples.push_back(unused);
  const std::vector<StrokeSample> drawn = samples;
  EXPECT_EQ(orient_strokes_alike(samples, solver), std::vector<int>{1});
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const bool turned = samples[k].stroke == 1;
    EXPECT_EQ(samples[k].pair.foreground, turned ? drawn[k].pair.background : drawn[k].pair.foreground);
    EXPECT_EQ(samples[k].pair.background, turned ? drawn[k].pair.foreground : drawn[k].pair.background);
    EXPECT_EQ(samples[k].normal, turned ? Eigen::Vector2d(-drawn[k].normal) : drawn[k].normal);
    EXPECT_EQ(samples[k].foreground_pixel, turned ? drawn[k].background_pixel : drawn[k].foreground_pixel);
  }
  // One stroke: nothing to orient, no solve.
  std::vector<StrokeSample> one(samples.begin(), samples.begin() + 6);
  EXPECT_TRUE(orient_strokes_alike(one, solver).empty());
}

}  // namespace
}  // namespace icutter
