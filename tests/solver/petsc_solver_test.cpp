// The PETSc linear solvers (mumps, gamg, hypre) on one process: they solve what UMFPACK solves
// (direct to round-off, Krylov to its tolerance), the rigid-body near-null space makes GAMG
// converge in fewer iterations on elasticity, a new pattern is copied again, failures are
// errors with a message, an unused PETSc option is reported. In a build without PETSc, asking
// for them is a clear error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "../support/asan_mpi_options.h"
#include "../support/grid_matrix.h"
#include "mortise/base/error.h"
#include "mortise/base/log.h"
#include "mortise/solver/linear_solver.h"

namespace mortise::solver {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using test::grid_laplacian;

/// A 3D elastic lattice: axial springs between every node of an m^3 grid and its 26
/// neighbours, 3 unknowns per node, held on the face x = 0. Without the support its null space
/// is the six rigid-body modes, the near-null space AMG must know.
struct Lattice {
  fem::SparseMatrix K;
  std::vector<double> coordinates;  // 3 per node
};

Lattice spring_lattice(int m) {
  Lattice lattice;
  const auto id = [m](int i, int j, int k) { return (k * m + j) * m + i; };
  const int n_nodes = m * m * m;
  lattice.coordinates.resize(3 * static_cast<std::size_t>(n_nodes));
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        double* x = &lattice.coordinates[3 * static_cast<std::size_t>(id(i, j, k))];
        x[0] = i;
        x[1] = j;
        x[2] = k;
      }
  std::vector<Eigen::Triplet<double>> t;
  const auto spring = [&](int a, int b) {
    Eigen::Vector3d d;
    for (int c = 0; c < 3; ++c)
      d[c] = lattice.coordinates[3 * static_cast<std::size_t>(b) + c] -
             lattice.coordinates[3 * static_cast<std::size_t>(a) + c];
    d.normalize();
    const Eigen::Matrix3d k = d * d.transpose();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        t.emplace_back(3 * a + r, 3 * a + c, k(r, c));
        t.emplace_back(3 * b + r, 3 * b + c, k(r, c));
        t.emplace_back(3 * a + r, 3 * b + c, -k(r, c));
        t.emplace_back(3 * b + r, 3 * a + c, -k(r, c));
      }
  };
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i)
        for (int dk = -1; dk <= 1; ++dk)
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
              const int i2 = i + di, j2 = j + dj, k2 = k + dk;
              if (i2 < 0 || j2 < 0 || k2 < 0 || i2 >= m || j2 >= m || k2 >= m) continue;
              if (id(i2, j2, k2) <= id(i, j, k)) continue;
              spring(id(i, j, k), id(i2, j2, k2));
            }
  fem::SparseMatrix K(3 * n_nodes, 3 * n_nodes);
  K.setFromTriplets(t.begin(), t.end());
  // Support: the nodes at x = 0 get identity rows and columns (as Newton imposes them).
  for (int j = 0; j < K.outerSize(); ++j)
    for (fem::SparseMatrix::InnerIterator it(K, j); it; ++it) {
      const bool fixed_row = lattice.coordinates[3 * (it.row() / 3)] == 0.0;
      const bool fixed_col = lattice.coordinates[3 * (it.col() / 3)] == 0.0;
      if (fixed_row || fixed_col) it.valueRef() = (it.row() == it.col()) ? 1.0 : 0.0;
    }
  K.makeCompressed();
  lattice.K = K;
  return lattice;
}

