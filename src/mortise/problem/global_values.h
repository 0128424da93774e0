#pragma once
// Per-step global values as a CSV table next to summary.json (`globals.csv`), a row for the
// reference configuration (step 0, t = 0) and one per converged step, for plotting load paths
// (force against displacement) without parsing JSON:
//   step, time, load_factor (t / end_time), iterations, cutbacks,
//   u_<set>_x|y|z                 per set of a boundary condition: the mean displacement of its
//                                 nodes (the prescribed value where it is prescribed alike)
//   reaction_<set>_x|y|z          the summed reaction force (interface forces on the set's
//                                 prescribed dofs included)
//   load_x|y|z, imbalance         the summed applied loads, and |loads + reactions|
//                                 (step_results.h: 0 up to Newton's tolerance)
//   tie_<name>_force_x|y|z        per tying interface: the total tying force on the slave side
//   contact_<name>_active, contact_<name>_slave_force_x|y|z, contact_<name>_master_force_x|y|z,
//   contact_<name>_max_penetration (geometric), contact_<name>_max_mortar_penetration
//                                 per contact interface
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
#include "mortise/problem/step_results.h"
#include "mortise/solver/newton.h"

namespace mortise::problem {

inline constexpr const char* globals_file_name = "globals.csv";

class GlobalValuesCsv {
 public:
  /// `keep_steps` >= 0 (restart): the file's rows of steps 1 .. keep_steps are kept (its header
  /// must be the same) and rows are appended after them; -1: the file is started afresh.
  GlobalValuesCsv(const std::filesystem::path& path, const input::ProblemConfig& config,
                  const mesh::Mesh& mesh, const InterfaceSystem& system, int keep_steps = -1);

  /// Row 0: the reference configuration before the first step (step_results.h).
  void write_initial(const StepResults& results);
  /// Appends the row of a converged step (and flushes it).
  void write(const solver::StepRecord& record, const StepResults& results);

 private:
  struct ReactionSet {
    std::string name;
    std::vector<Index> nodes;
  };
  std::filesystem::path path_;
  std::ofstream out_;
  std::vector<ReactionSet> sets_;
  double end_time_ = 1.0;
};

}  // namespace mortise::problem
