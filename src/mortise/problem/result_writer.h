#pragma once
// The results of the volume mesh at each written step: the VTU series (one file, or one piece per
// process with a .pvtu, and results.pvd) and the Exodus file, with the fields of output_fields.h.
#include <filesystem>
#include <optional>
#include <span>

#include "mortise/input/problem_config.h"
#include "mortise/mesh/mesh.h"
#include "mortise/mesh/partition.h"
#include "mortise/output/exodus_writer.h"
#include "mortise/output/pvd_writer.h"
#include "mortise/problem/output_fields.h"
#include "mortise/problem/solid_model.h"

namespace mortise::problem {

/// The VTU series' base name ("results.pvd", "results_<n>.vtu") and the Exodus file's name.
inline constexpr const char* results_base = "results";
inline constexpr const char* exodus_file_name = "results.exo";

/// Writes the results of one converged step (VTU series + optional Exodus), and the t = 0 frame.
class ResultWriter {
 public:
  /// `resume_up_to` (restart): continue the files in `directory`, keeping their frames up to
  /// that time. `piece`: on several processes, the cells whose VTU piece this process writes.
  ResultWriter(const input::ProblemConfig& config, const mesh::Mesh& mesh, const SolidModel& model,
               const std::filesystem::path& directory, bool has_multipliers,
               std::optional<double> resume_up_to, const mesh::SubMesh* piece);

  /// The undeformed reference configuration at t = 0 (zero displacement, so zero stresses and
  /// strains), so that every run's output has a first frame (even when step 1 fails).
  void write_initial();

  /// `multipliers`: 3 per node, or empty (zero) without tied interfaces. Collective: every
  /// process produces the fields (the stresses are computed distributed), also those that write
  /// no file (Exodus only: process 0 writes it).
  void write(double time, const fem::Vector& u, const fem::Vector& reactions,
             std::span<const double> multipliers);

 private:
  const mesh::Mesh& mesh_;
  FieldSet fields_;
  std::optional<output::VtuSeriesWriter> vtu_;
  std::optional<output::ExodusWriter> exodus_;
  bool writes_ = false;  ///< some process writes results (VTU pieces, or Exodus on process 0)
};

}  // namespace mortise::problem
