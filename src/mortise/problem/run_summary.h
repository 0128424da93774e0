#pragma once
// summary.json: what a run did, for scripts. Written (atomically: a reader sees the previous or
// the new file, whole) at the start of a run, after every converged step and at the end; its
// keys are documented in docs/input.md ("summary.json").
//
// RunSummary holds the document and writes it; the builders below turn the run's records into
// its parts, one function per part, so an output change touches this file only.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "mortise/contact/contact_interface.h"
#include "mortise/problem/checks.h"
#include "mortise/problem/interface_system.h"
#include "mortise/problem/restart.h"
#include "mortise/problem/step_results.h"
#include "mortise/solver/newton.h"
#include "mortise/tying/tying_interface.h"

namespace mortise::problem {

inline constexpr const char* summary_file_name = "summary.json";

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

class RunSummary {
 public:
  /// The document starts as `header` with empty `steps`, `cutbacks` and `checks` and status
  /// "running". `path` empty: kept in memory only (RunOptions::write_files false).
  RunSummary(std::filesystem::path path, nlohmann::json header);
  /// Unregisters the file's last words (base/interrupt.h).
  ~RunSummary();
  RunSummary(const RunSummary&) = delete;
  RunSummary& operator=(const RunSummary&) = delete;

  /// A restarted run: the stored run's steps and cutbacks up to the restart step (later ones, of
  /// a step whose restart file was not written, are dropped) and the list of restarts, read from
  /// the summary.json at `path` (a missing or unreadable one is a warning, not an error).
  void resume(const RestartPoint& point);

  void add_step(nlohmann::json step) { json_["steps"].push_back(std::move(step)); }
  void add_cutback(const solver::CutbackRecord& cutback);
  void add_check(const CheckResult& check);
  /// The final state of each interface, in input order (top-level `interfaces`).
  void add_interface(nlohmann::json interface) {
    json_["interfaces"].push_back(std::move(interface));
  }
  nlohmann::json& operator[](const char* key) { return json_[key]; }
  const nlohmann::json& json() const { return json_; }

  /// Writes the document (process 0; the others do nothing). Throws OutputError naming the
  /// file and the system's reason when it cannot be written; the previous file then stays.
  /// While the run is running, it also registers the document with status "interrupted" as the
  /// file's last words (set_last_words: written if a second signal quits the process at once).
  void write() const;
  /// write(), for the last words of a failed run: a failure to write is ignored.
  void write_if_possible() const noexcept;

 private:
  std::filesystem::path path_;
  nlohmann::json json_;
};

/// One converged step's record: Newton's iterations, the linear solver, cutbacks.
nlohmann::json step_json(const solver::StepRecord& record);
/// The global force balance of a step (step_results.h).
nlohmann::json equilibrium_json(const Equilibrium& e);
/// A tying interface at a converged step.
nlohmann::json tie_json(const tying::TyingInterface& tie, const InterfaceState& state);
/// A contact interface at a converged step.
nlohmann::json contact_json(const contact::ContactInterface& contact,
                            const contact::ContactState& state);
nlohmann::json check_json(const CheckResult& check);
nlohmann::json cutback_json(const solver::CutbackRecord& cutback);
nlohmann::json timings_json(const RunTimings& timings);

}  // namespace mortise::problem
