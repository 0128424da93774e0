#include "mortise/solver/linear_solver.h"

#include <Eigen/CholmodSupport>
#include <Eigen/UmfPackSupport>

#include <algorithm>
#include <vector>

#include "mortise/base/error.h"
#include "mortise/base/interrupt.h"
#include "mortise/base/log.h"
#include "mortise/base/timer.h"
#include "mortise/solver/pattern_record.h"
#include "mortise/solver/petsc_solver.h"

namespace mortise::solver {

std::string_view name(LinearSolverKind kind) {
  switch (kind) {
    case LinearSolverKind::automatic:
      return "auto";
    case LinearSolverKind::cholmod:
      return "cholmod";
    case LinearSolverKind::umfpack:
      return "umfpack";
    case LinearSolverKind::mumps:
      return "mumps";
    case LinearSolverKind::gamg:
      return "gamg";
    case LinearSolverKind::hypre:
      return "hypre";
  }
  return "?";
}

bool uses_petsc(LinearSolverKind kind) {
  return kind == LinearSolverKind::mumps || is_iterative(kind);
}

bool is_iterative(LinearSolverKind kind) {
  return kind == LinearSolverKind::gamg || kind == LinearSolverKind::hypre;
}

bool petsc_available() {
  return MORTISE_HAVE_PETSC != 0;
}

/// UMFPACK runs on 64-bit indices: its 32-bit version addresses at most 2^31 words of
/// factorisation memory and fails (as "singular") on 3D quadratic meshes near 10^5 equations.
using LongMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;

struct LinearSolver::Impl {
  LinearSolverKind kind;
  std::unique_ptr<PetscSolver> petsc;  ///< the PETSc backends
  Eigen::CholmodSupernodalLLT<fem::SparseMatrix, Eigen::Lower> cholmod;
  Eigen::UmfPackLU<LongMatrix> umfpack;
  LongMatrix long_matrix;  ///< the matrix UMFPACK factorises, kept while its factors live
  bool using_cholmod = false;
  bool fallback_reported = false;  ///< the switch to LU has been logged
  PatternRecord cholmod_pattern, umfpack_pattern;
  LinearSolverTimes times;

  Impl() {
    // A matrix that is not positive definite is an expected outcome of the automatic choice
    // (CHOLMOD is tried, UMFPACK takes over): CHOLMOD must not print it as a failure (its
    // "CHOLMOD warning: matrix not positive definite" needs print > 1; errors print > 0).
    cholmod.cholmod().print = 0;
    cholmod.cholmod().error_handler = nullptr;
    // UMFPACK orders with METIS (nested dissection) instead of its default AMD. Its automatic
    // strategy picks the symmetric one for these nearly symmetric FE patterns (the condensed
    // contact system: pattern symmetry 0.96) and orders A + A^T; on 3D meshes nested dissection
    // fills far less: the hex8 contact patch test at 58k equations has 68 M instead of 106 M
    // entries in L + U, numeric factorisation 8.5 s instead of 18 s, solve 0.45 s instead of
    // 1.9 s, 1.5 GB instead of 2.2 GB (docs/performance.md, "UMFPACK ordering").
    umfpack.umfpackControl()(UMFPACK_ORDERING) = UMFPACK_ORDERING_METIS;
  }

