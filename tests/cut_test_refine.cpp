// The refined cut (refine_part), its lines along mesh edges, and the split along them.
#include <gtest/gtest.h>

#include <cmath>

#include "icutter/cut.h"
#include "icutter/isoline.h"
#include "icutter/shapes.h"
#include "icutter/split.h"

namespace icutter {
namespace {

// A 2 x 2 sheet of 21 x 21 vertices (x and y every 0.1) with a field rising along x, F =
// (x + 1) / 2, and a first cut at x = 0.1: the part is the faces right of it.
struct Sheet {
  Mesh mesh;
  MeshGeometry geometry;
  Eigen::VectorXd field;
  std::vector<char> all, part;
  explicit Sheet(const std::function<double(double, double)>& height) : mesh(grid_surface(21, 2.0, height)) {
    geometry = compute_geometry(mesh);
    field = (mesh.V.col(0).array() + 1) / 2;
    all.assign(mesh.face_count(), 1);
    part = right_of(0.1);
  }
  double centroid_x(int f) const { return centroid(f, 0); }
  double centroid_y(int f) const { return centroid(f, 1); }
  double centroid(int f, int axis) const {
    return (mesh.V(mesh.F(f, 0), axis) + mesh.V(mesh.F(f, 1), axis) + mesh.V(mesh.F(f, 2), axis)) / 3;
  }
  std::vector<char> right_of(double x) const {
    std::vector<char> mask(mesh.face_count(), 0);
    for (int f = 0; f < mesh.face_count(); ++f) mask[f] = centroid_x(f) > x;
    return mask;
  }
};

TEST(Refine, TheCutMovesOntoAValleyInTheBand) {
  Sheet s([](double x, double) { return 0.5 * std::abs(x - 0.3); });  // a crease at x = 0.3
  // The band: x in (-0.2, 0.6) holds the first cut and the crease.
  const std::vector<char> refined = refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, RefineCosts{});
  EXPECT_EQ(refined, s.right_of(0.3));
  // A band that does not reach the crease (x in (0, 0.24)): the cut may move, but only
  // within the band.
  const std::vector<char> narrow = refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.5, 0.62, RefineCosts{});
  for (int f = 0; f < s.mesh.face_count(); ++f) {
    if (s.centroid_x(f) < 0.0) EXPECT_FALSE(narrow[f]);
    if (s.centroid_x(f) > 0.24) EXPECT_TRUE(narrow[f]);
  }
}

TEST(Refine, AConvexRidgeDoesNotDrawTheCut) {
  // A ridge at x = 0.3 where the valley was: with convex edges free of cost the ridge is no
  // cheaper than the flat, and the stroke at x = -0.1 decides.
  Sheet s([](double x, double) { return -0.5 * std::abs(x - 0.3); });
  RefineCosts costs;
  for (int j = 0; j <= 20; ++j) costs.stroke_lines.push_back({{-0.1, -1 + 0.1 * j, -0.2}});
  costs.stroke_radius = 0.1;
  costs.stroke_pull = 0.8;
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs), s.right_of(-0.1));
  // With Katz and Tal's convex weight the ridge is a crease too, and it wins over a weak pull.
  costs.convex_weight = 1;
  costs.stroke_pull = 0.1;
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs), s.right_of(0.3));
}

TEST(Refine, ASharpConvexEdgeDrawsTheCutAMildOneDoesNot) {
  // A rim at x = 0.3 whose faces meet at 127 degrees (a machined edge) counts as a crease
  // when sharp_convex is 1 - cos 60 degrees, and wins over a weak pull toward x = -0.1.
  const auto costs_on = [](double stroke_z) {
    RefineCosts costs;
    for (int j = 0; j <= 20; ++j) costs.stroke_lines.push_back({{-0.1, -1 + 0.1 * j, stroke_z}});
    costs.stroke_radius = 0.1;
    costs.stroke_pull = 0.1;
    costs.sharp_convex = 1 - std::cos(60 * M_PI / 180);
    return costs;
  };
  Sheet sharp([](double x, double) { return -2 * std::abs(x - 0.3); });
  const RefineCosts costs = costs_on(-0.8);  // the stroke on the surface
  EXPECT_EQ(refine_part(sharp.mesh, sharp.geometry, sharp.field, sharp.all, sharp.part, 0.4, 0.8, costs),
            sharp.right_of(0.3));
  // Without it the rim is a convex edge like any other, free of the crease discount.
  RefineCosts plain = costs;
  plain.sharp_convex = 0;
  EXPECT_EQ(refine_part(sharp.mesh, sharp.geometry, sharp.field, sharp.all, sharp.part, 0.4, 0.8, plain),
            sharp.right_of(-0.1));
  // A ridge whose faces meet at 53 degrees is not sharp: the stroke decides.
  Sheet mild([](double x, double) { return -0.5 * std::abs(x - 0.3); });
  EXPECT_EQ(refine_part(mild.mesh, mild.geometry, mild.field, mild.all, mild.part, 0.4, 0.8, costs_on(-0.2)),
            mild.right_of(-0.1));
}

