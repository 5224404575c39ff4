// The fast averaged field (ALGORITHM.md, "The fast way to the same numbers").
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <string>

#include "cholmod_handle.h"
#include "icutter/field.h"
#include "icutter/status.h"

namespace icutter {

struct HarmonicSolver::Impl {
  int n = 0;
  std::vector<int> component;  // #V
  int component_count = 0;
  std::vector<int> reduced;   // #V: index in the grounded system, -1 for grounded vertices
  std::vector<int> position;  // #reduced: position of a reduced index in the factor (P^-1)
  std::vector<int> parent;    // elimination tree of the factor, -1 at roots
  // first_descendant[j]: the smallest position in j's subtree. In a postordered tree (CHOLMOD
  // postorders by default) the subtree is exactly the positions first_descendant[j] .. j.
  std::vector<int> first_descendant;
  bool postordered = false;
  std::unique_ptr<detail::CholmodFactor> factor;

  // Workspace for the sparse forward solves, reused between strokes.
  mutable std::vector<double> work;
  mutable std::vector<int> path_a, path_b, merged;
  mutable std::vector<double> zbuf, rhs;
  // Workspace of the blocked solve: per factor position, its slot in the union of paths (-1
  // between calls); per slot, the node, its range of right-hand sides and their values.
  mutable std::vector<int> slot_of, union_nodes, range_lo, range_hi, offset, sources;
  mutable std::vector<double> block;

  bool is_ancestor_or_self(int j, int p) const { return first_descendant[j] <= p && p <= j; }

  struct FieldTerms;
  FieldTerms field_terms(const std::vector<VertexPair>& pairs, const std::vector<int>& extra_sources) const;
  // forward_done: the forward solves of every fixed vertex are already in `block` (made for
  // the averaged field of pairs over the same vertices), so none are made again.
  FieldTerms dirichlet_terms(const std::vector<int>& fixed_vertices, const std::vector<double>& fixed_values,
                             bool forward_done = false) const;
  // The fields of several terms that share one set of forward solves, with one backward
  // pass over the factor for all of them.
  std::vector<Eigen::VectorXd> fields_from(const std::vector<const FieldTerms*>& terms) const;
  Eigen::VectorXd field_from(const FieldTerms& terms) const { return std::move(fields_from({&terms})[0]); }
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs_full) const;  // HarmonicSolver::solve

  // The elimination tree (parent: the first row below the diagonal), the first descendant of
  // every node, and whether the tree is postordered (every subtree the contiguous range
  // first_descendant[j] .. j).
  void index_tree() {
    const int kept = factor->size();
    parent.assign(kept, -1);
    for (int j = 0; j < kept; ++j)
      if (const detail::FactorColumn col = factor->column(j); col.count > 1) parent[j] = col.rows[1];
    first_descendant.resize(kept);
    std::iota(first_descendant.begin(), first_descendant.end(), 0);
    std::vector<int> subtree(kept, 1);
    for (int j = 0; j < kept; ++j)
      if (const int p = parent[j]; p >= 0) {
        first_descendant[p] = std::min(first_descendant[p], first_descendant[j]);
        subtree[p] += subtree[j];
      }
    postordered = true;
    for (int j = 0; j < kept && postordered; ++j) postordered = j - first_descendant[j] + 1 == subtree[j];
  }

