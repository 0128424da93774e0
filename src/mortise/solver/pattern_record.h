#pragma once
// The sparsity structure of the matrix a symbolic analysis (or a copied matrix) was made for,
// compared entry by entry: a new pattern with the same size and entry count is noticed.
#include <algorithm>
#include <vector>

#include "mortise/fem/sparsity.h"

namespace mortise::solver {

struct PatternRecord {
  Eigen::Index rows = -1;
  std::vector<int> outer, inner;

  bool matches(const fem::SparseMatrix& A) const {
    if (rows != A.rows() || static_cast<Eigen::Index>(inner.size()) != A.nonZeros()) return false;
    return std::equal(outer.begin(), outer.end(), A.outerIndexPtr()) &&
           std::equal(inner.begin(), inner.end(), A.innerIndexPtr());
  }
  void record(const fem::SparseMatrix& A) {
    rows = A.rows();
    outer.assign(A.outerIndexPtr(), A.outerIndexPtr() + A.outerSize() + 1);
    inner.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
  }
};

}  // namespace mortise::solver
