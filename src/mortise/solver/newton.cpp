#include "mortise/solver/newton.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mortise/base/error.h"
#include "mortise/base/timer.h"
#include "mortise/solver/gmres.h"

namespace mortise::solver {
namespace {

/// Euclidean norms of R over the free dofs and over the prescribed ones (the reactions).
struct ResidualNorms {
  double free = 0;
  double prescribed = 0;
};

ResidualNorms residual_norms(const fem::Vector& R, const std::vector<char>& is_prescribed) {
  double f = 0, p = 0;
  for (Eigen::Index i = 0; i < R.size(); ++i) (is_prescribed[i] ? p : f) += R[i] * R[i];
  return {std::sqrt(f), std::sqrt(p)};
}

/// The round-off floor (newton.h): a correction of at most sqrt(eps) ||x|| that did not reduce
/// the residual it was computed from by this factor.
const double negligible_correction = std::sqrt(std::numeric_limits<double>::epsilon());
constexpr double stagnation_ratio = 0.5;
/// ... and never a residual above this fraction of the force scale: a stagnation there is not
/// round-off of a converged state (measured floors: 1e-7 F at a stiffness ratio of 1e8) but a
/// tangent that does not fit the residual, and it fails.
constexpr double floor_limit = 1e-5;

/// The round-off of evaluating a residual of the model: the forces are computed from
/// coordinates known to eps |X|, a stiffness K_ii turns that into eps |X| K_ii per row; with a
/// factor 1e3 for the sums over cells and rows. 0 without a coordinate scale.
double evaluation_roundoff(const fem::SparseMatrix& K, const std::vector<char>& is_prescribed,
                           double coordinate_scale) {
  if (coordinate_scale <= 0) return 0.0;
  double diagonal = 0;
  const int* outer = K.outerIndexPtr();
  const int* inner = K.innerIndexPtr();
  const double* values = K.valuePtr();
  for (Index j = 0; j < K.cols(); ++j) {
    if (is_prescribed[j]) continue;
    for (int p = outer[j]; p < outer[j + 1]; ++p)
      if (inner[p] == j) diagonal = std::max(diagonal, std::abs(values[p]));
  }
  return 1e3 * std::numeric_limits<double>::epsilon() * coordinate_scale * diagonal;
}

/// The residual test's target, as the messages show it.
std::string residual_target_text(const NewtonSettings& s, double force_scale, double target) {
  if (s.residual_abs >= s.residual_rel * force_scale)
    return fmt::format("{:.3e} (solver.newton.residual_abs)", target);
  return fmt::format("{:.3e} (solver.newton.residual_rel {:g} x force scale {:.3e})", target,
                     s.residual_rel, force_scale);
}

std::string increment_target_text(const NewtonSettings& s, double x_norm, double target) {
  if (s.increment_abs >= s.increment_rel * x_norm)
    return fmt::format("{:.3e} (solver.newton.increment_abs)", target);
  return fmt::format("{:.3e} (solver.newton.increment_rel {:g} x |x| {:.3e})", target,
                     s.increment_rel, x_norm);
}

/// Imposes dx = dx_D on the prescribed dofs of K dx = rhs: the known values are moved to the
/// right-hand side, their rows and columns replaced by the identity (K stays symmetric if it
/// was).
/// The prescribed rows and columns of K become the identity's. The right-hand side's share of
/// the prescribed increments is the caller's (NonlinearProblem::multiply, which knows which rows
/// of K this process completed).
void apply_prescribed(fem::SparseMatrix& K, const std::vector<char>& is_prescribed) {
  const int* outer = K.outerIndexPtr();
  const int* inner = K.innerIndexPtr();
  double* values = K.valuePtr();
  for (Index j = 0; j < K.cols(); ++j) {
    const bool col_prescribed = is_prescribed[j];
    bool diagonal_seen = !col_prescribed;
    for (int p = outer[j]; p < outer[j + 1]; ++p) {
      const int i = inner[p];
      if (col_prescribed) {
        values[p] = (i == j) ? 1.0 : 0.0;
        diagonal_seen = diagonal_seen || i == j;
      } else if (is_prescribed[i]) {
        values[p] = 0.0;
      }
    }
    MORTISE_CHECK(diagonal_seen,
                  "internal error: the tangent's pattern lacks the diagonal of prescribed dof {}",
                  j);
  }
}

}  // namespace

std::string_view name(Convergence c) {
  switch (c) {
    case Convergence::none:
      return "none";
    case Convergence::tolerances:
      return "tolerances";
    case Convergence::round_off_floor:
      return "round-off floor";
  }
  return "none";
}

NewtonResult newton_solve(NonlinearProblem& problem, double t, fem::Vector& x,
                          const NewtonSettings& settings, LinearSolver& linear_solver,
                          const IterationObserver& observer, const std::function<bool()>& stop,
                          fem::SparseMatrix* tangent) {
  NewtonResult result;
  const Index n = problem.n_dofs();
  MORTISE_CHECK(x.size() == n, "internal error: state has {} entries, problem {} dofs", x.size(),
                n);
  const LinearSolverTimes times_before = linear_solver.times();

  PrescribedDofs prescribed;
  problem.prescribed(t, prescribed);
  std::vector<char> is_prescribed(n, 0);
  fem::Vector dx_prescribed = fem::Vector::Zero(n);
  bool prescribed_change = false;
  for (std::size_t k = 0; k < prescribed.dofs.size(); ++k) {
    const Index d = prescribed.dofs[k];
    is_prescribed[d] = 1;
    dx_prescribed[d] = prescribed.values[k] - x[d];
    if (dx_prescribed[d] != 0.0) prescribed_change = true;
  }

  fem::SparseMatrix own_tangent;
  fem::SparseMatrix& K = tangent ? *tangent : own_tangent;
  fem::Vector R(n), rhs(n), dx(n);
  std::string linear_solver_name;
  // FGMRES with the problem's preconditioner: its set-up besides the factorisation (counted as
  // numeric: it prepares the matrix factorised) and its iterations besides the inner solves
  // (counted as solve).
  LinearSolverTimes krylov_times;
  double residual_reference = 0;  // the largest ||R_free|| of the step
  double force_scale = 0;
  double last_increment = 0;
  // The free residual the last correction was computed from (with the first iteration's
  // prescribed increments lifted into it): the stagnation test compares with it.
  double corrected_residual = 0;
  const auto finish = [&](std::string failure) {
    result.failure = std::move(failure);
    result.converged = result.failure.empty();
    if (!result.converged) result.convergence = Convergence::none;
    result.force_scale = force_scale;
    result.linear_times = linear_solver.times() - times_before;
    result.linear_times += krylov_times;
    return result;
  };

  for (int k = 0;; ++k) {
    if (stop && stop()) return finish(fmt::format("interrupted at iteration {}", k));
    Timer assembly_timer;
    try {
      problem.assemble(t, x, R, &K);
    } catch (const Error& e) {
      result.assembly_seconds += assembly_timer.seconds();
      return finish(fmt::format("iteration {}: {}", k, e.what()));
    }
    const double assembly_seconds = assembly_timer.seconds();
    result.assembly_seconds += assembly_seconds;
    MORTISE_CHECK(R.size() == n && K.rows() == n && K.cols() == n,
                  "internal error: assembled a {}-vector and a {}x{} matrix for {} dofs", R.size(),
                  K.rows(), K.cols(), n);
    const ResidualNorms norms = residual_norms(R, is_prescribed);
    const double r = norms.free;
    IterationRecord record;
    record.iteration = k;
    record.residual_norm = r;
    record.note = problem.iteration_note();
    record.assembly_seconds = assembly_seconds;
    if (!std::isfinite(r) || !std::isfinite(norms.prescribed)) {
      result.iterations.push_back(record);
      if (observer) observer(record);
      return finish(fmt::format("iteration {}: the residual is not finite (NaN or Inf)", k));
    }
    // The largest free residual of the step (as R_ref before) and the current reactions.
    residual_reference = std::max(residual_reference, r);
    force_scale = std::max(residual_reference, norms.prescribed);
    // The residual this iteration must reach (an iterative linear solver is told it).
    const double residual_target =
        std::max(settings.residual_abs, settings.residual_rel * force_scale);
    record.residual_target = residual_target;
    const double x_norm = x.norm();
    const double increment_target =
        std::max(settings.increment_abs, settings.increment_rel * x_norm);
    const bool residual_ok = r <= residual_target;
    const bool increment_ok = !settings.tests_increment() || last_increment <= increment_target;
    const bool state_ok = problem.state_converged();
    const bool negligible = last_increment <= negligible_correction * x_norm;
    const bool stagnates = r > stagnation_ratio * corrected_residual;
    const bool converged = k > 0 ? residual_ok && increment_ok && state_ok
                                 : !prescribed_change && residual_ok && state_ok;
    // Above the floor limit, a stagnation is still round-off where it is below the round-off of
    // evaluating the residual itself (a stress-free step, whose forces are round-off: F too).
    const bool at_floor = !converged && k > 0 && state_ok && negligible && stagnates &&
                          (r <= floor_limit * force_scale ||
                           r <= evaluation_roundoff(K, is_prescribed, problem.coordinate_scale()));
    if (converged || at_floor) {
      result.convergence = converged ? Convergence::tolerances : Convergence::round_off_floor;
      if (at_floor) {
        std::string unmet;
        if (!residual_ok)
          unmet = fmt::format("residual {:.3e} > target {}", r,
                              residual_target_text(settings, force_scale, residual_target));
        if (!increment_ok)
          unmet += fmt::format("{}increment {:.3e} > target {}", unmet.empty() ? "" : ", ",
                               last_increment,
                               increment_target_text(settings, x_norm, increment_target));
        result.convergence_note = fmt::format(
            "converged at the round-off floor: {}; the last correction ({:.1e} |x|) did not "
            "halve the residual",
            unmet, x_norm > 0 ? last_increment / x_norm : 0.0);
        record.note += (record.note.empty() ? "" : "  ") + result.convergence_note;
      }
      result.iterations.push_back(record);
      if (observer) observer(record);
      return finish("");
    }
    if (k == settings.max_iterations) {
      result.iterations.push_back(record);
      if (observer) observer(record);
      // Name every criterion that failed, its value and target, and what to change.
      std::vector<std::string> failed;
      if (!residual_ok) {
        const double relative = x_norm > 0 ? last_increment / x_norm : 0.0;
        std::string hint;
        if (stagnates && negligible && r > floor_limit * force_scale)
          hint = fmt::format(
              "it no longer decreases with corrections at round-off ({:.1e} |x|), at {:.1e} of the "
              "force scale, far above round-off: the tangent does not fit the residual (a "
              "linearisation error), or the model is singular",
              relative, force_scale > 0 ? r / force_scale : 0.0);
        else if (stagnates && negligible)
          hint = fmt::format(
              "it is at its round-off floor (the last correction, {:.1e} |x|, did not halve it)",
              relative);
        else if (stagnates)
          hint = fmt::format(
              "it no longer decreases, and the last correction ({:.1e} |x|) is above round-off "
              "(sqrt(eps) |x|): if {:.1e} is the model's round-off level, raise "
              "solver.newton.residual_rel to {:.0e} or set solver.newton.residual_abs to {:.0e}; "
              "otherwise the tangent may be inconsistent or the step too large",
              relative, r, force_scale > 0 ? 2 * r / force_scale : 0.0, 2 * r);
        else
          hint = fmt::format(
              "it still decreases: raise solver.newton.max_iterations ({}) or take smaller steps "
              "(steps.n_steps or steps.times)",
              settings.max_iterations);
        failed.push_back(fmt::format("residual {:.3e} > target {}: {}", r,
                                     residual_target_text(settings, force_scale, residual_target),
                                     hint));
      }
      if (!increment_ok)
        failed.push_back(
            fmt::format("increment {:.3e} > target {}: raise solver.newton.increment_rel or "
                        "solver.newton.increment_abs (0 for both turns the test off)",
                        last_increment, increment_target_text(settings, x_norm, increment_target)));
      if (!state_ok)
        failed.push_back(fmt::format(
            "the active set still changes: take smaller steps (steps.n_steps or steps.times) or "
            "raise solver.newton.max_iterations ({})",
            settings.max_iterations));
      std::string reasons;
      for (const std::string& f : failed) reasons += (reasons.empty() ? "" : "; ") + f;
      return finish(
          fmt::format("no convergence in {} iterations: {}", settings.max_iterations, reasons));
    }
    // K dx = -R with the prescribed increments (first iteration only) moved to the right.
    rhs = -R;
    if (k == 0 && prescribed_change) {
      problem.multiply(K, dx_prescribed, dx);
      rhs -= dx;
    }
    for (const Index d : prescribed.dofs) rhs[d] = 0.0;
    // The free residual this correction reduces (at k = 0 with the prescribed increments lifted).
    corrected_residual = k == 0 && prescribed_change ? rhs.norm() : r;
    if (k == 0)
      for (const Index d : prescribed.dofs) rhs[d] = dx_prescribed[d];
    apply_prescribed(K, is_prescribed);
    const LinearSolverTimes linear_before = linear_solver.times();
    record.unknowns = K.rows();
    record.matrix_nonzeros = K.nonZeros();
    LinearSolverTimes record_extra;
    const auto spent = [&](const LinearSolverTimes& since) {
      const LinearSolverTimes d = linear_solver.times() - since;
      return d.symbolic + d.numeric + d.solve;
    };
    const auto close_record = [&] {
      krylov_times += record_extra;
      record.linear_times = linear_solver.times() - linear_before;
      record.linear_times += record_extra;
    };
    try {
      bool solved = false;
      Timer setup_timer;
      const Preconditioner* preconditioner =
          settings.structured_solve ? problem.preconditioner(is_prescribed, linear_solver)
                                    : nullptr;
      record_extra.numeric = setup_timer.seconds() - spent(linear_before);
      if (preconditioner) {
        const LinearSolverTimes before_krylov = linear_solver.times();
        Timer krylov_timer;
        // The exact correction of K (not symmetric) by FGMRES; the preconditioner's solves are
        // the linear solver's. As accurate as a direct solve, or well below this iteration's
        // target.
        GmresSettings gs;
        gs.tolerance = std::max(1e-13 * rhs.norm(), 1e-3 * residual_target);
        dx.setZero(n);
        const GmresResult g =
            fgmres([&](const fem::Vector& v, fem::Vector& w) { problem.multiply(K, v, w); },
                   [&](const fem::Vector& v, fem::Vector& w) { preconditioner->apply(v, w); }, rhs,
                   dx, gs);
        record_extra.solve = krylov_timer.seconds() - spent(before_krylov);
        solved = g.converged;
        record.fgmres_iterations = g.iterations;
        problem.preconditioner_result(solved);
        if (solved)
          linear_solver_name =
              fmt::format("fgmres+{} ({})", linear_solver.backend(), preconditioner->name());
      }
      if (!solved) {
        linear_solver.factorize(K, problem.tangent_is_symmetric());
        // An iterative solver stops once well below the residual this iteration must reach.
        linear_solver.solve(rhs, dx, residual_target);
        linear_solver_name = std::string(linear_solver.backend());
      }
    } catch (const Error& e) {
      close_record();
      result.iterations.push_back(record);
      if (observer) observer(record);
      return finish(fmt::format("iteration {}: {}", k, e.what()));
    }
    close_record();
    result.linear_backend = linear_solver_name;
    record.linear_backend = result.linear_backend;
    last_increment = dx.norm();
    record.increment_norm = last_increment;
    result.iterations.push_back(record);
    if (observer) observer(record);
    if (!std::isfinite(last_increment))
      return finish(fmt::format("iteration {}: the increment is not finite (NaN or Inf)", k));
    problem.update(dx, x);
  }
}

SteppingResult run_steps(NonlinearProblem& problem, fem::Vector& x, const SteppingSettings& steps,
                         const NewtonSettings& newton, LinearSolver& linear_solver,
                         const SteppingObserver& observer, const SteppingStart& start) {
  SteppingResult result;
  double t = start.time;
  int step = start.step;
  fem::Vector x_previous;     // the converged state one step before x (extrapolation)
  fem::SparseMatrix tangent;  // Newton's matrix, for all steps
  double t_previous = 0;
  for (std::size_t k = start.next_target; k < steps.times.size(); ++k) {
    const double target = steps.times[k];
    MORTISE_CHECK(target > t, "step times must increase (got {} after {})", target, t);
    const bool resumed = k == start.next_target && start.increment > 0;
    int cutbacks = resumed ? start.target_cutbacks : 0;
    double dt = resumed ? start.increment : target - t;
    while (t < target) {
      const double t_next = (target - t <= dt * (1 + 1e-12)) ? target : t + dt;
      fem::Vector x_try = x;
      if (steps.extrapolate && x_previous.size() == x.size() && t > t_previous)
        x_try += ((t_next - t) / (t - t_previous)) * (x - x_previous);
      IterationObserver on_iteration;
      if (observer.on_iteration)
        on_iteration = [&](const IterationRecord& r) {
          observer.on_iteration(step + 1, t_next, r);
        };
      problem.begin_step(t_next, x);
      NewtonResult nr = newton_solve(problem, t_next, x_try, newton, linear_solver, on_iteration,
                                     observer.stop, &tangent);
      result.assembly_seconds += nr.assembly_seconds;
      result.linear_times += nr.linear_times;
      if (nr.converged) {
        // A converged state the problem does not accept fails like a diverged one.
        std::string refused = problem.accept_step(t_next, x_try);
        if (!refused.empty()) {
          nr.converged = false;
          nr.failure = std::move(refused);
        }
      }
      if (nr.converged) {
        problem.commit_step();
        if (steps.extrapolate) {
          x_previous = x;
          t_previous = t;
        }
        x = x_try;
        t = t_next;
        ++step;
        StepRecord record{step, t, cutbacks, std::move(nr)};
        const bool reached = !(t < target);
        record.next_target = reached ? k + 1 : k;
        record.increment = reached ? 0.0 : dt;
        record.target_cutbacks = reached ? 0 : cutbacks;
        if (observer.on_step) observer.on_step(record, x);
        result.steps.push_back(std::move(record));
        continue;
      }
      problem.reset_step();
      if (observer.stop && observer.stop()) {
        result.interrupted = true;
        result.failure = fmt::format("interrupted during the step to t = {}", t_next);
        return result;
      }
      if (cutbacks == steps.max_cutbacks) {
        result.failure =
            fmt::format("step {} (to t = {}) failed after {} cutback(s) (increment {:.4g}): {}",
                        step + 1, t_next, cutbacks, dt, nr.failure);
        return result;
      }
      ++cutbacks;
      CutbackRecord cutback{step + 1,           t,         t_next, t_next - t, 0.5 * dt, cutbacks,
                            steps.max_cutbacks, nr.failure};
      dt *= 0.5;
      if (observer.on_cutback) observer.on_cutback(cutback);
      result.cutbacks.push_back(std::move(cutback));
    }
  }
  result.completed = true;
  return result;
}

}  // namespace mortise::solver
