#include "mortise/solver/tie_condensation.h"

#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

#include "mortise/base/error.h"

namespace mortise::solver {

TieCondensation::TieCondensation(Index n_full, std::span<const TieTerm> ties) {
  std::vector<char> is_slave(n_full, 0);
  for (const TieTerm& t : ties) {
    MORTISE_CHECK(
        t.slave_dof >= 0 && t.slave_dof < n_full && t.master_dof >= 0 && t.master_dof < n_full,
        "internal error: tie {} -> {} outside the {} dofs", t.slave_dof, t.master_dof, n_full);
    is_slave[t.slave_dof] = 1;
  }
  for (const TieTerm& t : ties)
    MORTISE_CHECK(!is_slave[t.master_dof],
                  "tied dof {} (node {}) depends on dof {} (node {}) which is tied itself: "
                  "crossing interfaces need the crosspoint treatment (crosspoints: auto)",
                  t.slave_dof, t.slave_dof / 3, t.master_dof, t.master_dof / 3);
  reduced_index_.assign(n_full, -1);
  for (Index d = 0; d < n_full; ++d)
    if (!is_slave[d]) reduced_index_[d] = n_reduced_++;

  // T's rows: identity for unknowns, the ties for slaves.
  std::vector<Index> count(n_full, 0);
  for (Index d = 0; d < n_full; ++d)
    if (!is_slave[d]) count[d] = 1;
  for (const TieTerm& t : ties)
    if (t.coefficient != 0.0) ++count[t.slave_dof];
  row_begin_.assign(n_full + 1, 0);
  for (Index d = 0; d < n_full; ++d) row_begin_[d + 1] = row_begin_[d] + count[d];
  row_column_.resize(row_begin_.back());
  row_value_.resize(row_begin_.back());
  std::vector<Index> fill(row_begin_.begin(), row_begin_.end() - 1);
  for (Index d = 0; d < n_full; ++d)
    if (!is_slave[d]) {
      row_column_[fill[d]] = reduced_index_[d];
      row_value_[fill[d]++] = 1.0;
    }
  for (const TieTerm& t : ties)
    if (t.coefficient != 0.0) {
      row_column_[fill[t.slave_dof]] = reduced_index_[t.master_dof];
      row_value_[fill[t.slave_dof]++] = t.coefficient;
    }
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(row_begin_.back());
  for (Index d = 0; d < n_full; ++d)
    for (Index k = row_begin_[d]; k < row_begin_[d + 1]; ++k)
      triplets.emplace_back(d, row_column_[k], row_value_[k]);
  T_.resize(n_full, n_reduced_);
  T_.setFromTriplets(triplets.begin(), triplets.end());  // sums duplicate terms
  T_transpose_ = T_.transpose();
}

void TieCondensation::expand(const fem::Vector& u_reduced, fem::Vector& u_full) const {
  u_full.resize(n_full());
  for (Index d = 0; d < n_full(); ++d) {
    double s = 0.0;
    for (Index k = row_begin_[d]; k < row_begin_[d + 1]; ++k)
      s += row_value_[k] * u_reduced[row_column_[k]];
    u_full[d] = s;
  }
}

void TieCondensation::restrict(const fem::Vector& u_full, fem::Vector& u_reduced) const {
  u_reduced.resize(n_reduced_);
  for (Index d = 0; d < n_full(); ++d)
    if (reduced_index_[d] >= 0) u_reduced[reduced_index_[d]] = u_full[d];
}

void TieCondensation::reduce(const fem::Vector& R_full, fem::Vector& R_reduced) const {
  R_reduced.setZero(n_reduced_);
  for (Index d = 0; d < n_full(); ++d)
    for (Index k = row_begin_[d]; k < row_begin_[d + 1]; ++k)
      R_reduced[row_column_[k]] += row_value_[k] * R_full[d];
}

namespace {

/// The pattern of A B with values 0 (structural: no cancellation drops an entry), rows sorted
/// in each column. Symbolic only: column j is the union of A's columns k over the entries
/// (k, j) of B (no copies of A and B, no products of values).
fem::SparseMatrix product_pattern(const fem::SparseMatrix& A, const fem::SparseMatrix& B) {
  MORTISE_ASSERT(A.isCompressed() && B.isCompressed() && A.cols() == B.rows(),
                 "product_pattern: compressed, conforming matrices");
  const Index n = B.cols();
  const int* a_outer = A.outerIndexPtr();
  const int* a_inner = A.innerIndexPtr();
  const int* b_outer = B.outerIndexPtr();
  const int* b_inner = B.innerIndexPtr();
  std::vector<int> outer(static_cast<std::size_t>(n) + 1, 0);
  std::vector<int> inner;
  inner.reserve(static_cast<std::size_t>(A.nonZeros()) + static_cast<std::size_t>(B.nonZeros()));
  std::vector<Index> seen(static_cast<std::size_t>(A.rows()), -1);
  for (Index j = 0; j < n; ++j) {
    const std::size_t begin = inner.size();
    for (int q = b_outer[j]; q < b_outer[j + 1]; ++q) {
      const int k = b_inner[q];
      for (int p = a_outer[k]; p < a_outer[k + 1]; ++p) {
        const int i = a_inner[p];
        if (seen[i] != j) {
          seen[i] = j;
          inner.push_back(i);
        }
      }
    }
    std::sort(inner.begin() + static_cast<std::ptrdiff_t>(begin), inner.end());
    MORTISE_CHECK(inner.size() <= static_cast<std::size_t>(std::numeric_limits<int>::max()),
                  "the condensed matrix has more than 2^31 - 1 entries");
    outer[j + 1] = static_cast<int>(inner.size());
  }
  fem::SparseMatrix out(A.rows(), n);
  out.resizeNonZeros(static_cast<Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), out.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), out.innerIndexPtr());
  out.coeffs().setZero();
  return out;
}

}  // namespace

