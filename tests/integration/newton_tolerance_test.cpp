// Newton's convergence rule on whole problems (issue 25, item 6; docs/input.md `solver.newton`):
// a stiffness ratio of 1e6 and 1e8 between two bodies in contact, a saddle-point tie with a tight
// increment tolerance, and the same steel bar in Pa and in MPa, all with the default tolerances.
// Before the force scale and the round-off floor, the first two stalled at their round-off
// floors until the cutbacks were exhausted (exit 2), and the bar failed in both units.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <unistd.h>

#include "mortise/input/input_reader.h"
#include "mortise/problem/run.h"

namespace mortise {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  problem::RunResult result;
  nlohmann::json summary;
};

Outcome run_text(const std::string& name, const std::string& yaml) {
  const input::ProblemConfig config = input::parse_problem(yaml, name + ".yaml");
  problem::RunOptions options;
  options.output_directory = fs::temp_directory_path() / ("mortise_newton_tolerance_" + name + "_" +
                                                          std::to_string(::getpid()));
  fs::remove_all(*options.output_directory);
  Outcome o;
  o.result = problem::run(config, options);
  std::ifstream in(*options.output_directory / "summary.json");
  if (in) o.summary = nlohmann::json::parse(in);
  return o;
}

const problem::CheckResult* find_check(const problem::RunResult& r, const std::string& name) {
  for (const auto& c : r.checks)
    if (c.name == name) return &c;
  return nullptr;
}

void expect_checks_pass(const problem::RunResult& r) {
  for (const auto& c : r.checks)
    EXPECT_TRUE(c.passed) << c.name << ": " << c.description << " measured " << c.measured
                          << " expected " << c.expect << " tol " << c.tolerance;
}

/// Steps, iterations and how each step converged, for failure messages.
std::string history(const nlohmann::json& summary) {
  std::ostringstream out;
  for (const auto& s : summary["steps"]) {
    out << "step " << s["step"] << " (" << s["convergence"] << "):";
    for (const auto& it : s["iterations"]) out << " " << it["residual_norm"].get<double>();
    out << "\n";
  }
  return out.str();
}

constexpr double eps = std::numeric_limits<double>::epsilon();

// The contact patch test (uniform sigma_zz = -1, contact traction 1) with the master block at
// E_stiff and the slave at E = 10, default Newton settings. The stiff block's stresses come from
// strains of 1 / E_stiff formed from positions of up to |X| = 15, which round-off resolves to
// about eps |X| / h (h = 1.25 its cell size): its stresses are checked to that relative error,
// eps |X| E_stiff / h (measured: a tenth of it); the soft block's, the tractions and the forces
// to 1e-10.
class StiffnessRatio : public testing::TestWithParam<double> {};

