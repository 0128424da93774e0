#pragma once
// Per-step global values as a CSV table next to summary.json (`globals.csv`), one row per
// converged step, for plotting load paths without parsing JSON:
//   step, time, iterations, cutbacks,
//   reaction_<set>_x|y|z          per set of a boundary condition: the summed reaction force
//   tie_<name>_force_x|y|z        per tying interface: the total tying force on the slave side
//   contact_<name>_active, contact_<name>_slave_force_x|y|z, contact_<name>_master_force_x|y|z,
//   contact_<name>_max_penetration   per contact interface
// The file is rewritten from the header at the start of a run and a row is appended (and
// flushed) after every converged step, so an aborted run keeps its completed rows.
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "mortise/contact/contact_interface.h"
#include "mortise/input/problem_config.h"
#include "mortise/mesh/mesh.h"
#include "mortise/problem/interface_system.h"
#include "mortise/solver/newton.h"

namespace mortise::problem {

inline constexpr const char* globals_file_name = "globals.csv";

class GlobalValuesCsv {
 public:
  /// `keep_steps` >= 0 (restart): the file's rows of steps 1 .. keep_steps are kept (its header
  /// must be the same) and rows are appended after them; -1: the file is started afresh.
  GlobalValuesCsv(const std::filesystem::path& path, const input::ProblemConfig& config,
                  const mesh::Mesh& mesh, const InterfaceSystem& system, int keep_steps = -1);

  void write(const solver::StepRecord& record, std::span<const double> reactions,
             std::span<const InterfaceState> ties, std::span<const contact::ContactState> contacts);

 private:
  struct ReactionSet {
    std::string name;
    std::vector<Index> nodes;
  };
  std::filesystem::path path_;
  std::ofstream out_;
  std::vector<ReactionSet> sets_;
};

}  // namespace mortise::problem