  // Effective resistance R and x_b of every pair (see resistance()), from the forward
  // solves G y_s = e_s for every distinct pair vertex s in one pass over the union of their
  // elimination-tree paths: each factor column is read once and applied to the right-hand
  // sides nonzero there, which are a contiguous range when the sources are sorted (postorder).
  void resistances(const std::vector<VertexPair>& pairs, std::vector<double>& R, std::vector<double>& xb) const {
    sources.clear();
    for (const VertexPair& p : pairs)
      for (int v : {p.foreground, p.background})
        if (const int pos = factor_position(v); pos >= 0) sources.push_back(pos);
    std::sort(sources.begin(), sources.end());
    sources.erase(std::unique(sources.begin(), sources.end()), sources.end());
    auto rank_of = [&](int pos) {
      return pos < 0 ? -1 : static_cast<int>(std::lower_bound(sources.begin(), sources.end(), pos) - sources.begin());
    };
    // The union of the paths, ascending (children before parents).
    union_nodes.clear();
    for (int s : sources)
      for (int j = s; j >= 0 && slot_of[j] < 0; j = parent[j]) slot_of[j] = 0, union_nodes.push_back(j);
    std::sort(union_nodes.begin(), union_nodes.end());
    const std::size_t m = union_nodes.size();
    range_lo.resize(m);
    range_hi.resize(m);
    offset.resize(m + 1);
    offset[0] = 0;
    for (std::size_t k = 0; k < m; ++k) {
      const int j = union_nodes[k];
      slot_of[j] = static_cast<int>(k);
      range_lo[k] = rank_of(first_descendant[j]);
      range_hi[k] = static_cast<int>(std::upper_bound(sources.begin(), sources.end(), j) - sources.begin());
      offset[k + 1] = offset[k] + (range_hi[k] - range_lo[k]);
    }
    block.assign(offset[m], 0.0);
    for (std::size_t r = 0; r < sources.size(); ++r) {
      const int k = slot_of[sources[r]];
      block[offset[k] + r - range_lo[k]] = 1;
    }
    for (std::size_t k = 0; k < m; ++k) {
      const int j = union_nodes[k], lo = range_lo[k], width = range_hi[k] - lo;
      double* yj = block.data() + offset[k];
      const detail::FactorColumn col = factor->column(j);
      const double d = col.values[0];
      for (int t = 0; t < width; ++t) yj[t] /= d;
      for (int q = 1; q < col.count; ++q) {
        const int ki = slot_of[col.rows[q]];  // an ancestor of j: in the union, its range holds j's
        double* yi = block.data() + offset[ki] + (lo - range_lo[ki]);
        const double l = col.values[q];
        for (int t = 0; t < width; ++t) yi[t] -= l * yj[t];
      }
    }
    // y_s at slot k, or 0 where s is not below it.
    auto y = [&](int k, int r) {
      return r >= range_lo[k] && r < range_hi[k] ? block[offset[k] + r - range_lo[k]] : 0.0;
    };
    R.assign(pairs.size(), 0.0);
    xb.assign(pairs.size(), 0.0);
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      // A vertex alone (the sources averaged_field_at and dirichlet_field ride along): R and
      // x_b are 0, and only its forward solve was wanted.
      if (pairs[i].foreground == pairs[i].background) continue;
      const int pf = factor_position(pairs[i].foreground), pb = factor_position(pairs[i].background);
      const int rf = rank_of(pf), rb = rank_of(pb);
      // z = y_f - y_b over path(f), then over the part of path(b) that is not above f.
      double zz = 0, yb_z = 0;
      for (int j = pf; j >= 0; j = parent[j]) {
        const int k = slot_of[j];
        const double yf = y(k, rf), ybj = rb >= 0 ? y(k, rb) : 0.0, z = yf - ybj;
        zz += z * z;
        yb_z += ybj * z;
      }
      for (int j = pb; j >= 0 && (pf < 0 || !is_ancestor_or_self(j, pf)); j = parent[j]) {
        const double ybj = y(slot_of[j], rb);
        zz += ybj * ybj;
        yb_z -= ybj * ybj;
      }
      R[i] = zz;
      xb[i] = yb_z;
    }
    for (int j : union_nodes) slot_of[j] = -1;
  }

  // The fields G^-T y for y = sum_s weight[s] y_s, the y_s being the forward solves that
  // resistances() left in `block` (weight per source, in the order of `sources`), one per
  // weight vector. CHOLMOD's full solve would redo the forward half, which is nonzero only
  // on the union of the sources' paths; the backward half reads every column once (x_j =
  // (y_j - sum_i G_ij x_i) / G_jj, the rows i below j already known), for every field at
  // once: the factor's memory, not the arithmetic, is what a pass costs. Returns x per
  // factor position, the fields interleaved (x[j * #weights + w]).
  const std::vector<double>& backward_from_sources(const std::vector<const std::vector<double>*>& weights) const {
    const int kept = factor->size(), width = static_cast<int>(weights.size());
    std::vector<double>& x = rhs;
    x.assign(static_cast<std::size_t>(kept) * width, 0.0);
    for (std::size_t k = 0; k < union_nodes.size(); ++k) {
      const double* yk = block.data() + offset[k];
      for (int w = 0; w < width; ++w) {
        double sum = 0;
        for (int r = range_lo[k]; r < range_hi[k]; ++r) sum += (*weights[w])[r] * yk[r - range_lo[k]];
        x[static_cast<std::size_t>(union_nodes[k]) * width + w] = sum;
      }
    }
    // Isolated: a thread waiting here takes no unrelated work (another model's, in eval).
    tbb::this_task_arena::isolate([&] {
      switch (width) {
        case 1:
          backward_forest<1>(0, kept - 1, x);
          break;
        case 2:
          backward_forest<2>(0, kept - 1, x);
          break;
        default:
          throw Error(Status::NumericalFailure, "backward solve: at most two fields at once");
      }
    });
    return x;
  }

  // Column j of the backward solve of W interleaved fields, once every ancestor of j is done.
  template <int W>
  void backward_column(int j, std::vector<double>& x) const {
    const detail::FactorColumn col = factor->column(j);
    double sum[W];
    for (int w = 0; w < W; ++w) sum[w] = x[static_cast<std::size_t>(j) * W + w];
    for (int q = 1; q < col.count; ++q) {
      const double l = col.values[q];
      const double* xi = x.data() + static_cast<std::size_t>(col.rows[q]) * W;
      for (int w = 0; w < W; ++w) sum[w] -= l * xi[w];
    }
    for (int w = 0; w < W; ++w) x[static_cast<std::size_t>(j) * W + w] = sum[w] / col.values[0];
  }

  // The backward solve over the whole subtrees that make up positions lo..hi (postorder:
  // the last is a root, its subtree first_descendant[hi]..hi, and so on leftwards). Sibling
  // subtrees share no rows, so they run in parallel once their parent is done: runs of
  // small ones as one sweep each, large ones as tasks (backward_subtree).
  template <int W>
  void backward_forest(int lo, int hi, std::vector<double>& x) const {
    tbb::task_group tasks;
    int small_hi = -1;  // a run of adjacent small subtrees, swept as one task
    auto flush_small = [&](int small_lo) {
      if (small_hi >= small_lo)
        tasks.run([this, small_lo, small_hi, &x] {
          for (int j = small_hi; j >= small_lo; --j) backward_column<W>(j, x);
        });
      small_hi = -1;
    };
    for (int root = hi; root >= lo; root = first_descendant[root] - 1) {
      if (!is_large(root)) {
        if (small_hi < 0) small_hi = root;
        continue;
      }
      flush_small(root + 1);
      tasks.run([this, root, &x] { backward_subtree<W>(root, x); });
    }
    flush_small(lo);
    tasks.wait();
  }

  static constexpr int kSerialBelow = 20000;  // nodes; smaller subtrees run in one sweep
  bool is_large(int root) const { return root - first_descendant[root] + 1 >= kSerialBelow; }

  // The subtree of `root`, down its chain of only children (and of only large children, the
  // small siblings handed off as one forest), so that recursion happens only where two or
  // more large subtrees branch: at most #columns / kSerialBelow levels deep.
  template <int W>
  void backward_subtree(int root, std::vector<double>& x) const {
    tbb::task_group side;  // the small siblings along the way
    for (int j = root;;) {
      backward_column<W>(j, x);
      if (j == first_descendant[j]) break;  // a leaf
      int large = -1, large_count = 0;
      for (int child = j - 1; child >= first_descendant[j]; child = first_descendant[child] - 1)
        if (is_large(child)) large = child, ++large_count;
      if (large_count != 1) {  // all small (one sweep) or several large (in parallel)
        backward_forest<W>(first_descendant[j], j - 1, x);
        break;
      }
      // One large child: its small siblings (before and after it) run beside it.
      if (large < j - 1) side.run([this, from = large + 1, to = j - 1, &x] { backward_forest<W>(from, to, x); });
      if (first_descendant[j] < first_descendant[large])
        side.run([this, from = first_descendant[j], to = first_descendant[large] - 1, &x] {
          backward_forest<W>(from, to, x);
        });
      j = large;
    }
    side.wait();
  }

  // The factor positions that G^-1 e touches for e nonzero at factor position p: its
  // elimination-tree path to the root, ascending.
  void tree_path(int p, std::vector<int>& path) const {
    path.clear();
    for (; p >= 0; p = parent[p]) path.push_back(p);
  }

  // Solves G y = b where b is nonzero only at the first entries of `nodes` (sorted
  // ascending, closed under elimination-tree parents); `work` holds b at those positions
  // on entry and y on return. Touches only those columns.
  void forward_solve(const std::vector<int>& nodes) const {
    for (int j : nodes) {
      const detail::FactorColumn col = factor->column(j);
      const double yj = work[j] / col.values[0];
      work[j] = yj;
      if (yj == 0) continue;
      for (int q = 1; q < col.count; ++q) work[col.rows[q]] -= col.values[q] * yj;
    }
  }

  int factor_position(int vertex) const {
    const int r = reduced[vertex];
    return r < 0 ? -1 : position[r];
  }

  // Effective resistance R = z.z and x_b = y_b.z for z = G^-1 P (e_f - e_b),
  // y_b = G^-1 P e_b (both forward solves with sparse right-hand sides).
  void resistance(int f, int b, double& R, double& xb) const {
    const int pf = factor_position(f), pb = factor_position(b);
    double yb_dot_z = 0, z_dot_z = 0;
    path_a.clear();
    path_b.clear();
    if (pf >= 0) tree_path(pf, path_a);
    if (pb >= 0) tree_path(pb, path_b);
    merged.clear();
    std::set_union(path_a.begin(), path_a.end(), path_b.begin(), path_b.end(), std::back_inserter(merged));
    // z
    if (pf >= 0) work[pf] += 1;
    if (pb >= 0) work[pb] -= 1;
    forward_solve(merged);
    std::vector<double>& z = zbuf;
    z.resize(merged.size());
    for (std::size_t k = 0; k < merged.size(); ++k) {
      z[k] = work[merged[k]];
      z_dot_z += z[k] * z[k];
      work[merged[k]] = 0;
    }
    // y_b, then its dot with z over path(b) (a subset of merged, both ascending).
    if (pb >= 0) {
      work[pb] = 1;
      forward_solve(path_b);
      std::size_t k = 0;
      for (int node : path_b) {
        while (merged[k] != node) ++k;
        yb_dot_z += work[node] * z[k];
        work[node] = 0;
      }
    }
    R = z_dot_z;
    xb = yb_dot_z;
  }
};