TEST_P(StiffnessRatio, ContactPatchConvergesAtTheRoundOffFloorWithDefaults) {
  const double E = GetParam();
  const double stiff_tol = eps * 15 * E / 1.25;
  const std::string yaml = fmt::format(R"(mesh:
  - name: lower
    box: {{min: [0, 0, 0], max: [10, 10, 4], divisions: [8, 8, 3], element: hex8}}
  - name: upper
    box: {{min: [2.5, 2.5, 4], max: [7.5, 7.5, 8], divisions: [7, 7, 3], element: hex8}}
sets:
  - {{name: lower.free_top, from: lower.zmax, outside: {{min: [2.5, 2.5, 3], max: [7.5, 7.5, 5]}}}}
materials:
  soft: {{model: neo_hooke, E: 10, nu: 0.0}}
  stiff: {{model: neo_hooke, E: {}, nu: 0.0}}
bodies:
  lower: {{blocks: [lower.box], material: stiff}}
  upper: {{blocks: [upper.box], material: soft}}
boundary_conditions:
  - {{set: lower.zmin, components: [x, y, z], value: 0}}
  - {{set: upper.zmax, components: [x, y], value: 0}}
loads:
  - {{type: pressure, side_set: upper.zmax, value: 1.0}}
  - {{type: pressure, side_set: lower.free_top, value: 1.0}}
interfaces:
  - {{name: contact, type: contact, slave: upper.zmin, master: lower.zmax}}
steps: {{end_time: 1.0, n_steps: 2}}
checks:
  - {{name: sigma_zz_upper, quantity: stress, component: zz, body: upper, at: quadrature_points,
     expect: -1.0, rel_tol: 1.0e-10}}
  - {{name: sigma_zz_lower, quantity: stress, component: zz, body: lower, at: quadrature_points,
     expect: -1.0, rel_tol: {}}}
  - {{name: traction, quantity: contact_traction, component: normal, interface: contact,
     expect: 1.0, rel_tol: 1.0e-10}}
  - {{name: slave_force, quantity: slave_contact_force, component: z, interface: contact,
     expect: 25.0, rel_tol: 1.0e-10}}
  - {{name: all_active, quantity: active_nodes, interface: contact, expect: 64, abs_tol: 0}}
  - {{name: no_penetration, quantity: normal_gap, interface: contact, reduction: max_abs,
     expect: 0, abs_tol: 1.0e-10}}
)",
                                       E, stiff_tol);
  const Outcome o = run_text(fmt::format("stiff_{:g}", E), yaml);
  ASSERT_TRUE(o.result.completed) << o.result.failure;
  EXPECT_EQ(o.result.exit_code, problem::exit_ok);
  ASSERT_EQ(o.result.checks.size(), 6u);
  expect_checks_pass(o.result);
  const nlohmann::json& steps = o.summary["steps"];
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_TRUE(o.summary["cutbacks"].empty()) << o.summary["cutbacks"].dump();
  for (const auto& s : steps) {
    // The floor (about eps E |X| h^2, 1e-9 .. 1e-7) is far above residual_rel * F (~3e-10): the
    // step converges there, a few iterations after the quadratic phase.
    EXPECT_EQ(s["convergence"], "round-off floor") << history(o.summary);
    EXPECT_LE(s["iterations"].size(), 8u) << history(o.summary);
  }
  const auto* lower = find_check(o.result, "sigma_zz_lower");
  ASSERT_TRUE(lower);
  std::printf("E = %g: sigma_zz lower %.17g (tolerance %.2g)\n", E, lower->measured, stiff_tol);
}

INSTANTIATE_TEST_SUITE_P(NewtonTolerances, StiffnessRatio, testing::Values(1e7, 1e9),
                         [](const testing::TestParamInfo<double>& p) {
                           return p.param == 1e7 ? std::string("Ratio1e6")
                                                 : std::string("Ratio1e8");
                         });

// The mesh-tying patch test (examples/meshtying_patch, hex8) solved as a saddle point under a
// traction of 1 (sigma_zz = 1 exactly) with increment_rel: 1e-12: the multipliers are known to
// the round-off of the forces around them (about 2e-11, 3e-12 of |x|), above the increment
// tolerance, and the corrections, round-off of the solve, never shrink. Before: 25 iterations,
// six times, exit 2. Now the steps converge at the floor of the increment.
TEST(NewtonTolerances, SaddlePointTieWithATightIncrementToleranceConverges) {
  std::ifstream in(fs::path(MORTISE_SOURCE_DIR) /
                   "examples/meshtying_patch/meshtying_patch_hex8.yaml");
  ASSERT_TRUE(in);
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  yaml = std::regex_replace(yaml, std::regex("solution: condensation"), "solution: saddle_point");
  yaml = std::regex_replace(yaml, std::regex("vector: \\[0, 0, 1000\\]"), "vector: [0, 0, 1]");
  yaml = std::regex_replace(yaml, std::regex("newton: \\{[^}]*\\}"),
                            "newton: {increment_rel: 1.0e-12}");
  yaml = std::regex_replace(yaml, std::regex("expect: 1000, rel_tol: 1.0e-10"),
                            "expect: 1, rel_tol: 1.0e-10");
  yaml = std::regex_replace(yaml, std::regex("  - \\{name: top_uz[^\n]*\n"), "");
  ASSERT_NE(yaml.find("increment_rel: 1.0e-12"), std::string::npos);
  ASSERT_NE(yaml.find("expect: 1, rel_tol"), std::string::npos);
  const Outcome o = run_text("saddle_tie", yaml);
  ASSERT_TRUE(o.result.completed) << o.result.failure;
  EXPECT_EQ(o.result.exit_code, problem::exit_ok);
  expect_checks_pass(o.result);
  const auto* szz = find_check(o.result, "sigma_zz");
  ASSERT_TRUE(szz);
  EXPECT_EQ(szz->expect, 1.0);
  EXPECT_TRUE(o.summary["cutbacks"].empty()) << o.summary["cutbacks"].dump();
  int at_floor = 0;
  for (const auto& s : o.summary["steps"]) {
    EXPECT_NE(s["convergence"], "none");
    at_floor += s["convergence"] == "round-off floor";
    EXPECT_LE(s["iterations"].size(), 8u) << history(o.summary);
  }
  EXPECT_GT(at_floor, 0) << history(o.summary);
}

