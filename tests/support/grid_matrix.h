#pragma once
// Header-only (include as "../support/grid_matrix.h": it needs no test-support library): the
// 7-point finite-difference Laplacian on an m x m x m grid, a sparse SPD matrix with real
// supernodes for the linear-solver tests, plus `convection` times a one-sided difference in x
// (non-symmetric if non-zero).
#include <vector>

#include "mortise/fem/sparsity.h"

namespace mortise::test {

inline fem::SparseMatrix grid_laplacian(int m, double convection = 0.0) {
  const auto id = [m](int i, int j, int k) { return (k * m + j) * m + i; };
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        const int p = id(i, j, k);
        t.emplace_back(p, p, 6.0 + convection);
        if (i > 0) t.emplace_back(p, id(i - 1, j, k), -1.0 - convection);
        if (i + 1 < m) t.emplace_back(p, id(i + 1, j, k), -1.0);
        if (j > 0) t.emplace_back(p, id(i, j - 1, k), -1.0);
        if (j + 1 < m) t.emplace_back(p, id(i, j + 1, k), -1.0);
        if (k > 0) t.emplace_back(p, id(i, j, k - 1), -1.0);
        if (k + 1 < m) t.emplace_back(p, id(i, j, k + 1), -1.0);
      }
  fem::SparseMatrix A(m * m * m, m * m * m);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

}  // namespace mortise::test
