#include "mortise/solver/newton.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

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

// Springs on a line, one dof per node at coordinate X_i. Spring s between nodes a and b carries
// f = k e + c e^3 with the elongation e = (X_b + u_b) - (X_a + u_a) - (X_b - X_a) formed from the
// positions, as an element forms its strains: its round-off is about eps |X| whatever u is, so
// the residual's round-off floor is about eps k |X| (a stiff spring far from the origin has a
// high floor). Optional ties u_a = u_b with a multiplier each (a saddle point), prescribed dofs
// (value * t) and nodal loads (value * min(t, 1): held after t = 1).
class Springs final : public NonlinearProblem {
 public:
  struct Spring {
    Index a, b;
    double k, c;
  };
  std::vector<double> X;
  std::vector<Spring> springs;
  std::vector<std::pair<Index, Index>> ties;
  std::vector<std::pair<Index, double>> fixed, loads;
  double tangent_factor = 1;  ///< != 1: an inconsistent tangent
  /// Amplitude of a term in every force row that changes with every bit of x (as round-off
  /// does), pseudo-random in [-noise, noise].
  double noise = 0;
  bool knows_coordinates = true;  ///< coordinate_scale() gives max |X|

  double coordinate_scale() const override {
    if (!knows_coordinates) return 0.0;
    double m = 0;
    for (double v : X) m = std::max(m, std::abs(v));
    return m;
  }

  Index n_nodes() const { return static_cast<Index>(X.size()); }
  Index n_dofs() const override { return n_nodes() + static_cast<Index>(ties.size()); }
  bool tangent_is_symmetric() const override { return ties.empty(); }
  void assemble(double t, const fem::Vector& x, fem::Vector& R, fem::SparseMatrix* K) override {
    R.setZero(n_dofs());
    std::vector<Eigen::Triplet<double>> tr;
    for (Index i = 0; i < n_dofs(); ++i) tr.emplace_back(i, i, 0.0);
    for (const Spring& s : springs) {
      const double e = ((X[s.b] + x[s.b]) - (X[s.a] + x[s.a])) - (X[s.b] - X[s.a]);
      const double f = s.k * e + s.c * e * e * e;
      const double df = tangent_factor * (s.k + 3 * s.c * e * e);
      R[s.a] -= f;
      R[s.b] += f;
      tr.emplace_back(s.a, s.a, df);
      tr.emplace_back(s.b, s.b, df);
      tr.emplace_back(s.a, s.b, -df);
      tr.emplace_back(s.b, s.a, -df);
    }
    for (std::size_t j = 0; j < ties.size(); ++j) {
      const Index m = n_nodes() + static_cast<Index>(j);
      const auto [a, b] = ties[j];
      R[a] += x[m];
      R[b] -= x[m];
      R[m] = (X[a] + x[a]) - (X[b] + x[b]);  // the gap, from the positions
      for (const auto& [row, col, v] : {std::tuple{a, m, 1.0}, std::tuple{b, m, -1.0}}) {
        tr.emplace_back(row, col, v);
        tr.emplace_back(col, row, v);
      }
    }
    for (const auto& [node, value] : loads) R[node] -= std::min(t, 1.0) * value;
    if (noise > 0) {
      std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the bits of x
      for (Index i = 0; i < x.size(); ++i) {
        std::uint64_t bits;
        std::memcpy(&bits, &x[i], sizeof bits);
        h = (h ^ bits) * 1099511628211ull;
      }
      for (Index i = 0; i < n_nodes(); ++i) {  // the force rows
        h = (h ^ static_cast<std::uint64_t>(i)) * 1099511628211ull;
        R[i] += noise * (static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0);
      }
    }
    if (!K) return;
    K->resize(n_dofs(), n_dofs());
    K->setFromTriplets(tr.begin(), tr.end());
    K->makeCompressed();
  }
  void prescribed(double t, PrescribedDofs& out) const override {
    out = {};
    for (const auto& [dof, value] : fixed) {
      out.dofs.push_back(dof);
      out.values.push_back(value * t);
    }
  }
};

/// A bar of `n` springs of stiffness (1 + i) E and cubic stiffening 1e7 (1 + i) E between nodes
/// at X = 0, 0.1, ...: its left end held, its right end pulled 1e-4 * t (displacement-driven:
/// R = 0 before the first correction). E = 2.1e5 is steel in MPa, 2.1e11 in Pa.
Springs steel_bar(double E, int n = 6) {
  Springs p;
  for (int i = 0; i <= n; ++i) p.X.push_back(0.1 * i);
  for (int i = 0; i < n; ++i) p.springs.push_back({i, i + 1, (1.0 + i) * E, 1e7 * (1.0 + i) * E});
  p.fixed = {{0, 0.0}, {n, 1e-4}};
  return p;
}

