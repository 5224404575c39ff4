#include "icutter/session.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <type_traits>

#include "icutter/cutfile.h"
#include "icutter/demo.h"
#include "icutter/progress.h"
#include "icutter/shapes.h"
#include "icutter/simulate.h"
#include "icutter/status.h"

namespace icutter {
namespace {

// The ray-casting scene points at the session's mesh: a moved session would cast onto a
// moved-from mesh (found by the web server, which held sessions by value).
static_assert(!std::is_move_constructible_v<CutSession> && !std::is_move_assignable_v<CutSession>);

double iou(const std::vector<int>& labels, int label, const std::vector<int>& truth, int part) {
  int both = 0, either = 0;
  for (std::size_t f = 0; f < labels.size(); ++f) {
    const bool a = labels[f] == label, b = truth[f] == part;
    both += a && b;
    either += a || b;
  }
  return either ? double(both) / either : 1.0;
}

// 1 on the cut's part (CutResult::part_triangles), 0 elsewhere: #F.
std::vector<int> part_labels(const Mesh& mesh, const CutResult& result) {
  std::vector<int> labels(mesh.face_count(), 0);
  for (int t : result.part_triangles) labels[t] = 1;
  return labels;
}

class DemoTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { demo_ = new DemoShape(demo_shape(96)); }
  static void TearDownTestSuite() { delete demo_; }
  static DemoShape* demo_;
};
DemoShape* DemoTest::demo_ = nullptr;

TEST_F(DemoTest, HasAPartPerLimbAndACutForEach) {
  EXPECT_GT(demo_->mesh.vertex_count(), 5000);
  EXPECT_EQ(demo_->part_names.size(), 9u);
  EXPECT_EQ(demo_->cuts.cuts.size(), 8u);  // ears, tail, four legs, head
  std::set<int> parts(demo_->part_of_face.begin(), demo_->part_of_face.end());
  EXPECT_EQ(parts.size(), 9u);
}

TEST_F(DemoTest, EachStrokeAlongAJunctionCutsOffThatPart) {
  CutSession session(demo_->mesh);
  for (std::size_t c = 0; c < demo_->cuts.cuts.size(); ++c) {
    CutResult result = session.cut(to_request(demo_->cuts.cuts[c]));
    const int label = session.apply(result);
    const double score = iou(session.triangle_labels(), label, demo_->part_of_face, demo_->cut_part[c]);
    // Measured: 0.945-0.991 (kmin < 0, the default); 0.979-0.992 with H < 0 concavity.
    EXPECT_GE(score, 0.93) << "cut " << c << " (" << demo_->part_names[demo_->cut_part[c]] << "): IoU " << score
                           << ", chosen isoline " << result.chosen;
  }
  EXPECT_EQ(session.label_count(), 9);
}

// A cut drawn as two strokes, the second the other way round (a refining stroke's direction
// is the user's whim): its foreground would be the first stroke's background, and its
// pairs would cancel the first's. It is turned, and the cut is the one of two strokes
// drawn alike.
TEST_F(DemoTest, AStrokeDrawnTheOtherWayRoundIsTurned) {
  for (std::size_t c : {std::size_t(0), std::size_t(2), demo_->cuts.cuts.size() - 1}) {
    const CutSpec& spec = demo_->cuts.cuts[c];
    ASSERT_EQ(spec.strokes.size(), 1u);
    const Stroke& whole = spec.strokes[0];
    const std::size_t half = whole.size() / 2;
    CutRequest alike = to_request(spec);
    alike.strokes = {Stroke(whole.begin(), whole.begin() + half + 1), Stroke(whole.begin() + half, whole.end())};
    CutRequest reversed = alike;
    std::reverse(reversed.strokes[1].begin(), reversed.strokes[1].end());
    CutSession session(demo_->mesh);
    const CutResult a = session.cut(alike), b = session.cut(reversed);
    EXPECT_TRUE(a.turned_strokes.empty()) << "cut " << c;
    EXPECT_EQ(b.turned_strokes, std::vector<int>{1}) << "cut " << c;
    // Every pair of the turned stroke has its T_f on the part's side, as the first's have.
    std::set<int> foreground_a, foreground_b;
    for (const VertexPair& p : a.pairs) foreground_a.insert(p.foreground);
    for (const VertexPair& p : b.pairs) foreground_b.insert(p.foreground);
    int shared = 0;
    for (int v : foreground_b) shared += foreground_a.count(v);
    EXPECT_GT(shared, 0.7 * foreground_b.size()) << "cut " << c;  // the halves are resampled from either end
    const std::vector<int> labels_a = part_labels(demo_->mesh, a), labels_b = part_labels(demo_->mesh, b);
    EXPECT_GT(iou(labels_b, 1, labels_a, 1), 0.97) << "cut " << c;
    const int part = demo_->cut_part[c];
    EXPECT_NEAR(iou(labels_b, 1, demo_->part_of_face, part), iou(labels_a, 1, demo_->part_of_face, part), 0.02)
        << "cut " << c;
  }
}

// The direction a stroke is drawn in sets which side holds its T_f, and nothing else: the
// same stroke drawn backwards gives the same cut (the drawn cut's plane faces into the
// rest's side the candidate makes, CutPlaneNormal::IntoRest, not along T_f).
TEST_F(DemoTest, AStrokeDrawnBackwardsGivesTheSameCut) {
  CutSession session(demo_->mesh);
  for (std::size_t c = 0; c < demo_->cuts.cuts.size(); ++c) {
    CutRequest forward = to_request(demo_->cuts.cuts[c]), backward = forward;
    for (Stroke& stroke : backward.strokes) std::reverse(stroke.begin(), stroke.end());
    const CutResult a = session.cut(forward), b = session.cut(backward);
    const std::vector<int> labels_a = part_labels(demo_->mesh, a), labels_b = part_labels(demo_->mesh, b);
    // Measured: 0.991-0.999 (the samples are spaced from the other end).
    const double agreement = iou(labels_b, 1, labels_a, 1);
    EXPECT_GT(agreement, 0.97) << "cut " << c << ": IoU " << agreement;
  }
}

// A refining stroke drawn after turning the model: the second half of each junction's
// stroke is seen from 35 degrees further round (its surface points projected into that
// view, and drawn the other way round), with that view as its stroke camera. The cut is
// the one of the whole stroke in one view.
TEST_F(DemoTest, AStrokeDrawnInAnotherViewRefinesTheSameCut) {
  // The averaged field alone: it is the one that the misplaced pairs of a stroke sampled in
  // the wrong view move. The naive field's constraints need only straddle the junction, and
  // on the tail its cut came out as good either way (IoU 0.982 and 0.979).
  SessionOptions options;
  options.cut.naive_candidates = false;
  CutSession session(demo_->mesh, options);
  CutOptions isoline_cut = options.cut;  // on the same precomputed mesh (set_cut_options)
  isoline_cut.refine_band = 0;           // the isoline itself is the cut
  for (std::size_t c : {std::size_t(0), std::size_t(2), demo_->cuts.cuts.size() - 1}) {
    const CutSpec& spec = demo_->cuts.cuts[c];
    const Camera& first = spec.camera;
    std::vector<Eigen::Vector3d> points;  // the stroke's surface points
    std::vector<Eigen::Vector2d> pixels;
    for (const Eigen::Vector2d& p : spec.strokes[0]) {
      const Ray ray = first.ray(p.x(), p.y());
      if (auto hit = session.raycaster().first_hit(ray)) points.push_back(hit->point), pixels.push_back(p);
    }
    ASSERT_GT(points.size(), 10u);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& p : points) centre += p / points.size();
    const Eigen::Matrix4d to_world = first.view().inverse();
    const Eigen::Vector3d eye = to_world.block<3, 1>(0, 3), up = to_world.block<3, 1>(0, 1);
    const Eigen::Vector3d turned_eye = centre + Eigen::AngleAxisd(35 * M_PI / 180, up) * (eye - centre);
    const Camera second = Camera::look_at(first.width(), first.height(), turned_eye, centre, up, 40);
    const std::size_t half = points.size() / 2;
    Stroke near_half(pixels.begin(), pixels.begin() + half + 1), far_half;
    for (std::size_t k = points.size(); k-- > half;) {  // the other way round
      const auto px = second.project(points[k]);
      ASSERT_TRUE(px);
      const auto hit = session.raycaster().first_hit(second.ray(px->x(), px->y()));
      if (hit && (hit->point - points[k]).norm() < 1e-6 + 0.05 * (eye - centre).norm()) far_half.push_back(*px);
    }
    ASSERT_GT(far_half.size(), 5u) << "cut " << c;
    CutRequest one_view = to_request(spec), two_views = one_view;
    two_views.strokes = {near_half, far_half};
    two_views.stroke_cameras = {first, second};
    const CutResult a = session.cut(one_view), b = session.cut(two_views);
    EXPECT_EQ(b.turned_strokes, std::vector<int>{1}) << "cut " << c;
    const std::vector<int> labels_a = part_labels(demo_->mesh, a), labels_b = part_labels(demo_->mesh, b);
    EXPECT_GT(iou(labels_b, 1, labels_a, 1), 0.95) << "cut " << c;
    // In the first view only, the far half's pixels miss or land elsewhere, and the field's
    // isoline shows it. (The refined cut no longer does: since the walk to the drawn cut's
    // plane, stop 29, it mends cut 7 to IoU 0.999 either way.)
    CutRequest wrong = two_views;
    wrong.stroke_cameras.clear();
    session.set_cut_options(isoline_cut);
    const std::vector<int> line_a = part_labels(demo_->mesh, session.cut(one_view)),
                           line_b = part_labels(demo_->mesh, session.cut(two_views));
    try {
      const std::vector<int> labels_w = part_labels(demo_->mesh, session.cut(wrong));
      EXPECT_LT(iou(labels_w, 1, line_a, 1), iou(line_b, 1, line_a, 1)) << "cut " << c;
    } catch (const Error&) {  // no cut at all is as much a sign
    }
    session.set_cut_options(options.cut);
  }
}

