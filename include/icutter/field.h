// The scalar field of paper section 3.2: the mu-weighted average of per-pair harmonic
// fields, computed three ways (ALGORITHM.md):
//   - FieldMethod::Fast: one precomputed factorization of the grounded Laplacian; a
//     stroke costs sparse forward solves from the pairs' vertices (one blocked pass),
//     whose weighted sum is the forward half of the field, then one backward solve over
//     the whole factor (sibling subtrees of the elimination tree in parallel). That is
//     when CHOLMOD's factor is postordered (its default); else one full CHOLMOD solve.
//     A solver's const methods share its workspace: one call at a time per solver.
//   - FieldMethod::PerPair: the paper's way, one Dirichlet solve per pair (slow; checks).
//   - FieldMethod::Naive: one Dirichlet solve with every T_f = 1 and every T_b = 0.
// Fields are 0 on connected components that hold no pair.
#pragma once

#include <Eigen/Core>
#include <Eigen/Sparse>
#include <memory>
#include <vector>

namespace icutter {

struct VertexPair {
  int foreground = -1;  // T_f, a vertex index
  int background = -1;  // T_b
  double mu = 1;        // reliability weight, > 0
};

enum class FieldMethod { Fast, PerPair, Naive };

// Owns a CHOLMOD factorization L_g = G G^T of a Laplacian grounded at one vertex per
// connected component, and reuses it for every stroke. Construction does the symbolic
// analysis (METIS or AMD, CHOLMOD's choice) and the numeric factorization.
class HarmonicSolver {
 public:
  // laplacian: #V by #V (see laplacian.h). Connected components are those of its
  // off-diagonal pattern; a vertex no edge touches is a component of its own (its field
  // is 0). Throws Error(NumericalFailure) when the matrix cannot be factored.
  explicit HarmonicSolver(const Eigen::SparseMatrix<double>& laplacian);
  ~HarmonicSolver();
  HarmonicSolver(HarmonicSolver&&) noexcept;
  HarmonicSolver& operator=(HarmonicSolver&&) noexcept;

  int vertex_count() const;
  int component_of(int vertex) const;
  int component_count() const;

  // Effective resistance between two vertices of one component (x_f - x_b for
  // x = L^+ (e_f - e_b)); 0 when f == b.
  double effective_resistance(int f, int b) const;

  // The averaged field F = sum mu_i F_i / sum mu_i, the fast way. #V.
  Eigen::VectorXd averaged_field(const std::vector<VertexPair>& pairs) const;
  // The same field at a few vertices only (one value per entry of `vertices`), from the
  // forward solves of the pairs' and these vertices' elimination-tree paths: no solve over
  // the whole mesh (on a factor that is not postordered, the whole field is made).
  std::vector<double> averaged_field_at(const std::vector<VertexPair>& pairs, const std::vector<int>& vertices) const;

  // The harmonic field with u = value at the fixed vertices and L u = 0 elsewhere, as
  // dirichlet_field gives it, from this factor: u = L_g^-1 q + a constant per component, q
  // the charges at the fixed vertices, from the dense system of their Green's functions
  // (the Gram matrix of their forward solves, one blocked pass as for the resistances).
  // No factorization; a backward solve over the mesh and O(k^3) for k fixed vertices. A
  // component without a fixed vertex is 0; a vertex listed twice keeps its last value. #V.
  // Throws Error(IndexOutOfRange) for a vertex outside #V or not one value per vertex, and
  // Error(NumericalFailure) when the fixed vertices' system gives no finite charges.
  Eigen::VectorXd dirichlet_field(const std::vector<int>& fixed_vertices,
                                  const std::vector<double>& fixed_values) const;
  // Section 3.2.1's naive field (naive_field) from this factor. #V.
  Eigen::VectorXd naive_field(const std::vector<VertexPair>& pairs) const;
  // Both fields of the same pairs at once, each equal to averaged_field / naive_field: the
  // naive field's fixed vertices are the pairs' vertices, so their forward solves are made
  // once, and one backward pass over the factor makes both fields (a pass costs the
  // factor's memory traffic, about the same for two right-hand sides as for one). #V each.
  // naive is left empty (size 0) when its fixed vertices' system gives no finite charges;
  // the averaged field is made all the same (its errors are averaged_field's).
  void averaged_and_naive_field(const std::vector<VertexPair>& pairs, Eigen::VectorXd& averaged,
                                Eigen::VectorXd& naive) const;

  // x = L_g^-1 b with the grounded rows of b ignored and x = 0 there. #V.
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs) const;

  // Stored entries of the factor and their memory (size measures for benchmarks).
  std::size_t factor_nonzeros() const;
  std::size_t factor_bytes() const;
  // Milliseconds the construction spent on the symbolic analysis (fill-reducing ordering)
  // and on the numeric factorization (with the conversion to one simplicial factor).
  double ordering_ms() const;
  double factorization_ms() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The harmonic field with u = value at the fixed vertices and L u = 0 elsewhere, solved on
// the components that hold a fixed vertex (0 on the others). A fresh factorization per call.
Eigen::VectorXd dirichlet_field(const Eigen::SparseMatrix<double>& laplacian, const std::vector<int>& fixed_vertices,
                                const std::vector<double>& fixed_values);

// The paper's way: one Dirichlet solve per pair (u(T_f) = 1, u(T_b) = 0), then eq. (4).
Eigen::VectorXd per_pair_field(const Eigen::SparseMatrix<double>& laplacian, const std::vector<VertexPair>& pairs);

// Section 3.2.1: all T_f fixed to 1 and all T_b to 0 at once. A vertex that is both a
// foreground and a background vertex is left free.
Eigen::VectorXd naive_field(const Eigen::SparseMatrix<double>& laplacian, const std::vector<VertexPair>& pairs);
// The naive field's fixed vertices (ascending) and their values (1 foreground, 0 background).
void naive_constraints(const std::vector<VertexPair>& pairs, std::vector<int>& fixed_vertices,
                       std::vector<double>& fixed_values);

}  // namespace icutter
