#include "mortise/solver/newton.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string_view>

#include "mortise/base/error.h"

namespace mortise::solver {
namespace {

// R_i(u, t) = u_i^3 + u_i + 0.5 (u_i - u_{i+1}) + 0.5 (u_i - u_{i-1}) - t * b_i  (chain), dof 0
// prescribed to u_0 = 0.1 t. Symmetric positive definite tangent.
class Chain final : public NonlinearProblem {
 public:
  explicit Chain(int n_nodes) : n_(3 * n_nodes) {
    fem::SparsityBuilder builder(n_nodes);
    for (Index i = 0; i + 1 < n_nodes; ++i) {
      const Index pair[2] = {i, i + 1};
      builder.add_clique(pair);
    }
    pattern_ = builder.build();
  }
  Index n_dofs() const override { return n_; }
  const fem::SparseMatrix& pattern() const { return pattern_; }
  bool tangent_is_symmetric() const override { return true; }
  void assemble(double t, const fem::Vector& u, fem::Vector& R, fem::SparseMatrix* K) override {
    if (fail_above >= 0 && t > fail_above) throw Error("too large a step");
    R.setZero(n_);
    if (nan_from >= 0 && t >= nan_from && nan_assemblies != 0) {
      --nan_assemblies;
      R[n_ - 1] = std::numeric_limits<double>::quiet_NaN();
      if (K) *K = pattern_;
      return;
    }
    if (K && K->nonZeros() != pattern_.nonZeros()) *K = pattern_;
    if (K) K->coeffs().setZero();
    for (Index i = 0; i < n_; ++i) {
      R[i] += u[i] * u[i] * u[i] + u[i] - t * (1.0 + 0.1 * i);
      if (K) K->coeffRef(i, i) += 3 * u[i] * u[i] + 1;
      if (i + 3 < n_) {  // spring to the same component of the next node
        const double d = 0.5 * (u[i] - u[i + 3]);
        R[i] += d;
        R[i + 3] -= d;
        if (K) {
          K->coeffRef(i, i) += 0.5;
          K->coeffRef(i + 3, i + 3) += 0.5;
          K->coeffRef(i, i + 3) -= 0.5;
          K->coeffRef(i + 3, i) -= 0.5;
        }
      }
    }
  }
  void prescribed(double t, PrescribedDofs& out) const override {
    out.dofs = {0};
    out.values = {0.1 * t};
  }
  double fail_above = -1;
  double nan_from = -1;     ///< from this time on, the residual holds a NaN ...
  int nan_assemblies = -1;  ///< ... in this many assemblies (-1: always)

