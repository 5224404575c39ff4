#include "icutter/cut.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>

#include "icutter/geometry.h"
#include "icutter/isoline.h"
#include "icutter/shapes.h"
#include "icutter/split.h"

namespace icutter {
namespace {

// A unit sphere with the field z (height): the isoline at value c is the circle
// z = c of radius sqrt(1 - c^2).
struct SphereField {
  Mesh mesh = icosphere(1.0, 4);
  EdgeTopology topology = edge_topology(mesh);
  Eigen::VectorXd field = mesh.V.col(2);
  std::vector<char> all = std::vector<char>(mesh.face_count(), 1);
};

TEST(Isolines, CircleOfKnownRadiusOnASphere) {
  SphereField s;
  for (double c : {-0.5, 0.0, 0.3, 0.8}) {
    auto regions = superlevel_regions(s.mesh, s.topology, s.field, c, s.all);
    ASSERT_EQ(regions.size(), 1u) << c;
    ASSERT_EQ(regions[0].boundary.size(), 1u);
    const Polyline& loop = regions[0].boundary[0];
    EXPECT_TRUE(loop.closed);
    for (const EdgePoint& p : loop.points) {
      EXPECT_NEAR(p.position.z(), c, 1e-12);  // exactly on the level: z is linear on edges
      EXPECT_GE(p.t, 0.0);
      EXPECT_LE(p.t, 1.0);
    }
    const double r = std::sqrt(1 - c * c);
    EXPECT_NEAR(loop.length(), 2 * M_PI * r, 0.02 * 2 * M_PI * r);
  }
}

TEST(Isolines, TwoCapsAreTwoRegions) {
  SphereField s;
  Eigen::VectorXd f = s.field.cwiseAbs();  // |z| >= 0.5: a north and a south cap
  auto regions = superlevel_regions(s.mesh, s.topology, f, 0.5, s.all);
  ASSERT_EQ(regions.size(), 2u);
  for (const auto& r : regions) EXPECT_EQ(r.boundary.size(), 1u);
}

TEST(Isolines, MaskRestrictsTheRegion) {
  SphereField s;
  std::vector<char> north(s.mesh.face_count(), 0);
  for (int f = 0; f < s.mesh.face_count(); ++f) north[f] = s.mesh.V(s.mesh.F(f, 0), 2) > 0;
  auto regions = superlevel_regions(s.mesh, s.topology, -s.field, 0.5, north);  // z <= -0.5: outside the mask
  EXPECT_TRUE(regions.empty());
}

TEST(Isolines, SamplesInterpolateAlongEdges) {
  SphereField s;
  auto regions = superlevel_regions(s.mesh, s.topology, s.field, 0.2, s.all);
  Eigen::VectorXd x = s.mesh.V.col(0);
  // x on the circle z = 0.2 averages to about 0; z samples are exactly 0.2.
  auto zs = sample_along(regions[0].boundary, s.field, 0.05);
  EXPECT_GT(zs.size(), 50u);
  for (double z : zs) EXPECT_NEAR(z, 0.2, 1e-12);
  auto xs = sample_along(regions[0].boundary, x, 0.05);
  double mean = 0;
  for (double v : xs) mean += v / xs.size();
  EXPECT_NEAR(mean, 0.0, 0.02);
}

// The sweep must find exactly the regions of superlevel_regions at every value: same first
// faces and sizes, same boundary points in the same order, and the BFS face lists.
void expect_sweep_matches_reference(const Mesh& mesh, const Eigen::VectorXd& field, const std::vector<char>& mask,
                                    const std::vector<int>& queries) {
  const EdgeTopology topology = edge_topology(mesh);
  std::vector<double> values;
  for (int i = 1; i <= 15; ++i) values.push_back(i / 16.0);
  SweepWorkspace workspace;
  for (int round = 0; round < 2; ++round) {  // the second round reuses the workspace
    const auto sets = superlevel_sweep(mesh, topology, field, values, mask, queries, &workspace);
    ASSERT_EQ(sets.size(), values.size());
    for (std::size_t j = 0; j < values.size(); ++j) {
      const auto reference = superlevel_regions(mesh, topology, field, values[j], mask);
      // The sweep keeps the regions with a boundary and the last region holding each query.
      std::vector<char> queried(reference.size(), 0);
      for (int v : queries) {
        int last = -1;
        for (std::size_t k = 0; k < reference.size() && field[v] >= values[j]; ++k)
          for (int f : reference[k].faces)
            for (int c = 0; c < 3; ++c)
              if (mesh.F(f, c) == v) last = static_cast<int>(k);
        if (last >= 0) queried[last] = 1;
      }
      std::vector<const LevelRegion*> expected;
      for (std::size_t k = 0; k < reference.size(); ++k)
        if (!reference[k].boundary.empty() || queried[k]) expected.push_back(&reference[k]);
      ASSERT_EQ(sets[j].regions.size(), expected.size()) << "value " << values[j];
      for (std::size_t r = 0; r < expected.size(); ++r) {
        const LevelRegion& got = sets[j].regions[r];
        ASSERT_EQ(got.first_face, expected[r]->first_face);
        ASSERT_EQ(got.face_count, expected[r]->face_count);
        ASSERT_EQ(got.face_count, static_cast<int>(expected[r]->faces.size()));
        ASSERT_NEAR(got.length, expected[r]->length, 1e-12);
        ASSERT_EQ(got.boundary.size(), expected[r]->boundary.size());
        for (std::size_t b = 0; b < got.boundary.size(); ++b) {
          ASSERT_EQ(got.boundary[b].closed, expected[r]->boundary[b].closed);
          ASSERT_EQ(got.boundary[b].points.size(), expected[r]->boundary[b].points.size());
          for (std::size_t p = 0; p < got.boundary[b].points.size(); ++p) {
            ASSERT_EQ(got.boundary[b].points[p].v0, expected[r]->boundary[b].points[p].v0);
            ASSERT_EQ(got.boundary[b].points[p].v1, expected[r]->boundary[b].points[p].v1);
          }
        }
        EXPECT_EQ(superlevel_region_faces(mesh, topology, field, values[j], mask, got.first_face), expected[r]->faces);
      }
      // A query vertex's region: the last reference region holding it.
      for (std::size_t q = 0; q < queries.size(); ++q) {
        const int r = sets[j].region_of_query[q];
        int want = -1;
        for (std::size_t k = 0; k < reference.size() && field[queries[q]] >= values[j]; ++k)
          for (int f : reference[k].faces)
            for (int c = 0; c < 3; ++c)
              if (mesh.F(f, c) == queries[q]) want = reference[k].first_face;
        if (want < 0) {
          EXPECT_EQ(r, -1) << "query " << q << " value " << values[j];
          continue;
        }
        ASSERT_GE(r, 0);
        EXPECT_EQ(sets[j].regions[r].first_face, want) << "query " << q << " value " << values[j];
      }
    }
  }
}

TEST(Isolines, SweepAtAVertexWhereFacesMeetWithoutAnEdge) {
  // Two bowties: triangles 0-1 touch at vertex 0 only, and so do 2-3 at vertex 5.
  const Mesh mesh = mesh_from_arrays(
      (RowMatrixX3d(9, 3) << 0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0, 3, 0, 0, 4, 0, 0, 4, 1, 0, 2, -1, 0)
          .finished(),
      (RowMatrixX3i(4, 3) << 0, 1, 2, 0, 3, 4, 5, 6, 7, 5, 8, 1).finished());
  Eigen::VectorXd field(9);
  field << 0.9, 0.2, 0.3, 0.1, 0.5, 0.8, 0.1, 0.4, 0.6;
  expect_sweep_matches_reference(mesh, field, std::vector<char>(4, 1), {0, 5, 4, 0});
}

TEST(Isolines, SweepEqualsOneValueAtATimeOnABumpyField) {
  // A field with several maxima and saddles: many regions that merge as the value drops.
  const Mesh mesh = icosphere(1.0, 4);
  Eigen::VectorXd field(mesh.vertex_count());
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const Eigen::Vector3d p = mesh.V.row(v);
    field[v] = 0.5 + 0.25 * std::sin(5 * p.x()) * std::cos(4 * p.y()) + 0.2 * p.z();
  }
  std::vector<char> all(mesh.face_count(), 1);
  expect_sweep_matches_reference(mesh, field, all, {0, 17, 100, 2000, 2561, 17});
  // A mask with holes (every seventh face out) and a torus with an open grid beside it.
  std::vector<char> holes(mesh.face_count(), 1);
  for (int f = 0; f < mesh.face_count(); f += 7) holes[f] = 0;
  expect_sweep_matches_reference(mesh, field, holes, {3, 40});
  const Mesh two = merge_meshes(torus(2, 0.5, 40, 16), grid_surface(20, 2.0, [](double x, double y) { return x * y; }));
  Eigen::VectorXd g(two.vertex_count());
  for (int v = 0; v < two.vertex_count(); ++v) g[v] = 0.5 + 0.4 * std::sin(3 * two.V(v, 0) + 2 * two.V(v, 1));
  expect_sweep_matches_reference(two, g, std::vector<char>(two.face_count(), 1), {1, 700, two.vertex_count() - 1});
}

TEST(Candidates, CentrednessAndConcavenessFollowTheFormulas) {
  SphereField s;
  MeshGeometry g = compute_geometry(s.mesh);
  Eigen::VectorXd f = (s.field.array() + 1) / 2;  // 0..1
  // Pairs from the north pole's vertices to the south pole's.
  std::vector<VertexPair> pairs;
  int south = 0;
  for (int v = 0; v < s.mesh.vertex_count(); ++v) south = s.mesh.V(v, 2) < s.mesh.V(south, 2) ? v : south;
  for (int v = 0; v < s.mesh.vertex_count(); ++v)
    if (s.mesh.V(v, 2) > 0.99) pairs.push_back({v, south, 1.0});
  CutOptions paper;
  paper.isovalue_range = IsovalueRange::Unit;
  auto candidates = isoline_candidates(s.mesh, g, f, s.all, pairs, paper);
  ASSERT_EQ(candidates.size(), 15u);
  for (const auto& c : candidates) {
    EXPECT_TRUE(c.valid);
    EXPECT_NEAR(c.value, c.index / 16.0, 1e-15);
    EXPECT_NEAR(c.centerness, std::exp(-(c.index - 7.5) * (c.index - 7.5) / (2 * 7.5 * 7.5)), 1e-15);
    EXPECT_LE(c.mean_curvature, 0.0);
  }
  // A sphere has no concave point: every gamma_i is 0, so Gamma_i = 1 and the centre wins.
  for (const auto& c : candidates) EXPECT_DOUBLE_EQ(c.concaveness, 1.0);
  const int chosen = choose_isoline(candidates);
  EXPECT_TRUE(chosen == 7 || chosen == 8);
}

// Stop 12: the peak vertex and the chosen region's faces come from parallel chunks (16,384
// and 65,536 faces). On a sheet of 79,202 faces, half masked out, with a field that has two
// hills (so that some values have two regions): each region's scanned faces equal the walk's,
// and with no pair the fallback region is the one holding the highest vertex.
TEST(Candidates, ChunkedScansGiveTheSerialAnswersOnALargeMesh) {
  const Mesh mesh = grid_surface(200, 2.0, nullptr);
  const MeshGeometry g = compute_geometry(mesh);
  ASSERT_GT(mesh.face_count(), 65536);  // two chunks of the faces scan, five of the peak
  Eigen::VectorXd f(mesh.vertex_count());
  int peak = 0;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const double x = mesh.V(v, 0), y = mesh.V(v, 1);
    f[v] = std::exp(-8 * ((x - 0.5) * (x - 0.5) + y * y)) + 0.9 * std::exp(-8 * ((x + 0.5) * (x + 0.5) + y * y));
    if (f[v] > f[peak]) peak = v;
  }
  std::vector<char> mask(mesh.face_count(), 0);
  for (int t = 0; t < mesh.face_count(); ++t) mask[t] = t % 2 == 0 || t > mesh.face_count() / 3;
  auto candidates = isoline_candidates(mesh, g, f, mask, {}, CutOptions{});
  int filled = 0;
  for (IsolineCandidate& c : candidates) {
    if (c.region.first_face < 0) continue;
    fill_region_faces(mesh, g.topology, f, mask, c);
    EXPECT_EQ(c.region.faces, superlevel_region_faces(mesh, g.topology, f, c.value, mask, c.region.first_face));
    EXPECT_EQ(static_cast<int>(c.region.faces.size()), c.region.face_count);
    bool holds_peak = false;
    for (int t : c.region.faces)
      for (int k = 0; k < 3; ++k) holds_peak |= mesh.F(t, k) == peak;
    EXPECT_TRUE(holds_peak) << "value " << c.value;  // no votes: the peak's region
    ++filled;
  }
  EXPECT_GT(filled, 10);
}

