#pragma once
// What Newton's method solves: find x with R(x, t) = 0 on the free dofs, x = x_D(t) on the
// prescribed ones. A model (solid mechanics with mesh-tying and contact interfaces) implements
// this; the solver knows nothing of elements, materials or interfaces.
//
// State-dependent constraints (contact) plug in through the hooks: the tangent's sparsity may
// change from one assembly to the next, the problem applies the Newton correction itself
// (update(): condensed multipliers are recovered there), tells whether its discrete state (an
// active set) has settled (state_converged()), and keeps a step history that a failed step can
// be reset to before a cutback (commit_step(), reset_step()).
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mortise/fem/sparsity.h"

namespace mortise::solver {

/// Prescribed dofs with their values at one time (sorted by dof, unique).
struct PrescribedDofs {
  std::vector<Index> dofs;
  std::vector<double> values;
};

class LinearSolver;

/// An approximate inverse of a tangent that knows the problem's structure
/// (NonlinearProblem::preconditioner()).
class Preconditioner {
 public:
  virtual ~Preconditioner() = default;
  /// y ~ K^-1 r (y is sized by the callee).
  virtual void apply(const fem::Vector& r, fem::Vector& y) const = 0;
  /// For the log and summary.json.
  virtual std::string_view name() const = 0;
};

class NonlinearProblem {
 public:
  virtual ~NonlinearProblem() = default;

  virtual Index n_dofs() const = 0;
  /// Whether the tangent is symmetric (selects CHOLMOD vs UMFPACK with LinearSolverKind::
  /// automatic). May change with the state (it is asked after every assembly).
  virtual bool tangent_is_symmetric() const = 0;
  /// Residual R = f_int - f_ext (+ constraint terms) at (x, t), and the tangent dR/dx if `K` is
  /// non-null. The problem owns K's sparsity pattern: it gives K its structure (on the first
  /// call, and whenever its couplings change) and overwrites the values; the linear solver
  /// notices a new structure. Throws mortise::Error if the state is inadmissible (e.g. an
  /// inverted element); Newton then reports a failed iteration.
  virtual void assemble(double t, const fem::Vector& x, fem::Vector& R, fem::SparseMatrix* K) = 0;
  /// The prescribed dofs and their values at time t.
  virtual void prescribed(double t, PrescribedDofs& out) const = 0;

  /// A load step to time t starts from the converged state x (before its first assemble()).
  virtual void begin_step(double /*t*/, const fem::Vector& /*x*/) {}
  /// Applies the Newton correction dx (solution of K dx = -R of the last assemble()). The
  /// default is x += dx; a problem with condensed unknowns recovers them here.
  virtual void update(const fem::Vector& dx, fem::Vector& x) { x += dx; }
  /// False while a discrete part of the state (an active set) changed in the last assemble().
  virtual bool state_converged() const { return true; }
  /// A short note for the iteration log (e.g. "active 25 (+3/-0)"); empty by default.
  virtual std::string iteration_note() const { return {}; }
  /// The largest magnitude of the model's reference coordinates (0: unknown). Newton takes a
  /// residual of about eps times it times the tangent's largest diagonal entry for round-off
  /// (the residual of a stress-free state: a rigid motion before contact).
  virtual double coordinate_scale() const { return 0.0; }
  /// Newton converged at x for time t: whether the state is admissible as the step's result.
  /// Empty: accepted; else why not (e.g. bodies that passed through each other), and the step is
  /// treated as failed: reset_step(), then cut back. Called before commit_step().
  virtual std::string accept_step(double /*t*/, const fem::Vector& /*x*/) { return {}; }
  /// The step converged: its state becomes the start of the next step.
  virtual void commit_step() {}
  /// The step failed: return to the last committed state (a cutback follows).
  virtual void reset_step() {}
  /// Optional, after an assembly: an approximate inverse of its tangent K (with the prescribed
  /// rows and columns replaced by the identity: `is_prescribed`), set up with `linear`, which
  /// then holds the preconditioner's factorisation instead of K's. Newton solves K dx = rhs by
  /// FGMRES with it, and factorises K itself if that does not converge. nullptr (the
  /// default): factorise K.
  virtual const Preconditioner* preconditioner(std::span<const char> /*is_prescribed*/,
                                               LinearSolver& /*linear*/) {
    return nullptr;
  }
  /// Newton's report on the last preconditioner(): whether FGMRES converged with it.
  virtual void preconditioner_result(bool /*converged*/) {}
  /// w = K v for the tangent K of the last assemble() (FGMRES's operator). The default is the
  /// product itself; a problem whose assembly completes only some rows of K on each process
  /// (a distributed assembly) forms them where they are complete and sums over the processes.
  /// Collective there: every process calls it at the same point.
  virtual void multiply(const fem::SparseMatrix& K, const fem::Vector& v, fem::Vector& w) const {
    w = K * v;
  }
};

}  // namespace mortise::solver