// A steel bar (10 x 10 x 100 mm) pulled 0.1 mm by its end, in MPa (E = 2.1e5) and in Pa
// (E = 2.1e11): displacement-driven, so the residual before the first correction is zero. With
// the defaults both converge by their tolerances in the same iterations to the same
// displacements, the reactions 1e6 apart. Before, both failed: the absolute residual_abs 1e-10
// was below the round-off floor (about 1.6e-8 in MPa, 1.6e-2 in Pa).
TEST(NewtonTolerances, TheSameBarInPascalAndMegapascalConvergesInTheSameIterations) {
  std::vector<Outcome> runs;
  for (const char* E : {"2.1e5", "2.1e11"}) {
    const std::string yaml = fmt::format(R"(mesh:
  - name: bar
    box: {{min: [0, 0, 0], max: [10, 10, 100], divisions: [2, 2, 10], element: hex8}}
materials:
  steel: {{model: neo_hooke, E: {}, nu: 0.3}}
bodies:
  bar: {{blocks: [bar.box], material: steel}}
boundary_conditions:
  - {{set: bar.zmin, components: [z], value: 0}}
  - {{set: bar.xmin, components: [x], value: 0}}
  - {{set: bar.ymin, components: [y], value: 0}}
  - {{set: bar.zmax, components: [z], value: 0.1}}
steps: {{end_time: 1.0, n_steps: 2}}
checks:
  - {{name: reaction, quantity: reaction, component: z, set: bar.zmin, expect: 0,
     abs_tol: 1.0e30}}
  - {{name: contraction, quantity: displacement, component: x, set: bar.xmax, reduction: mean,
     expect: 0, abs_tol: 1.0e30}}
)",
                                         E);
    runs.push_back(run_text(std::string("bar_") + E, yaml));
    const Outcome& o = runs.back();
    ASSERT_TRUE(o.result.completed) << E << ": " << o.result.failure;
    EXPECT_EQ(o.result.exit_code, problem::exit_ok);
    for (const auto& s : o.summary["steps"])
      EXPECT_EQ(s["convergence"], "tolerances") << E << "\n" << history(o.summary);
  }
  const nlohmann::json& mpa = runs[0].summary["steps"];
  const nlohmann::json& pa = runs[1].summary["steps"];
  ASSERT_EQ(mpa.size(), 2u);
  ASSERT_EQ(pa.size(), 2u);
  for (std::size_t s = 0; s < 2; ++s)
    EXPECT_EQ(mpa[s]["iterations"].size(), pa[s]["iterations"].size())
        << history(runs[0].summary) << history(runs[1].summary);
  const auto* r_mpa = find_check(runs[0].result, "reaction");
  const auto* r_pa = find_check(runs[1].result, "reaction");
  const auto* u_mpa = find_check(runs[0].result, "contraction");
  const auto* u_pa = find_check(runs[1].result, "contraction");
  ASSERT_TRUE(r_mpa && r_pa && u_mpa && u_pa);
  // The lateral contraction at x = 10, about -nu * 1e-3 * 10 = -3e-3, the same in both units.
  EXPECT_LT(u_mpa->measured, -1e-3);
  EXPECT_NEAR(u_pa->measured, u_mpa->measured, 1e-10 * std::abs(u_mpa->measured));
  EXPECT_NEAR(r_pa->measured, 1e6 * r_mpa->measured, 1e-10 * std::abs(r_pa->measured));
}

}  // namespace
}  // namespace mortise