 private:
  Index n_;
  fem::SparseMatrix pattern_;
};

TEST(Newton, ConvergesQuadraticallyAndHonoursPrescribedDofs) {
  Chain problem(5);
  fem::Vector u = fem::Vector::Zero(problem.n_dofs());
  LinearSolver linear;
  NewtonSettings settings;
  settings.residual_abs = 1e-12;
  settings.residual_rel = 0;
  settings.increment_rel = 0;
  const NewtonResult result = newton_solve(problem, 2.0, u, settings, linear);
  ASSERT_TRUE(result.converged) << result.failure;
  EXPECT_EQ(result.linear_backend, "cholmod");
  EXPECT_DOUBLE_EQ(u[0], 0.2);
  fem::Vector R;
  problem.assemble(2.0, u, R, nullptr);
  for (Index i = 1; i < problem.n_dofs(); ++i) EXPECT_LT(std::abs(R[i]), 1e-12);
  // Quadratic rate from the last three residuals above the round-off floor (10x the smallest):
  // log(r_{k+1}/r_k) / log(r_k/r_{k-1}) -> 2.
  const auto& it = result.iterations;
  double floor = it[0].residual_norm;
  for (const auto& r : it) floor = std::min(floor, r.residual_norm);
  std::vector<double> r;
  for (const auto& rec : it)
    if (rec.residual_norm > 10 * floor) r.push_back(rec.residual_norm);
  ASSERT_GE(r.size(), 3u);
  const std::size_t k = r.size() - 1;
  const double rate = std::log(r[k] / r[k - 1]) / std::log(r[k - 1] / r[k - 2]);
  EXPECT_GT(rate, 1.8);
}

TEST(Newton, IterationsRecordTheirWork) {
  Chain problem(5);
  fem::Vector u = fem::Vector::Zero(problem.n_dofs());
  LinearSolver linear;
  const NewtonResult result = newton_solve(problem, 2.0, u, {}, linear);
  ASSERT_TRUE(result.converged) << result.failure;
  ASSERT_GE(result.iterations.size(), 2u);
  LinearSolverTimes sum;
  double assembly = 0;
  for (std::size_t k = 0; k < result.iterations.size(); ++k) {
    const IterationRecord& r = result.iterations[k];
    EXPECT_GE(r.assembly_seconds, 0.0);
    assembly += r.assembly_seconds;
    sum += r.linear_times;
    if (k + 1 < result.iterations.size()) {  // solved a correction
      EXPECT_EQ(r.unknowns, problem.n_dofs());
      EXPECT_EQ(r.matrix_nonzeros, problem.pattern().nonZeros());
      EXPECT_EQ(r.linear_backend, "cholmod");
      EXPECT_EQ(r.linear_times.n_numeric, 1);
      EXPECT_EQ(r.linear_times.n_solves, 1);
      EXPECT_EQ(r.linear_times.n_symbolic, k == 0 ? 1 : 0);  // the pattern is analysed once
    } else {
      EXPECT_EQ(r.unknowns, 0);
      EXPECT_EQ(r.linear_times.n_solves, 0);
    }
  }
  EXPECT_DOUBLE_EQ(result.assembly_seconds, assembly);
  EXPECT_EQ(result.linear_times.n_solves, sum.n_solves);
  EXPECT_NEAR(result.linear_times.numeric, sum.numeric, 1e-9);
}

TEST(Newton, ToyTangentMatchesFiniteDifferences) {
  Chain problem(3);
  fem::Vector u = fem::Vector::LinSpaced(problem.n_dofs(), 0.1, 0.9), R0, R1, R2;
  fem::SparseMatrix K = problem.pattern();
  problem.assemble(0.7, u, R0, &K);
  const Eigen::MatrixXd dense(K);
  for (Index j = 0; j < problem.n_dofs(); ++j) {
    fem::Vector up = u, um = u;
    up[j] += 1e-6;
    um[j] -= 1e-6;
    problem.assemble(0.7, up, R1, nullptr);
    problem.assemble(0.7, um, R2, nullptr);
    const fem::Vector column = (R1 - R2) / 2e-6;
    EXPECT_LT((column - dense.col(j)).norm(), 1e-7) << j;
  }
}

TEST(Newton, UmfpackGivesTheSameSolution) {
  Chain problem(4);
  fem::Vector u1 = fem::Vector::Zero(problem.n_dofs()), u2 = u1;
  LinearSolver cholmod(LinearSolverKind::cholmod), umfpack(LinearSolverKind::umfpack);
  ASSERT_TRUE(newton_solve(problem, 1.0, u1, {}, cholmod).converged);
  ASSERT_TRUE(newton_solve(problem, 1.0, u2, {}, umfpack).converged);
  EXPECT_LT((u1 - u2).norm(), 1e-12);
}

TEST(Stepping, CutbackHalvesUntilTheStepConverges) {
  Chain problem(3);
  // Assembly refuses times above 0.3 until the solver has reached 0.25 (simulating a step that is
  // too large): the step to 1.0 must be cut back to 0.25 first.
  struct Guarded final : NonlinearProblem {
    Chain& inner;
    double reached = 0;
    explicit Guarded(Chain& c) : inner(c) {}
    Index n_dofs() const override { return inner.n_dofs(); }
    bool tangent_is_symmetric() const override { return true; }
    void assemble(double t, const fem::Vector& u, fem::Vector& R, fem::SparseMatrix* K) override {
      if (t - reached > 0.3) throw Error("increment too large");
      inner.assemble(t, u, R, K);
    }
    void prescribed(double t, PrescribedDofs& out) const override { inner.prescribed(t, out); }
  } guarded(problem);
  fem::Vector u = fem::Vector::Zero(problem.n_dofs());
  LinearSolver linear;
  SteppingSettings steps{{1.0}, 3};
  std::vector<double> times;
  SteppingObserver observer;
  std::vector<double> cutback_times;
  observer.on_step = [&](const StepRecord& r, const fem::Vector&) {
    times.push_back(r.time);
    guarded.reached = r.time;
  };
  std::vector<CutbackRecord> cutbacks;
  observer.on_cutback = [&](const CutbackRecord& c) {
    cutback_times.push_back(c.failed_time);
    cutbacks.push_back(c);
  };
  const SteppingResult result = run_steps(guarded, u, steps, {}, linear, observer);
  ASSERT_TRUE(result.completed) << result.failure;
  ASSERT_EQ(times.size(), 4u);
  EXPECT_DOUBLE_EQ(times[0], 0.25);
  EXPECT_DOUBLE_EQ(times.back(), 1.0);
  EXPECT_EQ(result.steps[0].cutbacks, 2);
  EXPECT_EQ(cutback_times, (std::vector<double>{1.0, 0.5}));  // every cutback is reported
  ASSERT_EQ(cutbacks.size(), 2u);
  ASSERT_EQ(result.cutbacks.size(), 2u);
  EXPECT_EQ(cutbacks[1].step, 1);
  EXPECT_EQ(cutbacks[1].from_time, 0.0);
  EXPECT_DOUBLE_EQ(cutbacks[1].old_increment, 0.5);
  EXPECT_DOUBLE_EQ(cutbacks[1].new_increment, 0.25);
  EXPECT_EQ(cutbacks[1].cutback, 2);
  EXPECT_EQ(cutbacks[1].max_cutbacks, 3);
  EXPECT_FALSE(cutbacks[1].reason.empty());
  EXPECT_EQ(result.cutbacks[0].reason, cutbacks[0].reason);
}

TEST(Stepping, ExhaustedCutbackStopsWithAReasonAndKeepsCompletedSteps) {
  Chain problem(3);
  problem.fail_above = 0.6;
  fem::Vector u = fem::Vector::Zero(problem.n_dofs());
  LinearSolver linear;
  SteppingSettings steps{{0.5, 1.0}, 2};
  int completed = 0;
  SteppingObserver observer;
  observer.on_step = [&](const StepRecord&, const fem::Vector&) { ++completed; };
  const SteppingResult result = run_steps(problem, u, steps, {}, linear, observer);
  EXPECT_FALSE(result.completed);
  EXPECT_EQ(completed, 1);
  EXPECT_NE(result.failure.find("too large a step"), std::string::npos) << result.failure;
  EXPECT_NE(result.failure.find("2 cutback"), std::string::npos) << result.failure;
}

// A NaN in the residual is a failed Newton solve: a cutback, and the halved step converges;
// when the NaN persists, the failure names the step (issue 13).
TEST(Stepping, NanInTheResidualCutsBackThenNamesTheStep) {
  {
    Chain problem(3);
    problem.nan_from = 1.0;
    problem.nan_assemblies = 1;  // the first attempt at t = 1 only
    fem::Vector u = fem::Vector::Zero(problem.n_dofs());
    LinearSolver linear;
    const SteppingResult result = run_steps(problem, u, {{0.5, 1.0}, 3}, {}, linear, {});
    EXPECT_TRUE(result.completed) << result.failure;
    ASSERT_EQ(result.cutbacks.size(), 1u);
    EXPECT_EQ(result.cutbacks[0].step, 2);
    EXPECT_NE(result.cutbacks[0].reason.find("not finite (NaN or Inf)"), std::string::npos)
        << result.cutbacks[0].reason;
    EXPECT_TRUE(u.allFinite());
  }
  Chain problem(3);
  problem.nan_from = 0.6;  // from the middle of step 2 on: every cutback still sees it
  fem::Vector u = fem::Vector::Zero(problem.n_dofs());
  LinearSolver linear;
  const SteppingResult result = run_steps(problem, u, {{0.5, 1.0}, 2}, {}, linear, {});
  EXPECT_FALSE(result.completed);
  EXPECT_EQ(result.steps.size(), 1u);
  EXPECT_EQ(result.cutbacks.size(), 2u);
  EXPECT_NE(result.failure.find("step 2 (to t = 0.625) failed after 2 cutback(s)"),
            std::string::npos)
      << result.failure;
  EXPECT_NE(result.failure.find("the residual is not finite (NaN or Inf)"), std::string::npos)
      << result.failure;
  EXPECT_TRUE(u.allFinite()) << "the state is the last converged one";
}

/// The 6 x 6 pattern of two coupled nodes (zero values).
fem::SparseMatrix two_node_pattern() {
  fem::SparsityBuilder b(2);
  const Index pair[2] = {0, 1};
  b.add_clique(pair);
  return b.build();
}

// A linear problem converges after ONE solve with the default rule (the increment test is off);
// with an increment tolerance it needs a second, round-off-sized correction.
TEST(Newton, LinearProblemNeedsOneSolveByDefault) {
  struct Linear final : NonlinearProblem {
    fem::SparseMatrix K0;
    Linear() : K0(two_node_pattern()) {
      for (int i = 0; i < 6; ++i) K0.coeffRef(i, i) = 2.0 + i;
      K0.coeffRef(0, 3) = K0.coeffRef(3, 0) = -1.0;
    }
    Index n_dofs() const override { return 6; }
    bool tangent_is_symmetric() const override { return true; }
    void assemble(double t, const fem::Vector& u, fem::Vector& R, fem::SparseMatrix* K) override {
      R = K0 * u - t * fem::Vector::LinSpaced(6, 1.0, 6.0);
      if (K) *K = K0;
    }
    void prescribed(double, PrescribedDofs& out) const override { out = {}; }
  } problem;
  LinearSolver linear;
  fem::Vector u = fem::Vector::Zero(6);
  NewtonResult r = newton_solve(problem, 1.0, u, {}, linear);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(r.iterations.size(), 2u);  // one solve, then the converged check
  EXPECT_EQ(r.linear_times.n_numeric, 1);
  u.setZero();
  NewtonSettings with_increment;
  with_increment.increment_rel = 1e-12;
  r = newton_solve(problem, 1.0, u, with_increment, linear);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(r.iterations.size(), 3u);
}

// The prescribed increments' share of the right-hand side, -K dx_p, comes from the problem's
// product (NonlinearProblem::multiply): on several processes a distributed assembly completes
// only some rows of K, and the product sums them. Here K's off-diagonal entries in the
// prescribed column are wrong (as in a row another process completes) and multiply() gives the
// true product: a linear problem with a prescribed displacement is still solved by one
// correction, which it is not when Newton reads K's column.
TEST(Newton, PrescribedIncrementsEnterTheRightHandSideThroughTheProblemsProduct) {
  struct Partial final : NonlinearProblem {
    fem::SparseMatrix K0;
    bool exact_product = true;
    mutable int products = 0;
    Partial() : K0(two_node_pattern()) {
      for (int i = 0; i < 6; ++i) K0.coeffRef(i, i) = 4.0 + i;
      K0.coeffRef(0, 3) = K0.coeffRef(3, 0) = -1.5;
      K0.coeffRef(0, 4) = K0.coeffRef(4, 0) = 0.5;
    }
    Index n_dofs() const override { return 6; }
    bool tangent_is_symmetric() const override { return true; }
    void assemble(double t, const fem::Vector& u, fem::Vector& R, fem::SparseMatrix* K) override {
      R = K0 * u - t * fem::Vector::LinSpaced(6, 1.0, 6.0);
      if (!K) return;
      *K = K0;
      K->coeffRef(3, 0) = 7.0;  // an incomplete row of the prescribed column
      K->coeffRef(4, 0) = -3.0;
    }
    void prescribed(double t, PrescribedDofs& out) const override {
      out.dofs = {0};
      out.values = {0.25 * t};
    }
    void multiply(const fem::SparseMatrix& K, const fem::Vector& v, fem::Vector& w) const override {
      ++products;
      w = exact_product ? fem::Vector(K0 * v) : fem::Vector(K * v);
    }
  } problem;
  LinearSolver linear;
  fem::Vector u = fem::Vector::Zero(6);
  NewtonResult r = newton_solve(problem, 1.0, u, {}, linear);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(r.iterations.size(), 2u);  // one solve, then the converged check
  EXPECT_EQ(problem.products, 1);      // the first iteration's prescribed increment only
  EXPECT_DOUBLE_EQ(u[0], 0.25);
  fem::Vector R;
  problem.assemble(1.0, u, R, nullptr);
  for (Index i = 1; i < 6; ++i) EXPECT_LT(std::abs(R[i]), 1e-12);
  // Reading the assembled (incomplete) column instead: the first correction is wrong.
  problem.exact_product = false;
  u.setZero();
  r = newton_solve(problem, 1.0, u, {}, linear);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_GT(r.iterations.size(), 2u);
}

// The hooks of state-dependent problems: update() applies the correction, state_converged()
// holds convergence back, reset_step() follows a failed step and commit_step() a converged one,
// and the tangent's pattern may change between iterations.
TEST(Newton, StateDependentProblemHooks) {
  struct Stateful final : NonlinearProblem {
    int assemblies = 0, updates = 0, commits = 0, resets = 0;
    int unsettled = 2;  // the "active set" changes in the first two assemblies
    Index n_dofs() const override { return 3; }
    bool tangent_is_symmetric() const override { return false; }
    void assemble(double t, const fem::Vector& x, fem::Vector& R, fem::SparseMatrix* K) override {
      ++assemblies;
      R = x - fem::Vector::Constant(3, t);
      if (!K) return;
      // Alternate between two patterns with the same size and entry count.
      std::vector<Eigen::Triplet<double>> tr;
      for (int i = 0; i < 3; ++i) tr.emplace_back(i, i, 1.0);
      if (assemblies % 2 == 0)
        tr.emplace_back(0, 1, 0.0);
      else
        tr.emplace_back(1, 0, 0.0);
      K->resize(3, 3);
      K->setFromTriplets(tr.begin(), tr.end());
      K->makeCompressed();
    }
    void prescribed(double, PrescribedDofs& out) const override { out = {}; }
    void update(const fem::Vector& dx, fem::Vector& x) override {
      ++updates;
      x += dx;
    }
    bool state_converged() const override { return assemblies > unsettled; }
    std::string iteration_note() const override { return fmt::format("a{}", assemblies); }
    void commit_step() override { ++commits; }
    void reset_step() override { ++resets; }
  } problem;
  LinearSolver linear(LinearSolverKind::umfpack);
  fem::Vector x = fem::Vector::Zero(3);
  SteppingSettings steps{{1.0}, 1};
  const SteppingResult result = run_steps(problem, x, steps, {}, linear);
  ASSERT_TRUE(result.completed) << result.failure;
  const auto& its = result.steps[0].newton.iterations;
  EXPECT_EQ(its.size(), 3u);  // residual 0 after one solve, but the state settles only at 3
  EXPECT_EQ(its[1].note, "a2");
  EXPECT_EQ(problem.updates, 2);
  EXPECT_EQ(problem.commits, 1);
  EXPECT_EQ(problem.resets, 0);
  EXPECT_LT((x - fem::Vector::Ones(3)).norm(), 1e-14);
  EXPECT_EQ(result.steps[0].newton.linear_times.n_symbolic, 2);  // a new pattern is analysed
}

// An interrupt (the stop callback) ends the run cleanly: completed steps kept, the failed step
// reset, the result marked interrupted.
TEST(Stepping, StopCallbackInterrupts) {
  Chain problem(3);
  fem::Vector u = fem::Vector::Zero(problem.n_dofs());
  LinearSolver linear;
  int completed = 0;
  SteppingObserver observer;
  observer.on_step = [&](const StepRecord&, const fem::Vector&) { ++completed; };
  observer.stop = [&] { return completed == 1; };
  const SteppingResult result = run_steps(problem, u, {{0.5, 1.0}, 3}, {}, linear, observer);
  EXPECT_FALSE(result.completed);
  EXPECT_TRUE(result.interrupted);
  EXPECT_EQ(completed, 1);
  EXPECT_EQ(result.steps.size(), 1u);
}

TEST(Stepping, ExtrapolatedPredictorSavesIterationsAndGivesTheSameAnswer) {
  // Ten equal steps of the nonlinear chain: from the second step on, each starts from the
  // extrapolation of the last two converged states.
  std::vector<double> times;
  for (int k = 1; k <= 10; ++k) times.push_back(0.3 * k);
  NewtonSettings newton;
  newton.residual_abs = 1e-12;
  newton.residual_rel = 0;
  const auto iterations = [](const SteppingResult& r) {
    int n = 0;
    for (const StepRecord& s : r.steps) n += static_cast<int>(s.newton.iterations.size()) - 1;
    return n;
  };
  Chain a(5), b(5);
  fem::Vector ua = fem::Vector::Zero(a.n_dofs()), ub = fem::Vector::Zero(b.n_dofs());
  LinearSolver la, lb;
  const SteppingResult plain = run_steps(a, ua, SteppingSettings{times, 0, false}, newton, la, {});
  const SteppingResult extrapolated =
      run_steps(b, ub, SteppingSettings{times, 0, true}, newton, lb, {});
  ASSERT_TRUE(plain.completed && extrapolated.completed);
  EXPECT_EQ(plain.steps[0].newton.iterations.size(),
            extrapolated.steps[0].newton.iterations.size());
  EXPECT_LT(iterations(extrapolated), iterations(plain));
  EXPECT_LT((ua - ub).norm(), 1e-12 * ua.norm());
  EXPECT_NEAR(ub[0], 0.3, 1e-15);  // the prescribed dof is imposed, not extrapolated
}

// A problem offering a preconditioner (NonlinearProblem::preconditioner()): a good one (the
// factorised tangent itself) and a useless one (zero), to check that Newton uses FGMRES with it,
// reports the result, and falls back to factorising the tangent when FGMRES fails.
class ChainWithPreconditioner final : public NonlinearProblem {
 public:
  explicit ChainWithPreconditioner(bool useless) : chain_(5), useless_(useless) {}
  Index n_dofs() const override { return chain_.n_dofs(); }
  bool tangent_is_symmetric() const override { return true; }
  void assemble(double t, const fem::Vector& u, fem::Vector& R, fem::SparseMatrix* K) override {
    chain_.assemble(t, u, R, K);
    if (K) K_ = *K;
  }
  void prescribed(double t, PrescribedDofs& out) const override { chain_.prescribed(t, out); }
  const Preconditioner* preconditioner(std::span<const char> is_prescribed,
                                       LinearSolver& linear) override {
    ++offered;
    // The tangent as Newton will see it: prescribed rows and columns the identity.
    for (int j = 0; j < K_.outerSize(); ++j)
      for (fem::SparseMatrix::InnerIterator it(K_, j); it; ++it)
        if (is_prescribed[it.row()] || is_prescribed[j]) it.valueRef() = it.row() == j ? 1 : 0;
    linear.factorize(K_, true);
    pc_.linear = &linear;
    pc_.useless = useless_;
    return &pc_;
  }
  void preconditioner_result(bool converged) override { (converged ? succeeded : failed) += 1; }
  int offered = 0, succeeded = 0, failed = 0;

