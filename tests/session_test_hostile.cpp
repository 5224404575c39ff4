// Wild strokes and cameras: each gets a defined outcome, a valid cut or an icutter::Error
// with a Status, never a crash, a hang or a silent wrong cut. (A stroke entirely off the
// mesh, the isoline override and each degenerate camera form are tested in
// session_test.cpp and stroke_test_camera.cpp; here they go through the whole pipeline.)
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <string>

#include "icutter/cutfile.h"
#include "icutter/demo.h"
#include "icutter/session.h"
#include "icutter/shapes.h"
#include "icutter/status.h"

namespace icutter {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Runs `f` and returns the Status of the icutter::Error it throws (Ok when it returns).
template <class F>
Status status_of(F&& f, std::string* message = nullptr) {
  try {
    f();
    return Status::Ok;
  } catch (const Error& e) {
    if (message) *message = e.what();
    return e.status();
  }
}

std::string reasons(const CutResult& result) {
  std::string all;
  for (const StrokeSample& s : result.samples) all += s.dropped_because + ";";
  return all;
}

// The demo creature and the tail's stroke, which cuts the tail off.
class HostileStrokes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    demo_ = new DemoShape(demo_shape(64));
    session_ = new CutSession(demo_->mesh);
    tail_ = new CutRequest(to_request(demo_->cuts.cuts[2]));
    clean_ = new CutResult(session_->cut(*tail_));
  }
  static void TearDownTestSuite() {
    delete clean_;
    delete tail_;
    delete session_;
    delete demo_;
  }
  // The cut with these strokes instead of the tail's.
  static CutRequest with(std::vector<Stroke> strokes) {
    CutRequest request = *tail_;
    request.strokes = std::move(strokes);
    return request;
  }
  static Status cut_status(const CutRequest& request, std::string* message = nullptr) {
    return status_of([&] { session_->cut(request); }, message);
  }
  static DemoShape* demo_;
  static CutSession* session_;
  static CutRequest* tail_;
  static CutResult* clean_;
};
DemoShape* HostileStrokes::demo_ = nullptr;
CutSession* HostileStrokes::session_ = nullptr;
CutRequest* HostileStrokes::tail_ = nullptr;
CutResult* HostileStrokes::clean_ = nullptr;

TEST_F(HostileStrokes, NoStrokesOrEmptyStrokes) {
  std::string message;
  EXPECT_EQ(cut_status(with({}), &message), Status::StrokeMissesMesh);
  EXPECT_NE(message.find("0 samples"), std::string::npos) << message;
  EXPECT_EQ(cut_status(with({{}, {}})), Status::StrokeMissesMesh);
}

TEST_F(HostileStrokes, OnePointAndTwoIdenticalPoints) {
  const Eigen::Vector2d p = tail_->strokes[0][tail_->strokes[0].size() / 2];
  for (const Stroke& stroke : {Stroke{p}, Stroke{p, p}, Stroke(50, p)}) {
    std::string message;
    EXPECT_EQ(cut_status(with({stroke}), &message), Status::StrokeMissesMesh);
    EXPECT_NE(message.find("single point"), std::string::npos) << message;
  }
}

TEST_F(HostileStrokes, PartlyOffTheMeshCutsWithWhatIsOn) {
  // The tail's stroke, continued across the body and on into the empty top-left corner.
  Stroke stroke = tail_->strokes[0];
  const Eigen::Vector2d last = stroke.back();
  for (int k = 1; k <= 40; ++k) stroke.push_back(last + (Eigen::Vector2d(2, 2) - last) * (k / 40.0));
  auto overlap = [](const CutResult& x, const CutResult& y) {
    std::set<int> a(x.part_triangles.begin(), x.part_triangles.end()),
        b(y.part_triangles.begin(), y.part_triangles.end());
    int both = 0;
    for (int f : a) both += b.count(f);
    return double(both) / (a.size() + b.size() - both);
  };
  const CutResult result = session_->cut(with({stroke}));
  EXPECT_NE(reasons(result).find("misses the mesh"), std::string::npos);
  EXPECT_GT(result.chosen, 0);
  // The samples over the body count as much as the tail's under the default feature rule
  // (all mu_i equal): the tail is still cut, a little less cleanly (measured 0.79).
  EXPECT_GT(overlap(result, *clean_), 0.75) << "the part changed with the off-mesh tail";
  // The paper's rule trusts them less (they rarely sit on the window's most concave point).
  SessionOptions paper;
  paper.sampling.feature_rule = FeaturePointRule::MinCurvature;
  CutSession session(demo_->mesh, paper);
  EXPECT_GT(overlap(session.cut(with({stroke})), session.cut(*tail_)), 0.9);
}