// The same model in Pa and in MPa (moduli and loads times 1e6) converges with the default
// tolerances in the same iterations to the same displacements, by its tolerances: they refer to
// the model's forces (the reactions), not to numbers in the user's units. Before, the absolute
// residual_abs = 1e-10 was below the round-off floor of the model in Pa (about eps E |X| = 5e-6)
// and the step never converged.
TEST(Newton, SameModelInPascalAndMegapascalConvergesInTheSameIterations) {
  std::vector<NewtonResult> results;
  std::vector<fem::Vector> states;
  for (const double E : {2.1e5, 2.1e11}) {
    Springs bar = steel_bar(E);
    fem::Vector u = fem::Vector::Zero(bar.n_dofs());
    LinearSolver linear;
    results.push_back(newton_solve(bar, 1.0, u, {}, linear));
    states.push_back(u);
    ASSERT_TRUE(results.back().converged) << "E = " << E << ": " << results.back().failure;
    EXPECT_EQ(results.back().convergence, Convergence::tolerances) << E;
    EXPECT_GT(results.back().iterations.size(), 3u) << "a nonlinear step";
  }
  EXPECT_EQ(results[0].iterations.size(), results[1].iterations.size());
  EXPECT_LT((states[0] - states[1]).norm(), 1e-12 * states[0].norm());
  // The force scale is the reactions' (the end forces, about E * 1e-4 / sum(1 / k_i)).
  EXPECT_NEAR(results[1].force_scale / results[0].force_scale, 1e6, 1e-6 * 1e6);
  EXPECT_GT(results[0].force_scale, 1.0);
}

/// Stiff springs (1e8) alternating with soft nonlinear ones (1, cubic 0.5) at coordinates up to
/// 60, the left end held, a force of 1 at the right end: every spring carries 1. The stiff
/// springs' forces have a round-off floor of about eps * 1e8 * 60 = 1.3e-6, far above
/// residual_rel * F = 1e-10.
Springs stiff_and_soft() {
  Springs p;
  for (int i = 0; i <= 6; ++i) p.X.push_back(50.0 + 2.0 * i);
  for (int i = 0; i < 6; ++i)
    p.springs.push_back(i % 2 == 0 ? Springs::Spring{i, i + 1, 1e8, 0.0}
                                   : Springs::Spring{i, i + 1, 1.0, 0.5});
  p.fixed = {{0, 0.0}};
  p.loads = {{6, 1.0}};
  return p;
}

// A residual stuck at its round-off floor above the target (the stiffness ratio 1e8 of issue 25)
// converges at the floor, says so, and gives the exact answer to round-off. Before: 25
// iterations at |R| ~ 1e-7 with corrections of 1e-15, then failure.
TEST(Newton, StagnationAtTheRoundOffFloorOfTheResidualIsConvergence) {
  Springs p = stiff_and_soft();
  fem::Vector u = fem::Vector::Zero(p.n_dofs());
  LinearSolver linear;
  const NewtonResult r = newton_solve(p, 1.0, u, {}, linear);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(r.convergence, Convergence::round_off_floor);
  const IterationRecord& last = r.iterations.back();
  EXPECT_GT(last.residual_norm, 100 * last.residual_target) << "the floor is above the target";
  EXPECT_NE(r.convergence_note.find("round-off floor: residual"), std::string::npos)
      << r.convergence_note;
  EXPECT_NE(last.note.find(r.convergence_note), std::string::npos) << "the log line shows it";
  EXPECT_LT(r.iterations.size(), 10u);
  EXPECT_GE(r.force_scale, 1.0);  // at least the load (and the reaction)
  EXPECT_LT(r.force_scale, 2.0);
  // Exact: stiff springs stretch 1e-8, soft ones e + 0.5 e^3 = 1. Each elongation is known to
  // about eps |X| (|X| <= 62), the end displacement to six times that.
  double e = 1;
  for (int i = 0; i < 50; ++i) e -= (e + 0.5 * e * e * e - 1) / (1 + 1.5 * e * e);
  const double exact = 3 * e + 3e-8;
  EXPECT_NEAR(u[6], exact, 6 * 62 * std::numeric_limits<double>::epsilon());
}

