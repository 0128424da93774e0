#include "mortise/solver/blas_info.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "../support/grid_matrix.h"
#include "mortise/solver/linear_solver.h"

namespace mortise::solver {
namespace {

// CHOLMOD (through LinearSolver) brings libblas.so.3 in at load time; factorising a 3-D
// Laplacian large enough to have real supernodes makes sure the BLAS is also called.
void factorise_laplacian() {
  const fem::SparseMatrix A = test::grid_laplacian(12);
  const fem::Vector x_exact = fem::Vector::LinSpaced(A.rows(), 1.0, 2.0);
  const fem::Vector b = A * x_exact;
  LinearSolver solver(LinearSolverKind::cholmod);
  solver.factorize(A, true);
  fem::Vector x;
  solver.solve(b, x);
  ASSERT_LT((x - x_exact).norm(), 1e-10 * x_exact.norm());
}

TEST(BlasInfo, FindsTheLoadedBlasLibrary) {
  factorise_laplacian();
  const BlasInfo info = blas_info();
  ASSERT_FALSE(info.path.empty()) << info.name;
  EXPECT_TRUE(std::filesystem::path(info.path).is_absolute()) << info.path;
  EXPECT_TRUE(std::filesystem::exists(info.path)) << info.path;
  EXPECT_FALSE(info.name.empty());
}

// scripts/setup.sh installs OpenBLAS and selects it as libblas.so.3: the reference BLAS makes
// CHOLMOD several times slower, so running on it is a setup error this test reports.
TEST(BlasInfo, TheBlasSelectedBySetupIsOptimised) {
  factorise_laplacian();
  const BlasInfo info = blas_info();
  EXPECT_TRUE(info.optimised) << info.name << " at " << info.path
                              << ": run scripts/setup.sh (selects OpenBLAS)";
}

}  // namespace
}  // namespace mortise::solver
