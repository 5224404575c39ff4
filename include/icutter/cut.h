// The cutting boundary, paper section 3.3: candidate isolines, their centerness and
// concaveness, the choice, and the part it cuts out.
#pragma once

#include <vector>

#include "icutter/isoline.h"

namespace icutter {

enum class IsolineSelection {
  ICutter,        // the paper's: centerness * curvature concaveness (eq. 5, 6)
  CrossBoundary,  // Cross-Boundary Brushes: centerness * length-based concaveness (baseline)
};

enum class RegionRule {
  MostForeground,  // [choice, default] the region holding most foreground vertices T_f
};

struct CutOptions {
  int isoline_count = 15;  // N
  double k_gamma = 5;
  IsolineSelection selection = IsolineSelection::ICutter;
  RegionRule region_rule = RegionRule::MostForeground;
  double sample_spacing = 0;  // along isolines for concaveness; 0: the mesh's mean edge length
};

struct IsolineCandidate {
  int index = 0;  // 1..N
  double value = 0;
  bool valid = false;         // false when no region of {F >= value} exists in the segment
  double centerness = 0;      // Phi_i
  double mean_curvature = 0;  // gamma_i: mean of min(kmin, 0) along the boundary
  double concaveness = 0;     // Gamma_i
  double score = 0;           // Omega_i
  double length = 0;          // boundary length
  int foreground_in_region = 0;
  LevelRegion region;  // the chosen region of {F >= value} (region rule)
};

// Builds the N candidates on `field` restricted to the segment's faces.
// foreground: the T_f vertices of the used pairs (with repeats).
std::vector<IsolineCandidate> isoline_candidates(const Mesh& mesh, const MeshGeometry& geometry,
                                                 const Eigen::VectorXd& field, const std::vector<char>& segment_faces,
                                                 const std::vector<int>& foreground, const CutOptions& options = {});

// The 1-based index of the candidate with the largest score; 0 when none is valid.
int choose_isoline(const std::vector<IsolineCandidate>& candidates);

}  // namespace icutter