TEST(Refine, TheStrokePullsTheCutOnAFlatSheet) {
  Sheet s(nullptr);
  RefineCosts costs;
  for (int j = 0; j <= 20; ++j) costs.stroke_lines.push_back({{0.4, -1 + 0.1 * j, 0}});
  costs.stroke_radius = 0.1;
  costs.stroke_pull = 0.8;
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs), s.right_of(0.4));
  // Non-finite stroke points are ignored (with the segments they end), and points far
  // beyond int cells are no overflow.
  costs.stroke_lines.assign(3, {Eigen::Vector3d::Constant(std::nan(""))});
  costs.stroke_lines.push_back({Eigen::Vector3d::Constant(1e12), Eigen::Vector3d::Constant(-1e300)});
  costs.stroke_lines.push_back({{5, -1, 0}, Eigen::Vector3d::Constant(std::nan("")), {5, 1, 0}});
  // None of them is near the sheet: the cut is the one without a stroke (a NaN in the
  // costs would give another).
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs),
            refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, RefineCosts{}));
}

// Stop 12: the pull follows the stroke between its samples. The first cut (x = 0.1) lies in
// a shallow valley; two samples at x = 0.4 on the sheet's ends (y = -1 and 1) as lone points
// pull only there, and the valley keeps the cut; as one line they draw it onto x = 0.4.
TEST(Refine, AStrokeLinePullsBetweenItsSamples) {
  Sheet s([](double x, double) { return 0.02 * std::abs(x - 0.1); });
  RefineCosts costs;
  costs.stroke_radius = 0.1;
  costs.stroke_pull = 0.97;
  const std::vector<Eigen::Vector3d> samples = {{0.4, -1, 0.006}, {0.4, 1, 0.006}};
  for (const Eigen::Vector3d& p : samples) costs.stroke_lines.push_back({p});
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs), s.part);
  costs.stroke_lines = {samples};
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs), s.right_of(0.4));
}

// Stop 13: a mild valley under the stroke (x = 0.2) and a deep one beside it (x = 0.5).
// With Katz and Tal's linear crease cost the deep valley is so much cheaper that it wins
// over the pull; to the power 0.25 any crease is cheap but a deep one barely cheaper, and
// the stroke decides.
TEST(Refine, TheCreasePowerLetsTheStrokeChooseBetweenCreases) {
  Sheet s([](double x, double) { return 0.05 * std::abs(x - 0.2) + 0.3 * std::abs(x - 0.5); });
  RefineCosts costs;
  for (int j = 0; j <= 20; ++j) costs.stroke_lines.push_back({{0.2, -1 + 0.1 * j, 0.09}});
  costs.stroke_radius = 0.1;
  costs.stroke_pull = 0.7;
  costs.crease_power = 1;
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.9, costs), s.right_of(0.5));
  costs.crease_power = 0.25;
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.9, costs), s.right_of(0.2));
  // Without the stroke, the deep valley wins either way.
  costs.stroke_pull = 0;
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.9, costs), s.right_of(0.5));
}

TEST(Refine, TiesKeepTheFirstCutOnAFlatSheetAndFlipAlike) {
  // Every straight cut across the flat sheet is as long as the first: it stays, on either side.
  // The band is centred on the first cut's value (0.55 at x = 0.1), as the session makes it.
  Sheet s(nullptr);
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.35, 0.75, RefineCosts{}), s.part);
  std::vector<char> rest(s.part.size());
  for (std::size_t f = 0; f < rest.size(); ++f) rest[f] = !s.part[f];
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, rest, 0.35, 0.75, RefineCosts{}), rest);
}

// Counts the faces of `inner` that `outer` lacks and the faces `outer` has beyond `inner`.
std::pair<int, int> lost_and_gained(const std::vector<char>& inner, const std::vector<char>& outer) {
  int lost = 0, gained = 0;
  for (std::size_t f = 0; f < inner.size(); ++f) lost += inner[f] && !outer[f], gained += !inner[f] && outer[f];
  return {lost, gained};
}

TEST(Refine, ABalloonKeepsATaperingPartFromShrinkingToItsTip) {
  // A cone (z from -1 to 1, radius 1.4 at the bottom to 0.6 at the top) whose part is its
  // narrow end above z = 0, the band z in (-0.3, 0.3): with no crease the shortest loop,
  // at the band's narrow end, wins, and the part shrinks. Moving the cut down by s on this
  // cone lengthens it by 2 pi 0.4 s and gains balloon 2 pi r s of area: a balloon over 0.4
  // per unit of area holds it (here it goes to the band's wide end), 0.05 does not.
  Mesh cone = cylinder(1.0, 2.0, 32, 21, false);
  for (int v = 0; v < cone.vertex_count(); ++v) {
    const double r = 1 - 0.4 * cone.V(v, 2);
    cone.V(v, 0) *= r, cone.V(v, 1) *= r;
  }
  const MeshGeometry geometry = compute_geometry(cone);
  const Eigen::VectorXd field = (cone.V.col(2).array() + 1) / 2;
  const std::vector<char> all(cone.face_count(), 1);
  std::vector<char> part(cone.face_count(), 0);
  for (int f = 0; f < cone.face_count(); ++f)
    part[f] = cone.V(cone.F(f, 0), 2) + cone.V(cone.F(f, 1), 2) + cone.V(cone.F(f, 2), 2) > 0;
  RefineCosts costs;
  const std::vector<char> shrunk = refine_part(cone, geometry, field, all, part, 0.35, 0.65, costs);
  const auto [shrunk_lost, shrunk_gained] = lost_and_gained(part, shrunk);
  EXPECT_GT(shrunk_lost, 0);
  EXPECT_EQ(shrunk_gained, 0);
  costs.balloon = 0.05;
  EXPECT_EQ(refine_part(cone, geometry, field, all, part, 0.35, 0.65, costs), shrunk);
  costs.balloon = 1;
  const std::vector<char> held = refine_part(cone, geometry, field, all, part, 0.35, 0.65, costs);
  const auto [held_lost, held_gained] = lost_and_gained(part, held);
  EXPECT_EQ(held_lost, 0);
  EXPECT_GT(held_gained, 0);
  // Not finite or negative: no balloon.
  for (const double bad : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    costs.balloon = bad;
    EXPECT_EQ(refine_part(cone, geometry, field, all, part, 0.35, 0.65, costs), shrunk) << bad;
  }
}

