#pragma once
// A run's output directory: prepared before anything is read or solved, cleared of the files of an
// earlier run (only Mortise's own names), and written collectively (a failure on any process
// stops all of them, with exit code 4).
#include <filesystem>
#include <optional>

#include "mortise/base/error.h"
#include "mortise/solver/processes.h"

namespace mortise::problem {

inline constexpr const char* log_file_name = "mortise.log";

/// Creates the output directory and makes sure a file can be written into it (OutputError
/// otherwise).
void prepare_output_directory(const std::filesystem::path& directory);

/// Removes from `directory` the files an earlier run wrote there (only Mortise's own names:
/// results.pvd, results_<n>.vtu, results.exo, summary.json, mortise.log, globals.csv, the
/// interface series, restart.bin and their ".tmp" leftovers; regular files only, no
/// subdirectories). Returns how many were removed.
std::size_t remove_previous_results(const std::filesystem::path& directory);

/// Runs `write`, reporting a failure of the result writers as an OutputError (exit code 4).
/// Collective on several processes: every process calls it at the same point of the run (the
/// model is replicated, so they do), and when writing failed on any of them all throw: process
/// 0 alone writes the shared files, so its failure must stop the others too.
template <typename F>
void writing(F&& write) {
  std::optional<OutputError> failure;
  try {
    write();
  } catch (const OutputError& e) {
    failure = e;
  } catch (const Error& e) {
    failure.emplace(e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    failure.emplace(e.what());
  }
  if (solver::any_process(failure.has_value())) {
    if (failure) throw *failure;
    throw OutputError("another process failed to write its results (process 0 reports why)");
  }
}

}  // namespace mortise::problem
