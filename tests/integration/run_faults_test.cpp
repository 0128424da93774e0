// Faults during a run (issue 13, docs/reliability.md): an output folder that cannot be created or
// written is refused with exit code 4 before anything is solved; summary.json is valid JSON at
// every moment of a run (written to a temporary and renamed); a NaN in the residual cuts the step
// back and, when it persists, stops the run with a message naming the step (exit code 2) and the
// completed steps kept.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "mortise/output/pvd_writer.h"
#include "support/cli.h"

namespace mortise {
namespace {

namespace fs = std::filesystem;
using test_support::Cli;
using test_support::read_text;
using ::testing::HasSubstr;
using ::testing::Not;

std::string cube(int divisions, const std::string& load, const std::string& steps) {
  const std::string d = std::to_string(divisions);
  return "mesh:\n"
         "  - name: cube\n"
         "    box: {min: [0, 0, 0], max: [1, 1, 1], divisions: [" +
         d + ", " + d + ", " + d +
         "], element: hex8}\n"
         "materials:\n"
         "  m: {model: neo_hooke, E: 100, nu: 0.3}\n"
         "bodies:\n"
         "  cube: {blocks: [cube.box], material: m}\n"
         "boundary_conditions:\n"
         "  - {set: cube.zmin, components: [x, y, z], value: 0}\n"
         "loads:\n"
         "  - {type: pressure, side_set: cube.zmax, value: " +
         load + "}\n" + steps;
}

TEST(RunFaults, AnOutputPathThatIsAFileIsRefusedBeforeSolving) {
  Cli cli(MORTISE_BINARY, "mortise_run_faults_file");
  const fs::path input = cli.write("cube.yaml", cube(1, "1", "steps: {end_time: 1, n_steps: 2}\n"));
  const fs::path not_a_folder = cli.write("results", "a file where the folder should be");
  const auto o = cli.run("run " + input.string() + " -o " + not_a_folder.string());
  EXPECT_EQ(o.exit_code, 4) << o.output;
  EXPECT_THAT(o.output, HasSubstr("error: cannot create the output directory '" +
                                  not_a_folder.string() + "'"));
  EXPECT_THAT(o.output, Not(HasSubstr("step ")));  // nothing was solved
  EXPECT_EQ(read_text(not_a_folder), "a file where the folder should be");
}

TEST(RunFaults, AFolderThatCannotBeWrittenIsRefusedBeforeSolving) {
  Cli cli(MORTISE_BINARY, "mortise_run_faults_unwritable");
  const fs::path input = cli.write("cube.yaml", cube(1, "1", "steps: {end_time: 1, n_steps: 2}\n"));
  // root may write into any folder whatever its mode: it gets one of procfs, where no file can
  // be created.
  fs::path folder = "/proc/self";
  if (::geteuid() != 0) {
    folder = cli.work() / "read_only";
    fs::create_directories(folder);
    fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec);
  }
  const auto o = cli.run("run " + input.string() + " -o " + folder.string());
  if (::geteuid() != 0) fs::permissions(folder, fs::perms::owner_all);
  EXPECT_EQ(o.exit_code, 4) << o.output;
  EXPECT_THAT(o.output,
              HasSubstr("error: the output directory '" + folder.string() + "' is not writable"));
  EXPECT_THAT(o.output, Not(HasSubstr("step ")));
}

/// Runs `mortise run input -o out` in the background (stdout and stderr to `terminal`).
pid_t spawn_run(const fs::path& input, const fs::path& out, const fs::path& terminal) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(terminal.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execl(MORTISE_BINARY, MORTISE_BINARY, "run", "-q", input.c_str(), "-o", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// Read while the run writes it, many times over: summary.json parses every time.
TEST(RunFaults, SummaryJsonIsValidAtEveryMoment) {
  Cli cli(MORTISE_BINARY, "mortise_run_faults_summary");
  const fs::path out = cli.work() / "out";
  fs::remove_all(out);
  const fs::path input =
      cli.write("long.yaml", cube(3, "1", "steps: {end_time: 1, n_steps: 5000}\n"));
  const pid_t pid = spawn_run(input, out, cli.work() / "terminal.txt");
  ASSERT_GT(pid, 0);
  int reads = 0, invalid = 0;
  std::size_t steps = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while ((reads < 300 || steps < 20) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (!fs::exists(out / "summary.json")) continue;
    const nlohmann::json j = nlohmann::json::parse(read_text(out / "summary.json"), nullptr, false);
    ++reads;
    if (j.is_discarded()) {
      ++invalid;
      continue;
    }
    steps = j["steps"].size();
  }
  ::kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << read_text(cli.work() / "terminal.txt");
  EXPECT_EQ(WEXITSTATUS(status), 143);
  EXPECT_GE(reads, 300);
  EXPECT_GE(steps, 20u);
  EXPECT_EQ(invalid, 0) << "of " << reads << " reads";
  const nlohmann::json final_summary = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_EQ(final_summary["status"], "interrupted");
  EXPECT_FALSE(fs::exists(out / "summary.json.tmp"));
}

// The pressure is NaN after t = 0.5: step 2 and each of its cutbacks see a NaN residual.
TEST(RunFaults, APersistentNanInTheResidualNamesTheStep) {
  Cli cli(MORTISE_BINARY, "mortise_run_faults_nan");
  const fs::path input =
      cli.write("nan.yaml", cube(1, "{expression: \"t > 0.5 ? sqrt(0.5 - t) : t\"}",
                                 "steps: {end_time: 1, n_steps: 2, max_cutbacks: 3}\n"));
  const fs::path out = cli.work() / "out";
  const auto o = cli.run("run " + input.string() + " -o " + out.string());
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_THAT(o.output, HasSubstr("cutback: step 2 from t = 0.5 to t = 1 failed: iteration 0: the "
                                  "residual is not finite (NaN or Inf)"));
  EXPECT_THAT(o.output, HasSubstr("error: run stopped: step 2 (to t = 0.5625) failed after 3 "
                                  "cutback(s) (increment 0.0625): iteration 0: the residual is "
                                  "not finite (NaN or Inf)"));
  const nlohmann::json summary = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_EQ(summary["status"], "not_converged");
  EXPECT_THAT(summary["failure"].get<std::string>(), HasSubstr("step 2 (to t = 0.5625)"));
  ASSERT_EQ(summary["cutbacks"].size(), 3u);
  for (const auto& c : summary["cutbacks"]) {
    EXPECT_EQ(c["step"], 2);
    EXPECT_THAT(c["reason"].get<std::string>(), HasSubstr("not finite"));
  }
  // Step 1 is kept: its frame after the t = 0 one.
  EXPECT_EQ(summary["steps"].size(), 1u);
  EXPECT_EQ(output::read_pvd(out / "results.pvd").size(), 2u);
}

}  // namespace
}  // namespace mortise