TEST(Refine, ASmallBalloonLeavesTheValleyTheCut) {
  // The default's balloon (0.05 per pair distance; the pair distance is about the band here)
  // moves the cut on a flat sheet but not off a crease.
  Sheet valley([](double x, double) { return 0.5 * std::abs(x - 0.3); });
  RefineCosts costs;
  costs.balloon = 0.05;
  EXPECT_EQ(refine_part(valley.mesh, valley.geometry, valley.field, valley.all, valley.part, 0.4, 0.8, costs),
            valley.right_of(0.3));
  Sheet flat(nullptr);
  const auto [lost, gained] = lost_and_gained(
      flat.part, refine_part(flat.mesh, flat.geometry, flat.field, flat.all, flat.part, 0.35, 0.75, costs));
  EXPECT_EQ(lost, 0);
  EXPECT_GT(gained, 0);
}

TEST(Refine, TheCutsCostPerLengthIsOneOnAFlatSheetAndLessAlongACrease) {
  // The valley at x = 0.3 runs across the 2-wide sheet: the refined cut is that line, at a
  // crease's discount. On the flat sheet with no stroke every edge costs its length (up to
  // the tie bias's 1%).
  Sheet valley([](double x, double) { return 0.5 * std::abs(x - 0.3); });
  RefinedCutCost crease;
  EXPECT_EQ(refine_part(valley.mesh, valley.geometry, valley.field, valley.all, valley.part, 0.4, 0.8, RefineCosts{},
                        nullptr, nullptr, &crease),
            valley.right_of(0.3));
  EXPECT_NEAR(crease.length, 2.0, 0.02);
  EXPECT_LT(crease.mean(), 0.6);
  EXPECT_GT(crease.mean(), 0.0);
  Sheet flat(nullptr);
  RefinedCutCost plain;
  refine_part(flat.mesh, flat.geometry, flat.field, flat.all, flat.part, 0.35, 0.75, RefineCosts{}, nullptr, nullptr,
              &plain);
  EXPECT_GE(plain.length, 2.0 - 1e-9);
  EXPECT_NEAR(plain.mean(), 1.0, 0.01);
  // A band with no face on the cut leaves the part as it is, and the cost at none.
  RefinedCutCost none{5, 5};
  EXPECT_EQ(refine_part(flat.mesh, flat.geometry, flat.field, flat.all, flat.part, 0.9, 0.95, RefineCosts{}, nullptr,
                        nullptr, &none),
            flat.part);
  EXPECT_EQ(none.length, 0.0);
  EXPECT_EQ(none.mean(), 1.0);
}

// Regression (review of stop 11): on a closed mesh wound inward the valley looked convex
// (the geometry turns the vertex normals outward; the triangles' own normals did not).
TEST(Refine, InvertedWindingStillFindsTheGroove) {
  // A capped cone (z from -1 to 1, rows every 0.1, radius 0.5 to 1.5) with a V groove at
  // z = 0: the band's shortest loop is at its narrow end, its only valley is the groove.
  for (const bool inverted : {false, true}) {
    Mesh tube = cylinder(1.0, 2.0, 32, 21, true);
    for (int v = 0; v < tube.vertex_count(); ++v) {
      const double z = tube.V(v, 2), r = 1 + 0.5 * z - 0.1 * std::max(0.0, 1 - std::abs(z) / 0.1);
      tube.V(v, 0) *= r, tube.V(v, 1) *= r;
    }
    if (inverted) tube.F.col(1).swap(tube.F.col(2));
    const MeshGeometry geometry = compute_geometry(tube);
    const Eigen::VectorXd field = (tube.V.col(2).array() + 1) / 2;
    const std::vector<char> all(tube.face_count(), 1);
    auto above = [&](double z) {
      std::vector<char> mask(tube.face_count(), 0);
      for (int f = 0; f < tube.face_count(); ++f)
        mask[f] = tube.V(tube.F(f, 0), 2) + tube.V(tube.F(f, 1), 2) + tube.V(tube.F(f, 2), 2) > 3 * z;
      return mask;
    };
    EXPECT_EQ(refine_part(tube, geometry, field, all, above(-0.3), 0.15, 0.55, RefineCosts{}), above(0.0))
        << (inverted ? "wound inward" : "wound outward");
  }
}