HarmonicSolver::HarmonicSolver(const Eigen::SparseMatrix<double>& laplacian) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.n = static_cast<int>(laplacian.rows());
  s.component_count = detail::matrix_components(laplacian, s.component);
  // Ground the first vertex of each component.
  std::vector<char> grounded_component(s.component_count, 0);
  s.reduced.assign(s.n, -1);
  int kept = 0;
  for (int v = 0; v < s.n; ++v) {
    if (!grounded_component[s.component[v]]) {
      grounded_component[s.component[v]] = 1;
      continue;
    }
    s.reduced[v] = kept++;
  }
  if (kept > 0) {
    s.factor = std::make_unique<detail::CholmodFactor>(detail::reduced_lower(laplacian, s.reduced, kept));
    const int* perm = s.factor->permutation();
    s.position.assign(kept, 0);
    for (int k = 0; k < kept; ++k) s.position[perm[k]] = k;
    s.index_tree();
    s.slot_of.assign(kept, -1);
  }
  s.work.assign(kept, 0.0);
}

HarmonicSolver::~HarmonicSolver() = default;
HarmonicSolver::HarmonicSolver(HarmonicSolver&&) noexcept = default;
HarmonicSolver& HarmonicSolver::operator=(HarmonicSolver&&) noexcept = default;

