#pragma once
// Linear multi-point constraints eliminated by condensation: u = T u_r, where the reduced
// unknowns u_r are every dof that is not a slave and each slave dof is a fixed linear
// combination of non-slave dofs, u_s = sum_m c_sm u_m (dual mortar mesh tying: d_S = D^-1 M d_M).
// Reduced residual T^T R, reduced tangent T^T K T: symmetric positive definite stays so.
//
// The congruence T^T K T is prepared once per pattern of K (prepare(): the patterns of C = K T
// and K_r = T^T C); afterwards reduce() fills the values column by column with no allocation and
// no search (a row -> position scratch array per thread), one multiply-add per (entry of K,
// entry of T's column) and per (entry of C, entry of T's row): a slave dof tied to m masters
// costs O(m), not O(m^2), per matrix entry, and no per-entry plan is stored. The columns are
// computed in parallel (OpenMP), the same to the bit on any thread count.
#include <span>
#include <vector>

#include "mortise/fem/sparsity.h"

namespace mortise::solver {

/// One term of u_slave = sum coefficient * u_master.
struct TieTerm {
  Index slave_dof;
  Index master_dof;
  double coefficient;
};

class TieCondensation {
 public:
  TieCondensation() = default;
  /// Throws mortise::Error if a master dof is itself a slave (chained constraints), naming both
  /// (as dofs and nodes, 3 dofs per node).
  TieCondensation(Index n_full, std::span<const TieTerm> ties);

  Index n_full() const { return static_cast<Index>(reduced_index_.size()); }
  Index n_reduced() const { return n_reduced_; }
  bool empty() const { return n_reduced_ == n_full(); }
  /// Reduced index of a full dof, -1 for a slave dof.
  Index reduced_index(Index full_dof) const { return reduced_index_[full_dof]; }
  /// T (n_full x n_reduced).
  const fem::SparseMatrix& transformation() const { return T_; }

  /// u = T u_r.
  void expand(const fem::Vector& u_reduced, fem::Vector& u_full) const;
  /// The reduced unknowns of a full state (slave entries dropped).
  void restrict(const fem::Vector& u_full, fem::Vector& u_reduced) const;
  /// R_r = T^T R.
  void reduce(const fem::Vector& R_full, fem::Vector& R_reduced) const;

  /// Plans the reduction of matrices with K_pattern's structure; returns the reduced pattern.
  const fem::SparseMatrix& prepare(const fem::SparseMatrix& K_pattern);
  /// K_r = T^T K T for K with the prepared structure; K_r must have reduced_pattern()'s
  /// structure (its values are overwritten). With `columns` (one flag per reduced unknown), only
  /// the columns j with columns[j] != 0 are computed and the others are zero: a process of a
  /// distributed solve needs of a symmetric K_r only the columns of its own unknowns.
  void reduce(const fem::SparseMatrix& K, fem::SparseMatrix& K_reduced,
              std::span<const char> columns = {}) const;
  const fem::SparseMatrix& reduced_pattern() const { return pattern_; }

 private:
  Index n_reduced_ = 0;
  std::vector<Index> reduced_index_;
  std::vector<Index> row_begin_;  ///< T's rows (full dof -> its terms), CSR
  std::vector<Index> row_column_;
  std::vector<double> row_value_;
  fem::SparseMatrix T_, T_transpose_;
  fem::SparseMatrix pattern_;
  Eigen::Index planned_nnz_ = -1;
  mutable fem::SparseMatrix C_;  ///< K T (scratch of reduce())
  /// Per thread: row -> storage index in the current column, or -1 (scratch of reduce()).
  mutable std::vector<std::vector<int>> positions_;
};

}  // namespace mortise::solver
