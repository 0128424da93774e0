// The PETSc linear solvers on one process pass the examples' checks (examples_test.cpp runs
// them with the default solver).
#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "../support/asan_mpi_options.h"
#include "mortise/solver/linear_solver.h"
#include "run_example.h"

namespace mortise {
namespace {

using example_test::run_example;

// The PETSc linear solvers (one process) pass the examples' checks: MUMPS everywhere, the
// AMG-preconditioned Krylov solvers (CG, or GMRES for the non-symmetric condensed contact
// tangent) on the problems without saddle points.
class ExamplePetsc
    : public ::testing::TestWithParam<std::tuple<const char*, solver::LinearSolverKind>> {};

TEST_P(ExamplePetsc, RunsAndPassesItsChecks) {
  if (!solver::petsc_available()) GTEST_SKIP() << "this build has no PETSc";
  run_example(std::get<0>(GetParam()), std::nullopt, std::get<1>(GetParam()));
}

std::string petsc_example_name(
    const ::testing::TestParamInfo<std::tuple<const char*, solver::LinearSolverKind>>& info) {
  std::string n = std::get<0>(info.param);
  for (char& c : n)
    if (c == '/') c = '_';
  return n + "_" + std::string(solver::name(std::get<1>(info.param)));
}

INSTANTIATE_TEST_SUITE_P(Iterative, ExamplePetsc,
                         ::testing::Combine(::testing::Values("cantilever",
                                                              "uniaxial_compression_neohooke",
                                                              "curved_tie/curved_tie_hex20",
                                                              "contact_patch/contact_patch_hex8"),
                                            ::testing::Values(solver::LinearSolverKind::mumps,
                                                              solver::LinearSolverKind::gamg,
                                                              solver::LinearSolverKind::hypre)),
                         petsc_example_name);
INSTANTIATE_TEST_SUITE_P(Iterative20, ExamplePetsc,
                         ::testing::Combine(::testing::Values("contact_patch/contact_patch_hex20"),
                                            ::testing::Values(solver::LinearSolverKind::mumps,
                                                              solver::LinearSolverKind::gamg)),
                         petsc_example_name);

// GMRES + BoomerAMG on the hex20 patch test's condensed system with point, line and surface
// multipliers (the default there before issue 25). With mortar, the default now, hypre's GMRES
// breaks down (DIVERGED_BREAKDOWN in the first iteration of every cutback).
class ExamplePetscPointLineSurface
    : public ::testing::TestWithParam<std::tuple<const char*, solver::LinearSolverKind>> {};

TEST_P(ExamplePetscPointLineSurface, RunsAndPassesItsChecks) {
  if (!solver::petsc_available()) GTEST_SKIP() << "this build has no PETSc";
  run_example(std::get<0>(GetParam()), contact::Formulation::point_line_surface,
              std::get<1>(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(Iterative, ExamplePetscPointLineSurface,
                         ::testing::Combine(::testing::Values("contact_patch/contact_patch_hex20"),
                                            ::testing::Values(solver::LinearSolverKind::hypre)),
                         petsc_example_name);
INSTANTIATE_TEST_SUITE_P(
    SaddlePoint, ExamplePetsc,
    ::testing::Combine(::testing::Values("contact_patch/contact_patch_hex8_pls_saddle"),
                       ::testing::Values(solver::LinearSolverKind::mumps)),
    petsc_example_name);

}  // namespace
}  // namespace mortise
