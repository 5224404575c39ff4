// The cutting boundary, paper section 3.3: candidate isolines, their centerness and
// concaveness, the choice, and the part it cuts out.
#pragma once

#include <vector>

#include "icutter/field.h"
#include "icutter/isoline.h"

namespace icutter {

enum class IsolineSelection {
  ICutter,        // the paper's: centerness * curvature concaveness (eq. 5, 6)
  CrossBoundary,  // Cross-Boundary Brushes: centerness * length-based concaveness (baseline)
};

enum class RegionRule {
  MostForeground,      // [choice] the region holding most foreground vertices T_f
  SeparatesMostPairs,  // [choice, default] the same, and an isoline is a candidate only when at least half
                       // of the pairs have T_f inside that region and T_b outside it (tiny loops around a
                       // few T_f or T_b are no cut)
};

struct CutOptions {
  int isoline_count = 15;  // N
  double k_gamma = 5;
  IsolineSelection selection = IsolineSelection::ICutter;
  RegionRule region_rule = RegionRule::SeparatesMostPairs;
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
  int pairs_separated = 0;  // pairs with T_f in the region and T_b outside it
  LevelRegion region;       // the chosen region of {F >= value} (region rule)
};

// Builds the N candidates on `field` restricted to the segment's faces.
// pairs: the used foreground/background pairs (T_f, T_b).
std::vector<IsolineCandidate> isoline_candidates(const Mesh& mesh, const MeshGeometry& geometry,
                                                 const Eigen::VectorXd& field, const std::vector<char>& segment_faces,
                                                 const std::vector<VertexPair>& pairs, const CutOptions& options = {});

// The 1-based index of the candidate with the largest score; 0 when none is valid.
int choose_isoline(const std::vector<IsolineCandidate>& candidates);

}  // namespace icutter
