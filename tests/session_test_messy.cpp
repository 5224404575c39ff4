// Messy real meshes (ICUTTER_DATA/messy, see its ORIGIN.txt): every file there either
// loads and is cut by a simulated stroke into a valid labelling, or is refused with an
// icutter::Error whose message says what is wrong. The table below states, per file, which
// outcome is expected and why; a file that is not in the table fails the test, so a new
// messy file needs a decision. The same cut also goes through `icutter cut` (exit code,
// one-line "error: ..." message, and the same labels as the library).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "icutter/cutfile.h"
#include "icutter/io.h"
#include "icutter/session.h"
#include "icutter/simulate.h"
#include "icutter/status.h"
#include "support/test_support.h"

namespace icutter {
namespace {

namespace fs = std::filesystem;

enum class Outcome {
  Cut,          // loads, and the stroke gives a valid two-label cut
  CutRefused,   // loads, and the cut is refused with `status` (e.g. no isoline splits it)
  LoadRefused,  // refused at load with `status`
};

struct Expectation {
  const char* file;  // relative to messy/
  Outcome outcome;
  Status status;  // for the refusals
  const char* why;
  bool weld_on = false;        // load (and run icutter) with --weld on
  const char* hint = nullptr;  // what icutter cut adds to the library's message
};

// What each file is and what we expect of it (stats from ORIGIN.txt).
const std::vector<Expectation> kExpected = {
    {"ORIGIN.txt", Outcome::LoadRefused, Status::UnsupportedFormat, "not a mesh: '.txt' names no format"},
    {"cgal/fused_vertices.off", Outcome::Cut, Status::Ok,
     "5 non-manifold vertices, 6 duplicate positions: one surface"},
    {"cgal/non_manifold_face_graph.off", Outcome::Cut, Status::Ok,
     "10 quads/polygons in 3 components: triangulated, the stroke's component is cut"},
    {"cgal/non_manifold_vertex.off", Outcome::Cut, Status::Ok, "one non-manifold vertex, open"},
    {"cgal/overlapping_triangles.off", Outcome::Cut, Status::Ok,
     "2 triangles on 4 vertices: the isoline that leaves one whole triangle on each side wins"},
    {"common-3d/beetle.obj", Outcome::Cut, Status::Ok, "47 non-manifold edges, 2 components"},
    {"common-3d/cow-original-tristrips.ply", Outcome::Cut, Status::Ok,
     "binary PLY with the faces as one 'tristrips' element, decoded into triangles"},
    {"common-3d/ogre.obj", Outcome::Cut, Status::Ok, "124k faces, 44 components, non-manifold vertices, open"},
    {"common-3d/stanford-bunny.obj", Outcome::Cut, Status::Ok, "raw scan: 1,113 unreferenced vertices, 5 holes"},
    {"common-3d/suzanne.obj", Outcome::Cut, Status::Ok, "quads and triangles, 3 components (eyes), open"},
    {"common-3d/teapot.obj", Outcome::Cut, Status::Ok,
     "4 components, 403 unwelded seam vertices: the seams cut the surface into patches, so the spout's field has no "
     "isoline; a stroke across the body ends on other patches (components) until its missing pair points are moved "
     "in (SamplingOptions::retreat_steps), and then cuts the patch it is on"},
    {"common-3d/teapot.obj", Outcome::Cut, Status::Ok, "welded, the seams close and the spout is cut off", true},
    {"kentechx-hole-filling/LICENSE", Outcome::LoadRefused, Status::UnsupportedFormat, "not a mesh: no extension"},
    {"kentechx-hole-filling/bunny_hole.off", Outcome::Cut, Status::Ok, "several holes"},
    {"kentechx-hole-filling/elephant-with-holes.off", Outcome::Cut, Status::Ok,
     "1353 boundary edges, 65 duplicate positions"},
    {"kentechx-hole-filling/holes.off", Outcome::Cut, Status::Ok, "several holes"},
    {"kristoffer-dyrkorn-manifold/LICENSE", Outcome::LoadRefused, Status::UnsupportedFormat,
     "not a mesh: no extension"},
    {"kristoffer-dyrkorn-manifold/testdata/manifold/open_cube.obj", Outcome::Cut, Status::Ok,
     "a cube without its top: 10 triangles"},
    {"kristoffer-dyrkorn-manifold/testdata/manifold/simple.obj", Outcome::CutRefused, Status::StrokeMissesMesh,
     "a square of 2 triangles: an isoline can only clip a corner, which gives no whole triangle (NoUsableIsoline), or "
     "the stroke's window misses them"},
    {"kristoffer-dyrkorn-manifold/testdata/nonmanifold/closed_cube.obj", Outcome::Cut, Status::Ok,
     "a closed 12-triangle cube"},
    {"kristoffer-dyrkorn-manifold/testdata/nonmanifold/disjoint_meshes.obj", Outcome::Cut, Status::Ok,
     "2 far apart squares of 2 triangles: each stroke's window falls off them, until the missing pair points are "
     "moved in onto a square (SamplingOptions::retreat_steps)"},
    {"kristoffer-dyrkorn-manifold/testdata/nonmanifold/hole.obj", Outcome::Cut, Status::Ok,
     "7 triangles around a hole, 2 non-manifold vertices"},
    {"kristoffer-dyrkorn-manifold/testdata/nonmanifold/overlap.obj", Outcome::Cut, Status::Ok,
     "a non-manifold edge and an unreferenced vertex"},
    {"kristoffer-dyrkorn-manifold/testdata/nonmanifold/split_mesh_sharing_vertex.obj", Outcome::Cut, Status::Ok,
     "2 triangles sharing a vertex (non-manifold)"},
    {"kristoffer-dyrkorn-manifold/testdata/nonmanifold/t_junction.obj", Outcome::Cut, Status::Ok,
     "a T-junction and an unreferenced vertex"},
    {"ledas-cpp-tests/connected-pyramids.off", Outcome::Cut, Status::Ok, "2 non-manifold edges"},
    {"ledas-cpp-tests/connected-triangles.off", Outcome::CutRefused, Status::NoUsableIsoline,
     "4 thin triangles joined at vertices only: each stroke's window falls off them, and the points taken over "
     "the surface instead (SamplingOptions::across_outline) give a field no isoline of which splits them"},
    {"ledas-cpp-tests/cube-inverted-face.off", Outcome::Cut, Status::Ok, "a cube with one inverted face"},
    {"ledas-cpp-tests/cube-with-roof.off", Outcome::Cut, Status::Ok, "2 non-manifold edges"},
    {"ledas-cpp-tests/cube.off", Outcome::Cut, Status::Ok, "a clean cube"},
    {"ledas-cpp-tests/two-cubes.off", Outcome::Cut, Status::Ok, "2 cubes sharing one vertex (non-manifold)"},
    {"libigl/beetle.off", Outcome::Cut, Status::Ok, "1136 boundary edges"},
    {"libigl/camel_b.obj", Outcome::Cut, Status::Ok, "243 duplicate positions, open boundary"},
    {"libigl/truck.obj", Outcome::Cut, Status::Ok, "CAD: 54 non-manifold edges, 50 components, 1388 boundary edges"},
    {"thingi10k/43149.off", Outcome::Cut, Status::Ok,
     "an unwelded triangle soup (every face its own component): welded in auto mode"},
};

const char* outcome_name(Outcome o) {
  return o == Outcome::Cut ? "cut" : o == Outcome::CutRefused ? "cut refused" : "load refused";
}

// Where a simulated user strokes: the boundary of the faces whose centroid lies beyond the
// 75th percentile of the mesh's longest side (Far) or before its 25th (Near), seen from the
// side (simulate_stroke), or a straight stroke across the bounding box at 50%, 30% or 70% of
// that side, seen along its shortest side. nullopt when that boundary has no loop a view shows.
enum class Place { Far, Near, Middle, Third, TwoThirds };

std::optional<CutRequest> messy_stroke(const CutSession& session, Place place) {
  const Mesh& mesh = session.mesh();
  const Eigen::Vector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const Eigen::Vector3d size = hi - lo;
  int axis = 0, shortest = 0;
  for (int k = 1; k < 3; ++k) {
    if (size[k] > size[axis]) axis = k;
    if (size[k] < size[shortest]) shortest = k;
  }
  if (shortest == axis) shortest = (axis + 1) % 3;
  CutRequest request;
  if (place == Place::Far || place == Place::Near) {
    std::vector<double> centroid(mesh.face_count());
    for (int f = 0; f < mesh.face_count(); ++f)
      centroid[f] = (mesh.V(mesh.F(f, 0), axis) + mesh.V(mesh.F(f, 1), axis) + mesh.V(mesh.F(f, 2), axis)) / 3;
    std::vector<double> sorted = centroid;
    const std::size_t at = sorted.size() * (place == Place::Far ? 3 : 1) / 4;
    std::nth_element(sorted.begin(), sorted.begin() + at, sorted.end());
    std::vector<char> part(mesh.face_count());
    for (int f = 0; f < mesh.face_count(); ++f)
      part[f] = place == Place::Far ? centroid[f] > sorted[at] : centroid[f] < sorted[at];
    auto loops = part_boundary_loops(mesh, session.geometry().topology, part);
    std::sort(loops.begin(), loops.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
    for (const auto& loop : loops) {
      if (auto simulated = simulate_stroke(mesh, session.raycaster(), loop)) {
        request.camera = simulated->camera;
        request.strokes = {simulated->stroke};
        return request;
      }
    }
    return std::nullopt;
  }
  const int third = 3 - axis - shortest;
  const Eigen::Vector3d centre = (lo + hi) / 2;
  Eigen::Vector3d eye = centre, up = Eigen::Vector3d::Zero();
  eye[shortest] += 2.5 * size.norm() + 1e-9;
  up[axis] = 1;
  request.camera = Camera::look_at(800, 600, eye, centre, up, 40);
  Eigen::Vector3d a = centre, b = centre;
  a[axis] = b[axis] = lo[axis] + size[axis] * (place == Place::Middle ? 0.5 : place == Place::Third ? 0.3 : 0.7);
  a[third] = lo[third] - 0.05 * size[third];
  b[third] = hi[third] + 0.05 * size[third];
  Stroke stroke;
  for (int k = 0; k <= 40; ++k)
    if (auto px = request.camera.project(a + (b - a) * (k / 40.0))) stroke.push_back(*px);
  request.strokes = {stroke};
  return request;
}

struct Actual {
  Outcome outcome = Outcome::Cut;
  Status status = Status::Ok;
  std::string message;
  std::vector<int> labels;            // per input face, for a cut
  std::optional<CutRequest> request;  // the stroke that cut, or the last one refused
  double part_fraction = 0;           // of the segment's area, for a cut
  std::vector<std::string> attempts;  // the refused strokes before
};

// Loads the file, cuts it once with the simulated stroke, and checks what comes back.
Actual run_library(const fs::path& path, const std::string& name, bool weld_on) {
  Actual actual;
  std::optional<CutSession> session;
  try {
    LoadReport report;
    LoadOptions options;
    if (weld_on) options.weld = WeldMode::On;
    Mesh mesh = load_mesh(path.string(), options, &report);
    EXPECT_EQ(mesh.vertex_count() + report.unreferenced_vertices + report.welded_vertices, report.input_vertices)
        << name;
    session.emplace(std::move(mesh));
  } catch (const Error& e) {
    actual.outcome = Outcome::LoadRefused;
    actual.status = e.status();
    actual.message = e.what();
    return actual;
  }
  // The first place whose stroke cuts; each refusal on the way must be a defined Error.
  for (Place place : {Place::Far, Place::Near, Place::Middle, Place::Third, Place::TwoThirds}) {
    std::optional<CutRequest> request = messy_stroke(*session, place);
    if (!request) continue;
    actual.request = request;
    try {
      const CutResult result = session->cut(*request);
      // A valid cut: a chosen valid isoline, a part that is neither empty nor the segment.
      EXPECT_GT(result.chosen, 0) << name;
      EXPECT_TRUE(result.candidates.at(result.chosen - 1).valid) << name;
      EXPECT_GT(result.part_triangles.size(), 0u) << name;
      EXPECT_LT(result.part_triangles.size(), static_cast<std::size_t>(session->mesh().face_count())) << name;
      EXPECT_TRUE(result.field.allFinite()) << name;
      EXPECT_GT(result.part_area, 0) << name;
      EXPECT_LT(result.part_area, result.segment_area) << name;
      EXPECT_EQ(session->apply(result), 1) << name;
      actual.labels = session->input_face_labels();
      EXPECT_EQ(actual.labels.size(), static_cast<std::size_t>(session->mesh().input_face_count)) << name;
      const std::set<int> used(actual.labels.begin(), actual.labels.end());
      EXPECT_EQ(used, (std::set<int>{0, 1})) << name;
      actual.outcome = Outcome::Cut;
      actual.part_fraction = result.part_area / result.segment_area;
      return actual;
    } catch (const Error& e) {
      actual.outcome = Outcome::CutRefused;
      actual.status = e.status();
      actual.message = e.what();
      actual.attempts.push_back(std::string(status_name(e.status())) + " (" + e.what() + ")");
    }
  }
  return actual;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// `icutter cut` on the same file with the same stroke: exit code, message, labels.
void check_cli(const fs::path& path, const std::string& name, const Actual& actual, const Expectation& want,
               const fs::path& dir) {
  const bool weld_on = want.weld_on;
  if (!fs::exists(ICUTTER_CLI_PATH)) {
    std::cout << "[messy] " << name << ": " << ICUTTER_CLI_PATH << " is not built, the CLI check is skipped\n";
    return;
  }
  const fs::path cuts = dir / "cuts.json", labels = dir / "labels.seg", err = dir / "stderr.txt";
  fs::remove(labels);
  CutFile file;
  if (actual.request) {
    CutSpec spec;
    spec.camera = actual.request->camera;
    spec.strokes = actual.request->strokes;
    file.cuts.push_back(spec);
  } else {  // refused at load: any cut file will do
    file.cuts.emplace_back();
  }
  write_file_atomic(cuts.string(), cut_file_json(file).dump() + "\n");
  const std::string command = std::string("'") + ICUTTER_CLI_PATH + "' cut '" + path.string() + "' --strokes '" +
                              cuts.string() + "' --labels '" + labels.string() + "'" + (weld_on ? " --weld on" : "") +
                              " -q 2> '" + err.string() + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << name << ": icutter did not exit normally (" << status << ")";
  const int code = WEXITSTATUS(status);
  const std::string message = read_text(err);
  if (actual.outcome == Outcome::Cut) {
    EXPECT_EQ(code, 0) << name << ": " << message;
    EXPECT_EQ(read_seg(labels.string()), actual.labels) << name << ": the CLI's labels differ from the library's";
  } else {
    EXPECT_EQ(code, 1) << name;
    EXPECT_EQ(message.rfind("error: ", 0), 0u) << name << ": " << message;
    EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << name << ": " << message;
    EXPECT_NE(message.find(actual.message), std::string::npos)
        << name << ": the CLI says '" << message << "', the library '" << actual.message << "'";
    if (want.hint) EXPECT_NE(message.find(want.hint), std::string::npos) << name << ": " << message;
  }
}

TEST(Messy, EveryFileLoadsAndCutsOrIsRefusedWithAReason) {
  ICUTTER_REQUIRE_DATA(origin, "messy/ORIGIN.txt");
  const fs::path root = origin.parent_path();
  std::multimap<std::string, const Expectation*> expected;
  for (const Expectation& e : kExpected) expected.emplace(e.file, &e);
  std::set<std::string> seen;
  const fs::path dir = test::temp_dir("messy_" + std::to_string(::getpid()));
  std::map<Outcome, int> counts;
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(root))
    if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& path : files) {
    const std::string name = fs::relative(path, root).generic_string();
    seen.insert(name);
    SCOPED_TRACE(name);
    const auto [first, last] = expected.equal_range(name);
    if (first == last) {
      ADD_FAILURE() << name << " is not in the table of expected outcomes: decide what it should do";
      continue;
    }
    for (auto it = first; it != last; ++it) {
      const Expectation& want = *it->second;
      const Actual actual = run_library(path, name, want.weld_on);
      ++counts[actual.outcome];
      std::cout << "[messy] " << outcome_name(actual.outcome) << (want.weld_on ? " (--weld on)" : "") << ": " << name
                << " (" << want.why << ")";
      if (actual.outcome == Outcome::Cut) std::cout << ": part " << 100 * actual.part_fraction << "% of the area";
      if (actual.outcome != Outcome::Cut) std::cout << ": " << status_name(actual.status) << ": " << actual.message;
      std::cout << "\n";
      for (const std::string& attempt : actual.attempts) std::cout << "[messy]   a stroke refused: " << attempt << "\n";
      EXPECT_EQ(outcome_name(actual.outcome), std::string(outcome_name(want.outcome))) << actual.message;
      if (want.outcome != Outcome::Cut) {
        EXPECT_EQ(status_name(actual.status), std::string(status_name(want.status))) << actual.message;
        EXPECT_FALSE(actual.message.empty());
        EXPECT_EQ(actual.message.find('\n'), std::string::npos) << actual.message;
      }
      check_cli(path, name, actual, want, dir);
    }
  }
  for (const Expectation& e : kExpected) EXPECT_TRUE(seen.count(e.file)) << e.file << " is in the table but missing";
  std::cout << "[messy] " << counts[Outcome::Cut] << " cut, " << counts[Outcome::CutRefused] << " cut refused, "
            << counts[Outcome::LoadRefused] << " load refused\n";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace icutter
