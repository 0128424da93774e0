// Condensed contact solved by FGMRES with the symmetric null-space preconditioner
// (problem/contact_preconditioner.h, solver.contact_solve: auto) against the direct LU of the
// condensed system (contact_solve: direct): the same answers and Newton iterations, and the
// preconditioned solve is used where it applies.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include <unistd.h>

#include "mortise/input/input_reader.h"
#include "mortise/problem/run.h"
#include "support/vtu_reader.h"

namespace mortise {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("mortise_contact_solve_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct Outcome {
  problem::RunResult result;
  nlohmann::json summary;
  fs::path dir;
};

Outcome run(input::ProblemConfig config, bool structured, const std::string& name) {
  config.solver.newton.structured_solve = structured;
  problem::RunOptions options;
  Outcome r;
  r.dir = scratch(name + (structured ? "_auto" : "_direct"));
  options.output_directory = r.dir;
  r.result = problem::run(config, options);
  std::ifstream in(r.dir / "summary.json");
  r.summary = nlohmann::json::parse(in);
  return r;
}

double max_difference(const fs::path& a, const fs::path& b, const std::string& field,
                      double* scale) {
  const output::VtuFile fa = output::read_vtu(a), fb = output::read_vtu(b);
  const output::VtuArray* x = fa.find_point_array(field);
  const output::VtuArray* y = fb.find_point_array(field);
  if (!x || !y || x->values.size() != y->values.size()) return INFINITY;
  double d = 0;
  for (std::size_t i = 0; i < x->values.size(); ++i) {
    d = std::max(d, std::abs(x->values[i] - y->values[i]));
    *scale = std::max(*scale, std::abs(x->values[i]));
  }
  return d;
}

// The scaling study's contact patch test (bench/scaling_study.py, s = 1): linear elastic blocks,
// non-matching meshes, pressure on the reference surface; the structure's tangent is symmetric
// and no active node has a prescribed component.
constexpr const char* patch_yaml = R"(
title: "contact patch, linear elastic"
mesh:
  - name: lower
    box: {min: [0, 0, 0], max: [10, 10, 4], divisions: [10, 10, 4], element: hex8}
  - name: upper
    box: {min: [2, 2, 4], max: [8, 8, 8], divisions: [7, 7, 5], element: hex8}
sets:
  - {name: lower.free_top, from: lower.zmax, outside: {min: [2, 2, 3], max: [8, 8, 5]}}
materials:
  elastic: {model: linear_elastic, E: 1000, nu: 0.0}
bodies:
  lower: {blocks: [lower.box], material: elastic}
  upper: {blocks: [upper.box], material: elastic}
boundary_conditions:
  - {set: lower.zmin, components: [x, y, z], value: 0}
  - {set: upper.zmax, components: [x, y], value: 0}
loads:
  - {type: pressure, side_set: upper.zmax, value: 1.0, follower: false}
  - {type: pressure, side_set: lower.free_top, value: 1.0, follower: false}
interfaces:
  - {name: contact, type: contact, slave: upper.zmin, master: lower.zmax, formulation: mortar}
steps: {end_time: 1.0, n_steps: 1}
solver:
  newton: {residual_rel: 1.0e-12, residual_abs: 1.0e-11}
checks:
  - {name: sigma_zz_lower, quantity: stress, component: zz, body: lower, at: quadrature_points, expect: -1.0, rel_tol: 1.0e-10}
  - {name: sigma_zz_upper, quantity: stress, component: zz, body: upper, at: quadrature_points, expect: -1.0, rel_tol: 1.0e-10}
  - {name: top_uz, quantity: displacement, component: z, set: upper.zmax, expect: -0.008, rel_tol: 1.0e-9}
)";

TEST(ContactSolve, PatchTestIsExactInOneFgmresIterationWithASymmetricFactorisation) {
  const fs::path dir = scratch("patch_input");
  const fs::path input = dir / "patch.yaml";
  std::ofstream(input) << patch_yaml;
  const input::ProblemConfig config = input::read_problem(input);
  const Outcome a = run(config, true, "patch"), d = run(config, false, "patch");
  for (const Outcome* r : {&a, &d}) {
    ASSERT_TRUE(r->result.completed) << r->result.failure;
    for (const auto& c : r->result.checks) EXPECT_TRUE(c.passed) << c.name << " " << c.measured;
  }
  const auto& step = a.summary["steps"][0];
  EXPECT_EQ(step["linear_solver"].get<std::string>().rfind("fgmres+cholmod", 0), 0u)
      << step["linear_solver"];
  EXPECT_EQ(step["iterations"][0]["fgmres_iterations"], 1);  // the exact inverse here
  EXPECT_EQ(d.summary["steps"][0]["linear_solver"], "umfpack");
  EXPECT_EQ(step["iterations"].size(), d.summary["steps"][0]["iterations"].size());
  double scale = 0;
  const double du = max_difference(a.dir / "results_000001.vtu", d.dir / "results_000001.vtu",
                                   "displacement", &scale);
  EXPECT_LT(du, 1e-10 * scale);
}

TEST(ContactSolve, IroningGivesTheSameNewtonIterationsAndAnswers) {
  // Large sliding, finite strain, every slave node held in y (prescribed components at the
  // active nodes): the preconditioner is not the exact inverse, FGMRES takes a few iterations,
  // and Newton converges as with the direct solve. The first three steps: contact starts in the
  // second.
  input::ProblemConfig config =
      input::read_problem(fs::path(MORTISE_SOURCE_DIR) / "examples/ironing/ironing.yaml");
  config.steps.times.resize(3);
  config.checks.clear();  // they are about the whole run
  const Outcome a = run(config, true, "ironing"), d = run(config, false, "ironing");
  ASSERT_TRUE(a.result.completed) << a.result.failure;
  ASSERT_TRUE(d.result.completed) << d.result.failure;
  int fgmres = 0;
  for (std::size_t s = 0; s < 3; ++s) {
    const auto& ia = a.summary["steps"][s]["iterations"];
    const auto& id = d.summary["steps"][s]["iterations"];
    ASSERT_EQ(ia.size(), id.size()) << "step " << s + 1;
    for (std::size_t k = 0; k < ia.size(); ++k) {
      const double ra = ia[k]["residual_norm"], rd = id[k]["residual_norm"];
      // Converged residuals differ at round-off; the others agree closely.
      EXPECT_LE(std::abs(ra - rd), 1e-6 * rd + 1e-11) << "step " << s + 1 << " iteration " << k;
      fgmres += ia[k]["fgmres_iterations"].get<int>();
    }
  }
  EXPECT_GT(fgmres, 5);
  double scale = 0;
  const double du = max_difference(a.dir / "results_000003.vtu", d.dir / "results_000003.vtu",
                                   "displacement", &scale);
  EXPECT_LT(du, 1e-9 * scale);
}

}  // namespace
}  // namespace mortise