const fem::SparseMatrix& TieCondensation::prepare(const fem::SparseMatrix& K_pattern) {
  MORTISE_CHECK(K_pattern.rows() == n_full() && K_pattern.cols() == n_full(),
                "internal error: a {}x{} matrix for {} condensed dofs", K_pattern.rows(),
                K_pattern.cols(), n_full());
  C_ = product_pattern(K_pattern, T_);
  pattern_ = product_pattern(T_transpose_, C_);
  positions_.clear();  // sized for the thread count by reduce()
  planned_nnz_ = K_pattern.nonZeros();
  return pattern_;
}

void TieCondensation::reduce(const fem::SparseMatrix& K, fem::SparseMatrix& K_reduced,
                             std::span<const char> columns) const {
  MORTISE_CHECK(K.nonZeros() == planned_nnz_,
                "internal error: the matrix to condense does not have the prepared pattern");
  MORTISE_CHECK(columns.empty() || static_cast<Index>(columns.size()) == n_reduced_,
                "internal error: {} column flags for {} reduced unknowns", columns.size(),
                n_reduced_);
  MORTISE_ASSERT(K_reduced.nonZeros() == pattern_.nonZeros(), "reduced matrix pattern mismatch");
  const auto wanted = [&](Index j) { return columns.empty() || columns[j] != 0; };
  // Columns are independent (each writes only its own entries of C and K_r, with the same
  // operations in the same order on any thread): threaded, and the same to the bit on any
  // thread count. One row -> position scratch array per thread, kept between calls.
  const int n_threads = std::max(1, omp_get_max_threads());
  const auto scratch_size = static_cast<std::size_t>(std::max(n_full(), n_reduced_));
  if (static_cast<int>(positions_.size()) < n_threads)
    positions_.resize(static_cast<std::size_t>(n_threads));
  for (std::vector<int>& p : positions_)
    if (p.size() != scratch_size) p.assign(scratch_size, -1);
  const auto mark = [](std::vector<int>& position, const fem::SparseMatrix& m, Index j) {
    for (int p = m.outerIndexPtr()[j]; p < m.outerIndexPtr()[j + 1]; ++p)
      position[m.innerIndexPtr()[p]] = p;
  };
  const auto unmark = [](std::vector<int>& position, const fem::SparseMatrix& m, Index j) {
    for (int p = m.outerIndexPtr()[j]; p < m.outerIndexPtr()[j + 1]; ++p)
      position[m.innerIndexPtr()[p]] = -1;
  };
  double* c = C_.valuePtr();
  const double* k = K.valuePtr();
  double* out = K_reduced.valuePtr();
#pragma omp parallel num_threads(n_threads)
  {
    std::vector<int>& position = positions_[static_cast<std::size_t>(omp_get_thread_num())];
    // C(:, j) = sum over T's column j of t K(:, b).
#pragma omp for schedule(dynamic, 256)
    for (Index j = 0; j < n_reduced_; ++j) {
      std::fill(c + C_.outerIndexPtr()[j], c + C_.outerIndexPtr()[j + 1], 0.0);
      if (!wanted(j)) continue;
      mark(position, C_, j);
      for (fem::SparseMatrix::InnerIterator t(T_, j); t; ++t) {
        const Index b = t.row();
        for (int p = K.outerIndexPtr()[b]; p < K.outerIndexPtr()[b + 1]; ++p)
          c[position[K.innerIndexPtr()[p]]] += t.value() * k[p];
      }
      unmark(position, C_, j);
    }
    // K_r(:, j) = sum over C's column j of C(a, j) T(a, :)^T.
#pragma omp for schedule(dynamic, 256)
    for (Index j = 0; j < n_reduced_; ++j) {
      std::fill(out + pattern_.outerIndexPtr()[j], out + pattern_.outerIndexPtr()[j + 1], 0.0);
      if (!wanted(j)) continue;
      mark(position, pattern_, j);
      for (int p = C_.outerIndexPtr()[j]; p < C_.outerIndexPtr()[j + 1]; ++p) {
        const Index a = C_.innerIndexPtr()[p];
        for (Index r = row_begin_[a]; r < row_begin_[a + 1]; ++r)
          out[position[row_column_[r]]] += row_value_[r] * c[p];
      }
      unmark(position, pattern_, j);
    }
  }
}

}  // namespace mortise::solver
