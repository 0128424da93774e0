// A disk that fills while a run writes its results (issue 13, docs/reliability.md "Faults during a
// run"). Simulated without root by a file size limit: the program runs under RLIMIT_FSIZE with
// SIGXFSZ ignored, so a write past the limit fails with EFBIG ("File too large"), as a full disk
// fails with ENOSPC. results.exo grows with every step (the VTU files do not), so the limit is
// reached by it at a step that depends on the limit; a limit below one VTU file fails the t = 0
// frame. For every limit: exit code 4 and a message naming the file; every result file present
// is complete (each .vtu parses, results.exo reads, no .tmp is left), the steps before the
// failure are the unlimited run's, results.pvd and summary.json are valid and summary.json says
// `"status": "output_failed"`; and `--restart` without the limit completes the run with the
// unlimited run's results.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "mortise/output/exodus_readback.h"
#include "mortise/output/pvd_writer.h"
#include "support/cli.h"
#include "support/vtu_reader.h"

namespace mortise {
namespace {

namespace fs = std::filesystem;
using test_support::CliOutcome;
using test_support::read_text;
using ::testing::HasSubstr;

const std::string input_text =
    "mesh:\n"
    "  - name: cube\n"
    "    box: {min: [0, 0, 0], max: [1, 1, 1], divisions: [4, 4, 4], element: hex8}\n"
    "materials:\n"
    "  m: {model: neo_hooke, E: 100, nu: 0.3}\n"
    "bodies:\n"
    "  cube: {blocks: [cube.box], material: m}\n"
    "boundary_conditions:\n"
    "  - {set: cube.zmin, components: [x, y, z], value: 0}\n"
    "loads:\n"
    "  - {type: pressure, side_set: cube.zmax, value: 5}\n"
    "steps: {end_time: 1, n_steps: 6}\n"
    "output: {exodus: true}\n";

/// `mortise ARGS` with the file size limit `limit` (bytes; 0: none). The output comes through a
/// pipe, so the limit applies to the files the program writes only.
CliOutcome run_limited(const std::vector<std::string>& args, rlim_t limit) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return {-1, std::strerror(errno)};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(pipe_fds[1], STDOUT_FILENO);
    ::dup2(pipe_fds[1], STDERR_FILENO);
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    if (limit > 0) {
      std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead
      const rlimit r{limit, limit};
      ::setrlimit(RLIMIT_FSIZE, &r);
    }
    std::vector<char*> argv{const_cast<char*>(MORTISE_BINARY)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(MORTISE_BINARY, argv.data());
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  CliOutcome outcome;
  char buffer[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;)
    outcome.output.append(buffer, static_cast<std::size_t>(n));
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  outcome.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  return outcome;
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return INFINITY;
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

std::vector<double> vtu_displacement(const fs::path& file) {
  const output::VtuFile f = output::read_vtu(file);
  const output::VtuArray* u = f.find_point_array("displacement");
  return u ? u->values : std::vector<double>();
}

std::vector<double> exo_displacement(const fs::path& file, int step) {
  return output::read_exodus_field(file, output::FieldAssociation::point, "displacement", 3, step);
}

/// The folder of a run that stopped on a write failure, checked against the unlimited run in
/// `free`. Returns the number of frames in results.pvd.
std::size_t check_left_behind(const fs::path& dir, const fs::path& free) {
  // No partial file: no temporary left, every .vtu complete.
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  const std::vector<output::PvdEntry> frames = output::read_pvd(dir / "results.pvd");
  const std::vector<output::PvdEntry> all = output::read_pvd(free / "results.pvd");
  for (std::size_t k = 0; k < frames.size() && k < all.size(); ++k) {
    EXPECT_EQ(frames[k], all[k]);  // the same frames as the unlimited run, in order
    const std::string text = read_text(dir / frames[k].file);
    EXPECT_TRUE(text.ends_with("</VTKFile>\n")) << frames[k].file;
    EXPECT_EQ(max_difference(vtu_displacement(dir / frames[k].file),
                             vtu_displacement(free / all[k].file)),
              0.0)
        << frames[k].file;
  }
  // No .vtu of the series beyond the frames of results.pvd.
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const bool listed = std::any_of(frames.begin(), frames.end(),
                                    [&](const output::PvdEntry& f) { return f.file == name; });
    EXPECT_TRUE(listed || !name.starts_with("results_") || !name.ends_with(".vtu")) << name;
  }
  // results.exo, if there, reads and holds a prefix of the frames (the VTU of a step is written
  // before its Exodus step), with the unlimited run's values.
  // The run stopped before its end: a frame is missing from the series or from results.exo.
  const std::vector<double> exo_times = fs::exists(dir / "results.exo")
                                            ? output::read_exodus_times(dir / "results.exo")
                                            : std::vector<double>();
  EXPECT_TRUE(frames.size() < all.size() || exo_times.size() < all.size());
  if (fs::exists(dir / "results.exo")) {
    const std::vector<double>& times = exo_times;
    EXPECT_LE(times.size(), frames.size());
    EXPECT_GE(times.size() + 1, frames.size());
    for (std::size_t k = 0; k < times.size() && k < frames.size(); ++k) {
      EXPECT_EQ(times[k], frames[k].time);
      EXPECT_EQ(max_difference(exo_displacement(dir / "results.exo", static_cast<int>(k) + 1),
                               exo_displacement(free / "results.exo", static_cast<int>(k) + 1)),
                0.0);
    }
  }
  // summary.json: valid, says what happened; its steps are the completed ones.
  const nlohmann::json summary = nlohmann::json::parse(read_text(dir / "summary.json"));
  EXPECT_EQ(summary["status"], "output_failed");
  EXPECT_THAT(summary.value("failure", std::string()), HasSubstr("File too large"));
  EXPECT_GE(summary["steps"].size() + 1, frames.size() > 0 ? frames.size() - 1 : 0);
  // globals.csv: whole lines only.
  if (fs::exists(dir / "globals.csv")) {
    EXPECT_TRUE(read_text(dir / "globals.csv").ends_with("\n"));
  }
  return frames.size();
}

TEST(DiskFull, AFailedWriteStopsTheRunAndLeavesOnlyCompleteFiles) {
  test_support::Cli cli(MORTISE_BINARY, "mortise_disk_full");
  const fs::path input = cli.write("cube.yaml", input_text);
  const fs::path free = cli.work() / "free";
  fs::remove_all(free);
  const CliOutcome f = run_limited({"run", input.string(), "-o", free.string()}, 0);
  ASSERT_EQ(f.exit_code, 0) << f.output;
  const auto vtu_size = fs::file_size(free / "results_000001.vtu");
  const auto exo_size = fs::file_size(free / "results.exo");
  const auto summary_size = fs::file_size(free / "summary.json");
  const auto log_size = fs::file_size(free / "mortise.log");
  std::cout << "file sizes: results_000001.vtu " << vtu_size << ", results.exo " << exo_size
            << ", summary.json " << summary_size << ", mortise.log " << log_size << " bytes\n";
  // The limits must leave summary.json and the log below them, so that the failure is recorded.
  ASSERT_LT(std::max(summary_size, log_size), vtu_size / 2);
  ASSERT_LT(vtu_size, exo_size / 3);

  // Below one VTU file: the t = 0 frame fails. Then between a VTU and the whole results.exo:
  // results.exo fails at a later step each time.
  const std::vector<rlim_t> limits = {vtu_size / 2, vtu_size + (exo_size - vtu_size) / 4,
                                      vtu_size + (exo_size - vtu_size) / 2,
                                      vtu_size + (exo_size - vtu_size) * 7 / 8};
  std::size_t previous_frames = 0;
  for (std::size_t i = 0; i < limits.size(); ++i) {
    SCOPED_TRACE(fmt::format("file size limit {} bytes", limits[i]));
    const fs::path dir = cli.work() / fmt::format("limit_{}", i);
    fs::remove_all(dir);
    const CliOutcome o = run_limited({"run", input.string(), "-o", dir.string()}, limits[i]);
    EXPECT_EQ(o.exit_code, 4) << o.output;
    // The message names the file and the reason.
    EXPECT_THAT(o.output, HasSubstr("error: "));
    EXPECT_THAT(o.output, HasSubstr(i == 0 ? "results_000000.vtu" : "results.exo"));
    EXPECT_THAT(o.output, HasSubstr("File too large"));
    const std::size_t frames = check_left_behind(dir, free);
    std::cout << "limit " << limits[i] << " bytes: exit " << o.exit_code << ", " << frames
              << " complete frame(s) kept; "
              << o.output.substr(o.output.rfind("error: ") == std::string::npos
                                     ? 0
                                     : o.output.rfind("error: "));
    if (i == 0) {
      EXPECT_EQ(frames, 0u);
    } else {
      EXPECT_GT(frames, previous_frames);  // a larger limit gets further
    }
    previous_frames = frames;

    // Space again: the run is continued from its last restart point, to the unlimited results.
    if (i == 0) continue;
    const CliOutcome r = run_limited({"run", input.string(), "-o", dir.string(), "--restart"}, 0);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(output::read_pvd(dir / "results.pvd"), output::read_pvd(free / "results.pvd"));
    const std::vector<double> times = output::read_exodus_times(free / "results.exo");
    ASSERT_EQ(output::read_exodus_times(dir / "results.exo"), times);
    double d = 0;
    for (int step = 1; step <= static_cast<int>(times.size()); ++step)
      d = std::max(d, max_difference(exo_displacement(dir / "results.exo", step),
                                     exo_displacement(free / "results.exo", step)));
    EXPECT_LE(d, 1e-12);
    EXPECT_EQ(nlohmann::json::parse(read_text(dir / "summary.json"))["status"], "ok");
  }
}

}  // namespace
}  // namespace mortise