  void analyze_cholmod(const fem::SparseMatrix& A) {
    if (cholmod_pattern.matches(A)) return;
    Timer timer;
    cholmod.analyzePattern(A);
    cholmod_pattern.record(A);
    times.symbolic += timer.seconds();
    ++times.n_symbolic;
  }
  void analyze_umfpack(const fem::SparseMatrix& A) {
    if (umfpack_pattern.matches(A)) return;
    Timer timer;
    long_matrix = A.cast<double>();
    umfpack.analyzePattern(long_matrix);
    umfpack_pattern.record(A);
    times.symbolic += timer.seconds();
    ++times.n_symbolic;
  }
  bool try_cholmod(const fem::SparseMatrix& A) {
    analyze_cholmod(A);
    Timer timer;
    cholmod.factorize(A);
    times.numeric += timer.seconds();
    ++times.n_numeric;
    return cholmod.info() == Eigen::Success;
  }
  void run_umfpack(const fem::SparseMatrix& A) {
    analyze_umfpack(A);
    Timer timer;
    std::copy(A.valuePtr(), A.valuePtr() + A.nonZeros(), long_matrix.valuePtr());
    umfpack.factorize(long_matrix);
    times.numeric += timer.seconds();
    ++times.n_numeric;
    const auto status = umfpack.umfpackFactorizeReturncode();
    MORTISE_CHECK(status != UMFPACK_ERROR_out_of_memory,
                  "UMFPACK ran out of memory factorising the {}x{} system matrix", A.rows(),
                  A.cols());
    MORTISE_CHECK(umfpack.info() == Eigen::Success,
                  "the {}x{} system matrix is singular (UMFPACK status {}): a body is free to "
                  "move (check its supports) or a constraint is redundant",
                  A.rows(), A.cols(), static_cast<long>(status));
  }
};

namespace {
LinearSolverSettings settings_of(LinearSolverKind kind) {
  LinearSolverSettings settings;
  settings.kind = kind;
  return settings;
}
}  // namespace

LinearSolver::LinearSolver(LinearSolverKind kind) : LinearSolver(settings_of(kind)) {}

LinearSolver::LinearSolver(const LinearSolverSettings& settings) : impl_(std::make_unique<Impl>()) {
  impl_->kind = settings.kind;
  if (uses_petsc(settings.kind)) impl_->petsc = std::make_unique<PetscSolver>(settings);
}
LinearSolver::~LinearSolver() = default;
LinearSolver::LinearSolver(LinearSolver&&) noexcept = default;
LinearSolver& LinearSolver::operator=(LinearSolver&&) noexcept = default;

void LinearSolver::analyze(const fem::SparseMatrix& A, bool symmetric) {
  const SignalDispositionGuard signals;  // METIS (the orderings) replaces SIGTERM's handler
  Impl& s = *impl_;
  if (s.petsc) return;  // PETSc sets up symbolically and numerically in factorize()
  const bool cholmod =
      s.kind == LinearSolverKind::cholmod || (s.kind == LinearSolverKind::automatic && symmetric);
  if (cholmod)
    s.analyze_cholmod(A);
  else
    s.analyze_umfpack(A);
}

void LinearSolver::factorize(const fem::SparseMatrix& A, bool symmetric) {
  const SignalDispositionGuard signals;  // METIS (the orderings) replaces SIGTERM's handler
  Impl& s = *impl_;
  MORTISE_CHECK(A.isCompressed(), "internal error: the system matrix is not compressed");
  switch (s.kind) {
    case LinearSolverKind::mumps:
    case LinearSolverKind::gamg:
    case LinearSolverKind::hypre:
      s.petsc->factorize(A, symmetric, s.times);
      return;
    case LinearSolverKind::cholmod:
      MORTISE_CHECK(symmetric,
                    "linear solver 'cholmod' needs a symmetric system; use 'umfpack' or 'auto'");
      MORTISE_CHECK(s.try_cholmod(A),
                    "CHOLMOD could not factorise the {}x{} system matrix (not positive definite); "
                    "use linear solver 'auto' or 'umfpack'",
                    A.rows(), A.cols());
      s.using_cholmod = true;
      return;
    case LinearSolverKind::umfpack:
      s.run_umfpack(A);
      s.using_cholmod = false;
      return;
    case LinearSolverKind::automatic:
      if (symmetric && s.try_cholmod(A)) {
        s.using_cholmod = true;
        return;
      }
      if (symmetric && !s.fallback_reported) {
        s.fallback_reported = true;
        log::info(
            "linear solver: the symmetric system matrix is not positive definite (e.g. a saddle "
            "point): switched from CHOLMOD (Cholesky) to UMFPACK (LU)");
      }
      s.run_umfpack(A);
      s.using_cholmod = false;
      return;
  }
}

void LinearSolver::solve(const fem::Vector& b, fem::Vector& x, double residual_target) {
  if (impl_->petsc) {
    impl_->petsc->solve(b, x, residual_target, impl_->times);
    return;
  }
  Timer timer;
  if (impl_->using_cholmod) {
    x = impl_->cholmod.solve(b);
    MORTISE_CHECK(impl_->cholmod.info() == Eigen::Success, "CHOLMOD solve failed");
  } else {
    x = impl_->umfpack.solve(b);
    MORTISE_CHECK(impl_->umfpack.info() == Eigen::Success, "UMFPACK solve failed");
  }
  impl_->times.solve += timer.seconds();
  ++impl_->times.n_solves;
}

bool LinearSolver::wants_near_null_space() const {
  return is_iterative(impl_->kind);
}

void LinearSolver::set_near_null_space(NearNullSpace space) {
  if (impl_->petsc) impl_->petsc->set_near_null_space(std::move(space));
}

void LinearSolver::set_row_ownership(RowOwnership ownership) {
  if (impl_->petsc) impl_->petsc->set_row_ownership(std::move(ownership));
}

std::string_view LinearSolver::backend() const {
  if (impl_->petsc) return impl_->petsc->backend();
  return impl_->using_cholmod ? "cholmod" : "umfpack";
}

const LinearSolverTimes& LinearSolver::times() const {
  return impl_->times;
}

}  // namespace mortise::solver