// Regression (review of stop 11): a group of free faces that touched the part's side only
// (the sheet's edge beyond it) joined the part whole, and its cut vanished.
TEST(Refine, AGroupTouchingOneSideOnlyKeepsItsFaces) {
  Sheet s(nullptr);
  s.field = (s.mesh.V.col(0).array() + 0.15).abs();
  for (int f = 0; f < s.mesh.face_count(); ++f) s.part[f] = s.centroid_x(f) > -0.8 && s.centroid_x(f) < 0.5;
  const std::vector<char> refined = refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.45, 0.9, RefineCosts{});
  for (int f = 0; f < s.mesh.face_count(); ++f)
    if (s.centroid_x(f) < 0) EXPECT_EQ(refined[f], s.part[f]) << f;
}

TEST(Refine, OnlyFacesNearTheFirstCutMoveAndSeedsSpareTheScan) {
  Sheet s([](double x, double) { return 0.5 * std::abs(x - 0.3); });
  RefineCosts costs;
  costs.max_distance = 0.1;  // the crease is 0.2 away from the first cut at x = 0.1
  const std::vector<char> near = refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs);
  for (int f = 0; f < s.mesh.face_count(); ++f)
    if (std::abs(s.centroid_x(f) - 0.1) > 0.1 + 0.07) EXPECT_EQ(near[f], s.part[f]) << f;
  costs.max_distance = 0.5;
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs), s.right_of(0.3));
  // Seeds: the faces beside the first cut give what the scan finds; no seed on the cut, no move.
  std::vector<int> beside;
  for (int f = 0; f < s.mesh.face_count(); ++f)
    if (std::abs(s.centroid_x(f) - 0.1) < 0.1) beside.push_back(f);
  std::vector<int> moved;
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs, &beside, &moved), s.right_of(0.3));
  EXPECT_FALSE(moved.empty());
  const std::vector<int> far = {0};
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs, &far), s.part);
}

TEST(Refine, BehindTheStrokeTheCutReachesFarther) {
  // A valley at x = 0.3, 0.2 from the first cut at x = 0.1; a stroke line along the first
  // cut on the upper half (y >= 0) only. Reach 0.07: nothing gets to the valley. The band's
  // middle (x = 0.2, where ties go) draws the cut to the reach's edge, so with a far reach of
  // 0.35 the cut is made again: the lower half, far from the line, moves onto the valley;
  // the upper half does not get there (it may shift by a column towards it, to shorten the
  // step between the halves).
  Sheet s([](double x, double) { return 0.5 * std::abs(x - 0.3); });
  RefineCosts costs;
  costs.stroke_lines = {{{0.1, 0, 0}, {0.1, 1, 0}}};
  costs.stroke_radius = 0.3;
  costs.max_distance = 0.07;
  const std::vector<char> near = refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs);
  costs.far_distance = 0.35;
  const std::vector<char> far = refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs);
  int near_moved = 0, lower_on_valley = 0, lower = 0;
  for (int f = 0; f < s.mesh.face_count(); ++f) {
    const double x = s.centroid_x(f), y = s.centroid_y(f);
    near_moved += near[f] != s.part[f] && std::abs(x - 0.1) > 0.17;
    if (y > 0.2 && x > 0.25) EXPECT_EQ(far[f], s.part[f]) << "under the stroke, face " << f;
    if (y < -0.5 && x > 0 && x < 0.4) ++lower, lower_on_valley += far[f] == (x > 0.3);
  }
  EXPECT_EQ(near_moved, 0);
  EXPECT_EQ(lower_on_valley, lower);
  // No stroke line at all: everywhere is far.
  costs.stroke_lines.clear();
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs), s.right_of(0.3));
  // A band centred on the first cut (x = 0.1): nothing draws the cut to the reach's edge,
  // so it is not made again and the valley stays out of reach.
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.35, 0.75, costs), s.part);
}

// A valley at x = 0.3 and a stroke line along the first cut (x = 0.1) on its upper 60%
// only. Without a plane the lower half, far from the line, moves onto the valley; with the
// drawn cut's plane x = 0.1 it stays there too, and the upper half stays under the line
// either way. A plane normal that is not of unit length, or no pull, is no plane.
TEST(Refine, BehindTheStrokeTheCutStaysInThePlaneOfTheDrawnCut) {
  Sheet s([](double x, double) { return 0.5 * std::abs(x - 0.3); });
  RefineCosts costs;
  costs.crease_power = CutOptions{}.refine_crease_power;
  costs.stroke_lines = {{{0.1, -0.2, 0.1}, {0.1, 1, 0.1}}};  // on the surface
  costs.stroke_radius = 0.1;
  costs.stroke_pull = 0.9;
  const std::vector<char> free_lower = refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs);
  costs.plane_point = {0.1, 0.6, 0.1};
  costs.plane_normal = {1, 0, 0};
  costs.plane_radius = 0.05;
  costs.plane_pull = 0.9;
  const std::vector<char> planar = refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs);
  int lower = 0, lower_on_valley = 0, lower_on_plane = 0;
  for (int f = 0; f < s.mesh.face_count(); ++f) {
    const double x = s.centroid_x(f), y = s.centroid_y(f);
    if (y > 0.2) {
      EXPECT_EQ(free_lower[f], s.part[f]) << "under the stroke, face " << f;
      EXPECT_EQ(planar[f], s.part[f]) << "under the stroke, face " << f;
    }
    if (y < -0.5 && x > -0.2 && x < 0.6)
      ++lower, lower_on_valley += free_lower[f] == (x > 0.3), lower_on_plane += planar[f] == (x > 0.1);
  }
  EXPECT_EQ(lower_on_valley, lower);
  EXPECT_EQ(lower_on_plane, lower);
  costs.plane_normal = {2, 0, 0};
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs), free_lower);
  costs.plane_normal = {1, 0, 0};
  costs.plane_pull = 0;
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs), free_lower);
}

