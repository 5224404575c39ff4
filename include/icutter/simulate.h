// A simulated user: strokes drawn along the boundary of a known part, as a person would
// draw them, through a camera that sees the boundary from the side. Used by the demo's
// built-in cut file, the tests and the benchmark evaluation.
#pragma once

#include <optional>
#include <vector>

#include "icutter/camera.h"
#include "icutter/geometry.h"
#include "icutter/isoline.h"
#include "icutter/raycast.h"
#include "icutter/stroke.h"

namespace icutter {

// A ground-truth segment usable as a part: its boundary with the rest is closed loops (one
// unless asked for more) that hold every boundary edge, and its area is within the asked
// fraction of the mesh's.
struct GroundTruthPart {
  int label = 0;
  int faces = 0;  // triangles of the segment
  double area_fraction = 0;
  std::vector<std::vector<int>> loops;  // its boundary against the rest, most vertices first
};

// The parts of a per-triangle segmentation (#F labels, 0..k-1). within (#F, optional): only
// segments inside that region, with their boundary against the rest of it, and area
// fractions of its area. max_loops: the most boundary loops a part may have. Segments in
// label order.
std::vector<GroundTruthPart> ground_truth_parts(const Mesh& mesh, const MeshGeometry& geometry,
                                                const std::vector<int>& triangle_labels,
                                                double min_area_fraction = 0.02, double max_area_fraction = 0.45,
                                                const std::vector<char>* within = nullptr, int max_loops = 1);

struct StrokeSimulation {
  int width = 800, height = 600;
  double fov_y_deg = 40;
  double fill = 0.45;       // the loop's extent as a fraction of the image height
  double max_edge_px = 12;  // zoom no closer than the loops' mean edge at this many pixels
  // When no view within 25 degrees of the loop's plane shows it, try 50 and 75 degrees.
  bool steep_views = false;
  // A second stroke: the user turns the model to draw the part of the loop that this view
  // (the first stroke's) did not show. Only the points it did not show count, for the
  // choice of view and for the arc drawn. Null: a first stroke.
  const Camera* turn_from = nullptr;
  // Roughening, all 0 for a clean stroke along the visible boundary.
  unsigned seed = 0;
  double offset_px = 0;   // a constant shift off the boundary, across the stroke
  double wobble_px = 0;   // amplitude of a low-frequency wobble across the stroke
  double end_change = 0;  // each end cut short (< 0) or overshooting (> 0), fraction of length
};

struct SimulatedStroke {
  Camera camera;
  Stroke stroke;
  double visible_fraction = 0;  // of the loop's length
};

// Roughens a stroke as a hand would: ends cut short or extended by end_change, then an
// offset and a low-frequency wobble across it (seeded). Strokes of fewer than 3 points
// keep their ends; a single point is returned as it is.
Stroke roughen_stroke(Stroke stroke, const StrokeSimulation& options);

struct SimulatedStrokes {
  Camera camera;
  std::vector<Stroke> strokes;  // one per loop, in the loops' order
  double visible_fraction = 0;  // the least of the loops' visible fractions
};

// One view and a stroke along the longest visible arc of every loop in it, projected to
// pixels and roughened as asked (stroke l with seed + l): a part bounded by several loops,
// such as a cup's handle, is cut with one stroke at each end. The camera looks at the
// loops' points from the side (around the normal of their best-fit plane, at elevations 0
// and +-25 degrees, then, with steep_views, +-50 and +-75), far enough that they fill
// `fill` of the view (then half that) but no closer than where the loops' mean edge is
// max_edge_px; a loop point is seen when the ray to it first hits the mesh within 2.5 of
// the loops' mean edges of it. Of the views that show an arc of at least 4 points and 30 px
// of every loop, the one showing the most loop points wins. nullopt when none.
std::optional<SimulatedStrokes> simulate_strokes(const Mesh& mesh, const RayCaster& raycaster,
                                                 const std::vector<std::vector<int>>& loops,
                                                 const StrokeSimulation& options = {});

// simulate_strokes for one loop.
std::optional<SimulatedStroke> simulate_stroke(const Mesh& mesh, const RayCaster& raycaster,
                                               const std::vector<int>& loop, const StrokeSimulation& options = {});

}  // namespace icutter