NearNullSpace rigid_modes(const std::vector<double>& x) {
  NearNullSpace space;
  space.block_size = 3;
  const auto n = static_cast<Eigen::Index>(x.size());
  for (int mode = 0; mode < 6; ++mode) {
    fem::Vector v = fem::Vector::Zero(n);
    for (Eigen::Index i = 0; i < n / 3; ++i) {
      const Eigen::Vector3d p(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      if (mode < 3) {
        u[mode] = 1;
      } else {
        Eigen::Vector3d axis = Eigen::Vector3d::Zero();
        axis[mode - 3] = 1;
        u = axis.cross(p);
      }
      v.segment<3>(3 * i) = u;
    }
    space.vectors.push_back(v);
  }
  return space;
}

fem::Vector random_vector(Eigen::Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  fem::Vector v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

LinearSolverSettings settings(LinearSolverKind kind, double rtol = 1e-10,
                              std::string options = {}) {
  LinearSolverSettings s;
  s.kind = kind;
  s.rtol = rtol;
  s.petsc_options = std::move(options);
  return s;
}

class PetscSolvers : public ::testing::TestWithParam<LinearSolverKind> {
 protected:
  void SetUp() override {
    if (!petsc_available()) GTEST_SKIP() << "this build has no PETSc";
  }
};

TEST_P(PetscSolvers, SolveWhatUmfpackSolves) {
  for (const double convection : {0.0, 0.7}) {
    const bool symmetric = convection == 0.0;
    const fem::SparseMatrix A = grid_laplacian(9, convection);
    const fem::Vector b = random_vector(A.rows(), 3);
    fem::Vector x_ref, x;
    LinearSolver reference(LinearSolverKind::umfpack);
    reference.factorize(A, symmetric);
    reference.solve(b, x_ref);
    LinearSolver solver(settings(GetParam()));
    fem::SparseMatrix M = A;  // changed in place below
    solver.factorize(M, symmetric);
    solver.solve(b, x);
    EXPECT_EQ(solver.backend(), name(GetParam()));
    const double tolerance = is_iterative(GetParam()) ? 1e-8 : 1e-12;
    EXPECT_LT((A * x - b).norm(), tolerance * b.norm()) << "convection " << convection;
    EXPECT_LT((x - x_ref).norm(), 100 * tolerance * x_ref.norm()) << "convection " << convection;
    if (is_iterative(GetParam())) {
      EXPECT_GT(solver.times().krylov_iterations, 0);
    } else {
      EXPECT_EQ(solver.times().krylov_iterations, 0);
    }
    // New values in the same matrix: refreshed (or, symmetric, used in place), not set up as
    // a new pattern.
    M.coeffs() *= 2.0;
    solver.factorize(M, symmetric);
    solver.solve(b, x);
    EXPECT_LT((2.0 * (A * x) - b).norm(), tolerance * b.norm());
    EXPECT_EQ(solver.times().n_symbolic, 1);
    EXPECT_EQ(solver.times().n_numeric, 2);
    // Another matrix object with the same pattern and values: set up anew (a symmetric matrix
    // is used in place, so its storage must be the one factorised).
    const fem::SparseMatrix A3 = M;
    solver.factorize(A3, symmetric);
    solver.solve(b, x);
    EXPECT_LT((A3 * x - b).norm(), tolerance * b.norm());
    EXPECT_EQ(solver.times().n_symbolic, symmetric ? 2 : 1);
  }
}

TEST_P(PetscSolvers, ANewPatternWithTheSameCountIsCopiedAgain) {
  // Two matrices with the same size and entry count, different patterns.
  fem::SparseMatrix A1 = grid_laplacian(5, 0.0), A2 = A1;
  std::vector<Eigen::Triplet<double>> t1, t2;
  for (int j = 0; j < A1.outerSize(); ++j)
    for (fem::SparseMatrix::InnerIterator it(A1, j); it; ++it) {
      t1.emplace_back(it.row(), it.col(), it.value());
      t2.emplace_back(it.row(), it.col(), it.value());
    }
  t1.emplace_back(0, 60, 0.3);
  t1.emplace_back(60, 0, 0.3);
  t2.emplace_back(2, 77, 0.3);
  t2.emplace_back(77, 2, 0.3);
  A1.setFromTriplets(t1.begin(), t1.end());
  A2.setFromTriplets(t2.begin(), t2.end());
  A1.makeCompressed();
  A2.makeCompressed();
  ASSERT_EQ(A1.nonZeros(), A2.nonZeros());
  LinearSolver solver(settings(GetParam()));
  const fem::Vector b = random_vector(A1.rows(), 5);
  fem::Vector x;
  solver.factorize(A1, true);
  solver.solve(b, x);
  EXPECT_LT((A1 * x - b).norm(), 1e-8 * b.norm());
  solver.factorize(A2, true);
  solver.solve(b, x);
  EXPECT_LT((A2 * x - b).norm(), 1e-8 * b.norm());
  EXPECT_EQ(solver.times().n_symbolic, 2);
}

INSTANTIATE_TEST_SUITE_P(Kinds, PetscSolvers,
                         ::testing::Values(LinearSolverKind::mumps, LinearSolverKind::gamg,
                                           LinearSolverKind::hypre),
                         [](const auto& param_info) {
                           return std::string(name(param_info.param));
                         });

class PetscSolver : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!petsc_available()) GTEST_SKIP() << "this build has no PETSc";
  }
};