// A flat sheet whose first cut runs at x = 0.1 on the upper half, under a stroke line, and
// drifts to x = 0.4 on the lower half (a field's isoline behind the part), three columns
// beyond a reach of 0.07 from the drawn cut's plane x = 0.1. Without the walk the lower half
// can move at most about the reach; with it (RefineCosts::plane_walk) it walks back to the
// plane and cuts there, and under the line the cut stays. Without the plane's pull there
// is no walk.
TEST(Refine, BehindTheStrokeTheCutWalksToThePlaneBeyondItsReach) {
  Sheet s([](double, double) { return 0.0; });
  for (int f = 0; f < s.mesh.face_count(); ++f) s.part[f] = s.centroid_x(f) > (s.centroid_y(f) > 0 ? 0.1 : 0.4);
  RefineCosts costs;
  costs.crease_power = CutOptions{}.refine_crease_power;
  costs.stroke_lines = {{{0.1, 0.3, 0}, {0.1, 1, 0}}};
  costs.stroke_radius = 0.1;
  costs.stroke_pull = 0.9;
  costs.max_distance = 0.07;
  costs.plane_point = {0.1, 0.6, 0};
  costs.plane_normal = {1, 0, 0};
  costs.plane_radius = 0.05;
  costs.plane_pull = 0.9;
  const std::vector<char> reach_only = refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs);
  costs.plane_walk = true;
  const std::vector<char> walked = refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs);
  int lower = 0, lower_on_plane = 0;
  for (int f = 0; f < s.mesh.face_count(); ++f) {
    const double x = s.centroid_x(f), y = s.centroid_y(f);
    if (y < -0.2 && std::abs(x - 0.4) > 0.17) EXPECT_EQ(reach_only[f], s.part[f]) << "beyond the reach, face " << f;
    if (y > 0.5) EXPECT_EQ(walked[f], s.part[f]) << "under the stroke, face " << f;
    if (y < -0.3 && x > -0.2 && x < 0.6) ++lower, lower_on_plane += walked[f] == (x > 0.1);
  }
  EXPECT_GT(lower, 0);
  EXPECT_EQ(lower_on_plane, lower);
  costs.plane_pull = 0;
  const std::vector<char> no_pull = refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 0.8, costs);
  for (int f = 0; f < s.mesh.face_count(); ++f)
    if (s.centroid_y(f) < -0.2 && std::abs(s.centroid_x(f) - 0.4) > 0.17)
      EXPECT_EQ(no_pull[f], s.part[f]) << "no pull, face " << f;
}

// The plane of a half loop drawn round a tube along z (points at z = 1, x >= 0) with steps
// across it along z: the plane z = 1. A straight stroke has no plane of its own, so the
// steps give it. Steps along the stroke, steps that cancel, or fewer than two points: none.
TEST(StrokePlane, HoldsTheStrokeAndCrossesItAlongTheSteps) {
  Mesh mesh;
  mesh.V.resize(6, 3);
  mesh.V << 0, 0, 0.8, 0, 0, 1.2, 1, 0, 0.8, 1, 0, 1.2, 0, 1, 1, 0, 2, 1;
  mesh.F.resize(0, 3);
  std::vector<std::vector<Eigen::Vector3d>> arc(1);
  for (int k = 0; k <= 8; ++k) {
    const double a = M_PI * (k / 8.0 - 0.5);
    arc[0].push_back({std::cos(a), std::sin(a), 1.0});
  }
  const std::vector<std::pair<int, int>> across = {{0, 1}, {2, 3}};
  Eigen::Vector3d point, normal;
  ASSERT_TRUE(stroke_plane(mesh, arc, across, point, normal));
  EXPECT_NEAR(point.z(), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(normal.z()), 1.0, 1e-9);
  EXPECT_GT(normal.z(), 0);  // the steps' way
  const std::vector<std::vector<Eigen::Vector3d>> straight = {{{0, -1, 1}, {0, 0, 1}}, {{0, 1, 1}}};
  ASSERT_TRUE(stroke_plane(mesh, straight, across, point, normal));
  EXPECT_NEAR(normal.z(), 1.0, 1e-9);
  EXPECT_NEAR(point.y(), 0.0, 1e-12);
  const std::vector<std::pair<int, int>> along = {{4, 5}}, cancelling = {{0, 1}, {1, 0}};
  EXPECT_FALSE(stroke_plane(mesh, straight, along, point, normal));
  EXPECT_FALSE(stroke_plane(mesh, straight, cancelling, point, normal));
  EXPECT_FALSE(stroke_plane(mesh, {{{0, 0, 1}}}, across, point, normal));
  EXPECT_FALSE(stroke_plane(mesh, {{{0, 0, 1}, {0, 0, 1}}}, across, point, normal));  // one point twice
  const double nan = std::nan("");
  EXPECT_FALSE(stroke_plane(mesh, {{{nan, 0, 1}, {0, 0, 1}}}, across, point, normal));
  const std::vector<std::pair<int, int>> out_of_range = {{-1, 1}, {0, 6}};
  EXPECT_FALSE(stroke_plane(mesh, straight, out_of_range, point, normal));
}