int HarmonicSolver::vertex_count() const {
  return impl_->n;
}
int HarmonicSolver::component_of(int vertex) const {
  return impl_->component[vertex];
}
int HarmonicSolver::component_count() const {
  return impl_->component_count;
}
std::size_t HarmonicSolver::factor_nonzeros() const {
  return impl_->factor ? impl_->factor->nonzeros() : 0;
}
std::size_t HarmonicSolver::factor_bytes() const {
  return impl_->factor ? impl_->factor->memory_bytes() : 0;
}
double HarmonicSolver::ordering_ms() const {
  return impl_->factor ? impl_->factor->analyze_ms() : 0;
}
double HarmonicSolver::factorization_ms() const {
  return impl_->factor ? impl_->factor->factorize_ms() : 0;
}

double HarmonicSolver::effective_resistance(int f, int b) const {
  if (f == b) return 0;
  if (impl_->component[f] != impl_->component[b])
    throw Error(Status::NumericalFailure, "effective resistance between different components");
  double R = 0, xb = 0;
  impl_->resistance(f, b, R, xb);
  return R;
}

Eigen::VectorXd HarmonicSolver::Impl::solve(const Eigen::VectorXd& rhs_full) const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  if (!factor) return x;
  std::vector<double>& b = rhs;  // reused between strokes
  b.resize(factor->size());
  for (int v = 0; v < n; ++v)
    if (reduced[v] >= 0) b[reduced[v]] = rhs_full[v];
  factor->solve(b);
  for (int v = 0; v < n; ++v)
    if (reduced[v] >= 0) x[v] = b[reduced[v]];
  return x;
}

