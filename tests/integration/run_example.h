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
#include <sstream>
#include <string>
#include <vector>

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
  // Every step's loads and reactions (interface forces on supported nodes included) balance, to
  // 1e-10 of the largest force of the run, or Newton's tolerance where the example's is looser.
  {
    double scale = 0, worst = 0;
    for (const auto& step : summary["steps"]) {
      scale = std::max(scale, step["equilibrium"]["force_scale"].get<double>());
      worst = std::max(worst, step["equilibrium"]["imbalance"].get<double>());
    }
    EXPECT_LE(worst, std::max(1e-10, config.solver.newton.residual_rel) * scale)
        << "loads and reactions do not balance: " << worst << " of " << scale;
  }
  // The reaction checks measure what globals.csv lists for the last step.
  {
    std::ifstream csv(*options.output_directory / "globals.csv");
    std::string header, line, last;
    std::getline(csv, header);
    while (std::getline(csv, line)) last = line;
    const auto cells = [](const std::string& text) {
      std::vector<std::string> out;
      std::stringstream ss(text);
      for (std::string c; std::getline(ss, c, ',');) out.push_back(c);
      return out;
    };
    const std::vector<std::string> columns = cells(header), values = cells(last);
    for (std::size_t k = 0; k < config.checks.size(); ++k) {
      const input::Check& check = config.checks[k];
      if (check.quantity != input::CheckQuantity::reaction) continue;
      const std::string column =
          "reaction_" + check.target.name + "_" + std::string(input::name(check.component));
      const auto at = std::find(columns.begin(), columns.end(), column);
      ASSERT_NE(at, columns.end()) << column;
      EXPECT_EQ(std::stod(values[at - columns.begin()]), result.checks[k].measured) << column;
    }
  }
  if (formulation)
    for (const auto& i : summary["interfaces"])
      if (i.contains("formulation")) {
        EXPECT_EQ(i["formulation"], std::string(contact::name(*formulation)));
      }
  // The default formulation (auto) as docs/contact.md says: mortar where the slave face lies on
  // the master (the patch tests: its rim is where the contact zone ends), where its only feature
  // edges lie on symmetry planes (Hertz) or every slave node is held in y (ironing);
  // point_line_surface where feature edges beside no face on the master are left (the swapped
  // patch test's slave reaches beyond the master) and in the inputs that set it (`_pls`).
  if (!formulation && (dir == "contact_patch" || name == "hertz" || name == "ironing")) {
    const bool pls = name.find("_pls") != std::string::npos || name == "contact_patch_hex8_swapped";
    for (const auto& i : summary["interfaces"])
      if (i.contains("formulation")) {
        EXPECT_EQ(i["formulation"], pls ? "point_line_surface" : "mortar");
      }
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
    // The residuals above 10 x the round-off floor (the smallest residual), from the largest on
    // (a displacement-driven step's iteration 0 has the prescribed increment lifted out: its
    // residual is no Newton residual), and the first one at the floor after them.
    const auto peak = std::max_element(all.begin(), all.end());
    const double floor = *std::min_element(peak, all.end());
    std::vector<double> r;
    double next = floor;
    for (auto v = peak; v != all.end(); ++v) {
      if (*v <= 10 * floor) {
        next = *v;
        break;
      }
      r.push_back(*v);
    }
    ASSERT_GE(r.size(), 2u) << "too few iterations to see a rate";
    if (r.size() >= 3) {
      const std::size_t k = r.size() - 1;
      const double order = std::log(r[k] / r[k - 1]) / std::log(r[k - 1] / r[k - 2]);
      std::printf("last step: Newton order %.2f\n", order);
      EXPECT_GT(order, 1.8) << "Newton is not quadratic in the last step";
    } else {
      // Two residuals above the floor: the order through the floor value is a lower bound only;
      // below 1.8 the iteration still counts as quadratic where order 1.8 would have reached the
      // floor from the second residual, r_1 (r_1 / r_0)^1.8 <= 10 floor.
      const double bound = std::log(next / r[1]) / std::log(r[1] / r[0]);
      const double predicted = r[1] * std::pow(r[1] / r[0], 1.8);
      std::printf("last step: %.3e, %.3e, then the floor %.3e: Newton order >= %.2f\n", r[0], r[1],
                  next, bound);
      EXPECT_TRUE(bound > 1.8 || predicted <= 10 * floor)
          << "Newton is not quadratic in the last step: residuals " << r[0] << ", " << r[1]
          << ", then " << next << " (floor " << floor << ")";
    }
  }
  // The series starts with the undeformed frame at t = 0 and ends with the last step.
  const auto frames = output::read_pvd(*options.output_directory / "results.pvd");
  ASSERT_GE(frames.size(), 2u);
  EXPECT_EQ(frames.front().time, 0.0);
  EXPECT_DOUBLE_EQ(frames.back().time, config.steps.end_time());
  // Every interface's series is numbered like the volume series: the same times, frame 0 at
  // t = 0 (before, the interface series started with step 1 as its frame 0).
  for (const auto& entry : std::filesystem::directory_iterator(*options.output_directory)) {
    const std::string file = entry.path().filename().string();
    if (file.rfind("interface_", 0) != 0 || entry.path().extension() != ".pvd") continue;
    const auto surface = output::read_pvd(entry.path());
    ASSERT_EQ(surface.size(), frames.size()) << file;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      EXPECT_EQ(surface[k].time, frames[k].time) << file << " frame " << k;
      EXPECT_NE(surface[k].file.find(fmt::format("_{:06d}.vtu", k)), std::string::npos)
          << surface[k].file;
    }
  }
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