TEST_F(HostileStrokes, NonFinitePixelsAreSkipped) {
  Stroke stroke;
  for (const Eigen::Vector2d& p : tail_->strokes[0]) {
    stroke.push_back(p);
    stroke.push_back({kNaN, p.y()});
    stroke.push_back({p.x(), kInf});
  }
  const CutResult result = session_->cut(with({stroke}));
  EXPECT_EQ(result.part_triangles, clean_->part_triangles);
  EXPECT_EQ(cut_status(with({Stroke(20, Eigen::Vector2d(kNaN, kNaN))})), Status::StrokeMissesMesh);
}

TEST_F(HostileStrokes, HugeCoordinatesAreSkippedAndLongStrokesBounded) {
  // Points beyond 1e6 px (here up to 1e308, whose distances overflow) are skipped.
  Stroke stroke = tail_->strokes[0];
  stroke.insert(stroke.begin() + 3, Eigen::Vector2d(1e308, -1e308));
  stroke.push_back({-1e300, 5});
  EXPECT_EQ(session_->cut(with({stroke})).part_triangles, clean_->part_triangles);
  // A stroke 2.8 million pixels long: sampled sparsely (max_samples), answered quickly.
  const auto start = std::chrono::steady_clock::now();
  const Status status = cut_status(with({Stroke{{-1e6, -1e6}, {1e6, 1e6}}}));
  EXPECT_TRUE(status == Status::StrokeMissesMesh || status == Status::Ok || status == Status::NoUsableIsoline);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
}

TEST_F(HostileStrokes, HundredThousandPoints) {
  // A user scribbling for a minute along the tail's junction: 100,000 points back and forth
  // with a pixel of jitter. It is sampled at most max_samples times and still cuts the tail.
  const Stroke& base = tail_->strokes[0];
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-1, 1);
  Stroke scribble;
  scribble.reserve(100'000);
  while (scribble.size() < 100'000) {
    const std::size_t k = scribble.size() % (2 * base.size() - 2);
    const Eigen::Vector2d p = base[k < base.size() ? k : 2 * base.size() - 2 - k];
    scribble.push_back(p + Eigen::Vector2d(jitter(rng), jitter(rng)));
  }
  const auto start = std::chrono::steady_clock::now();
  const CutResult result = session_->cut(with({scribble}));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LE(static_cast<int>(result.samples.size()), SamplingOptions{}.max_samples + 1);
  EXPECT_GT(result.chosen, 0);
  std::set<int> a(result.part_triangles.begin(), result.part_triangles.end());
  int both = 0;
  for (int f : clean_->part_triangles) both += a.count(f);
  EXPECT_GT(double(both) / (a.size() + clean_->part_triangles.size() - both), 0.9);
  EXPECT_LT(seconds, 10.0);
  std::cout << "[hostile] 100,000-point stroke: " << result.samples.size() << " samples, " << result.pairs.size()
            << " pairs, " << 1000 * seconds << " ms\n";
  // As many strokes as samples allowed is a clear TooLarge.
  EXPECT_EQ(cut_status(with(std::vector<Stroke>(SamplingOptions{}.max_samples + 1, base))), Status::TooLarge);
}