Eigen::VectorXd HarmonicSolver::solve(const Eigen::VectorXd& rhs) const {
  return impl_->solve(rhs);
}

// The right-hand side of the averaged field, r = sum_i c_i (e_f - e_b) with c_i = mu_i /
// (R_i sum mu), and the constant per component that makes each pair's field 1 at T_f and
// 0 at T_b: what averaged_field and averaged_field_at share. With the forward solves of
// the pair vertices (resistances), r is a weight per source; else a dense vector.
struct HarmonicSolver::Impl::FieldTerms {
  bool from_sources = false;
  std::vector<double> weight;  // per source (from_sources)
  Eigen::VectorXd r;           // #V (else)
  std::vector<double> constant;
  std::vector<char> has_pair;
  bool any_pair() const { return std::find(has_pair.begin(), has_pair.end(), 1) != has_pair.end(); }
};

HarmonicSolver::Impl::FieldTerms HarmonicSolver::Impl::field_terms(const std::vector<VertexPair>& pairs,
                                                                   const std::vector<int>& extra_sources) const {
  FieldTerms t;
  double mu_sum = 0;
  for (const VertexPair& p : pairs)
    if (p.foreground != p.background) mu_sum += p.mu;
  t.constant.assign(component_count, 0.0);
  t.has_pair.assign(component_count, 0);
  if (mu_sum <= 0) return t;
  for (const VertexPair& p : pairs)
    if (p.foreground != p.background && component[p.foreground] != component[p.background])
      throw Error(Status::NumericalFailure, "a foreground/background pair spans two components");
  t.from_sources = factor && postordered;
  std::vector<double> resistance_of, background_value;
  if (t.from_sources) {
    // The extra vertices ride along as pairs of one vertex: their forward solves are made
    // with the pairs' (averaged_field_at reads them), their R and x_b are not used.
    std::vector<VertexPair> all = pairs;
    for (int v : extra_sources) all.push_back({v, v, 1.0});
    resistances(all, resistance_of, background_value);
  } else {
    for (const VertexPair& p : pairs) {
      double R = 0, xb = 0;
      if (p.foreground != p.background) resistance(p.foreground, p.background, R, xb);
      resistance_of.push_back(R);
      background_value.push_back(xb);
    }
  }
  // From the resistances' forward solves: r's weight per source (the forward half is their
  // weighted sum), then only the backward solve. Else CHOLMOD's full solve of r.
  if (t.from_sources)
    t.weight.assign(sources.size(), 0.0);
  else
    t.r = Eigen::VectorXd::Zero(n);
  auto add = [&](int vertex, double c) {
    if (!t.from_sources) {
      t.r[vertex] += c;
    } else if (const int pos = factor_position(vertex); pos >= 0) {
      t.weight[std::lower_bound(sources.begin(), sources.end(), pos) - sources.begin()] += c;
    }
  };
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const VertexPair& p = pairs[i];
    if (p.foreground == p.background) continue;
    const int comp = component[p.foreground];
    const double R = resistance_of[i], xb = background_value[i];
    if (!(R > 0) || !std::isfinite(R)) throw Error(Status::NumericalFailure, "a pair has no effective resistance");
    const double c = p.mu / (R * mu_sum);
    add(p.foreground, c), add(p.background, -c);
    t.constant[comp] -= c * xb;
    t.has_pair[comp] = 1;
  }
  return t;
}

