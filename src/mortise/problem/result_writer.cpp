#include "mortise/problem/result_writer.h"

#include <string>
#include <vector>

#include "mortise/base/error.h"
#include "mortise/solver/processes.h"

namespace mortise::problem {

ResultWriter::ResultWriter(const input::ProblemConfig& config, const mesh::Mesh& mesh,
                           const SolidModel& model, const std::filesystem::path& directory,
                           bool has_multipliers, std::optional<double> resume_up_to,
                           const mesh::SubMesh* piece)
    : mesh_(mesh),
      fields_(make_field_producers(config, mesh, model, has_multipliers), config.output),
      writes_(config.output.vtu || config.output.exodus) {
  // Names for the integer cell fields `block` (the block id) and `body` (1-based body).
  std::vector<std::pair<std::string, std::int32_t>> names;
  for (const mesh::Block& block : mesh.blocks)
    names.emplace_back(fmt::format("block {}: {}", block.id, block.name),
                       static_cast<std::int32_t>(block.id));
  for (std::size_t k = 0; k < config.bodies.size(); ++k)
    names.emplace_back(fmt::format("body {}: {}", k + 1, config.bodies[k].name),
                       static_cast<std::int32_t>(k + 1));
  if (config.output.vtu) {
    output::VtuOptions options;
    options.write_block_ids = false;
    options.named_values = std::move(names);
    std::optional<output::VtuPieces> pieces;
    if (piece) {
      // Every piece is on disk before process 0 lists them; a failed piece stops all.
      const auto synchronise = [](bool written) {
        if (solver::any_process(!written) && written)
          throw OutputError("another process failed to write its piece of the results");
      };
      pieces =
          output::VtuPieces{solver::process_rank(), solver::process_count(), piece, synchronise};
    }
    if (resume_up_to)
      vtu_.emplace(directory, results_base, options, *resume_up_to, pieces);
    else
      vtu_.emplace(directory, results_base, options, pieces);
  }
  // One Exodus file, written by process 0 (it has the whole replicated state).
  if (config.output.exodus && solver::process_rank() == 0) {
    if (resume_up_to)  // restart: results.exo keeps its steps up to the restart time
      exodus_.emplace(directory / exodus_file_name, mesh, *resume_up_to);
    else
      exodus_.emplace(directory / exodus_file_name, mesh);
  }
}

void ResultWriter::write_initial() {
  if (!writes_) return;
  const fem::Vector zero = fem::Vector::Zero(3 * mesh_.n_nodes());
  write(0.0, zero, zero, {});
}

void ResultWriter::write(double time, const fem::Vector& u, const fem::Vector& reactions,
                         std::span<const double> multipliers) {
  if (!writes_) return;
  const std::vector<output::Field>& all = fields_.produce({time, u, reactions, multipliers});
  if (vtu_) vtu_->write_step(time, mesh_, all);
  if (exodus_) exodus_->write_step(time, all);
}

}  // namespace mortise::problem
