#pragma once
// Newton-Raphson for one load step, with prescribed-displacement lifting, and load stepping with
// cutback.
//
// Convergence rule (one rule, documented in docs/input.md `solver.newton`). Norms are Euclidean,
// ||R|| over the free dofs. The step's force scale F is the larger of the largest ||R|| of the
// step so far and the current reactions (||R|| over the prescribed dofs): forces of the model
// itself, so the same model in other units (moduli and loads times 1e6) converges in the same
// iterations, and a displacement-driven step (R = 0 before its first correction) is measured
// against its reactions. Iteration k is converged by its tolerances when
//   1. ||R_k|| <= max(residual_abs, residual_rel * F) (residual_abs 0, off, by default), and
//   2. if an increment tolerance is set (increment_abs > 0 or increment_rel > 0), the last
//      correction satisfies ||dx_{k-1}|| <= max(increment_abs, increment_rel * ||x_k||), and
//   3. the problem's state has settled (NonlinearProblem::state_converged(): e.g. the contact
//      active set did not change).
// k = 0 counts only when the step prescribes no change (then 1. and 3. decide: a step that
// changes nothing costs no iteration).
// It is converged at the round-off floor (k >= 1, the state settled) when 1. or 2. fails but
// the last correction was negligible, ||dx_{k-1}|| <= sqrt(eps) ||x_k||, and did not halve the
// residual it was computed from (||R_k|| > 0.5 ||R_{k-1}||, with the prescribed increments lifted
// into R_0), and ||R_k|| <= max(1e-5 F, 1e3 eps |X| max K_ii) (|X| the largest reference
// coordinate, NonlinearProblem::coordinate_scale(): the second bound is the round-off of
// evaluating a residual at all, which decides a stress-free step whose F is itself round-off; a
// stagnation above both is a tangent that does not fit the residual, not round-off: it fails, and
// the message says so). With a consistent tangent the error after a correction dx is
// O(||dx||^2 / ||x||):
// round-off of the state once ||dx|| <= sqrt(eps) ||x||. A residual that such a correction does
// not reduce is round-off of its evaluation (about eps times a stiffness times the coordinates:
// it grows with the stiffness and is no fixed fraction of F, 1e-7 F at a stiffness ratio of
// 1e8), and the corrections computed from it are round-off of the solve (the multipliers of a
// saddle point). Such a solve reports Convergence::round_off_floor and says which test it could
// not meet. A failed solve names the tests that failed (residual, increment, active set) with
// their values and targets and the input key to change.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "mortise/solver/linear_solver.h"
#include "mortise/solver/nonlinear_problem.h"