// The whole fields from their terms: one backward solve of the sources' weights for all of
// them (the terms share their forward solves), or CHOLMOD's full solve of each r; each
// component with pairs shifted by its constant, the others 0 (one pass per field).
std::vector<Eigen::VectorXd> HarmonicSolver::Impl::fields_from(const std::vector<const FieldTerms*>& terms) const {
  std::vector<Eigen::VectorXd> fields(terms.size());
  auto shifted = [&](std::size_t i, auto&& solved) {
    const FieldTerms& t = *terms[i];
    fields[i].resize(n);
    for (int v = 0; v < n; ++v) {
      const int comp = component[v];
      fields[i][v] = t.has_pair[comp] ? solved(v) + t.constant[comp] : 0.0;
    }
  };
  std::vector<const std::vector<double>*> weights;
  std::vector<std::size_t> backward;  // the terms solved in the shared backward pass
  for (std::size_t i = 0; i < terms.size(); ++i) {
    if (!terms[i]->any_pair()) {
      fields[i] = Eigen::VectorXd::Zero(n);
    } else if (terms[i]->from_sources) {
      weights.push_back(&terms[i]->weight);
      backward.push_back(i);
    } else {
      const Eigen::VectorXd solved = solve(terms[i]->r);
      shifted(i, [&](int v) { return solved[v]; });
    }
  }
  if (!weights.empty()) {
    const std::vector<double>& x = backward_from_sources(weights);
    const std::size_t width = weights.size();
    for (std::size_t w = 0; w < width; ++w)
      shifted(backward[w], [&](int v) {
        return reduced[v] >= 0 ? x[static_cast<std::size_t>(position[reduced[v]]) * width + w] : 0.0;
      });
  }
  return fields;
}

