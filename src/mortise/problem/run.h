#pragma once
// Running a problem end to end: mesh, model, load steps, output, checks, summary.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mortise/input/problem_config.h"
#include "mortise/mesh/mesh.h"
#include "mortise/mesh/partition.h"
#include "mortise/problem/checks.h"
#include "mortise/problem/solid_model.h"

namespace mortise::problem {

/// Builds the mesh of all parts (generated or read, transformed, appended with "<part>." names)
/// and validates it (throws mortise::Error / InputError naming the source).
mesh::Mesh build_mesh(const input::ProblemConfig& config);

/// The mesh's cells split into `n_parts` parts (PT-Scotch on the cell dual graph, computed by
/// process 0 and given to every process, so all agree). Cells of bodies that share no face
/// (tied, in contact) are still balanced over the parts. Throws mortise::Error when a part gets
/// no cell (fewer cells than processes) or no partitioner is available.
mesh::MeshPartition partition_mesh(const mesh::Mesh& mesh, int n_parts);

/// Resolves the configuration's names against the mesh into the model's description.
SolidModelDescription describe_model(const input::ProblemConfig& config, const mesh::Mesh& mesh);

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

/// Files a run writes into its output directory besides the VTU series ("results.pvd",
/// "results_<n>.vtu"): removed, with the series, at the start of a run (never other files).
inline constexpr const char* results_base = "results";
inline constexpr const char* exodus_file_name = "results.exo";
inline constexpr const char* summary_file_name = "summary.json";
inline constexpr const char* log_file_name = "mortise.log";

/// Removes from `directory` the files an earlier run wrote there (only Mortise's own names:
/// results.pvd, results_<n>.vtu, results.exo, summary.json, mortise.log, globals.csv, the
/// interface series, restart.bin and their ".tmp" leftovers; regular files only, no
/// subdirectories). Returns how many were removed.
std::size_t remove_previous_results(const std::filesystem::path& directory);

/// Wall-clock seconds of the phases of a run.
struct RunTimings {
  double setup = 0;     ///< reading the mesh, building the model and interfaces
  double assembly = 0;  ///< residuals and tangents (every Newton iteration, reactions), of which:
  double solid_assembly = 0;        ///<   element residuals and tangents
  double interface_evaluation = 0;  ///<   contact: normals, search, integration, linearisation
  double condensation = 0;          ///<   tie and contact condensation, system assembly
  double factorisation = 0;         ///< linear solver: symbolic + numeric factorisation
  double symbolic = 0;              ///<   symbolic analysis (ordering)
  double numeric = 0;               ///<   numeric factorisation
  double linear_solve = 0;          ///< linear solver: forward/back substitution
  double output = 0;                ///< VTU/PVD/Exodus files and summary.json
  double total = 0;
  double peak_memory_mb = 0;  ///< the process's peak resident set size
  double linear() const { return factorisation + linear_solve; }
  double other() const { return total - setup - assembly - linear() - output; }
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
