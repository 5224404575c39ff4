// The simulated user, the PSB folder, the renderer and `run_eval` end to end.
#include <map>
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <sstream>

#include "eval/eval_internal.h"
#include "icutter/eval.h"
#include "icutter/psb.h"
#include "icutter/raycast.h"
#include "icutter/render.h"
#include "icutter/session.h"
#include "icutter/shapes.h"
#include "icutter/simulate.h"
#include "icutter/status.h"
#include "support/test_support.h"

namespace icutter {
namespace {

Stroke line_stroke() {
  Stroke s;
  for (int k = 0; k <= 40; ++k) s.emplace_back(100 + 5 * k, 300);
  return s;
}

TEST(SimulatedUser, RoughenedStrokesAreOffsetWobbledAndTrimmedAsAsked) {
  const Stroke clean = line_stroke();
  StrokeSimulation offset;
  offset.offset_px = 3;
  for (const auto& p : roughen_stroke(clean, offset)) EXPECT_NEAR(std::abs(p.y() - 300), 3, 1e-9);
  StrokeSimulation wobble;
  wobble.wobble_px = 4;
  wobble.seed = 5;
  const Stroke a = roughen_stroke(clean, wobble), b = roughen_stroke(clean, wobble);
  EXPECT_EQ(a, b);  // seeded
  double most = 0;
  for (const auto& p : a) most = std::max(most, std::abs(p.y() - 300));
  EXPECT_GT(most, 2);
  EXPECT_LE(most, 4 + 1e-9);
  wobble.seed = 6;
  EXPECT_NE(roughen_stroke(clean, wobble), a);
  StrokeSimulation shorter, longer;
  shorter.end_change = -0.1;
  longer.end_change = 0.1;
  EXPECT_EQ(roughen_stroke(clean, shorter).size(), clean.size() - 2 * 4);
  const Stroke extended = roughen_stroke(clean, longer);
  EXPECT_EQ(extended.size(), clean.size() + 2 * 4);
  EXPECT_LT(extended.front().x(), clean.front().x());
  EXPECT_GT(extended.back().x(), clean.back().x());
}

// A band around a sphere's equator is a part for the simulated user only within its area
// limits; its boundary within the band's complement is two loops, so not a part there.
TEST(SimulatedUser, GroundTruthPartsFollowAreaAndLoopRules) {
  const Mesh mesh = icosphere(1, 3);
  const MeshGeometry geometry = compute_geometry(mesh);
  std::vector<int> labels(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const double z = (mesh.V(mesh.F(f, 0), 2) + mesh.V(mesh.F(f, 1), 2) + mesh.V(mesh.F(f, 2), 2)) / 3;
    labels[f] = z > 0.7 ? 1 : z < -0.2 && z > -0.5 ? 2 : 0;  // a cap, a band, the rest
  }
  const auto parts = ground_truth_parts(mesh, geometry, labels);
  ASSERT_EQ(parts.size(), 1u);  // the cap; the band has two loops, the rest is most of the mesh
  EXPECT_EQ(parts[0].label, 1);
  EXPECT_GT(parts[0].area_fraction, 0.02);
  // Within the band and the cap only, the band's boundary against the cap is none: not a part.
  std::vector<char> within(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) within[f] = labels[f] != 0;
  EXPECT_TRUE(ground_truth_parts(mesh, geometry, labels, 0.0, 1.0, &within).empty());
}

// A third of a torus is bounded by two loops (a cup's handle is): a part only when the
// simulated user may take several loops, and then one view with a stroke along each loop
// cuts it out.
TEST(SimulatedUser, APartBoundedByTwoLoopsIsCutWithAStrokeAlongEach) {
  const int nu = 96, nv = 32;
  const Mesh mesh = torus(1, 0.3, nu, nv);
  CutSession session(mesh);
  const MeshGeometry& geometry = session.geometry();
  std::vector<int> labels(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) c += mesh.V.row(mesh.F(f, k)).transpose() / 3;
    const double u = std::atan2(c.y(), c.x());
    labels[f] = u > 0 && u < 2 * M_PI / 3;
  }
  EXPECT_TRUE(ground_truth_parts(mesh, geometry, labels).empty());  // two loops; the rest is 2/3
  const auto parts = ground_truth_parts(mesh, geometry, labels, 0.02, 0.45, nullptr, 2);
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_EQ(parts[0].label, 1);
  ASSERT_EQ(parts[0].loops.size(), 2u);
  EXPECT_EQ(parts[0].loops[0].size(), std::size_t(nv));

