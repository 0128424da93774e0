// Restart (issue 13 item 4, docs/reliability.md "Restart"): a contact run stopped after step 2
// and continued with `--restart` gives the uninterrupted run's later steps (displacements and
// contact multipliers to 1e-12; in fact to the bit), keeps and appends to the earlier output,
// and records the restart in summary.json, results.exo included; a changed input is refused
// naming the change, and a missing restart file is a clear error.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "mortise/output/exodus_readback.h"
#include "mortise/output/pvd_writer.h"
#include "support/cli.h"
#include "support/vtu_reader.h"

namespace mortise {
namespace {

namespace fs = std::filesystem;
using test_support::Cli;
using test_support::read_text;
using ::testing::HasSubstr;
using ::testing::Not;

// A block pressed 0.06 into contact with another (gap 0.02) until t = 2, then slid along x
// until t = 4: the active set grows and the contact zone moves. One target time with Newton
// limited to 4 iterations: the step to t = 4 and to t = 2 are cut back, and the run goes on in
// steps of 1 with 2 cutbacks recorded, so the restart must continue the cutback state (a fresh
// increment to the target would try t = 4 again). The condensed system is factorised directly
// (`contact_solve: direct`): the default formulation is mortar here (the slave face lies on the
// master), and with its FGMRES solve (`contact_solve: auto`) the continued run matches only to
// round-off (globals.csv differs in the last digits, results.exo by 5.9e-12; docs/reliability.md).
std::string problem(const std::string& modulus = "1000", const std::string& title = "restart") {
  return "title: \"" + title +
         "\"\n"
         "mesh:\n"
         "  - name: lower\n"
         "    box: {min: [0, 0, 0], max: [4, 4, 1], divisions: [6, 6, 2], element: hex8}\n"
         "  - name: upper\n"
         "    box: {min: [1, 1, 1.02], max: [3, 3, 2], divisions: [4, 4, 2], element: hex8}\n"
         "materials:\n"
         "  rubber: {model: neo_hooke, E: " +
         modulus +
         ", nu: 0.3}\n"
         "bodies:\n"
         "  lower: {blocks: [lower.box], material: rubber}\n"
         "  upper: {blocks: [upper.box], material: rubber}\n"
         "boundary_conditions:\n"
         "  - {set: lower.zmin, components: [x, y, z], value: 0}\n"
         "  - {set: upper.zmax, components: [y], value: 0}\n"
         "  - {set: upper.zmax, components: [z], value: {table: [[0, 0], [2, -0.08], [4, "
         "-0.08]]}}\n"
         "  - {set: upper.zmax, components: [x], value: {table: [[0, 0], [2, 0], [4, 0.3]]}}\n"
         "interfaces:\n"
         "  - {name: contact, type: contact, slave: upper.zmin, master: lower.zmax}\n"
         "steps: {times: [4.0], max_cutbacks: 4}\n"
         "solver:\n"
         "  newton: {max_iterations: 4, residual_rel: 1.0e-10, residual_abs: 1.0e-10}\n"
         "  contact_solve: direct\n";
}

nlohmann::json summary(const fs::path& dir) {
  return nlohmann::json::parse(read_text(dir / "summary.json"));
}

double max_difference(const fs::path& a, const fs::path& b, const std::string& field) {
  const output::VtuFile fa = output::read_vtu(a), fb = output::read_vtu(b);
  const output::VtuArray* x = fa.find_point_array(field);
  const output::VtuArray* y = fb.find_point_array(field);
  if (!x || !y || x->values.size() != y->values.size()) return INFINITY;
  double d = 0;
  for (std::size_t i = 0; i < x->values.size(); ++i)
    d = std::max(d, std::abs(x->values[i] - y->values[i]));
  return d;
}

double max_abs(const fs::path& a, const std::string& field) {
  const output::VtuFile f = output::read_vtu(a);
  double m = 0;
  for (double v : f.find_point_array(field)->values) m = std::max(m, std::abs(v));
  return m;
}

/// Every field ResultWriter writes to results.exo (the contact problem has no tying multipliers).
struct ExodusField {
  const char* name;
  output::FieldAssociation association;
  int n_components;
};
constexpr ExodusField exodus_fields[] = {
    {"displacement", output::FieldAssociation::point, 3},
    {"cauchy_stress", output::FieldAssociation::point, 6},
    {"reaction_force", output::FieldAssociation::point, 3},
    // Components "1", "2", "3": the variables principal_stress_1, _2, _3.
    {"principal_stress_1", output::FieldAssociation::point, 1},
    {"principal_stress_2", output::FieldAssociation::point, 1},
    {"principal_stress_3", output::FieldAssociation::point, 1},
    {"cell_cauchy_stress", output::FieldAssociation::cell, 6},
    {"von_mises", output::FieldAssociation::cell, 1},
    {"block", output::FieldAssociation::cell, 1},
    {"body", output::FieldAssociation::cell, 1},
};

/// The largest difference of any field of results.exo between two runs, over every step (the
/// files must hold the same times).
double max_exodus_difference(const fs::path& a, const fs::path& b) {
  const std::vector<double> times = output::read_exodus_times(a);
  if (times != output::read_exodus_times(b)) return INFINITY;
  double d = 0;
  for (int step = 1; step <= static_cast<int>(times.size()); ++step)
    for (const ExodusField& f : exodus_fields) {
      const auto x = output::read_exodus_field(a, f.association, f.name, f.n_components, step);
      const auto y = output::read_exodus_field(b, f.association, f.name, f.n_components, step);
      if (x.size() != y.size()) return INFINITY;
      for (std::size_t i = 0; i < x.size(); ++i) d = std::max(d, std::abs(x[i] - y[i]));
    }
  return d;
}

/// Runs the problem to `dir`, stopped after step 2 (exit 130, as SIGINT would).
void run_stopped(Cli& cli, const fs::path& input, const fs::path& dir) {
  const auto o = cli.run("run " + input.string() + " -o " + dir.string() + " --stop-after-step 2");
  ASSERT_EQ(o.exit_code, 130) << o.output;
  ASSERT_TRUE(fs::exists(dir / "restart.bin"));
  ASSERT_EQ(summary(dir)["status"], "interrupted");
}

TEST(Restart, ContinuedRunEqualsTheUninterruptedRun) {
  Cli cli(MORTISE_BINARY, "mortise_restart_equal");
  const fs::path input = cli.write("contact.yaml", problem());
  const fs::path full = cli.work() / "full", part = cli.work() / "part";
  fs::remove_all(full);
  fs::remove_all(part);
  const auto f = cli.run("run " + input.string() + " -o " + full.string());
  ASSERT_EQ(f.exit_code, 0) << f.output;
  const nlohmann::json sf = summary(full);
  ASSERT_EQ(sf["steps"].size(), 4u);
  EXPECT_EQ(sf["cutbacks"].size(), 2u);  // the restart continues a cut-back increment

  run_stopped(cli, input, part);
  EXPECT_EQ(summary(part)["steps"].size(), 2u);
  const auto r = cli.run("run " + input.string() + " -o " + part.string() + " --restart");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("restart: continuing from step 2 (t = 2)"));
  EXPECT_THAT(r.output, Not(HasSubstr("step   1  t")));
  EXPECT_THAT(r.output, Not(HasSubstr("cutback:")));  // the halved increment is kept