// Stop 30: 300 degrees of a loop round a seat's underside (z = 1), with steps into the
// seat from all round, a little up: they mostly cancel, and their mean leans 60 degrees
// off the loop's axis, so the plane would run across the seat. The loop's own plane is
// taken instead, on the steps' side. Steps that agree (a half loop's, all tilted the same
// way up a slanted tube) still tilt the plane.
TEST(StrokePlane, ALoopWhoseStepsCancelOutHasItsOwnPlane) {
  std::vector<std::vector<Eigen::Vector3d>> loop(1);
  Mesh mesh;
  const int n = 26;
  mesh.V.resize(2 * n, 3);
  std::vector<std::pair<int, int>> into_seat;
  for (int k = 0; k < n; ++k) {
    const double a = (k / (n - 1.0) - 0.5) * 300 * M_PI / 180;
    loop[0].push_back({std::cos(a), std::sin(a), 1.0});
    mesh.V.row(k) << std::cos(a), std::sin(a), 1.0;
    mesh.V.row(n + k) << 0.5 * std::cos(a), 0.5 * std::sin(a), 1.05;
    into_seat.emplace_back(k, n + k);
  }
  mesh.F.resize(0, 3);
  Eigen::Vector3d point, normal;
  ASSERT_TRUE(stroke_plane(mesh, loop, into_seat, point, normal));
  EXPECT_NEAR(normal.z(), 1.0, 1e-9);
  EXPECT_NEAR(point.z(), 1.0, 1e-12);
  // Agreeing steps: a half loop (x >= 0), each step up and out by the same tilt.
  std::vector<std::vector<Eigen::Vector3d>> half(1);
  std::vector<std::pair<int, int>> tilted;
  for (int k = 0; k < n; ++k) {
    const double a = (k / (n - 1.0) - 0.5) * M_PI;
    half[0].push_back({std::cos(a), std::sin(a), 1.0});
    mesh.V.row(k) << std::cos(a), std::sin(a), 1.0;
    mesh.V.row(n + k) << std::cos(a) + 0.05, std::sin(a), 1.1;
    tilted.emplace_back(k, n + k);
  }
  ASSERT_TRUE(stroke_plane(mesh, half, tilted, point, normal));
  EXPECT_NEAR(normal.z(), 2 / std::sqrt(5.0), 1e-9);
  EXPECT_NEAR(normal.x(), 1 / std::sqrt(5.0), 1e-9);
}