// The Dirichlet field's terms. Per component with fixed vertices the unknowns are the
// charges q at its fixed vertices that are not grounded and its constant a; the equations
// are u_c = sum_c' K_cc' q_c' + a = value_c at every fixed vertex (K = L_g^-1 among them;
// the grounded vertex has x = 0, so u = a there) and, when the grounded vertex is free,
// sum q = 0: no current leaves through it, so u is harmonic there as well.
HarmonicSolver::Impl::FieldTerms HarmonicSolver::Impl::dirichlet_terms(const std::vector<int>& fixed_vertices,
                                                                       const std::vector<double>& fixed_values,
                                                                       bool forward_done) const {
  if (fixed_vertices.size() != fixed_values.size())
    throw Error(Status::IndexOutOfRange, "dirichlet_field: not one value per fixed vertex");
  FieldTerms t;
  t.constant.assign(component_count, 0.0);
  t.has_pair.assign(component_count, 0);
  std::map<int, double> fixed;  // by vertex; the last value of a vertex listed twice
  for (std::size_t i = 0; i < fixed_vertices.size(); ++i) {
    const int v = fixed_vertices[i];
    if (v < 0 || v >= n) throw Error(Status::IndexOutOfRange, "dirichlet_field: vertex " + std::to_string(v));
    fixed[v] = fixed_values[i];
  }
  if (fixed.empty()) return t;
  std::vector<int> charged;  // the fixed vertices with a factor position (not grounded)
  for (const auto& [v, value] : fixed) {
    t.has_pair[component[v]] = 1;
    if (factor_position(v) >= 0) charged.push_back(v);
  }
  const int k = static_cast<int>(charged.size());
  // K among the sources (the charged vertices, and with forward_done the other sources in
  // `block`), row rank[i] for charged[i].
  Eigen::MatrixXd K;
  std::vector<int> rank(k);
  t.from_sources = factor && postordered;
  if (t.from_sources && k > 0) {
    if (!forward_done) {
      std::vector<VertexPair> ones;
      for (int v : charged) ones.push_back({v, v, 1.0});
      std::vector<double> unused_r, unused_xb;
      resistances(ones, unused_r, unused_xb);  // the forward solves, in `block` by source
    }
    // K = sum over the paths' nodes of y y^T on the node's range of sources: a run of nodes
    // with one range (the separators high in the tree, below every source) is one product.
    K = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(sources.size()), static_cast<Eigen::Index>(sources.size()));
    const std::size_t m = union_nodes.size();
    for (std::size_t a = 0; a < m;) {
      std::size_t b = a + 1;
      while (b < m && range_lo[b] == range_lo[a] && range_hi[b] == range_hi[a]) ++b;
      const int lo = range_lo[a], width = range_hi[a] - lo;
      const Eigen::Map<const Eigen::MatrixXd> Y(block.data() + offset[a], width, static_cast<Eigen::Index>(b - a));
      K.block(lo, lo, width, width).selfadjointView<Eigen::Lower>().rankUpdate(Y);
      a = b;
    }
    K = K.selfadjointView<Eigen::Lower>();
    for (int i = 0; i < k; ++i) {
      const auto at = std::lower_bound(sources.begin(), sources.end(), factor_position(charged[i]));
      if (at == sources.end() || *at != factor_position(charged[i]))
        throw Error(Status::NumericalFailure, "dirichlet_field: a fixed vertex has no forward solve");
      rank[i] = static_cast<int>(at - sources.begin());
    }
    t.weight.assign(sources.size(), 0.0);
  } else {
    t.from_sources = false;
    K = Eigen::MatrixXd::Zero(k, k);
    t.r = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < k; ++i) {  // no forward solves to reuse: a full solve per vertex
      Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
      e[charged[i]] = 1;
      const Eigen::VectorXd x = solve(e);
      for (int j = 0; j < k; ++j) K(j, i) = x[charged[j]];
      rank[i] = i;
    }
  }
  // One dense system per component.
  std::map<int, std::vector<int>> members;  // component: indices into `charged`
  for (int i = 0; i < k; ++i) members[component[charged[i]]].push_back(i);
  for (int comp = 0; comp < component_count; ++comp) {
    if (!t.has_pair[comp]) continue;
    const std::vector<int>& in = members[comp];
    const int s = static_cast<int>(in.size());
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(s + 1, s + 1);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(s + 1);
    for (int r = 0; r < s; ++r) {
      for (int c = 0; c < s; ++c) A(r, c) = K(rank[in[r]], rank[in[c]]);
      A(r, s) = 1;
      rhs[r] = fixed.at(charged[in[r]]);
    }
    // The grounded vertex: fixed (u = a there) or free (the charges sum to 0).
    const auto grounded = std::find_if(fixed.begin(), fixed.end(), [&](const std::pair<const int, double>& f) {
      return component[f.first] == comp && factor_position(f.first) < 0;
    });
    if (grounded != fixed.end()) {
      A(s, s) = 1;
      rhs[s] = grounded->second;
    } else {
      A.row(s).head(s).setOnes();
    }
    const Eigen::VectorXd z = A.partialPivLu().solve(rhs);
    if (!z.allFinite())
      throw Error(Status::NumericalFailure, "dirichlet_field: the fixed vertices' system is singular");
    for (int r = 0; r < s; ++r) {
      if (t.from_sources)
        t.weight[rank[in[r]]] = z[r];
      else
        t.r[charged[in[r]]] = z[r];
    }
    t.constant[comp] = z[s];
  }
  return t;
}