  // Every later step: displacements and contact multipliers.
  double max_u = 0, max_z = 0;
  for (int n : {3, 4}) {
    const std::string name = fmt::format("results_{:06d}.vtu", n);
    max_u = std::max(max_u, max_difference(full / name, part / name, "displacement"));
    const std::string surface = fmt::format("interface_contact_{:06d}.vtu", n - 1);
    max_z = std::max(max_z, max_difference(full / surface, part / surface, "lagrange_multiplier"));
    EXPECT_GT(max_abs(full / surface, "lagrange_multiplier"), 1.0);  // in contact
  }
  RecordProperty("max_displacement_difference", fmt::format("{:.3g}", max_u));
  RecordProperty("max_multiplier_difference", fmt::format("{:.3g}", max_z));
  std::cout << "max |u_restart - u_full| = " << max_u << ", max |z_restart - z_full| = " << max_z
            << "\n";
  EXPECT_LE(max_u, 1e-12);
  EXPECT_LE(max_z, 1e-12);

  // The earlier output is kept and continued: the series, globals.csv, summary.json.
  EXPECT_EQ(output::read_pvd(part / "results.pvd"), output::read_pvd(full / "results.pvd"));
  EXPECT_EQ(output::read_pvd(part / "interface_contact.pvd"),
            output::read_pvd(full / "interface_contact.pvd"));
  EXPECT_EQ(read_text(part / "globals.csv"), read_text(full / "globals.csv"));
  const nlohmann::json sp = summary(part);
  EXPECT_EQ(sp["status"], "ok");
  ASSERT_EQ(sp["steps"].size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(sp["steps"][k]["step"], sf["steps"][k]["step"]);
    EXPECT_EQ(sp["steps"][k]["time"], sf["steps"][k]["time"]);
    EXPECT_EQ(sp["steps"][k]["cutbacks"], sf["steps"][k]["cutbacks"]);
  }
  EXPECT_EQ(sp["cutbacks"], sf["cutbacks"]);
  EXPECT_EQ(sp["restarted_from_step"], 2);
  ASSERT_EQ(sp["restarts"].size(), 1u);
  EXPECT_EQ(sp["restarts"][0]["step"], 2);
  EXPECT_EQ(sp["restarts"][0]["time"], 2.0);
  // The log is appended to: the first run's lines are still there.
  const std::string log = read_text(part / "mortise.log");
  EXPECT_THAT(log, HasSubstr("step   2  t = 2"));
  EXPECT_THAT(log, HasSubstr("step   4  t = 4"));