namespace mortise::solver {

struct NewtonSettings {
  int max_iterations = 25;
  double residual_abs = 0.0;    ///< in the residual's units; 0: only the relative test
  double residual_rel = 1e-10;  ///< relative to the step's force scale
  double increment_abs = 0.0;   ///< 0: not tested
  double increment_rel = 0.0;   ///< 0: not tested
  bool tests_increment() const { return increment_abs > 0.0 || increment_rel > 0.0; }
  /// Use the problem's preconditioner where it offers one (NonlinearProblem::preconditioner():
  /// condensed contact), solving by FGMRES; false: always factorise the tangent (input
  /// solver.contact_solve: direct).
  bool structured_solve = true;
};

struct IterationRecord {
  int iteration = 0;
  double residual_norm = 0;    ///< ||R_free|| at the start of the iteration
  double increment_norm = 0;   ///< ||dx|| of the iteration's correction (0 for the last record)
  double residual_target = 0;  ///< max(residual_abs, residual_rel * force scale) it had to meet
  /// The problem's iteration_note() after its assembly; on the record where the solve converged
  /// at the round-off floor, followed by Newton's note saying so.
  std::string note;
  double assembly_seconds = 0;  ///< assembling R (and K) at the start of the iteration
  /// Factorisation and solve of the iteration's correction (zero for the last record).
  LinearSolverTimes linear_times;
  Index unknowns = 0;          ///< size of the linear system solved (0 for the last record)
  Index matrix_nonzeros = 0;   ///< its stored entries
  std::string linear_backend;  ///< the backend that factorised it ("" for the last record)
  /// FGMRES iterations with the problem's preconditioner (0: the tangent was factorised).
  int fgmres_iterations = 0;
};

/// How a Newton solve ended.
enum class Convergence {
  none,             ///< not converged (NewtonResult::failure says why)
  tolerances,       ///< every test met
  round_off_floor,  ///< a tolerance unmet, but the iteration stagnated at round-off
};
/// "none", "tolerances", "round-off floor" (summary.json steps[].convergence).
std::string_view name(Convergence c);

struct NewtonResult {
  bool converged = false;
  Convergence convergence = Convergence::none;
  /// For Convergence::round_off_floor: which test was unmet, with values and targets.
  std::string convergence_note;
  double force_scale = 0;  ///< the step's force scale F at the last iteration
  std::vector<IterationRecord> iterations;
  /// Why it failed ("" when converged): the criteria that failed, their values and targets,
  /// and the input key to change.
  std::string failure;
  std::string linear_backend;
  LinearSolverTimes linear_times;  ///< of this Newton solve
  double assembly_seconds = 0;     ///< of this Newton solve
};

/// Called after every Newton iteration (for progress lines), also for the last record of a
/// failed solve.
using IterationObserver = std::function<void(const IterationRecord&)>;

/// Solves R(x, t) = 0 starting from x (in/out). On failure x is left at the last iterate.
/// `stop`, if given, is polled before every iteration: when it returns true the solve fails
/// with "interrupted". `tangent`, if given, is the tangent's storage, kept between calls
/// (run_steps passes one for all its steps: the matrix is allocated once, and the problem need
/// not keep a copy of its pattern to give it its structure again).
NewtonResult newton_solve(NonlinearProblem& problem, double t, fem::Vector& x,
                          const NewtonSettings& settings, LinearSolver& linear_solver,
                          const IterationObserver& observer = {},
                          const std::function<bool()>& stop = {},
                          fem::SparseMatrix* tangent = nullptr);

struct StepRecord {
  int step = 0;  ///< 1-based count of completed steps
  double time = 0;
  int cutbacks = 0;  ///< cutbacks needed to reach this time
  NewtonResult newton;
  /// Where the load stepping stands after this step (a restart continues from here): the index
  /// of the target time being worked on (steps.times.size() when done), and, while a target is
  /// not reached yet, the current increment and the cutbacks made for it.
  std::size_t next_target = 0;
  double increment = 0;  ///< 0 when this step reached its target (the next starts afresh)
  int target_cutbacks = 0;
};

struct SteppingSettings {
  std::vector<double> times;  ///< increasing target times (> 0); the final time is the last
  int max_cutbacks = 5;       ///< halvings allowed for one target step
  /// Start each step's Newton iteration from the linear extrapolation of the last two converged
  /// states, x + (t_next - t) / (t - t_prev) (x - x_prev), instead of x (from the second step
  /// on; the first step after a restart starts from x).
  bool extrapolate = false;
};

/// A failed attempt of step `step` from `from_time` to `failed_time`, retried with half the
/// increment.
struct CutbackRecord {
  int step = 0;  ///< 1-based number the step will get
  double from_time = 0;
  double failed_time = 0;
  double old_increment = 0;
  double new_increment = 0;
  int cutback = 0;  ///< 1 for the first cutback of this target step, ...
  int max_cutbacks = 0;
  std::string reason;  ///< Newton's failure
};

/// Result of a stepped run. `completed` is false when cutback was exhausted or the run was
/// stopped; `failure` then says at which time and why.
struct SteppingResult {
  bool completed = false;
  bool interrupted = false;  ///< stopped by the `stop` callback
  std::vector<StepRecord> steps;
  std::vector<CutbackRecord> cutbacks;
  std::string failure;
  /// Work of every Newton solve, converged or not.
  double assembly_seconds = 0;
  LinearSolverTimes linear_times;
};

/// What run_steps reports as it goes; every member is optional.
struct SteppingObserver {
  /// Every Newton iteration of the step to `time` (step = 1-based number it will get).
  std::function<void(int step, double time, const IterationRecord&)> on_iteration;
  /// A converged step (output is written here, so an aborted run keeps every completed step).
  std::function<void(const StepRecord&, const fem::Vector& x)> on_step;
  /// A failed attempt that will be retried with half the increment.
  std::function<void(const CutbackRecord&)> on_cutback;
  /// Polled before every Newton iteration: true stops the run (interrupt).
  std::function<bool()> stop;
};

/// Where run_steps begins: t = 0 (the default), or a converged step of an earlier run (restart),
/// as StepRecord::next_target, increment and target_cutbacks describe it.
struct SteppingStart {
  int step = 0;  ///< steps completed before
  double time = 0;
  std::size_t next_target = 0;
  double increment = 0;  ///< 0: the full remaining increment to the target
  int target_cutbacks = 0;
};

/// Runs the load steps from t = 0 (x given, usually zero), or from `start`. A failed Newton step is
/// reset (NonlinearProblem::reset_step) and retried with half the increment, up to max_cutbacks
/// times in a row; then the run stops.
SteppingResult run_steps(NonlinearProblem& problem, fem::Vector& x, const SteppingSettings& steps,
                         const NewtonSettings& newton, LinearSolver& linear_solver,
                         const SteppingObserver& observer = {}, const SteppingStart& start = {});

}  // namespace mortise::solver
