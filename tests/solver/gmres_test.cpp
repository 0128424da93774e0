#include "mortise/solver/gmres.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace mortise::solver {
namespace {

// A well-conditioned unsymmetric matrix: the identity, a random perturbation and a skew part.
Eigen::MatrixXd test_matrix(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n) * 4.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) += u(rng) / std::sqrt(static_cast<double>(n));
  return A;
}

TEST(Fgmres, ConvergesToTheSolutionWithoutAPreconditioner) {
  const int n = 80;
  const Eigen::MatrixXd A = test_matrix(n, 1);
  const Eigen::VectorXd x_exact = Eigen::VectorXd::LinSpaced(n, -1, 2);
  const Eigen::VectorXd b = A * x_exact;
  fem::Vector x;
  GmresSettings s;
  s.tolerance = 1e-12 * b.norm();
  s.max_iterations = 200;
  s.restart = 5;  // several cycles
  const GmresResult r = fgmres([&](const fem::Vector& v, fem::Vector& w) { w = A * v; },
                               [](const fem::Vector& v, fem::Vector& w) { w = v; }, b, x, s);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 5);
  EXPECT_LE(r.residual, s.tolerance);
  EXPECT_LT((x - x_exact).norm(), 1e-10 * x_exact.norm());
}

TEST(Fgmres, TheExactInverseAsPreconditionerTakesOneIteration) {
  const int n = 50;
  const Eigen::MatrixXd A = test_matrix(n, 2);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(A);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
  fem::Vector x;
  GmresSettings s;
  s.tolerance = 1e-12 * b.norm();
  const GmresResult r =
      fgmres([&](const fem::Vector& v, fem::Vector& w) { w = A * v; },
             [&](const fem::Vector& v, fem::Vector& w) { w = lu.solve(v); }, b, x, s);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_LT((A * x - b).norm(), 1e-12 * b.norm());
}

TEST(Fgmres, APreconditionerThatChangesBetweenApplicationsStillConverges) {
  // Flexible GMRES: an inexact inner solve (a few Jacobi sweeps, their count varying) is fine.
  const int n = 60;
  const Eigen::MatrixXd A = test_matrix(n, 3);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, 1, 3);
  int calls = 0;
  const auto jacobi = [&](const fem::Vector& v, fem::Vector& w) {
    w = v.cwiseQuotient(A.diagonal());
    for (int k = 0; k < 1 + (calls++ % 3); ++k) w += (v - A * w).cwiseQuotient(A.diagonal());
  };
  fem::Vector x;
  GmresSettings s;
  s.tolerance = 1e-11 * b.norm();
  s.max_iterations = 100;
  const GmresResult r =
      fgmres([&](const fem::Vector& v, fem::Vector& w) { w = A * v; }, jacobi, b, x, s);
  EXPECT_TRUE(r.converged);
  EXPECT_LT((A * x - b).norm(), 1e-11 * b.norm());
}

TEST(Fgmres, ReportsWhenTheIterationBudgetIsNotEnough) {
  const int n = 80;
  const Eigen::MatrixXd A = test_matrix(n, 4);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
  fem::Vector x;
  GmresSettings s;
  s.tolerance = 1e-14;
  s.max_iterations = 3;
  const GmresResult r = fgmres([&](const fem::Vector& v, fem::Vector& w) { w = A * v; },
                               [](const fem::Vector& v, fem::Vector& w) { w = v; }, b, x, s);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_NEAR(r.residual, (b - A * x).norm(), 1e-12);
  EXPECT_LT(r.residual, b.norm());  // it still reduced the residual
}

}  // namespace
}  // namespace mortise::solver