// Pairs straddling the equator and the stroke along it: the isolines near the equator run
// along the stroke (near_stroke about 1), those far from it not at all (0), and the score
// carries the factor; without near_stroke every factor is 1.
TEST(Candidates, NearnessToTheStrokeScalesTheScore) {
  SphereField s;
  MeshGeometry g = compute_geometry(s.mesh);
  const Eigen::VectorXd f = (s.field.array() + 1) / 2;
  std::vector<VertexPair> pairs;
  std::vector<int> stroke;
  for (int v = 0; v < s.mesh.vertex_count(); ++v) {
    const double z = s.mesh.V(v, 2);
    if (std::abs(z) < 0.03) stroke.push_back(v);
    if (std::abs(z - 0.1) < 0.03) pairs.push_back({v, v, 1.0});
  }
  // Each foreground vertex with the vertex mirrored below the equator as its background.
  for (VertexPair& p : pairs) {
    int mirror = 0;
    const Eigen::RowVector3d target(s.mesh.V(p.foreground, 0), s.mesh.V(p.foreground, 1), -s.mesh.V(p.foreground, 2));
    for (int v = 0; v < s.mesh.vertex_count(); ++v)
      if ((s.mesh.V.row(v) - target).squaredNorm() < (s.mesh.V.row(mirror) - target).squaredNorm()) mirror = v;
    p.background = mirror;
  }
  ASSERT_GT(pairs.size(), 10u);
  ASSERT_GT(stroke.size(), 10u);
  const auto candidates = isoline_candidates(s.mesh, g, f, s.all, pairs, {}, nullptr, stroke);
  int near = 0, far = 0;
  for (const auto& c : candidates) {
    if (!c.valid) continue;
    const double z = 2 * c.value - 1;  // the isoline's height
    if (std::abs(z) < 0.05) {
      EXPECT_GT(c.near_stroke, 0.95) << z;
      ++near;
    }
    if (std::abs(z) > 0.4) {
      EXPECT_EQ(c.near_stroke, 0.0) << z;
      ++far;
    }
    const CutOptions defaults;
    EXPECT_GT(c.part_fraction, 0.0);
    EXPECT_LE(c.part_fraction, 0.5);
    EXPECT_DOUBLE_EQ(c.score, c.centerness * c.concaveness * std::pow(c.near_stroke, defaults.near_power) *
                                  std::pow(c.stroke_coverage, defaults.coverage_power) *
                                  std::pow(c.part_fraction, defaults.part_power));
  }
  EXPECT_GT(near, 0);
  EXPECT_GT(far, 0);
  CutOptions paper;
  paper.near_stroke = false;
  for (const auto& c : isoline_candidates(s.mesh, g, f, s.all, pairs, paper, nullptr, stroke))
    EXPECT_EQ(c.near_stroke, 1.0);
}