// A tangent 1e9 times too stiff gives corrections at round-off and a residual that hardly falls,
// far above round-off of the forces: that is no floor but a tangent that does not fit (a wrong
// answer if accepted), and the solve fails saying so.
TEST(Newton, AStagnationFarAboveRoundOffIsNotTakenForTheFloor) {
  Springs p = stiff_and_soft();
  fem::Vector u = fem::Vector::Zero(p.n_dofs());
  LinearSolver linear;
  ASSERT_TRUE(newton_solve(p, 1.0, u, {}, linear).converged);
  u[5] += 0.01;  // off the solution, by a displacement that is small next to |x| (about 2.5)
  p.tangent_factor = 1e9;
  NewtonSettings settings;
  settings.max_iterations = 6;
  const NewtonResult r = newton_solve(p, 1.0, u, settings, linear);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.convergence, Convergence::none);
  EXPECT_NE(r.failure.find("the tangent does not fit the residual"), std::string::npos)
      << r.failure;
}

// A stress-free step (a rigid translation of a chain far from the origin, nothing loaded): the
// forces are round-off of the coordinates, and so is the force scale; the residual cannot fall
// below its evaluation's round-off, eps |X| K. It converges at the floor, as the model's
// coordinate scale tells; without one it does not (the contact corpus' rigid motion before
// contact, rotated and offset, failed so).
TEST(Newton, AStressFreeStepConvergesAtTheRoundOffOfItsEvaluation) {
  for (const bool knows : {true, false}) {
    Springs p;
    for (int i = 0; i <= 6; ++i) p.X.push_back(50.0 + 0.37 * i);
    for (int i = 0; i < 6; ++i) p.springs.push_back({i, i + 1, 1e6, 0.0});
    p.fixed = {{0, 0.3}, {6, 0.3}};  // both ends moved alike: a rigid translation
    // Round-off of the forces that changes with every bit of x (about eps |X| k here, 1e-8;
    // smaller, so that the test does not depend on how the chain's sums happen to round).
    p.noise = 1e-9;
    p.knows_coordinates = knows;
    fem::Vector u = fem::Vector::Zero(p.n_dofs());
    LinearSolver linear;
    NewtonSettings settings;
    settings.max_iterations = 8;
    const NewtonResult r = newton_solve(p, 1.0, u, settings, linear);
    if (knows) {
      ASSERT_TRUE(r.converged) << r.failure;
      for (int i = 0; i <= 6; ++i) EXPECT_NEAR(u[i], 0.3, 1e-12);
    } else {
      // The force scale is round-off too: 1e-5 of it is below the residual's round-off.
      EXPECT_FALSE(r.converged);
    }
  }
}

// The saddle-point case of issue 25: a tie's multiplier (a force of 75) is known only to the
// round-off of the forces around it (here 1e-9, 1.3e-11 of the force scale: the residual test
// passes), above an increment tolerance of 1e-12 |x|; the correction, round-off of the solve,
// never shrinks. It converges at the floor of the increment. Before: 25 iterations, failure.
TEST(Newton, AnIncrementAtRoundOffOfTheSolveIsConvergenceAtTheFloor) {
  Springs p;
  p.X = {0, 2, 4, 4, 6, 8};  // two bars, nodes 2 and 3 coincide and are tied
  for (Index i : {0, 1, 3, 4}) p.springs.push_back({i, i + 1, 1e6, 1e6});
  p.ties = {{2, 3}};
  p.fixed = {{0, 0.0}, {5, 0.0}};  // both ends held: the load is shared
  p.loads = {{1, 300.0}};
  p.noise = 4e-9;
  NewtonSettings settings;
  settings.increment_rel = 1e-12;
  fem::Vector x = fem::Vector::Zero(p.n_dofs());
  LinearSolver linear;
  const NewtonResult r = newton_solve(p, 1.0, x, settings, linear);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(r.convergence, Convergence::round_off_floor);
  EXPECT_NE(r.convergence_note.find("round-off floor: increment"), std::string::npos)
      << r.convergence_note;
  EXPECT_EQ(r.convergence_note.find("residual "), std::string::npos)
      << "the residual test itself passed: " << r.convergence_note;
  EXPECT_LE(r.iterations.back().residual_norm, r.iterations.back().residual_target);
  EXPECT_LT(r.iterations.size(), 10u);
  // Exact: node 1 moves u, the left spring stretches u, the three springs of the right path
  // (in series through the tie) are compressed u / 3 each, and the two forces carry the load.
  const auto force = [](double e) { return 1e6 * e + 1e6 * e * e * e; };
  double u = 0;
  for (int i = 0; i < 50; ++i)
    u -= (force(u) + force(u / 3) - 300) / (1e6 * (1 + 3 * u * u) + 1e6 * (1 + u * u / 3) / 3);
  EXPECT_NEAR(std::abs(x[6]), force(u / 3), 1e-8) << "the tie force";
  EXPECT_NEAR(x[1], u, 1e-14);
}