  StrokeSimulation view;
  view.offset_px = 3;
  view.wobble_px = 3;
  view.seed = 7;
  const auto strokes = simulate_strokes(mesh, session.raycaster(), parts[0].loops, view);
  ASSERT_TRUE(strokes);
  ASSERT_EQ(strokes->strokes.size(), 2u);
  EXPECT_GT(strokes->visible_fraction, 0.2);
  // Each stroke lies over its own loop: its middle point's ray hits within a tube radius of it.
  for (int l = 0; l < 2; ++l) {
    const Stroke& s = strokes->strokes[l];
    const auto hit = session.raycaster().first_hit(strokes->camera.ray(s[s.size() / 2].x(), s[s.size() / 2].y()));
    ASSERT_TRUE(hit);
    double nearest = 1e9;
    for (int v : parts[0].loops[l]) nearest = std::min(nearest, (mesh.V.row(v).transpose() - hit->point).norm());
    EXPECT_LT(nearest, 0.3) << "stroke " << l;
  }
  CutRequest request;
  request.camera = strokes->camera;
  request.strokes = strokes->strokes;
  const CutResult result = session.cut(request);
  int both = 0, either = 0;
  std::vector<char> part(mesh.face_count(), 0);
  for (int t : result.part_triangles) part[t] = 1;
  for (int t = 0; t < mesh.face_count(); ++t) both += part[t] && labels[t], either += part[t] || labels[t];
  EXPECT_GT(double(both) / either, 0.9);
}

// Regression (PSB 1, a foot: the ankle's loop of short edges on a body of long ones). A thin
// finely meshed rod beside a coarse ball: the camera zooms by the loop's own edges, and the
// far half of the rod's ring is hidden. With the mesh's mean edge (the ball's long edges
// make it several rod widths) the ring was a few pixels across and passed for visible all
// round, so the stroke ran down the near side and back up the far one.
TEST(SimulatedUser, AThinLimbOnACoarseMeshIsSeenCloseAndFromOneSide) {
  const int around = 24;
  Mesh rod = cylinder(0.05, 1.0, around, 41, true);
  Mesh ball = icosphere(20, 1);
  ball.V.col(0).array() += 60;
  const Mesh mesh = merge_meshes(rod, ball);
  const MeshGeometry geometry = compute_geometry(mesh);
  ASSERT_GT(2.5 * geometry.mean_edge_length, 0.1);  // the old tolerance spanned the rod
  const RayCaster raycaster(mesh);
  std::vector<int> ring;  // the middle ring, z = 0
  for (int i = 0; i < around; ++i) ring.push_back(20 * around + i);
  const auto stroke = simulate_stroke(mesh, raycaster, ring);  // clean: no roughening
  ASSERT_TRUE(stroke);
  EXPECT_GT(stroke->visible_fraction, 0.3);
  EXPECT_LT(stroke->visible_fraction, 0.7);
  Eigen::AlignedBox2d extent;
  for (const auto& p : stroke->stroke) extent.extend(p);
  // Zoomed until the ring's 24 edges are max_edge_px each: about 90 px across (the ball's
  // edges would have made it 3 px, too short for a stroke).
  EXPECT_GT(extent.sizes().maxCoeff(), 60);
}

// A second stroke after a failure: the user turns the model to the part of the ring the
// first view did not show, and draws that.
TEST(SimulatedUser, ASecondStrokeIsDrawnWhereTheFirstViewSawNothing) {
  const int around = 48;
  const Mesh mesh = cylinder(0.5, 4.0, around, 33, true);
  const MeshGeometry geometry = compute_geometry(mesh);
  const RayCaster raycaster(mesh);
  std::vector<int> ring;  // the middle ring, z = 0
  for (int i = 0; i < around; ++i) ring.push_back(16 * around + i);
  const auto first = simulate_stroke(mesh, raycaster, ring);
  ASSERT_TRUE(first);
  StrokeSimulation turned;
  turned.turn_from = &first->camera;
  const auto second = simulate_stroke(mesh, raycaster, ring, turned);
  ASSERT_TRUE(second);
  EXPECT_GT(second->visible_fraction, 0.3);
  // The second stroke's surface points are ring points the first camera does not see.
  auto eye = [](const Camera& c) -> Eigen::Vector3d { return c.view().inverse().block<3, 1>(0, 3); };
  int hidden = 0, hits = 0;
  for (const Eigen::Vector2d& p : second->stroke) {
    const auto hit = raycaster.first_hit(second->camera.ray(p.x(), p.y()));
    if (!hit) continue;
    ++hits;
    const auto back = raycaster.first_hit(
        first->camera.ray(first->camera.project(hit->point)->x(), first->camera.project(hit->point)->y()));
    hidden += !back || (back->point - hit->point).norm() > 0.1;
  }
  ASSERT_GT(hits, 5);
  EXPECT_GT(hidden, 0.8 * hits);
  EXPECT_LT(eye(first->camera).head<2>().dot(eye(second->camera).head<2>()), 0);  // from the other side
}

// A sphere's equator behind a wall around it is hidden from every side view, and seen
// from 50 degrees above only when steep views are allowed.
TEST(SimulatedUser, SteepViewsSeeALoopBehindAWall) {
  const Mesh mesh = merge_meshes(icosphere(1, 4), cylinder(1.5, 1.0, 96, 12, false));
  const MeshGeometry geometry = compute_geometry(mesh);
  const RayCaster raycaster(mesh);
  std::vector<int> equator;  // the sphere's vertices nearest z = 0, in order around
  std::vector<int> labels(mesh.face_count(), 0);
  const int sphere_faces = icosphere(1, 4).face_count();
  for (int f = 0; f < sphere_faces; ++f)
    labels[f] = mesh.V(mesh.F(f, 0), 2) + mesh.V(mesh.F(f, 1), 2) + mesh.V(mesh.F(f, 2), 2) > 0 ? 1 : 0;
  for (int f = sphere_faces; f < mesh.face_count(); ++f) labels[f] = 2;
  std::vector<char> sphere(mesh.face_count(), 0);
  for (int f = 0; f < sphere_faces; ++f) sphere[f] = 1;
  const auto parts = ground_truth_parts(mesh, geometry, labels, 0.0, 1.0, &sphere);
  ASSERT_EQ(parts.size(), 2u);  // both hemispheres within the sphere
  StrokeSimulation side;
  EXPECT_FALSE(simulate_stroke(mesh, raycaster, parts[0].loops[0], side));
  StrokeSimulation steep = side;
  steep.steep_views = true;
  const auto stroke = simulate_stroke(mesh, raycaster, parts[0].loops[0], steep);
  ASSERT_TRUE(stroke);
  EXPECT_GT(stroke->visible_fraction, 0.1);
  const Eigen::Vector3d eye = stroke->camera.ray(400, 300).origin;
  EXPECT_GT(std::abs(eye.z()) / eye.norm(), std::sin(40 * M_PI / 180));  // from above or below
}

// A torus in three arcs of 150, 120 and 90 degrees and a ball apart: no arc is bounded by
// one loop, so the smallest arc goes first with a stroke at each end; then the 120-degree
// arc has one loop left; the 150-degree one is the largest, and the ball has no boundary.
TEST(FullSegmentation, ArcsOfATorusAreCutTwoLoopsFirstAndABallApartIsUnbounded) {
  Mesh ball = icosphere(0.3, 3);
  ball.V.col(0).array() += 3;
  const Mesh torus_mesh = torus(1, 0.3, 96, 32);
  const Mesh mesh = merge_meshes(torus_mesh, mesh_from_arrays(ball.V, ball.F));
  CutSession session(mesh);
  std::vector<int> labels(mesh.face_count(), 3);
  for (int f = 0; f < torus_mesh.face_count(); ++f) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) c += mesh.V.row(mesh.F(f, k)).transpose() / 3;
    const double degrees = std::atan2(c.y(), c.x()) * 180 / M_PI + 180;  // 0..360
    labels[f] = degrees < 150 ? 0 : degrees < 270 ? 1 : 2;
  }
  const detail::FullPlan plan = detail::plan_full_segmentation(session, labels, StrokeSimulation{});
  ASSERT_EQ(plan.steps.size(), 2u);
  EXPECT_EQ(plan.steps[0].first, 2);
  EXPECT_EQ(plan.steps[0].second.strokes.size(), 2u);  // one at each end of the arc
  EXPECT_EQ(plan.steps[1].first, 1);
  EXPECT_EQ(plan.steps[1].second.strokes.size(), 1u);
  const Eigen::VectorXd& area = session.geometry().face_area;
  double ball_area = 0, arc0 = 0;
  for (int f = 0; f < mesh.face_count(); ++f) {
    if (labels[f] == 3) ball_area += area[f];
    if (labels[f] == 0) arc0 += area[f];
  }
  EXPECT_NEAR(plan.last, arc0 / area.sum(), 1e-9);
  EXPECT_NEAR(plan.unbounded, ball_area / area.sum(), 1e-9);
  EXPECT_EQ(plan.tiny + plan.several_loops + plan.without_view, 0);
  EXPECT_NEAR(plan.planned + plan.last + plan.tiny + plan.several_loops + plan.without_view + plan.unbounded, 1, 1e-9);

  const FullSegmentation full =
      detail::run_full_segmentation(session, eval_method("icutter"), labels, {labels}, StrokeSimulation{});
  EXPECT_EQ(full.planned, 2);
  EXPECT_EQ(full.made, 2);
  EXPECT_NEAR(full.left_unbounded, plan.unbounded, 1e-9);
  // The floor is the ball merged with the largest arc. A torus has no crease to cut along,
  // so where each cut lands along the tube is the stroke's and the field's guess (a 20%
  // smaller visibility tolerance moved it by hundreds of faces: 1 - RI 0.145 against the
  // floor's 0.119 and no cut's 0.733): the cuts must come most of the way to the floor.
  std::vector<int> floor = labels;
  for (int& l : floor) l = l == 3 ? 0 : l;
  EXPECT_NEAR(full.plan_rand_error, rand_index_error(floor, labels), 1e-12);
  EXPECT_GT(full.plan_rand_error, 0);
  const double no_cut = rand_index_error(std::vector<int>(labels.size(), 0), labels);
  EXPECT_LT(full.plan_rand_error, no_cut);
  EXPECT_LT(full.scores.rand_index_error, full.plan_rand_error + 0.1 * (no_cut - full.plan_rand_error));
}