 private:
  struct Inverse final : Preconditioner {
    LinearSolver* linear = nullptr;
    bool useless = false;
    void apply(const fem::Vector& r, fem::Vector& y) const override {
      if (useless)
        y = fem::Vector::Zero(r.size());
      else
        linear->solve(r, y);
    }
    std::string_view name() const override { return "test"; }
  };
  Chain chain_;
  bool useless_;
  fem::SparseMatrix K_;
  Inverse pc_;
};

/// The chain solved with its tangent factorised: the reference of the preconditioned solves.
NewtonResult solve_chain_directly(const NewtonSettings& settings, fem::Vector& u) {
  Chain direct(5);
  u = fem::Vector::Zero(direct.n_dofs());
  LinearSolver linear;
  return newton_solve(direct, 2.0, u, settings, linear);
}

TEST(Newton, SolvesWithTheProblemsPreconditionerByFgmres) {
  ChainWithPreconditioner problem(false);
  fem::Vector u = fem::Vector::Zero(problem.n_dofs());
  LinearSolver linear;
  NewtonSettings settings;
  settings.residual_abs = 1e-12;
  settings.residual_rel = 0;
  const NewtonResult result = newton_solve(problem, 2.0, u, settings, linear);
  ASSERT_TRUE(result.converged) << result.failure;
  EXPECT_EQ(result.linear_backend, "fgmres+cholmod (test)");
  EXPECT_GT(problem.offered, 2);
  EXPECT_EQ(problem.succeeded, problem.offered);
  for (const IterationRecord& r : result.iterations)
    if (!r.linear_backend.empty()) {
      EXPECT_EQ(r.fgmres_iterations, 1);  // the exact inverse
    }
  // The same iterates as the direct solve.
  fem::Vector v;
  const NewtonResult reference = solve_chain_directly(settings, v);
  ASSERT_EQ(result.iterations.size(), reference.iterations.size());
  EXPECT_LT((u - v).norm(), 1e-12 * v.norm());
  // structured_solve = false: the tangent is factorised, the preconditioner never asked for.
  ChainWithPreconditioner off(false);
  fem::Vector w = fem::Vector::Zero(off.n_dofs());
  settings.structured_solve = false;
  const NewtonResult plain = newton_solve(off, 2.0, w, settings, linear);
  ASSERT_TRUE(plain.converged);
  EXPECT_EQ(off.offered, 0);
  EXPECT_EQ(plain.linear_backend, "cholmod");
}

TEST(Newton, FallsBackToFactorisingTheTangentWhenFgmresFails) {
  ChainWithPreconditioner problem(true);  // FGMRES cannot converge with a zero preconditioner
  fem::Vector u = fem::Vector::Zero(problem.n_dofs());
  LinearSolver linear;
  NewtonSettings settings;
  settings.residual_abs = 1e-12;
  settings.residual_rel = 0;
  const NewtonResult result = newton_solve(problem, 2.0, u, settings, linear);
  ASSERT_TRUE(result.converged) << result.failure;
  EXPECT_EQ(result.linear_backend, "cholmod");  // the corrections came from the factorisation
  EXPECT_GT(problem.failed, 2);
  EXPECT_EQ(problem.succeeded, 0);
  fem::Vector v;
  const NewtonResult reference = solve_chain_directly(settings, v);
  EXPECT_EQ(result.iterations.size(), reference.iterations.size());
  EXPECT_LT((u - v).norm(), 1e-12 * v.norm());
}

}  // namespace
}  // namespace mortise::solver
