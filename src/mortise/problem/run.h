#pragma once
// Running a problem end to end: mesh, model, load steps, output, checks, summary.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mortise/input/problem_config.h"
#include "mortise/mesh/mesh.h"
#include "mortise/problem/checks.h"
#include "mortise/problem/model_setup.h"
#include "mortise/problem/output_directory.h"
#include "mortise/problem/result_writer.h"
#include "mortise/problem/run_summary.h"
#include "mortise/problem/solid_model.h"

namespace mortise::problem {

struct RunOptions {
  std::optional<std::filesystem::path> output_directory;  ///< overrides output.directory
  /// Write results, summary.json and mortise.log (and first remove those of an earlier run).
  bool write_files = true;
  /// Polled before every Newton iteration: true stops the run cleanly (completed steps and their
  /// output are kept, summary.json says "interrupted", exit_interrupted). The command-line
  /// program passes interrupt_requested() (SIGINT, SIGTERM).
  std::function<bool()> stop;
  /// Continue the run stored in the output directory from its last converged step (restart.bin,
  /// problem/restart.h) instead of starting at t = 0: its result files are kept and appended to.
  /// Throws mortise::Error (exit code 3) when there is no restart file, it is damaged, or the
  /// input changed in a way the restart cannot honour (the message says what changed).
  bool restart = false;
  /// Testing: stop (as if interrupted) once step `stop_after_step` and its files are written
  /// (0: never). The command line's hidden --stop-after-step.
  int stop_after_step = 0;
};

/// Exit codes of `mortise` (run() returns the first four and exit_interrupted; the command-line
/// program adds the others). Documented in README.md and docs/input.md.
enum ExitCode : int {
  exit_ok = 0,
  exit_checks_failed = 1,
  exit_not_converged = 2,  ///< a step failed after every allowed cutback
  exit_input_error = 3,    ///< bad input file or mesh
  exit_failure = 4,        ///< anything else: output cannot be written, out of memory, a bug
  exit_usage = 64,         ///< bad command line (BSD's EX_USAGE)
  exit_interrupted = 130,  ///< stopped by SIGINT (Ctrl-C); 143 (128 + 15) for SIGTERM
};

/// One tying interface at the final state.
struct InterfaceResult {
  std::string name;
  std::size_t multiplier_nodes = 0;
  std::size_t nodes_without_multiplier = 0;
  double max_jump = 0;
  Vec3 slave_force = Vec3::Zero();  ///< total tying force on the slave side
};

struct RunResult {
  int exit_code = exit_ok;
  bool completed = false;
  std::vector<CheckResult> checks;
  std::vector<InterfaceResult> interfaces;
  std::filesystem::path output_directory;
  std::string failure;
  int n_steps = 0;
  bool interrupted = false;      ///< stopped by RunOptions::stop
  int restarted_from_step = -1;  ///< RunOptions::restart: the step the run continued from
  double wall_seconds = 0;
  RunTimings timings;
};

RunResult run(const input::ProblemConfig& config, const RunOptions& options = {});

}  // namespace mortise::problem