// A straight stroke along the rim of a cap (the edge y = 0, z = 0 between a cap face z = 0,
// y < 0, and a cylinder wall y = 0, z < 0): the step into the rest runs down the wall and
// gives the cap's own plane z = 0, as CutPlaneNormal::IntoRest asks; T_b -> T_f (stop 26's
// AcrossPairs) leans 45 degrees between the wall and the face.
TEST(StrokePlane, AStepIntoTheRestAtARimGivesTheCapsPlane) {
  Mesh mesh;
  mesh.V.resize(9, 3);
  // Stroke points T_i on the rim, T_f on the cap face, T_b down the wall.
  mesh.V << -1, 0, 0, 0, 0, 0, 1, 0, 0, -1, -0.5, 0, 0, -0.5, 0, 1, -0.5, 0, -1, 0, -0.5, 0, 0, -0.5, 1, 0, -0.5;
  mesh.F.resize(0, 3);
  const std::vector<std::vector<Eigen::Vector3d>> rim = {{{-1, 0, 0}, {0, 0, 0}, {1, 0, 0}}};
  std::vector<std::pair<int, int>> into_rest, across;
  for (int k = 0; k < 3; ++k) into_rest.emplace_back(k, 6 + k), across.emplace_back(6 + k, 3 + k);
  Eigen::Vector3d point, normal;
  ASSERT_TRUE(stroke_plane(mesh, rim, into_rest, point, normal));
  EXPECT_NEAR(std::abs(normal.z()), 1.0, 1e-9);
  ASSERT_TRUE(stroke_plane(mesh, rim, across, point, normal));
  EXPECT_NEAR(std::abs(normal.z()), std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(std::abs(normal.y()), std::sqrt(0.5), 1e-9);
}

// Why CutPlaneNormal::IntoStraighterSide faces the plane up a fin standing on a fuselage:
// steps along a cylinder's axis (a limb, a bearing's shaft) or up a flat plate (the fin)
// run straight on, bend 0; steps round the cylinder (along the fin's root on the fuselage)
// bend by sin(half the angle they turn through).
TEST(StepBend, ZeroAlongACylinderAndAPlateAndSinHalfTheTurnRoundIt) {
  const int around = 24;
  const Mesh tube = cylinder(1.0, 4.0, around, 9, false);
  const MeshGeometry geometry = compute_geometry(tube);
  std::vector<std::pair<int, int>> along, round;
  for (int i = 0; i < around; ++i) {
    along.emplace_back(3 * around + i, 5 * around + i);                 // two rings up, away from the ends
    round.emplace_back(4 * around + i, 4 * around + (i + 2) % around);  // 30 degrees round
  }
  EXPECT_NEAR(step_bend(tube, geometry.normals, along), 0.0, 1e-9);
  EXPECT_NEAR(step_bend(tube, geometry.normals, round), std::sin(M_PI / 12), 1e-9);
  // A plate in the plane x = 0, its normals along x: steps within it run straight on.
  Mesh plate;
  plate.V.resize(3, 3);
  plate.V << 0, 0, 0, 0, 0, 1, 0, 1, 1;
  RowMatrixX3d normals(3, 3);
  normals << 1, 0, 0, 1, 0, 0, 1, 0, 0;
  EXPECT_NEAR(step_bend(plate, normals, {{0, 1}, {0, 2}}), 0.0, 1e-12);
  // A step onto a face turned to meet it counts fully; bad steps are skipped; none left: NaN.
  normals.row(1) << 0, 0, 1;
  EXPECT_NEAR(step_bend(plate, normals, {{0, 1}, {0, 0}, {-1, 2}, {0, 7}}), 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(step_bend(plate, normals, {{1, 1}, {3, 0}})));
  EXPECT_TRUE(std::isnan(step_bend(plate, normals, {})));
}

TEST(PlaneSide, IntoTheRestUnlessThePartIsClearlyStraighterAndHarderWhereItsSideIsStraight) {
  const CutOptions options;  // IntoStraighterSide, share 0.5, straight pull 0.5 under bend 0.05
  ASSERT_EQ(options.refine_plane_normal, CutPlaneNormal::IntoStraighterSide);
  EXPECT_FALSE(plane_side(0.2, 0.3, 0.3, options).into_part);  // straighter, but not by half
  EXPECT_TRUE(plane_side(0.1, 0.3, 0.3, options).into_part);
  EXPECT_DOUBLE_EQ(plane_side(0.1, 0.3, 0.3, options).pull, 0.3);  // neither side straight
  // A fin on a fuselage: the fin's steps run straight up it; the pull grows by 0.5 x (1 - 0.01 / 0.05).
  const PlaneSide fin = plane_side(0.01, 0.26, 0.3, options);
  EXPECT_TRUE(fin.into_part);
  EXPECT_NEAR(fin.pull, 0.3 + 0.5 * 0.8, 1e-12);
  // A bearing's shaft below its cap's rim: the rest's side, and at most a pull of 1.
  const PlaneSide shaft = plane_side(0.7, 0.0, 0.8, options);
  EXPECT_FALSE(shaft.into_part);
  EXPECT_DOUBLE_EQ(shaft.pull, 1.0);
  // No steps: into the rest, the pull as it was.
  const double nan = std::nan("");
  EXPECT_FALSE(plane_side(nan, nan, 0.3, options).into_part);
  EXPECT_DOUBLE_EQ(plane_side(nan, nan, 0.3, options).pull, 0.3);
  EXPECT_FALSE(plane_side(0.0, nan, 0.3, options).into_part);
  // IntoRest never faces into the part; without the straight pull the pull stays.
  CutOptions rest = options;
  rest.refine_plane_normal = CutPlaneNormal::IntoRest;
  rest.refine_plane_straight_pull = 0;
  EXPECT_FALSE(plane_side(0.0, 0.5, 0.3, rest).into_part);
  EXPECT_DOUBLE_EQ(plane_side(0.0, 0.0, 0.3, rest).pull, 0.3);
}

// Regression (stop 14): on a tilted plane 1 - cos between face normals is rounding (1e-16),
// and divided by its mean it made random edges look like deep creases: the cut wandered.
TEST(Refine, ATiltedPlaneHasNoCreases) {
  Sheet s([](double x, double y) { return 0.5 * x + 0.3 * y; });
  RefineCosts costs;
  costs.max_distance = 0.07;
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.35, 0.75, costs), s.part);
}

TEST(Refine, NothingMovesWithoutBothSidesOutsideTheBand) {
  Sheet s([](double x, double) { return 0.5 * std::abs(x - 0.3); });
  // The band holds every part face: no fixed face of the part is left to keep.
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.4, 2.0, RefineCosts{}), s.part);
  // The band misses the cut.
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.8, 0.9, RefineCosts{}), s.part);
  // An empty band.
  EXPECT_EQ(refine_part(s.mesh, s.geometry, s.field, s.all, s.part, 0.6, 0.5, RefineCosts{}), s.part);
  // Faces outside the segment never move: a segment of the left half only.
  std::vector<char> left(s.mesh.face_count(), 0);
  for (int f = 0; f < s.mesh.face_count(); ++f) left[f] = s.centroid_x(f) < 0.5;
  std::vector<char> part = s.part;
  for (int f = 0; f < s.mesh.face_count(); ++f) part[f] = part[f] && left[f];
  const std::vector<char> refined = refine_part(s.mesh, s.geometry, s.field, left, part, 0.4, 0.8, RefineCosts{});
  for (int f = 0; f < s.mesh.face_count(); ++f)
    if (!left[f]) EXPECT_EQ(refined[f], part[f]);
}