// The stroke along the front half of the equator only (x > 0): an isoline near the equator
// runs near the stroke for half its length (near_stroke about 0.5) but follows all of the
// stroke (coverage 1); an isoline far from it covers none of it. With a second stroke line
// at z = 0.6, the equator's isolines cover about half of the stroke. coverage_power 0: every
// coverage is 1 and the score is stop 14's.
TEST(Candidates, CoverageOfTheStrokeScalesTheScore) {
  SphereField s;
  MeshGeometry g = compute_geometry(s.mesh);
  const Eigen::VectorXd f = (s.field.array() + 1) / 2;
  std::vector<VertexPair> pairs;
  std::vector<int> front, high;
  int south = 0;
  for (int v = 0; v < s.mesh.vertex_count(); ++v) south = s.mesh.V(v, 2) < s.mesh.V(south, 2) ? v : south;
  for (int v = 0; v < s.mesh.vertex_count(); ++v) {
    const double x = s.mesh.V(v, 0), z = s.mesh.V(v, 2);
    if (std::abs(z) < 0.03 && x > 0.05) front.push_back(v);
    if (std::abs(z - 0.6) < 0.03 && x > 0.05) high.push_back(v);
    if (z > 0.99) pairs.push_back({v, south, 1.0});
  }
  ASSERT_GT(front.size(), 10u);
  ASSERT_GT(high.size(), 5u);
  CutOptions options;
  options.near_radius = 0.08 / median_pair_distance(s.mesh, pairs);  // 0.08 on the sphere
  int at_equator = 0;
  for (const auto& c : isoline_candidates(s.mesh, g, f, s.all, pairs, options, nullptr, front)) {
    if (!c.valid) continue;
    const double z = 2 * c.value - 1;
    if (std::abs(z) < 0.02) {
      EXPECT_NEAR(c.near_stroke, 0.5, 0.1) << z;
      EXPECT_GT(c.stroke_coverage, 0.95) << z;
      ++at_equator;
    }
    if (std::abs(z) > 0.3) EXPECT_EQ(c.stroke_coverage, 0.0) << z;
  }
  EXPECT_GT(at_equator, 0);
  std::vector<int> both = front;
  both.insert(both.end(), high.begin(), high.end());
  const double expected = double(front.size()) / both.size();
  at_equator = 0;
  for (const auto& c : isoline_candidates(s.mesh, g, f, s.all, pairs, options, nullptr, both))
    if (c.valid && std::abs(2 * c.value - 1) < 0.02) {
      EXPECT_NEAR(c.stroke_coverage, expected, 0.05);
      ++at_equator;
    }
  EXPECT_GT(at_equator, 0);
  options.coverage_power = 0;
  for (const auto& c : isoline_candidates(s.mesh, g, f, s.all, pairs, options, nullptr, front)) {
    EXPECT_EQ(c.stroke_coverage, 1.0);
    if (c.valid)
      EXPECT_DOUBLE_EQ(c.score, c.centerness * c.concaveness * std::pow(c.near_stroke, options.near_power) *
                                    std::pow(c.part_fraction, options.part_power));
  }
}

