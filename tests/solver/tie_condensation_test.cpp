// Condensation of linear ties u = T u_r: the planned congruence T^T K T equals a sparse
// product, vectors reduce and expand consistently, chained ties are refused.
#include "mortise/solver/tie_condensation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "mortise/base/error.h"

namespace mortise::solver {
namespace {

// A chain of 6 nodes with random symmetric 3x3 blocks.
fem::SparseMatrix chain_matrix(Index n_nodes) {
  fem::SparsityBuilder builder(n_nodes);
  for (Index i = 0; i + 1 < n_nodes; ++i) {
    const Index pair[2] = {i, i + 1};
    builder.add_clique(pair);
  }
  fem::SparseMatrix K = builder.build();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  for (int j = 0; j < K.outerSize(); ++j)
    for (fem::SparseMatrix::InnerIterator it(K, j); it; ++it) it.valueRef() = d(rng);
  return fem::SparseMatrix(K + fem::SparseMatrix(K.transpose()));
}

// Node 3 = (node 1 + node 2) / 2 (all components); node 4 x = 0.25 node 0 x + 0.75 node 5 x.
std::vector<TieTerm> ties() {
  std::vector<TieTerm> t;
  for (int c = 0; c < 3; ++c) {
    t.push_back({9 + c, 3 + c, 0.5});
    t.push_back({9 + c, 6 + c, 0.5});
  }
  t.push_back({12, 0, 0.25});
  t.push_back({12, 15, 0.75});
  return t;
}

TEST(TieCondensation, PlannedCongruenceEqualsTheSparseProduct) {
  const fem::SparseMatrix K = chain_matrix(6);
  const std::vector<TieTerm> terms = ties();
  TieCondensation c(18, terms);
  EXPECT_EQ(c.n_reduced(), 18 - 4);
  EXPECT_EQ(c.reduced_index(9), -1);
  fem::SparseMatrix K_r = c.prepare(K);
  c.reduce(K, K_r);
  const fem::SparseMatrix& T = c.transformation();
  const Eigen::MatrixXd reference = Eigen::MatrixXd(fem::SparseMatrix(T.transpose()) * K * T);
  EXPECT_LT((Eigen::MatrixXd(K_r) - reference).norm(), 1e-14 * reference.norm());
  // The plan stays valid for new values with the same pattern.
  fem::SparseMatrix K2 = K;
  K2.coeffs() *= -2.0;
  c.reduce(K2, K_r);
  EXPECT_LT((Eigen::MatrixXd(K_r) + 2.0 * reference).norm(), 1e-13 * reference.norm());

  // Vectors: u = T u_r, restrict drops the slaves, reduce = T^T.
  fem::Vector u_r = fem::Vector::LinSpaced(c.n_reduced(), -1.0, 2.0), u, back, R_r;
  c.expand(u_r, u);
  EXPECT_LT((u - T * u_r).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(u[9], 0.5 * (u[3] + u[6]));
  EXPECT_DOUBLE_EQ(u[12], 0.25 * u[0] + 0.75 * u[15]);
  c.restrict(u, back);
  EXPECT_EQ(back, u_r);
  const fem::Vector R = fem::Vector::LinSpaced(18, 0.5, 3.0);
  c.reduce(R, R_r);
  EXPECT_LT((R_r - fem::SparseMatrix(T.transpose()) * R).norm(), 1e-14);
}

// A long chain with every third node tied to its neighbours: enough columns for every thread.
TEST(TieCondensation, ThreadedReductionIsTheSameOnAnyThreadCount) {
  const Index n_nodes = 3000;
  const fem::SparseMatrix K = chain_matrix(n_nodes);
  std::vector<TieTerm> terms;
  for (Index node = 1; node + 1 < n_nodes; node += 3)
    for (int c = 0; c < 3; ++c) {
      terms.push_back({3 * node + c, 3 * (node - 1) + c, 0.3});
      terms.push_back({3 * node + c, 3 * (node + 1) + c, 0.7});
    }
  TieCondensation c(3 * n_nodes, terms);
  const fem::SparseMatrix pattern = c.prepare(K);
  const int threads = omp_get_max_threads();
  fem::SparseMatrix one = pattern, many = pattern;
  omp_set_num_threads(1);
  c.reduce(K, one);
  omp_set_num_threads(4);  // more threads than cores: the columns interleave
  c.reduce(K, many);
  omp_set_num_threads(threads);
  ASSERT_EQ(one.nonZeros(), many.nonZeros());
  for (Index p = 0; p < one.nonZeros(); ++p)
    ASSERT_EQ(one.valuePtr()[p], many.valuePtr()[p]) << "entry " << p;
  const fem::SparseMatrix& T = c.transformation();
  const fem::SparseMatrix reference = fem::SparseMatrix(T.transpose()) * K * T;
  EXPECT_LT((many - reference).norm(), 1e-13 * reference.norm());

  // Only the flagged columns (a process's own, in a distributed solve); the others are zero.
  std::vector<char> columns(static_cast<std::size_t>(c.n_reduced()), 0);
  for (Index j = 0; j < c.n_reduced(); j += 2) columns[static_cast<std::size_t>(j)] = 1;
  fem::SparseMatrix some = many;  // stale values everywhere: the others must come out zero
  c.reduce(K, some, columns);
  double max_flagged = 0, max_other = 0;
  for (Index j = 0; j < some.outerSize(); ++j)
    for (fem::SparseMatrix::InnerIterator it(some, j); it; ++it) {
      if (columns[static_cast<std::size_t>(j)])
        max_flagged = std::max(max_flagged, std::abs(it.value() - many.coeff(it.row(), j)));
      else
        max_other = std::max(max_other, std::abs(it.value()));
    }
  EXPECT_EQ(max_flagged, 0.0);
  EXPECT_EQ(max_other, 0.0);
}

TEST(TieCondensation, ChainedTiesAreRefused) {
  std::vector<TieTerm> t = ties();
  t.push_back({15, 9, 1.0});  // dof 15 is a master of dof 12 and depends on the tied dof 9
  EXPECT_THAT([&] { TieCondensation(18, t); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("tied itself")));
}

}  // namespace
}  // namespace mortise::solver
