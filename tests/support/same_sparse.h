#pragma once
// Header-only (include as "../support/same_sparse.h"): whether two sparse matrices are the same
// bit for bit (sizes, structure in storage order, values), for the tests that require a result
// to be exactly another's (threads, processes).
#include <Eigen/SparseCore>

namespace mortise::test {

template <typename Scalar, int Options, typename StorageIndex>
bool same_sparse(const Eigen::SparseMatrix<Scalar, Options, StorageIndex>& a,
                 const Eigen::SparseMatrix<Scalar, Options, StorageIndex>& b) {
  using Matrix = Eigen::SparseMatrix<Scalar, Options, StorageIndex>;
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.nonZeros() != b.nonZeros()) return false;
  for (Eigen::Index r = 0; r < a.outerSize(); ++r) {
    typename Matrix::InnerIterator ia(a, r), ib(b, r);
    for (; ia && ib; ++ia, ++ib)
      if (ia.index() != ib.index() || ia.value() != ib.value()) return false;
    if (ia || ib) return false;
  }
  return true;
}

}  // namespace mortise::test
