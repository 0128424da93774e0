#pragma once
// Linear solvers behind one small interface. Serial sparse direct solvers (SuiteSparse, always
// built): CHOLMOD (supernodal Cholesky) for symmetric positive definite systems, UMFPACK (LU)
// otherwise; the symbolic analysis is redone only when the matrix's sparsity pattern differs
// from the one analysed last (compared entry by entry, so a new pattern with the same size and
// count is noticed); each Newton iteration refactorises numerically. Through PETSc (builds with
// MORTISE_WITH_PETSC, solver/petsc_solver.h): MUMPS (direct), and Krylov methods (CG for
// symmetric, GMRES otherwise) preconditioned by algebraic multigrid, PETSc's GAMG or hypre's
// BoomerAMG, with the rigid-body modes as near-null space.
#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "mortise/fem/sparsity.h"

namespace mortise::solver {

enum class LinearSolverKind : unsigned char {
  automatic,  ///< CHOLMOD if the matrix is symmetric positive definite, else UMFPACK
  cholmod,
  umfpack,
  mumps,  ///< PETSc + MUMPS: Cholesky (LDL^T) if the matrix is symmetric, else LU
  gamg,   ///< PETSc: CG (symmetric) or GMRES, preconditioned by smoothed-aggregation AMG (GAMG)
  hypre,  ///< PETSc: CG (symmetric) or GMRES, preconditioned by hypre's BoomerAMG
};
inline constexpr std::array all_linear_solver_kinds = {
    LinearSolverKind::automatic, LinearSolverKind::cholmod, LinearSolverKind::umfpack,
    LinearSolverKind::mumps,     LinearSolverKind::gamg,    LinearSolverKind::hypre};

/// Input-file name: "auto", "cholmod", "umfpack", "mumps", "gamg", "hypre".
std::string_view name(LinearSolverKind kind);
/// Whether the solver runs through PETSc (mumps, gamg, hypre).
bool uses_petsc(LinearSolverKind kind);
/// Whether the solver is iterative (Krylov + AMG: gamg, hypre).
bool is_iterative(LinearSolverKind kind);
/// Whether this build of Mortise has PETSc (CMake option MORTISE_WITH_PETSC).
bool petsc_available();

/// How the linear systems are solved (input: solver.linear).
struct LinearSolverSettings {
  LinearSolverKind kind = LinearSolverKind::automatic;
  /// Krylov solvers: converged when |b - A x| <= max(rtol |b|, 0.1 * the Newton target |R|)
  /// (the residual Newton must reach at this iteration), so an inexact solve never holds the
  /// Newton iteration back: each Newton step reduces its residual by at least 1/rtol.
  double rtol = 1e-10;
  int max_iterations = 1000;  ///< Krylov iterations per solve
  /// Further PETSc options for this solver ("-ksp_monitor -pc_gamg_threshold 0.02"); they
  /// override Mortise's settings. An option PETSc did not use is reported as a warning.
  std::string petsc_options;
};

/// Near-null space of the operator for algebraic multigrid: the rigid-body modes of elasticity
/// (zero on multiplier unknowns). `block_size` > 1: the unknowns come in nodal blocks of that
/// size (3 displacement components), which the AMG aggregates together.
struct NearNullSpace {
  int block_size = 1;
  std::vector<fem::Vector> vectors;
};

/// Which process owns which rows of the system, for the distributed PETSc solvers on several
/// processes: owner[k] owns rows block_size * k .. block_size * (k + 1) - 1. PETSc numbers the
/// rows process by process (each process's in increasing order); the solver maps b and x.
/// Without one, the rows are split into equal contiguous ranges of whole blocks.
struct RowOwnership {
  int block_size = 1;
  std::vector<int> owner;
};

/// Accumulated work of a LinearSolver (seconds and counts).
struct LinearSolverTimes {
  double symbolic = 0, numeric = 0, solve = 0;
  int n_symbolic = 0, n_numeric = 0, n_solves = 0;
  int krylov_iterations = 0;  ///< Krylov iterations of all solves (iterative solvers)
  LinearSolverTimes operator-(const LinearSolverTimes& o) const {
    return {symbolic - o.symbolic,
            numeric - o.numeric,
            solve - o.solve,
            n_symbolic - o.n_symbolic,
            n_numeric - o.n_numeric,
            n_solves - o.n_solves,
            krylov_iterations - o.krylov_iterations};
  }
  LinearSolverTimes& operator+=(const LinearSolverTimes& o) {
    symbolic += o.symbolic;
    numeric += o.numeric;
    solve += o.solve;
    n_symbolic += o.n_symbolic;
    n_numeric += o.n_numeric;
    n_solves += o.n_solves;
    krylov_iterations += o.krylov_iterations;
    return *this;
  }
};

class LinearSolver {
 public:
  explicit LinearSolver(LinearSolverKind kind = LinearSolverKind::automatic);
  /// Throws mortise::Error if the settings ask for PETSc in a build without it.
  explicit LinearSolver(const LinearSolverSettings& settings);
  ~LinearSolver();
  LinearSolver(LinearSolver&&) noexcept;
  LinearSolver& operator=(LinearSolver&&) noexcept;

  /// Factorises A. A must stay alive and unchanged until the last solve() that follows: the
  /// PETSc solvers use a symmetric A in place, without a copy. `symmetric` tells whether A is
  /// symmetric (then, with `automatic`, CHOLMOD is
  /// tried first and UMFPACK used if A turns out not to be positive definite: an indefinite but
  /// regular matrix is not a failure, so CHOLMOD prints nothing and the switch is logged as one
  /// info line, the first time only). Throws mortise::Error if A is singular.
  void factorize(const fem::SparseMatrix& A, bool symmetric);
  /// Only the symbolic analysis (ordering, elimination tree, supernodes) of A's pattern with the
  /// backend factorize() would try first; factorize() then skips it for the same pattern. For
  /// timing the phases separately (bench/linear_solver_bench.cpp).
  void analyze(const fem::SparseMatrix& A, bool symmetric);
  /// Solves A x = b with the last factorisation (or preconditioner). `residual_target` > 0: the
  /// residual Newton must reach at this iteration; an iterative solver may stop once
  /// |b - A x| is below a tenth of it. Throws mortise::Error if an iterative solver does not
  /// converge.
  void solve(const fem::Vector& b, fem::Vector& x, double residual_target = 0);
  /// Whether the solver uses a near-null space (the AMG-preconditioned ones).
  bool wants_near_null_space() const;
  /// The near-null space for the matrices factorised from now on.
  void set_near_null_space(NearNullSpace space);
  /// On several processes: the rows each process owns, for the matrices factorised from now on
  /// (a distributed assembly completes only those rows on each process: SolidModel::
  /// distribute()). Of a matrix factorised as symmetric a process reads its columns instead (the
  /// same entries), so only those need be complete (InterfaceSystem computes only its columns of
  /// T^T K T). Throws mortise::Error when a matrix of another size is factorised then.
  /// Ignored by the serial solvers and on one process.
  void set_row_ownership(RowOwnership ownership);
  /// The backend actually used by the last factorisation ("cholmod", "umfpack", "mumps",
  /// "gamg", "hypre").
  std::string_view backend() const;
  const LinearSolverTimes& times() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mortise::solver