TEST_F(PetscSolver, RigidBodyModesSpeedUpGamgOnElasticity) {
  const Lattice lattice = spring_lattice(12);
  const fem::Vector b = random_vector(lattice.K.rows(), 7);
  int iterations[2] = {0, 0};
  for (int with_modes = 0; with_modes < 2; ++with_modes) {
    LinearSolver solver(settings(LinearSolverKind::gamg, 1e-10));
    if (with_modes) solver.set_near_null_space(rigid_modes(lattice.coordinates));
    fem::Vector x;
    solver.factorize(lattice.K, true);
    solver.solve(b, x);
    EXPECT_LT((lattice.K * x - b).norm(), 1e-10 * b.norm());
    iterations[with_modes] = solver.times().krylov_iterations;
  }
  // Measured: 17 CG iterations with the modes against 51 without (m = 12).
  EXPECT_LT(iterations[1], 0.6 * iterations[0])
      << "with modes " << iterations[1] << ", without " << iterations[0];
}

TEST_F(PetscSolver, StopsAtTheNewtonTargetAndRespectsUserTolerances) {
  const fem::SparseMatrix A = grid_laplacian(10, 0.0);
  const fem::Vector b = random_vector(A.rows(), 11);
  fem::Vector x;
  LinearSolver tight(settings(LinearSolverKind::gamg, 1e-12));
  tight.factorize(A, true);
  tight.solve(b, x);
  const int tight_iterations = tight.times().krylov_iterations;
  // Newton needs |R| <= 1e-3 |b| only: the solve stops at a tenth of that, earlier.
  LinearSolver loose(settings(LinearSolverKind::gamg, 1e-12));
  loose.factorize(A, true);
  loose.solve(b, x, 1e-3 * b.norm());
  EXPECT_LE((A * x - b).norm(), 1e-4 * b.norm());
  EXPECT_LT(loose.times().krylov_iterations, tight_iterations);
  // The user's -ksp_max_it wins over max_iterations: 1 iteration cannot converge.
  LinearSolver capped(settings(LinearSolverKind::gamg, 1e-12, "-ksp_max_it 1"));
  capped.factorize(A, true);
  EXPECT_THAT([&] { capped.solve(b, x); },
              ThrowsMessage<Error>(HasSubstr("did not converge (DIVERGED_ITS) in 1 iterations")));
}

TEST_F(PetscSolver, SingularMatrixIsAnError) {
  fem::SparseMatrix A = grid_laplacian(4, 0.0);
  for (int j = 0; j < A.outerSize(); ++j)
    for (fem::SparseMatrix::InnerIterator it(A, j); it; ++it)
      if (it.row() == 5 || it.col() == 5) it.valueRef() = 0.0;
  LinearSolver solver(settings(LinearSolverKind::mumps));
  const fem::Vector b = fem::Vector::Ones(A.rows());
  fem::Vector x;
  EXPECT_THAT(
      [&] {
        solver.factorize(A, false);
        solver.solve(b, x);
      },
      ThrowsMessage<Error>(HasSubstr("singular")));
}

TEST_F(PetscSolver, UnusedOptionIsReportedOnce) {
  log::set_level(log::Level::normal);
  const fem::SparseMatrix A = grid_laplacian(4, 0.0);
  LinearSolver solver(settings(LinearSolverKind::gamg, 1e-10, "-pc_gamg_treshold 0.05"));
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  solver.factorize(A, true);
  solver.factorize(A, true);
  std::fflush(nullptr);
  const std::string out =
      ::testing::internal::GetCapturedStdout() + ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(out, HasSubstr("PETSc option -pc_gamg_treshold 0.05 was not used"));
  EXPECT_EQ(out.find("was not used"), out.rfind("was not used")) << out;
}

TEST(PetscUnavailable, AskingForAPetscSolverIsAClearError) {
  if (petsc_available()) GTEST_SKIP() << "this build has PETSc";
  EXPECT_THAT([] { LinearSolver solver(settings(LinearSolverKind::gamg)); },
              ThrowsMessage<Error>(HasSubstr("needs PETSc, and this build of Mortise has none")));
}

}  // namespace
}  // namespace mortise::solver