TEST(CutLines, AnOpenLineAcrossASheetAndALoopAroundACap) {
  Sheet s(nullptr);
  const std::vector<char> part = s.right_of(0.3);
  const std::vector<Polyline> lines = part_cut_lines(s.mesh, s.geometry.topology, s.all, part);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_FALSE(lines[0].closed);
  EXPECT_EQ(lines[0].points.size(), 21u);
  for (const EdgePoint& p : lines[0].points) {
    EXPECT_NEAR(p.position.x(), 0.3, 1e-12);
    EXPECT_EQ(p.v0, p.v1);
    EXPECT_EQ(p.edge, -1);
  }
  EXPECT_NEAR(lines[0].length(), 2.0, 1e-9);
  // The same line from the faces beside it only.
  std::vector<int> beside;
  for (int f = 0; f < s.mesh.face_count(); ++f)
    if (std::abs(s.centroid_x(f) - 0.3) < 0.1) beside.push_back(f);
  const std::vector<Polyline> again = part_cut_lines(s.mesh, s.geometry.topology, s.all, part, &beside);
  ASSERT_EQ(again.size(), 1u);
  ASSERT_EQ(again[0].points.size(), 21u);
  for (std::size_t k = 0; k < 21; ++k) EXPECT_EQ(again[0].points[k].v0, lines[0].points[k].v0);

  const Mesh sphere = icosphere(1.0, 3);
  const EdgeTopology topology = edge_topology(sphere);
  std::vector<char> cap(sphere.face_count(), 0), all(sphere.face_count(), 1);
  for (int f = 0; f < sphere.face_count(); ++f)
    cap[f] = sphere.V(sphere.F(f, 0), 2) + sphere.V(sphere.F(f, 1), 2) + sphere.V(sphere.F(f, 2), 2) > 1.5;
  const std::vector<Polyline> loops = part_cut_lines(sphere, topology, all, cap);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_TRUE(loops[0].closed);
  // Regression (review of stop 11): a cut that moved onto the band's far edge on the part's
  // side lies between fixed part faces and moved faces; listing the moved faces finds it.
  Sheet crease([](double x, double) { return 0.5 * std::abs(x - 0.6); });
  std::vector<int> beside_first, moved;
  for (int f = 0; f < crease.mesh.face_count(); ++f)
    if (std::abs(crease.centroid_x(f) - 0.1) < 0.1) beside_first.push_back(f);
  const std::vector<char> moved_part = refine_part(crease.mesh, crease.geometry, crease.field, crease.all, crease.part,
                                                   0.4, 0.8, RefineCosts{}, &beside_first, &moved);
  ASSERT_EQ(moved_part, crease.right_of(0.6));
  moved.insert(moved.end(), beside_first.begin(), beside_first.end());
  const std::vector<Polyline> far_edge =
      part_cut_lines(crease.mesh, crease.geometry.topology, crease.all, moved_part, &moved);
  ASSERT_EQ(far_edge.size(), 1u);
  EXPECT_EQ(far_edge[0].points.size(), 21u);
  // Nothing to cut: no line.
  EXPECT_TRUE(part_cut_lines(sphere, topology, all, all).empty());
}

TEST(CutLines, ChainsOpenFirstThenLoops) {
  const std::multimap<int, int> next = {{1, 2}, {2, 3}, {3, 1}, {5, 6}, {6, 7}};
  const std::vector<EdgeChain> chains = chain_edges(next);
  ASSERT_EQ(chains.size(), 2u);
  EXPECT_FALSE(chains[0].closed);
  EXPECT_EQ(chains[0].vertices, (std::vector<int>{5, 6, 7}));
  EXPECT_TRUE(chains[1].closed);
  EXPECT_EQ(chains[1].vertices, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(closed_loops(next), (std::vector<std::vector<int>>{{1, 2, 3}}));
  // Regression (review of stop 11): a chain that runs into a loop at a pinch vertex left
  // the loop out of closed_loops.
  EXPECT_EQ(closed_loops({{1, 2}, {2, 3}, {3, 1}, {5, 1}}), (std::vector<std::vector<int>>{{1, 2, 3}}));
}

TEST(Split, AssignMovesWholeTrianglesAndCapsTheirLoop) {
  const Mesh sphere = icosphere(1.0, 3);
  std::vector<char> cap(sphere.face_count(), 0);
  double cap_area = 0;
  const Eigen::VectorXd area = face_areas(sphere);
  for (int f = 0; f < sphere.face_count(); ++f) {
    cap[f] = sphere.V(sphere.F(f, 0), 2) + sphere.V(sphere.F(f, 1), 2) + sphere.V(sphere.F(f, 2), 2) > 1.5;
    if (cap[f]) cap_area += area[f];
  }
  SplitMesh split(sphere);
  split.assign(0, cap, 1);
  EXPECT_EQ(split.piece_count(), sphere.face_count());  // nothing split
  const std::vector<double> areas = split.label_areas();
  ASSERT_EQ(areas.size(), 2u);
  EXPECT_NEAR(areas[1], cap_area, 1e-12);
  EXPECT_NEAR(areas[0] + areas[1], area.sum(), 1e-9);
  for (int label : {0, 1}) {
    RowMatrixX3d V;
    RowMatrixX3i F;
    split.part(label, true, V, F);
    Mesh capped;
    capped.V = V;
    capped.F = F;
    const EdgeTopology t = edge_topology(capped);
    EXPECT_EQ(V.rows() - t.edges.rows() + F.rows(), 2) << label;  // closed, a sphere's Euler characteristic
    EXPECT_EQ(2 * t.edges.rows(), 3 * F.rows()) << label;
  }
}

}  // namespace
}  // namespace icutter