Eigen::VectorXd HarmonicSolver::dirichlet_field(const std::vector<int>& fixed_vertices,
                                                const std::vector<double>& fixed_values) const {
  const Impl& s = *impl_;
  return s.field_from(s.dirichlet_terms(fixed_vertices, fixed_values));
}

Eigen::VectorXd HarmonicSolver::naive_field(const std::vector<VertexPair>& pairs) const {
  std::vector<int> vertices;
  std::vector<double> values;
  naive_constraints(pairs, vertices, values);
  return dirichlet_field(vertices, values);
}

void HarmonicSolver::averaged_and_naive_field(const std::vector<VertexPair>& pairs, Eigen::VectorXd& averaged,
                                              Eigen::VectorXd& naive) const {
  const Impl& s = *impl_;
  const Impl::FieldTerms averaged_terms = s.field_terms(pairs, {});
  std::vector<int> vertices;
  std::vector<double> values;
  naive_constraints(pairs, vertices, values);
  // The naive field's fixed vertices are pair vertices, whose forward solves the averaged
  // field's terms just made (when they come from sources; else each is solved afresh).
  std::optional<Impl::FieldTerms> naive_terms;
  try {
    naive_terms = s.dirichlet_terms(vertices, values, averaged_terms.from_sources);
  } catch (const Error&) {  // the averaged field is still made
  }
  if (!naive_terms) {
    averaged = s.field_from(averaged_terms);
    naive.resize(0);
    return;
  }
  std::vector<Eigen::VectorXd> both = s.fields_from({&averaged_terms, &*naive_terms});
  averaged = std::move(both[0]);
  naive = std::move(both[1]);
}

Eigen::VectorXd HarmonicSolver::averaged_field(const std::vector<VertexPair>& pairs) const {
  const Impl& s = *impl_;
  return s.field_from(s.field_terms(pairs, {}));
}

std::vector<double> HarmonicSolver::averaged_field_at(const std::vector<VertexPair>& pairs,
                                                      const std::vector<int>& vertices) const {
  const Impl& s = *impl_;
  const Impl::FieldTerms t = s.field_terms(pairs, vertices);
  std::vector<double> values(vertices.size(), 0.0);
  if (!t.any_pair()) return values;
  if (!t.from_sources) {  // no forward solves to read: the whole field, from the same terms
    const Eigen::VectorXd field = s.field_from(t);
    for (std::size_t q = 0; q < vertices.size(); ++q) values[q] = field[vertices[q]];
    return values;
  }
  // F(v) = (G^-1 P e_v) . (G^-1 P r) + constant: the forward solves alone, the dot over
  // the path of v (where G^-1 P e_v is nonzero), r's forward half per slot of the union.
  const std::size_t m = s.union_nodes.size();
  std::vector<double> forward_r(m, 0.0);
  for (std::size_t k = 0; k < m; ++k) {
    const double* yk = s.block.data() + s.offset[k];
    for (int r = s.range_lo[k]; r < s.range_hi[k]; ++r) forward_r[k] += t.weight[r] * yk[r - s.range_lo[k]];
  }
  for (std::size_t q = 0; q < vertices.size(); ++q) {
    const int v = vertices[q], comp = s.component[v];
    if (!t.has_pair[comp]) continue;
    double dot = 0;
    if (const int pv = s.factor_position(v); pv >= 0) {
      const int rv = static_cast<int>(std::lower_bound(s.sources.begin(), s.sources.end(), pv) - s.sources.begin());
      for (int j = pv; j >= 0; j = s.parent[j]) {
        const int k =
            static_cast<int>(std::lower_bound(s.union_nodes.begin(), s.union_nodes.end(), j) - s.union_nodes.begin());
        if (rv >= s.range_lo[k] && rv < s.range_hi[k]) dot += s.block[s.offset[k] + rv - s.range_lo[k]] * forward_r[k];
      }
    }
    values[q] = dot + t.constant[comp];
  }
  return values;
}

}  // namespace icutter