// On a sphere, the height z is uniform by area (Archimedes): a field a + b z has its
// trimmed range at a + b (2 trim - 1) and a + b (1 - 2 trim).
TEST(Candidates, IsovaluesSpreadOverTheTrimmedFieldRange) {
  SphereField s;
  MeshGeometry g = compute_geometry(s.mesh);
  CutOptions options;  // FieldRange, trim 0.01
  for (const auto& [a, b] : {std::pair{0.5, 0.5}, std::pair{0.5, 0.04}, std::pair{-3.0, 10.0}}) {
    const Eigen::VectorXd f = (a + b * s.field.array()).matrix();
    const auto [lo, hi] = isovalue_range(s.mesh, g, f, s.all, options);
    EXPECT_NEAR(lo, a + b * (2 * 0.01 - 1), 0.01 * b) << a << " " << b;
    EXPECT_NEAR(hi, a + b * (1 - 2 * 0.01), 0.01 * b) << a << " " << b;
    const auto candidates = isoline_candidates(s.mesh, g, f, s.all, {}, options);
    for (const auto& c : candidates) EXPECT_NEAR(c.value, lo + (hi - lo) * c.index / 16.0, 1e-12);
  }
  // Trim 0: the extremes of the faces' mean values; Unit: [0, 1]; a constant field: [0, 1].
  options.range_trim = 0;
  const auto [lo0, hi0] = isovalue_range(s.mesh, g, s.field, s.all, options);
  EXPECT_GT(lo0, -1.0);
  EXPECT_LT(lo0, -0.95);
  EXPECT_LT(hi0, 1.0);
  EXPECT_GT(hi0, 0.95);
  EXPECT_EQ(isovalue_range(s.mesh, g, Eigen::VectorXd::Constant(s.mesh.vertex_count(), 0.3), s.all, options),
            std::make_pair(0.0, 1.0));
  options.isovalue_range = IsovalueRange::Unit;
  EXPECT_EQ(isovalue_range(s.mesh, g, s.field, s.all, options), std::make_pair(0.0, 1.0));
}

