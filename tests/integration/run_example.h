#pragma once
// Runs an example input as a test: its checks, Newton's rate (contact), its output files
// (shared by examples_test.cpp and examples_petsc_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include <unistd.h>

#include "mortise/contact/contact_settings.h"
#include "mortise/input/input_reader.h"
#include "mortise/output/exodus_readback.h"
#include "mortise/output/pvd_writer.h"
#include "mortise/problem/run.h"
#include "mortise/solver/linear_solver.h"

namespace mortise::example_test {

inline const std::filesystem::path source_dir = MORTISE_SOURCE_DIR;

inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mortise_examples_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

/// Runs an example and asserts its checks, Newton's rate (contact) and its output. "dir" means
/// examples/dir/dir.yaml, "dir/file" examples/dir/file.yaml. `formulation`: if set, every contact
/// interface of the example uses it instead of the file's, and the summary must report it.
/// `linear`: if set, the example's linear solver is replaced by it.
inline void run_example(const std::string& param, std::optional<contact::Formulation> formulation,
                        std::optional<solver::LinearSolverKind> linear = std::nullopt) {
  const auto slash = param.find('/');
  const std::string name = slash == std::string::npos ? param : param.substr(slash + 1);
  const std::string dir = slash == std::string::npos ? param : param.substr(0, slash);
  const auto input = source_dir / "examples" / dir / (name + ".yaml");
  input::ProblemConfig config = input::read_problem(input);
  ASSERT_FALSE(config.checks.empty()) << "an example without checks verifies nothing";
  if (formulation)
    for (auto& i : config.interfaces)
      if (i.kind == input::InterfaceKind::contact) i.contact.formulation = *formulation;
  if (linear) config.solver.linear.kind = *linear;
  problem::RunOptions options;
  options.output_directory =
      scratch_dir((formulation ? name + "_" + std::string(contact::name(*formulation)) : name) +
                  (linear ? "_" + std::string(solver::name(*linear)) : std::string()));
  const problem::RunResult result = problem::run(config, options);
  EXPECT_TRUE(result.completed) << result.failure;
  for (const auto& c : result.checks)
    EXPECT_TRUE(c.passed) << c.name << ": " << c.description << " measured " << c.measured
                          << " expected " << c.expect << " tol " << c.tolerance;
  EXPECT_EQ(result.exit_code, problem::exit_ok);
  EXPECT_TRUE(std::filesystem::exists(*options.output_directory / "results.pvd"));
  std::ifstream in(*options.output_directory / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["status"], "ok");
  if (linear)
    for (const auto& step : summary["steps"]) {
      // Directly, or as the inner solver of FGMRES with the contact preconditioner.
      const std::string used = step["linear_solver"];
      const std::string want(solver::name(*linear));
      EXPECT_TRUE(used == want || used.rfind("fgmres+" + want + " ", 0) == 0) << used;
    }
  EXPECT_EQ(summary["steps"].size(), config.steps.times.size());
  if (formulation)
    for (const auto& i : summary["interfaces"])
      if (i.contains("formulation")) {
        EXPECT_EQ(i["formulation"], std::string(contact::name(*formulation)));
      }
  // The default formulation (auto) as docs/contact.md says: point, line and surface multipliers
  // where the slave has feature edges (the patch tests' block rims), mortar where its only
  // feature edges lie on symmetry planes (Hertz) or every slave node is held in y (ironing).
  if (!formulation && (dir == "contact_patch" || name == "hertz" || name == "ironing"))
    for (const auto& i : summary["interfaces"])
      if (i.contains("formulation")) {
        EXPECT_EQ(i["formulation"], dir == "contact_patch" ? "point_line_surface" : "mortar");
      }
  // Contact: the semi-smooth Newton method converges quadratically once the active set has
  // settled (consistent linearisation). Order p = log(r2/r1) / log(r1/r0) from the last three
  // residuals of the last step clearly above its round-off floor (10x the smallest residual);
  // when only two are above it, the first residual at the floor stands in for r2 (a lower
  // bound of the order: the true r2 is no larger).
  const bool contact = std::any_of(config.interfaces.begin(), config.interfaces.end(),
                                   [](auto& i) { return i.kind == input::InterfaceKind::contact; });
  if (name == "ironing") {
    // While sliding (t > 1): the active set moves every step (nodes enter and leave), no step
    // is cut back, and the normal force stays smooth (within 0.1 % of its mean).
    std::vector<double> fz;
    for (const auto& step : summary["steps"]) {
      if (step["time"].get<double>() <= 1.0 + 1e-12) continue;
      EXPECT_EQ(step["cutbacks"].get<int>(), 0) << "step " << step["step"];
      for (const auto& i : step["interfaces"]) {
        if (!i.contains("active_nodes")) continue;
        int added = 0, removed = 0;
        for (const auto& a : i["active_set_per_iteration"]) {
          added += a["added"].get<int>();
          removed += a["removed"].get<int>();
        }
        EXPECT_GT(added, 0) << "step " << step["step"] << ": the active set did not move";
        EXPECT_GT(removed, 0) << "step " << step["step"] << ": the active set did not move";
        fz.push_back(i["slave_contact_force"][2].get<double>());
      }
    }
    ASSERT_GT(fz.size(), 10u);
    double mean = 0;
    for (double f : fz) mean += f / static_cast<double>(fz.size());
    for (double f : fz) EXPECT_LT(std::abs(f - mean), 1e-3 * std::abs(mean));
  }
  if (contact) {
    std::vector<double> all;
    for (const auto& it : summary["steps"].back()["iterations"])
      all.push_back(it["residual_norm"].get<double>());
    const double floor = *std::min_element(all.begin(), all.end());
    std::vector<double> r;
    for (double v : all)
      if (v > 10 * floor) r.push_back(v);
    if (r.size() < 3)
      for (double v : all)
        if (v <= 10 * floor) {
          r.push_back(v);
          break;
        }
    ASSERT_GE(r.size(), 3u) << "too few iterations to measure a rate";
    const std::size_t k = r.size() - 1;
    const double order = std::log(r[k] / r[k - 1]) / std::log(r[k - 1] / r[k - 2]);
    std::printf("last step: Newton order %.2f\n", order);
    EXPECT_GT(order, 1.8) << "Newton is not quadratic in the last step";
  }
  // The series starts with the undeformed frame at t = 0 and ends with the last step.
  const auto frames = output::read_pvd(*options.output_directory / "results.pvd");
  ASSERT_GE(frames.size(), 2u);
  EXPECT_EQ(frames.front().time, 0.0);
  EXPECT_DOUBLE_EQ(frames.back().time, config.steps.end_time());
  if (config.output.exodus) {  // the Exodus file holds t = 0, every step, the final displacement
    const auto exo = *options.output_directory / "results.exo";
    ASSERT_TRUE(std::filesystem::exists(exo));
    const auto times = output::read_exodus_times(exo);
    ASSERT_EQ(times.size(), config.steps.times.size() + 1);
    EXPECT_EQ(times.front(), 0.0);
    EXPECT_DOUBLE_EQ(times.back(), config.steps.end_time());
    const auto u = output::read_exodus_field(exo, output::FieldAssociation::point, "displacement",
                                             3, static_cast<int>(times.size()));
    double max_abs = 0;
    for (double v : u) max_abs = std::max(max_abs, std::abs(v));
    EXPECT_GT(max_abs, 0.0);
  }
}

}  // namespace mortise::example_test