// The stroke cameras in the cut file: null is the cut's camera; the count must match.
TEST(CutFile, StrokeCamerasRoundTripAndAreCheckedPerStroke) {
  const nlohmann::json camera = {{"width", 100},        {"height", 80},    {"eye", {0, 0, 3}},
                                 {"target", {0, 0, 0}}, {"up", {0, 1, 0}}, {"fov_y_deg", 40}};
  nlohmann::json other = camera;
  other["eye"] = {3, 0, 0};
  nlohmann::json cut = {{"camera", camera},
                        {"strokes", {{{10, 10}, {20, 20}}, {{30, 30}, {40, 40}}}},
                        {"stroke_cameras", {nullptr, other}}};
  const CutFile file = parse_cut_file(cut);
  ASSERT_EQ(file.cuts[0].stroke_cameras.size(), 2u);
  EXPECT_EQ(file.cuts[0].stroke_cameras[0].view(), file.cuts[0].camera.view());
  EXPECT_NE(file.cuts[0].stroke_cameras[1].view(), file.cuts[0].camera.view());
  const CutFile again = parse_cut_file(cut_file_json(file));
  ASSERT_EQ(again.cuts[0].stroke_cameras.size(), 2u);
  EXPECT_TRUE(again.cuts[0].stroke_cameras[1].view().isApprox(file.cuts[0].stroke_cameras[1].view()));
  EXPECT_TRUE(to_request(again.cuts[0]).stroke_cameras[1].view().isApprox(file.cuts[0].stroke_cameras[1].view()));
  EXPECT_FALSE(cut_file_json(parse_cut_file({{"camera", camera}, {"strokes", cut["strokes"]}}))["cuts"][0].contains(
      "stroke_cameras"));
  auto message = [&](nlohmann::json j) {
    try {
      parse_cut_file(j);
    } catch (const Error& e) {
      EXPECT_EQ(e.status(), Status::InvalidCutFile);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  nlohmann::json short_list = cut;
  short_list["stroke_cameras"] = {other};
  EXPECT_NE(message(short_list).find("stroke_cameras"), std::string::npos);
  nlohmann::json bad_camera = cut;
  bad_camera["stroke_cameras"][1].erase("eye");
  EXPECT_NE(message(bad_camera).find("stroke_cameras[1]"), std::string::npos) << message(bad_camera);
}

TEST_F(DemoTest, FastFieldEqualsThePapersPerPairField) {
  CutSession session(demo_->mesh);
  CutRequest request = to_request(demo_->cuts.cuts[2]);  // the tail
  CutResult fast = session.cut(request);
  request.method = FieldMethod::PerPair;
  CutResult slow = session.cut(request);
  ASSERT_EQ(fast.pairs.size(), slow.pairs.size());
  EXPECT_LT((fast.field - slow.field).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_EQ(fast.chosen, slow.chosen);
  EXPECT_EQ(fast.part_triangles, slow.part_triangles);
}

TEST_F(DemoTest, NaiveFieldRunsAndHonoursItsConstraints) {
  CutSession session(demo_->mesh);
  CutRequest request = to_request(demo_->cuts.cuts[3]);
  request.method = FieldMethod::Naive;
  CutResult result = session.cut(request);
  EXPECT_EQ(result.field_used, FieldMethod::Naive);
  // Every T_f is 1 and every T_b 0, but a vertex that is both (left free: between them).
  std::set<int> foreground, background;
  for (const VertexPair& p : result.pairs) foreground.insert(p.foreground), background.insert(p.background);
  for (const VertexPair& p : result.pairs) {
    if (!background.count(p.foreground)) EXPECT_NEAR(result.field[p.foreground], 1.0, 1e-12);
    if (!foreground.count(p.background)) EXPECT_NEAR(result.field[p.background], 0.0, 1e-12);
  }
  EXPECT_GE(result.field.minCoeff(), -1e-9);
  EXPECT_LE(result.field.maxCoeff(), 1 + 1e-9);
  EXPECT_GT(result.chosen, 0);
}

// CutOptions::naive_candidates: the naive field's candidates compete with the averaged
// field's, and the naive field's best must score naive_margin times the averaged field's
// to be cut. So the chosen score is never below the averaged field's alone; when the
// averaged field wins, the cut is the averaged-only one; when the naive field wins, the
// field is the naive one (its constraints hold). The demo's strokes, drawn exactly and
// shifted 6 px off the junction.
TEST_F(DemoTest, TheNaiveFieldsCandidatesCompeteAndTheBetterScoreIsCut) {
  // Margin 1 here, so that both fields win some of the demo's strokes (16 of 24 go to the
  // naive field; with the default margin, 1.5, none does).
  SessionOptions with_options;
  with_options.cut.naive_margin = 1;
  CutSession with(demo_->mesh, with_options);
  SessionOptions alone_options;
  alone_options.cut.naive_candidates = false;
  CutSession alone(demo_->mesh, alone_options);
  int naive_won = 0, cuts = 0;
  for (const double shift : {0.0, 6.0, -6.0})
    for (std::size_t c = 0; c < demo_->cuts.cuts.size(); ++c) {
      CutRequest request = to_request(demo_->cuts.cuts[c]);
      for (Stroke& stroke : request.strokes)
        for (Eigen::Vector2d& p : stroke) p.y() += shift;
      const CutResult a = with.cut(request), b = alone.cut(request);
      ++cuts;
      const double best = a.candidates[choose_isoline(a.candidates) - 1].score,
                   alone_best = b.candidates[choose_isoline(b.candidates) - 1].score;
      EXPECT_GE(best, alone_best) << "cut " << c << " shift " << shift;
      if (a.field_used == FieldMethod::Fast) {
        EXPECT_EQ(a.chosen, b.chosen);
        EXPECT_EQ(a.part_triangles, b.part_triangles);
        EXPECT_EQ((a.field - b.field).lpNorm<Eigen::Infinity>(), 0.0);
      } else {
        ++naive_won;
        EXPECT_EQ(a.field_used, FieldMethod::Naive);
        EXPECT_GT(best, with.options().cut.naive_margin * alone_best);
        std::set<int> background;
        for (const VertexPair& p : a.pairs) background.insert(p.background);
        for (const VertexPair& p : a.pairs)
          if (!background.count(p.foreground)) EXPECT_NEAR(a.field[p.foreground], 1.0, 1e-9);
      }
    }
  EXPECT_GT(naive_won, 0);
  EXPECT_LT(naive_won, cuts);
  // A cut with more pairs than naive_max_pairs goes by the averaged field alone.
  with_options.cut.naive_max_pairs = 1;
  CutSession few(demo_->mesh, with_options);
  for (const CutSpec& spec : demo_->cuts.cuts) {
    const CutResult a = few.cut(to_request(spec)), b = alone.cut(to_request(spec));
    EXPECT_EQ(a.field_used, FieldMethod::Fast);
    EXPECT_EQ(a.part_triangles, b.part_triangles);
  }
}

// CutOptions::rerank_count: of the best candidates by score, the one whose refined cut
// runs most along creases and the stroke (score x mean cost^-power) is cut, exactly as that
// isoline asked for by hand would be.
TEST_F(DemoTest, TheBestOfTheTopCandidatesAfterRefiningIsCut) {
  CutSession session(demo_->mesh);
  const CutOptions& options = session.options().cut;
  SessionOptions one_options;
  one_options.cut.rerank_count = 1;
  CutSession one(demo_->mesh, one_options);
  SessionOptions small_options;
  small_options.cut.rerank_max_triangles = demo_->mesh.face_count() - 1;
  CutSession small(demo_->mesh, small_options);
  int moved = 0;
  for (const double shift : {0.0, 8.0})
    for (std::size_t c = 0; c < demo_->cuts.cuts.size(); ++c) {
      CutRequest request = to_request(demo_->cuts.cuts[c]);
      for (Stroke& stroke : request.strokes)
        for (Eigen::Vector2d& p : stroke) p.y() += shift;
      const CutResult result = session.cut(request);
      std::vector<int> top;
      for (const IsolineCandidate& candidate : result.candidates)
        if (candidate.valid) top.push_back(candidate.index);
      std::stable_sort(top.begin(), top.end(),
                       [&](int a, int b) { return result.candidates[a - 1].score > result.candidates[b - 1].score; });
      top.resize(std::min<std::size_t>(top.size(), options.rerank_count));
      ASSERT_GE(top.size(), 2u);
      int best = 0;
      double best_merit = -1;
      for (int index : top) {
        CutRequest forced = request;
        forced.isoline = index;
        const CutResult r = session.cut(forced);
        EXPECT_GT(r.cut_mean_cost, 0.0);
        EXPECT_LE(r.cut_mean_cost, 1.01);
        const double merit = r.candidates[index - 1].score * std::pow(r.cut_mean_cost, -options.rerank_power) *
                             std::exp(-options.rerank_plane_weight * off_plane_ratio(r.cut));
        if (merit > best_merit) best = index, best_merit = merit;
        if (index == result.chosen) {
          EXPECT_EQ(r.part_triangles, result.part_triangles) << "cut " << c;
          EXPECT_EQ(r.cut_mean_cost, result.cut_mean_cost);
        }
      }
      EXPECT_EQ(result.chosen, best) << "cut " << c << " shift " << shift;
      // One candidate, or a segment over rerank_max_triangles: the best score is cut.
      const CutResult alone = one.cut(request);
      EXPECT_EQ(alone.chosen, top[0]);
      EXPECT_EQ(small.cut(request).chosen, top[0]);
      moved += result.chosen != top[0];
    }
  std::printf("the rerank moved %d of %zu cuts off the best score\n", moved, 2 * demo_->cuts.cuts.size());
  EXPECT_GT(moved, 0);  // measured: 10 of 16
}

TEST_F(DemoTest, FlipTakesTheOtherSideAndIsolineOverrideIsHonoured) {
  CutSession session(demo_->mesh);
  CutRequest request = to_request(demo_->cuts.cuts[3]);
  CutResult normal = session.cut(request);
  request.flip = true;
  CutResult flipped = session.cut(request);
  // The same candidate wins (the rerank's merit does not depend on the side), and the
  // parts are exact complements.
  EXPECT_EQ(flipped.chosen, normal.chosen);
  std::vector<int> both = normal.part_triangles;
  both.insert(both.end(), flipped.part_triangles.begin(), flipped.part_triangles.end());
  std::sort(both.begin(), both.end());
  EXPECT_EQ(std::adjacent_find(both.begin(), both.end()), both.end());
  EXPECT_EQ(both.size(), static_cast<std::size_t>(session.mesh().face_count()));
  request.flip = false;
  // Another valid isoline is honoured; an invalid one is a clear error.
  int other_valid = 0, invalid = 0;
  for (const auto& c : normal.candidates) {
    if (c.valid && c.index != normal.chosen && !other_valid) other_valid = c.index;
    if (!c.valid && !invalid) invalid = c.index;
  }
  ASSERT_GT(other_valid, 0);
  request.isoline = other_valid;
  CutResult other = session.cut(request);
  EXPECT_EQ(other.chosen, other_valid);
  EXPECT_NE(other.part_triangles, normal.part_triangles);
  if (invalid) {
    request.isoline = invalid;
    try {
      session.cut(request);
      ADD_FAILURE() << "isoline " << invalid << " should not split the segment";
    } catch (const Error& e) {
      EXPECT_EQ(e.status(), Status::NoUsableIsoline);
    }
  }
}

TEST_F(DemoTest, CutFileRoundTripsAndGivesTheSameLabels) {
  nlohmann::json j = cut_file_json(demo_->cuts);
  CutFile again = parse_cut_file(nlohmann::json::parse(j.dump()));
  ASSERT_EQ(again.cuts.size(), demo_->cuts.cuts.size());
  CutSession a(demo_->mesh), b(demo_->mesh);
  for (std::size_t c = 0; c < 3; ++c) {
    a.apply(a.cut(to_request(demo_->cuts.cuts[c])));
    b.apply(b.cut(to_request(again.cuts[c])));
  }
  EXPECT_EQ(a.input_face_labels(), b.input_face_labels());
}

TEST_F(DemoTest, TheRefinedCutIsWhatApplyLabelsAndSplits) {
  for (const double band : {3.0, 0.0}) {  // refined (the default), the paper's isoline
    SessionOptions options;
    options.cut.refine_band = band;
    CutSession session(demo_->mesh, options);
    int refined = 0;
    for (std::size_t c = 0; c < demo_->cuts.cuts.size(); ++c) {
      const CutResult result = session.cut(to_request(demo_->cuts.cuts[c]));
      refined += result.refined;
      ASSERT_FALSE(result.cut.empty());
      const int label = session.apply(result);
      std::vector<int> labelled;
      for (int f = 0; f < demo_->mesh.face_count(); ++f)
        if (session.triangle_labels()[f] == label) labelled.push_back(f);
      EXPECT_EQ(labelled, result.part_triangles) << "cut " << c << ", band " << band;
      // A refined part is whole triangles: the split mesh's area of the label is theirs.
      if (result.refined) EXPECT_NEAR(session.split_mesh().label_areas()[label], result.part_area, 1e-9);
    }
    if (band > 0) EXPECT_GT(refined, 0);
    if (band == 0) EXPECT_EQ(refined, 0);
  }
}

TEST_F(DemoTest, PartsAreClosedWhenCapped) {
  CutSession session(demo_->mesh);
  session.apply(session.cut(to_request(demo_->cuts.cuts[2])));
  for (int label = 0; label < 2; ++label) {
    RowMatrixX3d V;
    RowMatrixX3i F;
    session.split_mesh().part(label, true, V, F);
    Mesh part;
    part.V = V;
    part.F = F;
    EdgeTopology t = edge_topology(part);
    EXPECT_EQ(2 * t.edges.rows(), 3 * F.rows()) << "part " << label << " is not closed";
  }
}

TEST_F(DemoTest, AStrokeOffTheMeshIsAClearError) {
  CutSession session(demo_->mesh);
  CutRequest request = to_request(demo_->cuts.cuts[0]);
  for (auto& p : request.strokes[0]) p = Eigen::Vector2d(5 + p.x() * 0.01, 5 + p.y() * 0.01);  // top-left corner
  try {
    session.cut(request);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.status(), Status::StrokeMissesMesh);
  }
}

// Long precomputations report on the terminal: one line per new stage once the wait is
// long enough, nothing before.
TEST(Progress, OneLinePerStageAfterTheDelay) {
  auto read_all = [](std::FILE* f) {
    std::rewind(f);
    std::string text;
    for (int c; (c = std::fgetc(f)) != EOF;) text += static_cast<char>(c);
    return text;
  };
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  ProgressCallback now = terminal_progress(out, "precompute", 0);
  now("geometry", 0.0);
  now("geometry", 0.1);  // the same stage again: no new line
  now("factorization", 0.5);
  EXPECT_EQ(read_all(out), "precompute:   0% geometry\nprecompute:  50% factorization\n");
  std::fclose(out);
  std::FILE* quiet = std::tmpfile();
  ProgressCallback later = terminal_progress(quiet, "precompute", 60000);
  later("geometry", 0.0);
  later("done", 1.0);
  EXPECT_EQ(read_all(quiet), "");
  std::fclose(quiet);
}

TEST(CutFile, WrongKeysNameThemselves) {
  auto expect_error = [](const char* text, const char* key) {
    try {
      parse_cut_file(nlohmann::json::parse(text));
      FAIL() << "no error for " << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.status(), Status::InvalidCutFile) << e.what();
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  const char* camera =
      R"("camera": {"width": 100, "height": 100, "eye": [0,0,3], "target": [0,0,0], "up": [0,1,0], "fov_y_deg": 40})";
  expect_error(R"({"strokes": []})", "camera");
  expect_error((std::string("{") + camera + "}").c_str(), "strokes");
  expect_error((std::string("{") + camera + R"(, "strokes": [[[1, "a"]]]})").c_str(), "strokes[0][0]");
  expect_error((std::string("{") + camera + R"(, "strokes": [], "flip": 1})").c_str(), "flip");
  expect_error((std::string("{") + camera + R"(, "strokes": [], "isoline": 16})").c_str(), "isoline");
  expect_error((std::string("{") + camera + R"(, "strokes": [], "method": "fast"})").c_str(), "method");
  expect_error(R"({"version": 2, "cuts": []})", "version");
  expect_error(R"({"cuts": {}})", "cuts");
  // Unknown keys are ignored.
  CutFile ok =
      parse_cut_file(nlohmann::json::parse(std::string("{") + camera + R"(, "strokes": [], "colour": "red"})"));
  EXPECT_EQ(ok.cuts.size(), 1u);
}

// Stop 30: a stroke right along the outline of a capped cylinder's top, the cap seen
// exactly edge-on (PSB Mech 326 and 327 have such strokes round a box's or a cylinder's
// end): every sample's point above misses. It cuts the cap off instead of failing with
// StrokeMissesMesh.
TEST(Outline, AStrokeAlongACapSeenEdgeOnCutsTheCapOff) {
  const Mesh mesh = subdivide_uniform(cylinder(0.5, 1.0, 48, 12, true), 2);
  CutSession session(mesh);
  CutRequest request;
  request.camera = Camera::look_at(400, 400, {0, -5, 0.5}, {0, 0, 0.5}, {0, 0, 1}, 40);
  Stroke stroke;
  for (double x = -0.3; x <= 0.3; x += 0.02)
    stroke.push_back(*request.camera.project({x, -std::sqrt(0.25 - x * x), 0.49}));
  request.strokes = {stroke};
  const CutResult result = session.cut(request);
  int cap = 0, cap_in_part = 0;
  std::vector<char> in_part(mesh.face_count(), 0);
  for (int f : result.part_triangles) in_part[f] = 1;
  for (int f = 0; f < mesh.face_count(); ++f) {
    const bool on_cap = (mesh.V(mesh.F(f, 0), 2) + mesh.V(mesh.F(f, 1), 2) + mesh.V(mesh.F(f, 2), 2)) / 3 > 0.5 - 1e-9;
    cap += on_cap;
    cap_in_part += on_cap && in_part[f];
  }
  ASSERT_GT(cap, 0);
  const double iou = double(cap_in_part) / (cap + result.part_triangles.size() - cap_in_part);
  EXPECT_GT(iou, 0.9) << result.part_triangles.size() << " part faces, " << cap << " on the cap";
}

}  // namespace
}  // namespace icutter