// A capped tube (z from -2 to 2) with a field peaked at its middle: {F >= 0.5} is a band
// |z| <= 1 with two boundary loops, and the rest falls into a bottom and a top piece.
struct BandOnATube {
  Mesh mesh = cylinder(1.0, 4.0, 32, 41, true);
  EdgeTopology topology = edge_topology(mesh);
  Eigen::VectorXd field;
  std::vector<char> all = std::vector<char>(mesh.face_count(), 1);
  BandOnATube() : field(mesh.vertex_count()) {
    for (int v = 0; v < mesh.vertex_count(); ++v) field[v] = 1 - std::abs(mesh.V(v, 2)) / 2;
  }
  int vertex_at(double z) const {
    int best = 0;
    for (int v = 0; v < mesh.vertex_count(); ++v)
      if (std::abs(mesh.V(v, 2) - z) < std::abs(mesh.V(best, 2) - z)) best = v;
    return best;
  }
  IsolineCandidate band() const {
    IsolineCandidate c;
    c.index = 8;
    c.value = 0.5;
    c.valid = true;
    c.region = superlevel_regions(mesh, topology, field, 0.5, all).at(0);
    return c;
  }
};

TEST(CutSides, TheLoopAroundTheBackgroundPieceIsTheCut) {
  BandOnATube t;
  IsolineCandidate c = t.band();
  ASSERT_EQ(c.region.boundary.size(), 2u);
  const std::vector<VertexPair> pairs = {{t.vertex_at(0.0), t.vertex_at(-1.5), 1.0}};
  Eigen::VectorXd field = t.field;
  ASSERT_TRUE(keep_background_piece(t.mesh, t.topology, field, t.all, pairs, c));
  // One loop left, at z = -1; the top piece joined the region, its field raised to 0.5.
  ASSERT_EQ(c.region.boundary.size(), 1u);
  for (const EdgePoint& p : c.region.boundary[0].points) EXPECT_NEAR(p.position.z(), -1.0, 1e-9);
  for (int v = 0; v < t.mesh.vertex_count(); ++v) {
    if (t.mesh.V(v, 2) > 1.0 + 1e-9) EXPECT_EQ(field[v], 0.5);
    if (t.mesh.V(v, 2) <= 1.0 + 1e-9) EXPECT_EQ(field[v], t.field[v]);
  }
  int top_faces = 0;
  for (int f : c.region.faces) top_faces += t.mesh.V(t.mesh.F(f, 0), 2) > 1.5;
  EXPECT_GT(top_faces, 0);
}