// A hold step (loads and prescribed values as before) after a step that met its tolerances costs
// no iteration: its first residual meets the test on the model's forces.
TEST(Stepping, AHoldStepCostsNoIteration) {
  Springs p = steel_bar(2.1e11);
  p.fixed = {{0, 0.0}};
  p.loads = {{6, 1e8}};
  fem::Vector u = fem::Vector::Zero(p.n_dofs());
  LinearSolver linear;
  const SteppingResult r = run_steps(p, u, {{1.0, 2.0}, 0}, {}, linear, {});
  ASSERT_TRUE(r.completed) << r.failure;
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.steps[0].newton.convergence, Convergence::tolerances);
  EXPECT_GT(r.steps[0].newton.iterations.size(), 2u);
  EXPECT_EQ(r.steps[1].newton.iterations.size(), 1u);
  EXPECT_EQ(r.steps[1].newton.linear_times.n_solves, 0);
}

// A failed solve names each criterion that failed, its value and target, and the key to change.
TEST(Newton, FailureNamesTheCriterionItsTargetAndTheKeyToChange) {
  LinearSolver linear;
  {  // still decreasing when the iterations run out
    Springs bar = steel_bar(2.1e5);
    fem::Vector u = fem::Vector::Zero(bar.n_dofs());
    NewtonSettings s;
    s.max_iterations = 2;
    const NewtonResult r = newton_solve(bar, 1.0, u, s, linear);
    ASSERT_FALSE(r.converged);
    EXPECT_EQ(r.convergence, Convergence::none);
    for (const char* part : {"no convergence in 2 iterations: residual ", "> target ",
                             "solver.newton.residual_rel 1e-10 x force scale",
                             "it still decreases: raise solver.newton.max_iterations (2)"})
      EXPECT_NE(r.failure.find(part), std::string::npos) << part << " in: " << r.failure;
    EXPECT_EQ(r.failure.find("increment"), std::string::npos) << r.failure;
  }
  {  // an increment test that is not met (and residual_abs named where it sets the target)
    Springs bar = steel_bar(2.1e5);
    fem::Vector u = fem::Vector::Zero(bar.n_dofs());
    NewtonSettings s;
    s.max_iterations = 2;
    s.residual_abs = 1e30;
    s.increment_rel = 1e-12;
    const NewtonResult r = newton_solve(bar, 1.0, u, s, linear);
    ASSERT_FALSE(r.converged);
    for (const char* part : {"increment ", "solver.newton.increment_rel 1e-12 x |x|",
                             "raise solver.newton.increment_rel or solver.newton.increment_abs"})
      EXPECT_NE(r.failure.find(part), std::string::npos) << part << " in: " << r.failure;
    EXPECT_EQ(r.failure.find("residual "), std::string::npos) << r.failure;
  }
  {  // an inconsistent tangent: the residual no longer halves, far above round-off
    Springs bar = steel_bar(2.1e5);
    bar.tangent_factor = 3;
    fem::Vector u = fem::Vector::Zero(bar.n_dofs());
    NewtonSettings s;
    s.max_iterations = 8;
    s.residual_abs = 1e-3;
    const NewtonResult r = newton_solve(bar, 1.0, u, s, linear);
    ASSERT_FALSE(r.converged);
    for (const char* part :
         {"(solver.newton.residual_abs)", "it no longer decreases",
          "raise solver.newton.residual_rel to", "the tangent may be inconsistent"})
      EXPECT_NE(r.failure.find(part), std::string::npos) << part << " in: " << r.failure;
  }
  {  // an active set that keeps changing
    struct Unsettled final : NonlinearProblem {
      Index n_dofs() const override { return 1; }
      bool tangent_is_symmetric() const override { return true; }
      void assemble(double t, const fem::Vector& x, fem::Vector& R, fem::SparseMatrix* K) override {
        R = x - fem::Vector::Constant(1, t);
        if (K) *K = fem::SparseMatrix(fem::Vector::Ones(1).asDiagonal());
      }
      void prescribed(double, PrescribedDofs& out) const override { out = {}; }
      bool state_converged() const override { return false; }
    } problem;
    fem::Vector x = fem::Vector::Zero(1);
    NewtonSettings s;
    s.max_iterations = 3;
    const NewtonResult r = newton_solve(problem, 1.0, x, s, linear);
    ASSERT_FALSE(r.converged);
    EXPECT_NE(r.failure.find("no convergence in 3 iterations: the active set still changes: take "
                             "smaller steps (steps.n_steps or steps.times) or raise "
                             "solver.newton.max_iterations (3)"),
              std::string::npos)
        << r.failure;
  }
}

}  // namespace
}  // namespace mortise::solver
