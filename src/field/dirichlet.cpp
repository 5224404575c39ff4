// Harmonic fields with Dirichlet conditions, one factorization per call: the paper's
// per-pair way and the naive field (baselines and checks for the fast field).
#include <map>

#include "cholmod_handle.h"
#include "icutter/field.h"
#include "icutter/status.h"

namespace icutter {

Eigen::VectorXd dirichlet_field(const Eigen::SparseMatrix<double>& laplacian, const std::vector<int>& fixed_vertices,
                                const std::vector<double>& fixed_values) {
  const int n = static_cast<int>(laplacian.rows());
  std::vector<int> component;
  const int components = detail::matrix_components(laplacian, component);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
  std::vector<char> fixed(n, 0), active_component(components, 0);
  for (std::size_t k = 0; k < fixed_vertices.size(); ++k) {
    fixed[fixed_vertices[k]] = 1;
    u[fixed_vertices[k]] = fixed_values[k];
    active_component[component[fixed_vertices[k]]] = 1;
  }
  std::vector<int> free_index(n, -1);
  int free_count = 0;
  for (int v = 0; v < n; ++v)
    if (!fixed[v] && active_component[component[v]]) free_index[v] = free_count++;
  if (free_count == 0) return u;
  // L_FF u_F = -L_FB u_B
  std::vector<double> rhs(free_count, 0.0);
  for (int col = 0; col < laplacian.outerSize(); ++col) {
    if (!fixed[col] || u[col] == 0) continue;
    for (Eigen::SparseMatrix<double>::InnerIterator it(laplacian, col); it; ++it)
      if (free_index[it.row()] >= 0) rhs[free_index[it.row()]] -= it.value() * u[col];
  }
  detail::CholmodFactor factor(detail::reduced_lower(laplacian, free_index, free_count));
  factor.solve(rhs);
  for (int v = 0; v < n; ++v)
    if (free_index[v] >= 0) u[v] = rhs[free_index[v]];
  return u;
}

Eigen::VectorXd per_pair_field(const Eigen::SparseMatrix<double>& laplacian, const std::vector<VertexPair>& pairs) {
  Eigen::VectorXd field = Eigen::VectorXd::Zero(laplacian.rows());
  double mu_sum = 0;
  for (const VertexPair& p : pairs) {
    if (p.foreground == p.background) continue;
    field += p.mu * dirichlet_field(laplacian, {p.foreground, p.background}, {1.0, 0.0});
    mu_sum += p.mu;
  }
  if (mu_sum > 0) field /= mu_sum;
  return field;
}

void naive_constraints(const std::vector<VertexPair>& pairs, std::vector<int>& fixed_vertices,
                       std::vector<double>& fixed_values) {
  std::map<int, int> role;  // 1 foreground, 2 background, 3 both (left free)
  for (const VertexPair& p : pairs) {
    role[p.foreground] |= 1;
    role[p.background] |= 2;
  }
  fixed_vertices.clear();
  fixed_values.clear();
  for (const auto& [v, r] : role)
    if (r != 3) fixed_vertices.push_back(v), fixed_values.push_back(r == 1 ? 1.0 : 0.0);
}

Eigen::VectorXd naive_field(const Eigen::SparseMatrix<double>& laplacian, const std::vector<VertexPair>& pairs) {
  std::vector<int> vertices;
  std::vector<double> values;
  naive_constraints(pairs, vertices, values);
  return dirichlet_field(laplacian, vertices, values);
}

}  // namespace icutter
