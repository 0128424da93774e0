#pragma once
// The PETSc backends of LinearSolver (mumps, gamg, hypre), on one process: the system matrix is
// copied into a PETSc AIJ matrix (compressed rows, built once per sparsity pattern, then only
// its values are refreshed) and solved by a KSP:
//  * mumps: no Krylov iteration (KSPPREONLY), MUMPS's Cholesky (LDL^T, so symmetric indefinite
//    saddle points work too) for a symmetric matrix, its LU otherwise;
//  * gamg / hypre: CG for a symmetric matrix, GMRES(100) otherwise, preconditioned by GAMG
//    (smoothed aggregation, the near-null space given) or hypre's BoomerAMG (nodal systems
//    coarsening with the block size given).
// PETSc (and MPI, as a singleton process when not started by mpirun) is initialised on first
// use and finalised at exit; its signal handlers are not installed, its errors become
// mortise::Error. In a build without PETSc the constructor throws a clear Error.
#include <memory>
#include <string_view>

#include "mortise/solver/linear_solver.h"

namespace mortise::solver {

class PetscSolver {
 public:
  explicit PetscSolver(const LinearSolverSettings& settings);
  ~PetscSolver();
  PetscSolver(const PetscSolver&) = delete;
  PetscSolver& operator=(const PetscSolver&) = delete;

  /// Copies A (its pattern only when it changed) and sets the factorisation / preconditioner up.
  void factorize(const fem::SparseMatrix& A, bool symmetric, LinearSolverTimes& times);
  void solve(const fem::Vector& b, fem::Vector& x, double residual_target,
             LinearSolverTimes& times);
  void set_near_null_space(NearNullSpace space);
  void set_row_ownership(RowOwnership ownership);
  std::string_view backend() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mortise::solver