  // Nothing is left to continue once the run completed.
  const auto again = cli.run("run " + input.string() + " -o " + part.string() + " --restart");
  EXPECT_EQ(again.exit_code, 3) << again.output;
  EXPECT_THAT(again.output, HasSubstr("nothing to continue"));
}

// results.exo is continued: its steps up to the restart are kept and the later ones appended, to
// the uninterrupted run's values; a step written to it whose restart point was not stored (the
// run died between the two) is dropped and computed again.
TEST(Restart, ExodusOutputIsContinued) {
  Cli cli(MORTISE_BINARY, "mortise_restart_exodus");
  const fs::path input = cli.write("contact.yaml", problem() + "output: {exodus: true}\n");
  const fs::path full = cli.work() / "full", part = cli.work() / "part",
                 ahead = cli.work() / "ahead";
  for (const fs::path& d : {full, part, ahead}) fs::remove_all(d);
  const auto f = cli.run("run " + input.string() + " -o " + full.string());
  ASSERT_EQ(f.exit_code, 0) << f.output;
  const std::vector<double> times = {0, 1, 2, 3, 4};  // the t = 0 frame and steps 1 to 4
  ASSERT_EQ(output::read_exodus_times(full / "results.exo"), times);

  // Stopped after step 2, continued.
  run_stopped(cli, input, part);
  EXPECT_EQ(output::read_exodus_times(part / "results.exo"), std::vector<double>({0, 1, 2}));
  const auto r = cli.run("run " + input.string() + " -o " + part.string() + " --restart");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(output::read_exodus_times(part / "results.exo"), times);
  const double d_part = max_exodus_difference(full / "results.exo", part / "results.exo");

  // A step written but not checkpointed: stopped after step 2, continued and stopped after
  // step 3, then the restart file of step 2 put back. results.exo holds t = 3, restart.bin
  // knows t = 2: the restart drops t = 3 and computes it again.
  run_stopped(cli, input, ahead);
  fs::copy_file(ahead / "restart.bin", cli.work() / "restart_step2.bin",
                fs::copy_options::overwrite_existing);
  const auto s3 =
      cli.run("run " + input.string() + " -o " + ahead.string() + " --restart --stop-after-step 3");
  ASSERT_EQ(s3.exit_code, 130) << s3.output;
  ASSERT_EQ(output::read_exodus_times(ahead / "results.exo"), std::vector<double>({0, 1, 2, 3}));
  fs::copy_file(cli.work() / "restart_step2.bin", ahead / "restart.bin",
                fs::copy_options::overwrite_existing);
  const auto a = cli.run("run " + input.string() + " -o " + ahead.string() + " --restart");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  EXPECT_THAT(a.output, HasSubstr("restart: continuing from step 2 (t = 2)"));
  EXPECT_EQ(output::read_exodus_times(ahead / "results.exo"), times);
  const double d_ahead = max_exodus_difference(full / "results.exo", ahead / "results.exo");

  RecordProperty("max_exodus_difference", fmt::format("{:.3g}", std::max(d_part, d_ahead)));
  std::cout << "results.exo, every field and step: max |restart - full| = " << d_part
            << " (stopped after step 2), " << d_ahead << " (a step written but not checkpointed)\n";
  EXPECT_LE(d_part, 1e-12);
  EXPECT_LE(d_ahead, 1e-12);
  // The VTU series is continued alongside, as without Exodus.
  EXPECT_EQ(output::read_pvd(part / "results.pvd"), output::read_pvd(full / "results.pvd"));
  EXPECT_EQ(output::read_pvd(ahead / "results.pvd"), output::read_pvd(full / "results.pvd"));
  EXPECT_FALSE(fs::exists(part / "results.exo.tmp"));
}

TEST(Restart, AChangedInputIsRefusedNamingTheChange) {
  Cli cli(MORTISE_BINARY, "mortise_restart_changed");
  const fs::path input = cli.write("contact.yaml", problem());
  const fs::path dir = cli.work() / "out";
  fs::remove_all(dir);
  run_stopped(cli, input, dir);
  const std::string before = read_text(dir / "summary.json");

  // A material changed: refused, naming the section; nothing in the folder changes.
  const fs::path stiffer = cli.write("stiffer.yaml", problem("2000"));
  const auto o = cli.run("run " + stiffer.string() + " -o " + dir.string() + " --restart");
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_THAT(o.output, HasSubstr("cannot restart from"));
  EXPECT_THAT(o.output, HasSubstr("the input file changed (hash "));
  EXPECT_THAT(o.output, HasSubstr("section(s) `materials` differ"));
  EXPECT_EQ(read_text(dir / "summary.json"), before);
  EXPECT_FALSE(fs::exists(dir / "results_000003.vtu"));

  // Another mesh: refused, naming the mesh.
  std::string finer = problem();
  finer.replace(finer.find("divisions: [4, 4, 2]"), 20, "divisions: [5, 5, 2]");
  const fs::path finer_input = cli.write("finer.yaml", finer);
  const auto m = cli.run("run " + finer_input.string() + " -o " + dir.string() + " --restart");
  EXPECT_EQ(m.exit_code, 3) << m.output;
  EXPECT_THAT(m.output, HasSubstr("`mesh`"));
  EXPECT_THAT(m.output, HasSubstr("the mesh changed: 255 nodes"));

  // A new title (does not change the solution): accepted, and said.
  const fs::path retitled = cli.write("retitled.yaml", problem("1000", "restart, new title"));
  const auto t = cli.run("run " + retitled.string() + " -o " + dir.string() + " --restart");
  EXPECT_EQ(t.exit_code, 0) << t.output;
  EXPECT_THAT(t.output, HasSubstr("section(s) `title` differ"));
  EXPECT_EQ(summary(dir)["steps"].size(), 4u);
}

TEST(Restart, WithoutARestartFileIsAClearError) {
  Cli cli(MORTISE_BINARY, "mortise_restart_missing");
  const fs::path input = cli.write("contact.yaml", problem());
  const fs::path dir = cli.work() / "empty";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto o = cli.run("run " + input.string() + " -o " + dir.string() + " --restart");
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_THAT(o.output, HasSubstr("cannot restart: there is no restart file '" +
                                  (dir / "restart.bin").string() + "'"));
  EXPECT_THAT(o.output, Not(HasSubstr("step ")));
  EXPECT_FALSE(fs::exists(dir / "summary.json"));

  // A damaged one is refused too.
  std::ofstream(dir / "restart.bin") << "MORTISE-RESTART 1\ngarbage";
  const auto d = cli.run("run " + input.string() + " -o " + dir.string() + " --restart");
  EXPECT_EQ(d.exit_code, 3) << d.output;
  EXPECT_THAT(d.output, HasSubstr("cannot restart:"));
}

}  // namespace
}  // namespace mortise