TEST(CutSides, NothingChangesWithOnePieceOrNoBackgroundOutside) {
  BandOnATube t;
  // Every T_b inside the region: no piece to keep.
  IsolineCandidate c = t.band();
  Eigen::VectorXd field = t.field;
  EXPECT_FALSE(keep_background_piece(t.mesh, t.topology, field, t.all, {{t.vertex_at(0.0), t.vertex_at(0.5), 1.0}}, c));
  EXPECT_EQ(field, t.field);
  EXPECT_EQ(c.region.boundary.size(), 2u);
  // A field rising along the tube: one loop, one piece.
  for (int v = 0; v < t.mesh.vertex_count(); ++v) field[v] = (t.mesh.V(v, 2) + 2) / 4;
  IsolineCandidate one;
  one.value = 0.5;
  one.region = superlevel_regions(t.mesh, t.topology, field, 0.5, t.all).at(0);
  const Eigen::VectorXd before = field;
  EXPECT_FALSE(
      keep_background_piece(t.mesh, t.topology, field, t.all, {{t.vertex_at(1.0), t.vertex_at(-1.0), 1.0}}, one));
  EXPECT_EQ(field, before);
}

// A band -1.5 <= z <= -0.5 on the same tube: a small bottom piece and a large top one. With
// the T_b in the small piece, its flood ends first holding every vote, so the large piece is
// never flooded whole but still joins the region, right up to the top cap; with the T_b in
// the large piece, the small one joins and nothing else changes.
TEST(CutSides, AWholePieceWithMostBackgroundStopsTheFloods) {
  BandOnATube t;
  for (int v = 0; v < t.mesh.vertex_count(); ++v) t.field[v] = 1 - std::abs(t.mesh.V(v, 2) + 1);
  for (const double background : {-1.8, 1.5}) {
    IsolineCandidate c = t.band();
    ASSERT_EQ(c.region.boundary.size(), 2u);
    Eigen::VectorXd field = t.field;
    ASSERT_TRUE(keep_background_piece(t.mesh, t.topology, field, t.all,
                                      {{t.vertex_at(-1.0), t.vertex_at(background), 1.0}}, c));
    ASSERT_EQ(c.region.boundary.size(), 1u);
    const double kept_loop = background < 0 ? -1.5 : -0.5;
    for (const EdgePoint& p : c.region.boundary[0].points) EXPECT_NEAR(p.position.z(), kept_loop, 1e-9);
    for (int v = 0; v < t.mesh.vertex_count(); ++v) {
      const double z = t.mesh.V(v, 2);
      const bool joined = background < 0 ? z > -0.5 + 1e-9 : z < -1.5 - 1e-9;
      EXPECT_EQ(field[v], joined ? 0.5 : t.field[v]) << z;
    }
    int faces = 0;
    for (int f = 0; f < t.mesh.face_count(); ++f) {
      bool above = false;
      for (int k = 0; k < 3; ++k) above |= field[t.mesh.F(f, k)] >= 0.5;
      faces += above;
    }
    EXPECT_EQ(c.region.face_count, faces);
  }
}