TEST(Render, SphereInTheMiddleBackgroundInTheCornerPngRoundTrip) {
  const Mesh mesh = icosphere(1, 2);
  const Camera camera = Camera::look_at(64, 48, {0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 40);
  Image image = render_mesh(mesh, camera, std::vector<Rgb>(mesh.face_count(), Rgb{200, 0, 0}));
  EXPECT_GT(image.at(32, 24)[0], 150);  // facing the light
  EXPECT_EQ(image.at(32, 24)[1], 0);
  EXPECT_EQ(image.at(0, 0), (Rgb{255, 255, 255}));
  EXPECT_NEAR(image.depth[24 * 64 + 32], 4, 0.05);  // the sphere's front, 4 from the eye
  draw_polyline(image, {{0, 47}, {63, 47}}, {0, 0, 255}, 1);
  EXPECT_EQ(image.at(10, 47), (Rgb{0, 0, 255}));
  const auto path = (test::temp_dir("render") / "sphere.png").string();
  write_png(path, image);
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&png, path.c_str()));
  png.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(png));
  ASSERT_TRUE(png_image_finish_read(&png, nullptr, pixels.data(), 0, nullptr));
  EXPECT_EQ(png.width, 64u);
  EXPECT_EQ(pixels, image.rgb);
}

// A near clipping depth leaves out the triangles in front of it: the sphere's front half
// goes, and its back half shows from the inside.
TEST(Render, TrianglesNearerThanTheNearDepthAreLeftOut) {
  const Mesh mesh = icosphere(1, 2);
  const Camera camera = Camera::look_at(64, 48, {0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 40);
  const std::vector<Rgb> red(mesh.face_count(), Rgb{200, 0, 0});
  EXPECT_NEAR(render_mesh(mesh, camera, red).depth[24 * 64 + 32], 4, 0.05);
  const Image clipped = render_mesh(mesh, camera, red, {255, 255, 255}, 5);
  EXPECT_NEAR(clipped.depth[24 * 64 + 32], 6, 0.05);  // the back, 6 from the eye
  EXPECT_EQ(clipped.at(32, 24)[1], 0);
  const Image all_gone = render_mesh(mesh, camera, red, {255, 255, 255}, 7);
  EXPECT_EQ(all_gone.at(32, 24), (Rgb{255, 255, 255}));
}

TEST(Diagnose, SeenIouCountsOnlyTheTrianglesTheCameraSees) {
  CutSession session(icosphere(1, 3));
  const Mesh& mesh = session.mesh();
  const Camera camera = Camera::look_at(400, 300, {0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 40);
  std::vector<char> front(mesh.face_count(), 0), back(mesh.face_count(), 0), all(mesh.face_count(), 1),
      none(mesh.face_count(), 0);
  for (int f = 0; f < mesh.face_count(); ++f) {
    const double z = (mesh.V(mesh.F(f, 0), 2) + mesh.V(mesh.F(f, 1), 2) + mesh.V(mesh.F(f, 2), 2)) / 3;
    (z > 0.05 ? front : back)[f] = 1;
  }
  // The whole sphere against its front: half right in all, wholly right where seen.
  EXPECT_DOUBLE_EQ(detail::seen_iou(session, camera, all, front), 1.0);
  // The back against the front: the camera sees only the front's triangles.
  EXPECT_DOUBLE_EQ(detail::seen_iou(session, camera, back, front), 0.0);
  EXPECT_DOUBLE_EQ(detail::seen_iou(session, camera, back, back), -1.0);  // nothing of either in view
  EXPECT_DOUBLE_EQ(detail::seen_iou(session, camera, none, none), -1.0);
}

TEST(Diagnose, BestSegmentIouIsTheClosestSegmentOfAnyOtherSegmentation) {
  // Six triangles; the part is triangles 0-2.
  const std::vector<char> part = {1, 1, 1, 0, 0, 0};
  const std::vector<int> halves = {0, 0, 0, 1, 1, 1};  // segment 0 is the part exactly
  const std::vector<int> thirds = {0, 0, 1, 1, 2, 2};  // best: segment 0, 2 of 3 (IoU 2/3)
  const std::vector<int> one = {0, 0, 0, 0, 0, 0};     // the whole mesh: IoU 1/2
  EXPECT_DOUBLE_EQ(detail::best_segment_iou(part, {&thirds}), 2.0 / 3);
  EXPECT_DOUBLE_EQ(detail::best_segment_iou(part, {&one}), 0.5);
  EXPECT_DOUBLE_EQ(detail::best_segment_iou(part, {&one, &halves, &thirds}), 1.0);
  EXPECT_DOUBLE_EQ(detail::best_segment_iou(part, {}), -1.0);  // no other person
  const std::vector<char> nothing(6, 0);
  EXPECT_DOUBLE_EQ(detail::best_segment_iou(nothing, {&halves}), 0.0);
}

TEST(Eval, UnknownMethodNamesTheKnownOnes) {
  EXPECT_EQ(eval_method("cross-boundary").cut.selection, IsolineSelection::CrossBoundary);
  EXPECT_EQ(eval_method("cotangent").weights, WeightScheme::Cotangent);
  try {
    eval_method("magic");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("icutter, naive"), std::string::npos);
  }
}

TEST(EvalPsb, ModelsSpreadOverCategoriesAndFilter) {
  ICUTTER_REQUIRE_DATA(psb, "psb/off");
  const auto models = psb_models(psb.parent_path());
  ASSERT_GE(models.size(), 19u);
  std::set<std::string> first;
  for (std::size_t k = 0; k < 19; ++k) first.insert(models[k].category);
  EXPECT_EQ(first.size(), 19u);  // any prefix spreads over the categories
  const auto fourlegs = psb_models(psb.parent_path(), {}, "fourleg");
  ASSERT_FALSE(fourlegs.empty());
  for (const PsbModel& m : fourlegs) EXPECT_EQ(m.category, "Fourleg");
  EXPECT_EQ(psb_category(1), "Human");
  EXPECT_EQ(psb_category(265), "");  // Spring is not part of the benchmark
}

TEST(Psb, TheTuningAndJudgingHalvesAreFourModelsOfEveryCategoryEach) {
  std::map<std::string, std::pair<int, int>> per_category;  // tune, judge
  for (int id = 1; id <= 400; ++id) {
    const bool tune = in_split(id, PsbSplit::Tune), judge = in_split(id, PsbSplit::Judge);
    EXPECT_FALSE(tune && judge) << id;
    EXPECT_TRUE(in_split(id, PsbSplit::All));
    if (psb_category(id).empty()) continue;
    per_category[psb_category(id)].first += tune;
    per_category[psb_category(id)].second += judge;
  }
  EXPECT_EQ(per_category.size(), 19u);
  for (const auto& [name, counts] : per_category) {
    EXPECT_EQ(counts.first, 4) << name;
    EXPECT_EQ(counts.second, 4) << name;
  }
  EXPECT_TRUE(in_split(1, PsbSplit::Tune) && in_split(4, PsbSplit::Tune) && in_split(21, PsbSplit::Tune));
  EXPECT_TRUE(in_split(5, PsbSplit::Judge) && in_split(8, PsbSplit::Judge) && !in_split(9, PsbSplit::Judge));
  EXPECT_EQ(parse_psb_split("judge"), PsbSplit::Judge);
  EXPECT_THROW(parse_psb_split("half"), Error);
}

// The first `limit` strokes of a category of the PSB folder that holds `off` (`off`'s path).
EvalOptions psb_options(const std::filesystem::path& off, const char* category, int limit, int variants) {
  EvalOptions options;
  options.psb = off.parent_path();
  options.seg_dir = options.psb / "seg";
  options.limit = limit;
  options.variants = variants;
  options.category = category;
  return options;
}

// After each failure a second stroke, from a view of the boundary the first did not show,
// is cut with the first (each stroke in its own view); a success stays as it was.
TEST(EvalPsb, ASecondStrokeIsTriedAfterEachFailure) {
  ICUTTER_REQUIRE_DATA(psb, "psb/off");
  EvalOptions options = psb_options(psb, "Fish", 30, 1);
  options.full_segmentation = false;
  options.second_stroke = true;
  options.methods = {eval_method("icutter")};
  const EvalResults results = run_eval(options);
  ASSERT_EQ(results.cases.size(), 30u);
  int failures = 0, tried = 0;
  for (const StrokeCase& c : results.cases) {
    const MethodOutcome& o = c.outcomes[0];
    const bool ok = o.error.empty() && o.iou >= 0.9;
    if (ok) {
      EXPECT_EQ(o.iou_two_strokes, o.iou);
      continue;
    }
    ++failures;
    EXPECT_GE(o.iou_two_strokes, 0);
    EXPECT_LE(o.iou_two_strokes, 1);
    if (!c.second_view) continue;
    ++tried;
    ASSERT_EQ(c.second_view->strokes.size(), 2u);
    ASSERT_EQ(c.second_view->stroke_cameras.size(), 2u);
    EXPECT_EQ(c.second_view->strokes[0], c.spec.strokes[0]);
    EXPECT_FALSE(c.second_view->stroke_cameras[1].view().isApprox(c.spec.camera.view()));
  }
  const MethodSummary s = summarize(results)[0];
  ASSERT_GT(failures, 0);  // Fish: about 30% of first strokes fail
  EXPECT_GT(tried, 0);
  EXPECT_GT(s.successes_two_strokes, s.successes) << summary_markdown(results);
  EXPECT_NE(summary_markdown(results).find("within two strokes"), std::string::npos);
}

TEST(EvalPsb, RunIsDeterministicAndScoresMatchTheOutcomes) {
  ICUTTER_REQUIRE_DATA(psb, "psb/off");
  EvalOptions options = psb_options(psb, "Octopus", 12, 2);
  options.methods = {eval_method("icutter"), eval_method("uniform")};
  const EvalResults a = run_eval(options), b = run_eval(options);
  ASSERT_EQ(a.cases.size(), 12u);
  ASSERT_EQ(b.cases.size(), 12u);
  for (std::size_t i = 0; i < a.cases.size(); ++i) {
    EXPECT_EQ(a.cases[i].spec.strokes, b.cases[i].spec.strokes);
    EXPECT_EQ(a.cases[i].outcomes[0].iou, b.cases[i].outcomes[0].iou);
    ASSERT_EQ(a.cases[i].outcomes.size(), 2u);
    // IoU = (T - missed) / (T + extra), both shares of the true segment's T triangles.
    for (const MethodOutcome& o : a.cases[i].outcomes)
      if (o.error.empty()) {
        EXPECT_GE(o.missed, 0);
        EXPECT_LE(o.missed, 1);
        EXPECT_GE(o.extra, 0);
        EXPECT_NEAR(o.iou, (1 - o.missed) / (1 + o.extra), 1e-12);
      }
  }
  EXPECT_NE(a.cases[0].spec.strokes, a.cases[1].spec.strokes);  // two variants of one part
  const std::vector<MethodSummary> s = summarize(a);
  int ok = 0;
  for (const StrokeCase& c : a.cases) ok += c.outcomes[0].iou >= 0.9 && c.outcomes[0].error.empty();
  EXPECT_EQ(s[0].successes, ok);
  EXPECT_GE(s[0].success, 0.5) << summary_markdown(a);  // octopus legs: 23/24 in the session test
  int naive = 0;  // cuts the naive field's candidates made (CutOptions::naive_candidates)
  for (const StrokeCase& c : a.cases) naive += c.outcomes[0].error.empty() && c.outcomes[0].naive_field;
  EXPECT_EQ(s[0].naive_cuts, naive);
  const std::string line = summary_line(a);
  EXPECT_TRUE(std::regex_match(
      line,
      std::regex(
          R"(psb: success=[0-9]\.[0-9]{3} medianIoU=[0-9]\.[0-9]{3} RIerr=[0-9]\.[0-9]{4} cases=12 failures=[0-9]+ balanced=[0-9]\.[0-9]{3})")))
      << line;
  double rates = 0;  // the category-balanced success: each category's rate, averaged
  for (const auto& [name, counts] : s[0].per_category) rates += double(counts.first) / counts.second;
  EXPECT_NEAR(s[0].balanced, rates / s[0].per_category.size(), 1e-12);
  ASSERT_FALSE(a.full.empty());
  for (const FullSegmentation& f : a.full) {
    EXPECT_LE(f.made, f.planned);
    EXPECT_LT(f.planned, f.segments);
    EXPECT_GE(f.scores.rand_index_error, 0);
    EXPECT_LE(f.scores.rand_index_error, 1);
    // Exact cuts of the planned segments: 0 when every segment but the largest is planned.
    EXPECT_GE(f.plan_rand_error, 0);
    if (f.planned == f.segments - 1) EXPECT_EQ(f.plan_rand_error, 0);
    EXPECT_LE(f.left_tiny + f.left_several_loops + f.left_without_view + f.left_unbounded, 1);
  }
  // Octopus legs are one-loop parts: on the whole, the rebuilt segmentations are near people's.
  EXPECT_LT(summarize_full(a).rand_error, 0.1) << summary_markdown(a);
  const auto dir = std::filesystem::temp_directory_path() / ("icutter_eval_full_" + std::to_string(::getpid()));
  // The report also renders the cases asked for, and names the ones that are not there.
  const StrokeCase& asked = a.cases[1];
  const std::string key = std::to_string(asked.model) + "_" + std::to_string(asked.human) + "_" +
                          std::to_string(asked.label) + "_" + std::to_string(asked.variant);
  options.show = {key, "9999_0_0_0"};
  write_report(a, options, dir);
  std::ifstream readme(dir / "README.md");
  const std::string md((std::istreambuf_iterator<char>(readme)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("### Asked for: Octopus " + std::to_string(asked.model)), std::string::npos) << md;
  EXPECT_NE(md.find("Asked for but not among the cases: 9999_0_0_0."), std::string::npos) << md;
  // Four panels: the user's view, the overview, the part from behind, the field. An octopus
  // leg cut well is green from behind too.
  const std::string image = (dir / "examples" /
                             ("asked_" + std::to_string(asked.model) + "_h" + std::to_string(asked.human) + "_s" +
                              std::to_string(asked.label) + "_v" + std::to_string(asked.variant) + ".png"))
                                .string();
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&png, image.c_str())) << image;
  png.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(png));
  ASSERT_TRUE(png_image_finish_read(&png, nullptr, pixels.data(), 0, nullptr));
  const int width = asked.spec.camera.width(), height = asked.spec.camera.height();
  EXPECT_EQ(static_cast<int>(png.width), 4 * width + 24);
  EXPECT_EQ(static_cast<int>(png.height), height);
  if (asked.outcomes[0].iou >= 0.9) {
    int green = 0;
    for (int y = 0; y < height; ++y)
      for (int x = 2 * (width + 8); x < 2 * (width + 8) + width; ++x) {
        const std::uint8_t* p = &pixels[3 * (static_cast<std::size_t>(y) * png.width + x)];
        green += p[1] > p[0] + 40 && p[1] > p[2] + 40;
      }
    EXPECT_GT(green, 100);
  }
  std::ifstream tsv(dir / "full.tsv");
  std::string header;
  std::getline(tsv, header);
  EXPECT_NE(header.find("plan_rand_error"), std::string::npos) << header;
  const auto columns = [](const std::string& line) { return std::count(line.begin(), line.end(), '\t') + 1; };
  int lines = 0;
  for (std::string line; std::getline(tsv, line);) {
    ++lines;
    EXPECT_EQ(columns(line), columns(header)) << line;
  }
  EXPECT_EQ(lines, static_cast<int>(a.full.size()));
  // cases.tsv names the field of each cut.
  std::ifstream cases(dir / "cases.tsv");
  std::getline(cases, header);
  const auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream in(line);
    for (std::string cell; std::getline(in, cell, '\t');) cells.push_back(cell);
    return cells;
  };
  const std::vector<std::string> names = split(header);
  const auto field_column = std::find(names.begin(), names.end(), "icutter_field") - names.begin();
  ASSERT_LT(field_column, static_cast<long>(names.size())) << header;
  int naive_lines = 0, case_lines = 0;
  for (std::string line; std::getline(cases, line); ++case_lines) {
    const std::string field = split(line).at(field_column);
    EXPECT_TRUE(field == "averaged" || field == "naive" || field.empty()) << line;
    naive_lines += field == "naive";
  }
  EXPECT_EQ(case_lines, static_cast<int>(a.cases.size()));
  EXPECT_EQ(naive_lines, naive);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace icutter
