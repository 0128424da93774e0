#include "mortise/fem/pattern_sum.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

namespace mortise::fem {
namespace {

SparseMatrix random_sparse(Index rows, Index cols, double density, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1), v(-1, 1);
  std::vector<Eigen::Triplet<double>> t;
  for (Index j = 0; j < cols; ++j)
    for (Index i = 0; i < rows; ++i)
      if (u(rng) < density) t.emplace_back(i, j, v(rng));
  SparseMatrix m(rows, cols);
  m.setFromTriplets(t.begin(), t.end());
  m.makeCompressed();
  return m;
}

Eigen::MatrixXd embedded(const SparseMatrix& A, Index n) {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, n);
  d.topLeftCorner(A.rows(), A.cols()) = Eigen::MatrixXd(A);
  return d;
}

TEST(PatternSum, GrownPatternIsTheUnionAndHoldsTheSum) {
  const Index n = 60, m = 50;  // A at the top left, smaller than the system
  const SparseMatrix A = random_sparse(m, m, 0.2, 1);
  const SparseMatrix B = random_sparse(n, n, 0.05, 2);
  Pattern p;
  grow_pattern(p, n, n, A, B);
  SparseMatrix S;
  adopt_pattern(p, S);
  EXPECT_TRUE(has_pattern(S, p));
  EXPECT_EQ(S.norm(), 0.0);
  // Exactly the union: an entry of S's pattern is an entry of A or of B.
  Eigen::MatrixXd mask = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < A.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(A, j); it; ++it) mask(it.row(), j) = 1;
  for (int j = 0; j < B.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(B, j); it; ++it) mask(it.row(), j) = 1;
  EXPECT_EQ(static_cast<double>(S.nonZeros()), mask.sum());
  for (int j = 0; j < S.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(S, j); it; ++it) EXPECT_EQ(mask(it.row(), j), 1.0);
  ASSERT_TRUE(sum_into_pattern(A, B, S));
  EXPECT_EQ((Eigen::MatrixXd(S) - (embedded(A, n) + Eigen::MatrixXd(B))).cwiseAbs().maxCoeff(),
            0.0);
  // Values are rewritten, not accumulated: a second sum gives the same.
  ASSERT_TRUE(sum_into_pattern(A, B, S));
  EXPECT_EQ((Eigen::MatrixXd(S) - (embedded(A, n) + Eigen::MatrixXd(B))).cwiseAbs().maxCoeff(),
            0.0);
}

TEST(PatternSum, AnEntryOutsideThePatternIsReportedAndGrowingKeepsTheOldEntries) {
  const Index n = 40;
  const SparseMatrix A = random_sparse(n, n, 0.1, 3);
  const SparseMatrix B1 = random_sparse(n, n, 0.05, 4);
  const SparseMatrix B2 = random_sparse(n, n, 0.05, 5);  // another contact state
  Pattern p;
  grow_pattern(p, n, n, A, B1);
  SparseMatrix S;
  adopt_pattern(p, S);
  ASSERT_TRUE(sum_into_pattern(A, B1, S));
  EXPECT_FALSE(sum_into_pattern(A, B2, S));  // B2 has entries B1 has not
  const std::size_t before = p.inner.size();
  grow_pattern(p, n, n, A, B2);
  EXPECT_GT(p.inner.size(), before);
  adopt_pattern(p, S);
  ASSERT_TRUE(sum_into_pattern(A, B2, S));
  EXPECT_EQ((Eigen::MatrixXd(S) - (Eigen::MatrixXd(A) + Eigen::MatrixXd(B2))).cwiseAbs().maxCoeff(),
            0.0);
  ASSERT_TRUE(sum_into_pattern(A, B1, S));  // the union still holds the first state
  EXPECT_FALSE(has_pattern(SparseMatrix(A), p));
}

TEST(PatternSum, GrowingPatternKeepsTheUnionAcrossStatesAndRestartsOnANewSize) {
  const Index n = 30;
  const SparseMatrix A = random_sparse(n, n, 0.1, 8);
  const SparseMatrix B1 = random_sparse(n, n, 0.05, 9), B2 = random_sparse(n, n, 0.05, 10);
  Pattern p;
  SparseMatrix S;
  sum_in_growing_pattern(p, A, B1, S);
  EXPECT_EQ((S - SparseMatrix(A + B1)).norm(), 0.0);
  sum_in_growing_pattern(p, A, B2, S);  // grows
  EXPECT_EQ((S - SparseMatrix(A + B2)).norm(), 0.0);
  const std::size_t united = p.inner.size();
  SparseMatrix fresh;  // a new matrix (Newton's next step) gets the kept pattern
  sum_in_growing_pattern(p, A, B1, fresh);
  EXPECT_TRUE(has_pattern(fresh, p));
  EXPECT_EQ(p.inner.size(), united);
  EXPECT_EQ((fresh - SparseMatrix(A + B1)).norm(), 0.0);
  const SparseMatrix C = random_sparse(n + 5, n + 5, 0.05, 11);  // another system size
  sum_in_growing_pattern(p, A, C, S);
  EXPECT_EQ(p.rows, n + 5);
  EXPECT_EQ((Eigen::MatrixXd(S) - (embedded(A, n + 5) + Eigen::MatrixXd(C))).cwiseAbs().maxCoeff(),
            0.0);
}

TEST(PatternSum, SameValuesOnAnyThreadCount) {
  const Index n = 6000;  // above the threading threshold
  const SparseMatrix A = random_sparse(n, n, 0.002, 6);
  const SparseMatrix B = random_sparse(n, n, 0.0005, 7);
  Pattern p;
  grow_pattern(p, n, n, A, B);
  SparseMatrix S1, S2;
  adopt_pattern(p, S1);
  adopt_pattern(p, S2);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  ASSERT_TRUE(sum_into_pattern(A, B, S1));
  omp_set_num_threads(4);
  ASSERT_TRUE(sum_into_pattern(A, B, S2));
  omp_set_num_threads(threads);
  for (Index k = 0; k < S1.nonZeros(); ++k) ASSERT_EQ(S1.valuePtr()[k], S2.valuePtr()[k]);
  const SparseMatrix sum = A + B;
  EXPECT_EQ((S1 - sum).norm(), 0.0);
}

}  // namespace
}  // namespace mortise::fem
