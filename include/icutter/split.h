// The mesh cut exactly along the accepted isolines: triangles crossed by a cut are split,
// the new vertices lie on the isoline and are shared by both sides. Each piece keeps the
// input triangle it came from, so the pieces of every label are a mesh of their own.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "icutter/mesh.h"

namespace icutter {

class SplitMesh {
 public:
  SplitMesh() = default;
  explicit SplitMesh(const Mesh& mesh);  // every triangle one piece, label 0

  // Splits the pieces of `segment_label` whose input triangle is marked in `segment_faces`
  // by the level `value` of `field` (#V of the input mesh): in triangles marked in
  // `region_faces` (#F) the side F >= value goes to `above_label`, the other side to
  // `below_label`; unmarked triangles of the segment go to `below_label` whole.
  // Pieces whose input triangle is not in the segment are left as they are.
  void split(const Eigen::VectorXd& field, double value, int segment_label, const std::vector<char>& segment_faces,
             const std::vector<char>& region_faces, int above_label, int below_label);

  // Moves the pieces of `segment_label` whose input triangle is marked in `part_faces` (#F)
  // to `part_label` whole, splitting none: a cut along mesh edges (a refined cut). The
  // vertices the two labels then share are on the cut (part's cap closes their loops).
  void assign(int segment_label, const std::vector<char>& part_faces, int part_label);

  // The pieces of one label as an indexed mesh (#V by 3, #F by 3), vertices shared
  // along cuts are duplicated per part. cap: close every boundary loop made by a cut
  // with a fan around its centroid (holes that the input had are left open).
  void part(int label, bool cap, RowMatrixX3d& V, RowMatrixX3i& F) const;

  // Area of each label's pieces, indexed by label (size = max label + 1).
  std::vector<double> label_areas() const;

  int piece_count() const { return static_cast<int>(pieces_.size()); }

 private:
  struct Vertex {
    Eigen::Vector3d position;
    std::array<int, 3> source{-1, -1, -1};  // input vertices this one interpolates
    std::array<double, 3> weight{0, 0, 0};
    bool on_cut = false;  // created by a split
  };
  struct Piece {
    std::array<int, 3> v;
    int triangle;  // input triangle
    int label;
  };
  int input_triangles_ = 0;
  std::vector<Vertex> vertices_;
  std::vector<Piece> pieces_;
};

}  // namespace icutter