TEST_F(HostileStrokes, DegenerateCamerasInACutFile) {
  auto camera_status = [](const std::string& camera) {
    return status_of([&] {
      const CutFile file =
          parse_cut_file(nlohmann::json::parse(R"({"camera": )" + camera + R"(, "strokes": [[[1, 1], [2, 2]]]})"));
      session_->cut(to_request(file.cuts[0]));
    });
  };
  const std::string size = R"("width": 100, "height": 100, )";
  EXPECT_EQ(camera_status("{" + size + R"("eye": [0,0,3], "target": [0,0,3], "up": [0,1,0], "fov_y_deg": 40})"),
            Status::InvalidCamera);  // eye == target
  EXPECT_EQ(camera_status("{" + size + R"("eye": [0,0,3], "target": [0,0,0], "up": [0,1,0], "fov_y_deg": 0})"),
            Status::InvalidCamera);  // zero field of view
  EXPECT_EQ(camera_status("{" + size + R"("eye": [0,0,3], "target": [0,0,0], "up": [0,0,1], "fov_y_deg": 40})"),
            Status::InvalidCamera);  // up along the view
  const std::string zero = "[0,0,0,0, 0,0,0,0, 0,0,0,0, 0,0,0,0]", id = "[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]";
  EXPECT_EQ(camera_status("{" + size + R"("view": )" + zero + R"(, "projection": )" + id + "}"),
            Status::InvalidCamera);  // singular view
  EXPECT_EQ(camera_status("{" + size + R"("view": )" + id + R"(, "projection": )" + zero + "}"),
            Status::InvalidCamera);  // singular projection
  EXPECT_EQ(camera_status(
                R"({"width": 0, "height": 100, "eye": [0,0,3], "target": [0,0,0], "up": [0,1,0], "fov_y_deg": 40})"),
            Status::InvalidCamera);
}

TEST_F(HostileStrokes, ErrorsLeaveTheSessionAsItWas) {
  CutSession session(demo_->mesh);
  for (const CutRequest& bad : {with({}), with({Stroke(3, Eigen::Vector2d(kNaN, 0))}), with({{{1, 1}, {2, 1}}})})
    EXPECT_NE(status_of([&] { session.apply(session.cut(bad)); }), Status::Ok);
  EXPECT_EQ(session.label_count(), 1);
  const int label = session.apply(session.cut(*tail_));
  EXPECT_EQ(label, 1);
  std::vector<int> expected(session.mesh().face_count(), 0);
  for (int f : clean_->part_triangles) expected[f] = 1;
  EXPECT_EQ(session.triangle_labels(), expected);
}

// Two spheres side by side: components the field cannot join.
struct TwoSpheres {
  Mesh mesh;
  TwoSpheres(const Eigen::Vector3d& second_centre) {
    Mesh b = icosphere(1, 3);
    b.V.rowwise() += second_centre.transpose();
    mesh = merge_meshes(icosphere(1, 3), b);
  }
};

TEST(HostileComponents, PairsAcrossTwoComponentsAreDropped) {
  // The spheres at x = 0 and x = 2.2, seen from the front; a vertical stroke through the gap
  // puts every foreground point on one sphere and every background point on the other.
  TwoSpheres scene({2.2, 0, 0});
  CutSession session(scene.mesh);
  CutRequest request;
  request.camera = Camera::look_at(400, 400, {1.1, 0, 8}, {1.1, 0, 0}, {0, 1, 0}, 40);
  const Eigen::Vector2d top = *request.camera.project({1.1, 0.5, 0}), bottom = *request.camera.project({1.1, -0.5, 0});
  request.strokes = {{top, bottom}};
  SamplingOptions wide;
  wide.m = 12;  // a window wide enough to reach across the gap
  session.set_sampling_options(wide);
  std::string message;
  EXPECT_EQ(status_of([&] { session.cut(request); }, &message), Status::StrokeMissesMesh);
  EXPECT_NE(message.find("different components"), std::string::npos) << message;
}