// The band |z| <= 1 of BandOnATube as a candidate, with the stroke along its bottom loop
// (z = -1). With the T_b below the band, the cut keeps the bottom loop only, so the nearness
// is that loop's (near the stroke all along), not the whole boundary's (half of its length),
// and the part size is that of the cut keep_background_piece makes; with the T_b above it,
// the cut keeps the top loop, which is nowhere near the stroke.
TEST(Candidates, TheScoreIsMeasuredOnTheLinesTheCutKeeps) {
  BandOnATube t;
  const MeshGeometry g = compute_geometry(t.mesh);
  std::vector<int> stroke;
  for (int v = 0; v < t.mesh.vertex_count(); ++v)
    if (std::abs(t.mesh.V(v, 2) + 1) < 0.01) stroke.push_back(v);
  ASSERT_GT(stroke.size(), 20u);
  for (const double background : {-1.5, 1.5}) {
    const std::vector<VertexPair> pairs = {{t.vertex_at(0.0), t.vertex_at(background), 1.0}};
    CutOptions options;
    options.near_radius = 0.2 / median_pair_distance(t.mesh, pairs);  // 0.2 on the tube
    CutOptions whole = options;
    whole.score_kept_lines = false;
    auto kept = isoline_candidates(t.mesh, g, t.field, t.all, pairs, options, nullptr, stroke);
    const auto both = isoline_candidates(t.mesh, g, t.field, t.all, pairs, whole, nullptr, stroke);
    int checked = 0;
    for (std::size_t i = 0; i < kept.size(); ++i) {
      if (!kept[i].valid || std::abs(kept[i].value - 0.5) > 0.03) continue;
      ++checked;
      ASSERT_EQ(kept[i].region.boundary.size(), 2u);  // the candidate's region stays the band
      EXPECT_NEAR(both[i].near_stroke, 0.5, 0.05);
      EXPECT_GT(both[i].stroke_coverage, 0.95);
      if (background < 0) {
        EXPECT_GT(kept[i].near_stroke, 0.95);
        EXPECT_GT(kept[i].stroke_coverage, 0.95);
        EXPECT_GT(kept[i].score, both[i].score);
      } else {
        EXPECT_EQ(kept[i].near_stroke, 0.0);
        EXPECT_EQ(kept[i].stroke_coverage, 0.0);
        EXPECT_EQ(kept[i].score, 0.0);
      }
      IsolineCandidate cut = kept[i];
      Eigen::VectorXd field = t.field;
      fill_region_faces(t.mesh, t.topology, field, t.all, cut);
      ASSERT_TRUE(keep_background_piece(t.mesh, t.topology, field, t.all, pairs, cut));
      const int n = t.mesh.face_count(), a = cut.region.face_count;
      EXPECT_EQ(kept[i].part_fraction, double(std::min(a, n - a)) / n);
      EXPECT_NE(kept[i].part_fraction, both[i].part_fraction);
    }
    EXPECT_GT(checked, 0) << background;
  }
}

