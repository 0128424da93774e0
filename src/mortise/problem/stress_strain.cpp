#include "mortise/problem/stress_strain.h"

#include <algorithm>

#include "mortise/base/log.h"

namespace mortise::problem {

StressStrainRecovery::StressStrainRecovery(const SolidModel& model, fem::NodalRecovery method)
    : model_(model), method_(method) {
  const mesh::Mesh& mesh = model.mesh();
  std::vector<Index> mesh_first(mesh.blocks.size() + 1, 0);
  for (std::size_t b = 0; b < mesh.blocks.size(); ++b)
    mesh_first[b + 1] = mesh_first[b] + mesh.blocks[b].n_cells();
  std::vector<fem::ProjectionBlock> blocks;
  for (const SolidBlock& sb : model.description().blocks) {
    const mesh::Block& block = mesh.blocks[sb.block];
    blocks.push_back({block.type, block.connectivity, &fem::projection_rule(block.type)});
    first_cell_.push_back(mesh_first[sb.block]);
    n_cells_.push_back(static_cast<std::size_t>(block.n_cells()));
  }
  projection_ =
      std::make_unique<fem::NodalProjection>(mesh.coordinates, mesh.n_nodes(), std::move(blocks));
}

StressStrainRecovery::~StressStrainRecovery() = default;

void StressStrainRecovery::compute(const fem::Vector& u, StressStrainFields& out,
                                   bool with_strain) const {
  const mesh::Mesh& mesh = model_.mesh();
  const std::size_t n_blocks = projection_->n_blocks();
  std::vector<std::vector<double>> sigma(n_blocks), strain(n_blocks);
  for (std::size_t b = 0; b < n_blocks; ++b)
    model_.point_values(b, u, *projection_->block(b).rule, &sigma[b],
                        with_strain ? &strain[b] : nullptr);
  const auto recover = [&](const std::vector<std::vector<double>>& values,
                           std::vector<double>& cells, std::vector<double>& nodes) {
    std::vector<std::span<const double>> views(values.begin(), values.end());
    // Cell averages in the projection's block order, then moved to the mesh's cell numbering.
    std::size_t n_values = 0;
    for (std::size_t b = 0; b < n_blocks; ++b) n_values += 6 * n_cells_[b];
    std::vector<double> block_cells(n_values);
    projection_->cell_averages(views, 6, block_cells);
    cells.assign(static_cast<std::size_t>(mesh.n_cells()) * 6, 0.0);
    std::size_t offset = 0;
    for (std::size_t b = 0; b < n_blocks; ++b) {
      std::copy_n(block_cells.begin() + static_cast<std::ptrdiff_t>(offset), 6 * n_cells_[b],
                  cells.begin() + 6 * first_cell_[b]);
      offset += 6 * n_cells_[b];
    }
    nodes.assign(static_cast<std::size_t>(mesh.n_nodes()) * 6, 0.0);
    return projection_->recover(method_, views, 6, nodes);
  };
  out.projection_residual = recover(sigma, out.cell_stress, out.nodal_stress);
  if (with_strain)
    out.projection_residual =
        std::max(out.projection_residual, recover(strain, out.cell_strain, out.nodal_strain));
  else
    out.cell_strain.clear(), out.nodal_strain.clear();
  if (out.projection_residual > 1e3 * fem::NodalProjection::tolerance)
    log::warning("stress recovery: the L2 projection reached a relative residual of {:.2e} only",
                 out.projection_residual);
}

}  // namespace mortise::problem