TEST(HostileComponents, CrossingASilhouetteOntoAFarSurface) {
  // A near sphere in front of a far one: a horizontal stroke starts on the near sphere and
  // runs over its silhouette onto the far one. Pairs that straddle the silhouette join two
  // components and are dropped; the others give a valid cut on the component most of the
  // stroke lies on.
  TwoSpheres scene({4, 0, -6});
  CutSession session(scene.mesh);
  CutRequest request;
  request.camera = Camera::look_at(600, 400, {0, 0, 6}, {2, 0, -3}, {0, 1, 0}, 50);
  Stroke stroke;
  for (int k = 0; k <= 60; ++k) {
    const Eigen::Vector3d p = Eigen::Vector3d(-0.5, 0.3, 1) + (k / 60.0) * Eigen::Vector3d(4.5, -0.3, -6);
    if (auto px = request.camera.project(p)) stroke.push_back(*px);
  }
  request.strokes = {stroke};
  CutResult result;
  const Status status = status_of([&] { result = session.cut(request); });
  ASSERT_TRUE(status == Status::Ok || status == Status::NoUsableIsoline || status == Status::StrokeMissesMesh);
  std::cout << "[hostile] stroke over a silhouette: " << status_name(status) << "\n";
  if (status != Status::Ok) return;
  const std::vector<int>& component = session.geometry().components.of_vertex;
  std::set<int> hit;  // the stroke does run over both spheres
  for (const StrokeSample& s : result.samples)
    if (s.face >= 0) hit.insert(session.geometry().components.of_face[s.face]);
  EXPECT_EQ(hit.size(), 2u) << reasons(result);
  for (const VertexPair& p : result.pairs) EXPECT_EQ(component[p.foreground], component[p.background]);
  const std::set<int> part_components = [&] {
    std::set<int> c;
    for (int f : result.part_triangles) c.insert(session.geometry().components.of_face[f]);
    return c;
  }();
  EXPECT_EQ(part_components.size(), 1u) << "a part spans both spheres";
}

TEST(HostileComponents, NoUsableIsolineOnTwoTriangles) {
  // A square of two triangles filling the view: any isoline only clips a corner off, which
  // gives no whole triangle to either side.
  RowMatrixX3d V(4, 3);
  V << -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0;
  RowMatrixX3i F(2, 3);
  F << 0, 1, 2, 0, 2, 3;
  CutSession session(mesh_from_arrays(V, F));
  CutRequest request;
  request.camera = Camera::look_at(200, 200, {0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 40);
  request.strokes = {{{20, 110}, {180, 90}}};
  std::string message;
  const Status status = status_of([&] { session.cut(request); }, &message);
  EXPECT_EQ(status_name(status), std::string("NoUsableIsoline")) << message;
  EXPECT_FALSE(message.empty());
  EXPECT_EQ(session.label_count(), 1);
}

TEST(HostileMeshes, ExtremeButFiniteCoordinates) {
  // Coordinates beyond float range cannot be ray cast (Embree works in float): refused
  // when the session is built. Tiny ones (1e-300) load and precompute without NaN; a camera
  // that close is refused as degenerate, so no stroke reaches them.
  Mesh huge = cylinder(1, 2, 12, 9, true);
  huge.V *= 1e200;
  EXPECT_EQ(status_of([&] { CutSession session(huge); }), Status::NonFiniteVertex);
  Mesh tiny = cylinder(1, 2, 12, 9, true);
  tiny.V *= 1e-300;
  CutSession session(tiny);
  EXPECT_TRUE(session.geometry().normals.allFinite());
  EXPECT_TRUE(session.geometry().curvatures.kmin.allFinite());
  EXPECT_EQ(status_of([] {
              Camera::look_at(200, 200, {0, 0, 4e-300}, {0, 0, 0}, {0, 1, 0}, 40);
            }),
            Status::InvalidCamera);
}

}  // namespace
}  // namespace icutter