TEST(Split, PiecesCoverTheAreaAndShareCutVertices) {
  SphereField s;
  SplitMesh split(s.mesh);
  std::vector<char> region(s.mesh.face_count(), 1);
  split.split(s.field, 0.25, 0, s.all, region, 1, 0);
  auto areas = split.label_areas();
  ASSERT_EQ(areas.size(), 2u);
  const double total = face_areas(s.mesh).sum();
  EXPECT_NEAR(areas[0] + areas[1], total, 1e-9 * total);
  // The cap z >= 0.25 of a unit sphere has area 2 pi (1 - 0.25), less polyhedral error.
  EXPECT_NEAR(areas[1], 2 * M_PI * 0.75, 0.02 * 2 * M_PI * 0.75);
  RowMatrixX3d V0, V1;
  RowMatrixX3i F0, F1;
  split.part(0, false, V0, F0);
  split.part(1, false, V1, F1);
  // Every vertex of the cap's boundary is on z = 0.25 exactly and appears in both parts.
  for (int v = 0; v < V1.rows(); ++v) EXPECT_GE(V1(v, 2), 0.25 - 1e-12);
  for (int v = 0; v < V0.rows(); ++v) EXPECT_LE(V0(v, 2), 0.25 + 1e-12);
  // Capped, each part is closed: every edge has two faces (Euler characteristic 2).
  split.part(1, true, V1, F1);
  Mesh capped;
  capped.V = V1;
  capped.F = F1;
  EdgeTopology t = edge_topology(capped);
  EXPECT_EQ(V1.rows() - t.edges.rows() + F1.rows(), 2);
  EXPECT_EQ(2 * t.edges.rows(), 3 * F1.rows());
}

// Stop 30: the refined candidates are ranked down by how far their cut runs out of a
// plane. A loop round a limb in one plane, however tilted: 0. A loop that runs up and down
// (a saddle, z = 0.5 sin 2a) is well out of it; a straight line, or two points, has no
// plane to leave: 0.
TEST(OffPlaneRatio, ZeroForAPlaneLoopAndLargeForASaddle) {
  const auto loop = [](const std::function<Eigen::Vector3d(double)>& at) {
    Polyline line;
    line.closed = true;
    for (int k = 0; k < 64; ++k) {
      EdgePoint p;
      p.position = at(2 * M_PI * k / 64);
      line.points.push_back(p);
    }
    return std::vector<Polyline>{line};
  };
  const Eigen::Vector3d tilt = Eigen::Vector3d(1, 2, 3).normalized();
  const Eigen::Vector3d u = tilt.unitOrthogonal(), w = tilt.cross(u);
  EXPECT_NEAR(off_plane_ratio(loop([&](double a) -> Eigen::Vector3d {
                return Eigen::Vector3d(5, 0, 1) + std::cos(a) * u + std::sin(a) * w;
              })),
              0, 1e-6);
  const double saddle =
      off_plane_ratio(loop([](double a) { return Eigen::Vector3d(std::cos(a), std::sin(a), 0.5 * std::sin(2 * a)); }));
  EXPECT_NEAR(saddle, 0.5, 1e-9);  // variances 1/2, 1/2 and 1/8 per point
  EXPECT_EQ(off_plane_ratio(loop([](double a) { return Eigen::Vector3d(a, 2 * a, 0); })), 0);
  EXPECT_EQ(off_plane_ratio({}), 0);
  Polyline two;
  two.points.resize(2);
  two.points[0].position = {0, 0, 0};
  two.points[1].position = {1, 0, 0};
  EXPECT_EQ(off_plane_ratio({two}), 0);
}

}  // namespace
}  // namespace icutter
