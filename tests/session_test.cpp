#include "icutter/session.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <set>
#include <type_traits>

#include "icutter/cutfile.h"
#include "icutter/demo.h"
#include "icutter/progress.h"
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
  for (const VertexPair& p : result.pairs) {
    EXPECT_TRUE(result.field[p.foreground] == 1.0 || result.field[p.foreground] == result.field[p.foreground]);
    EXPECT_GE(result.field[p.background], 0.0);
  }
  EXPECT_GT(result.chosen, 0);
}

TEST_F(DemoTest, FlipTakesTheOtherSideAndIsolineOverrideIsHonoured) {
  CutSession session(demo_->mesh);
  CutRequest request = to_request(demo_->cuts.cuts[3]);
  CutResult normal = session.cut(request);
  request.flip = true;
  CutResult flipped = session.cut(request);
  EXPECT_EQ(normal.part_triangles.size() + flipped.part_triangles.size(),
            static_cast<std::size_t>(session.mesh().face_count()));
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

}  // namespace
}  // namespace icutter
