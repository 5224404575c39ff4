// A simulated user: strokes drawn along the boundary of a known part, as a person would
// draw them, through a camera that sees the boundary from the side. Used by the demo's
// built-in cut file, the tests and the benchmark evaluation.
#pragma once

#include <optional>
#include <vector>

#include "icutter/camera.h"
#include "icutter/geometry.h"
#include "icutter/raycast.h"
#include "icutter/stroke.h"

namespace icutter {

// The closed loops of vertices along the edges between faces marked in part_faces (#F)
// and the other faces. Open chains (at holes, non-manifold spots) are left out.
std::vector<std::vector<int>> part_boundary_loops(const Mesh& mesh, const EdgeTopology& topology,
                                                  const std::vector<char>& part_faces);

struct StrokeSimulation {
  int width = 800, height = 600;
  double fov_y_deg = 40;
  double fill = 0.45;       // the loop's extent as a fraction of the image height
  double max_edge_px = 12;  // zoom no closer than mean mesh edges of this many pixels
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

// A camera looking at the loop from the side (perpendicular to the loop's axis, the
// direction from which most of it is visible), and the longest visible arc of the loop
// projected to pixels, roughened as asked. nullopt when no view shows a usable arc.
std::optional<SimulatedStroke> simulate_stroke(const Mesh& mesh, const MeshGeometry& geometry,
                                               const RayCaster& raycaster, const std::vector<int>& loop,
                                               const StrokeSimulation& options = {});

}  // namespace icutter
