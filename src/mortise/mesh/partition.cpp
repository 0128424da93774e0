#include "mortise/mesh/partition.h"

#include <algorithm>

#include "mortise/base/error.h"
#include "mortise/mesh/topology.h"

namespace mortise::mesh {

namespace {
/// First global cell number of every block (block-major numbering), plus the total.
std::vector<Index> block_cell_offsets(const Mesh& mesh) {
  std::vector<Index> offset(mesh.blocks.size() + 1, 0);
  for (std::size_t b = 0; b < mesh.blocks.size(); ++b)
    offset[b + 1] = offset[b] + mesh.blocks[b].n_cells();
  return offset;
}
}  // namespace

CellGraph cell_dual_graph(const Mesh& mesh) {
  const std::vector<Index> first = block_cell_offsets(mesh);
  const Index n_cells = first.back();
  const FaceAdjacency faces = face_adjacency(mesh);
  const auto cell_of_slot = [&](std::int64_t slot) {
    const Side side = faces.side(mesh, slot);
    return first[static_cast<std::size_t>(side.block)] + side.cell;
  };
  CellGraph g;
  g.offsets.assign(static_cast<std::size_t>(n_cells) + 1, 0);
  for (std::int64_t s = 0; s < faces.n_slots(); ++s)
    if (faces.neighbour[static_cast<std::size_t>(s)] >= 0) ++g.offsets[cell_of_slot(s) + 1];
  for (Index c = 0; c < n_cells; ++c) g.offsets[c + 1] += g.offsets[c];
  g.adjacency.resize(static_cast<std::size_t>(g.offsets.back()));
  std::vector<Index> fill(g.offsets.begin(), g.offsets.end() - 1);
  for (std::int64_t s = 0; s < faces.n_slots(); ++s) {
    const std::int64_t other = faces.neighbour[static_cast<std::size_t>(s)];
    if (other >= 0)
      g.adjacency[static_cast<std::size_t>(fill[cell_of_slot(s)]++)] = cell_of_slot(other);
  }
  // Slots are visited face by face, so each row is in local-face order; sort for determinism
  // independent of the face numbering.
  for (Index c = 0; c < n_cells; ++c)
    std::sort(g.adjacency.begin() + g.offsets[c], g.adjacency.begin() + g.offsets[c + 1]);
  return g;
}

std::vector<Index> MeshPartition::cells_of(int part) const {
  std::vector<Index> cells;
  for (std::size_t c = 0; c < cell_part.size(); ++c)
    if (cell_part[c] == part) cells.push_back(static_cast<Index>(c));
  return cells;
}

std::vector<Index> MeshPartition::cell_counts() const {
  std::vector<Index> count(static_cast<std::size_t>(n_parts), 0);
  for (int p : cell_part) ++count[static_cast<std::size_t>(p)];
  return count;
}

MeshPartition make_partition(const Mesh& mesh, std::vector<int> cell_part, int n_parts) {
  const Index n_cells = mesh.n_cells();
  MORTISE_CHECK(n_parts >= 1, "mesh partition: {} parts", n_parts);
  MORTISE_CHECK(static_cast<Index>(cell_part.size()) == n_cells,
                "mesh partition: {} cell parts for a mesh of {} cells", cell_part.size(), n_cells);
  std::vector<Index> count(static_cast<std::size_t>(n_parts), 0);
  for (std::size_t c = 0; c < cell_part.size(); ++c) {
    const int p = cell_part[c];
    MORTISE_CHECK(p >= 0 && p < n_parts, "mesh partition: cell {} has part {}, not in 0..{}", c, p,
                  n_parts - 1);
    ++count[static_cast<std::size_t>(p)];
  }
  for (int p = 0; p < n_parts; ++p)
    if (count[static_cast<std::size_t>(p)] == 0)
      fail(
          "the mesh partition leaves process {} of {} without cells (the mesh has {} cells): run "
          "on fewer processes",
          p, n_parts, n_cells);
  MeshPartition partition;
  partition.n_parts = n_parts;
  partition.node_owner.assign(static_cast<std::size_t>(mesh.n_nodes()), n_parts);
  Index c = 0;
  for (const Block& block : mesh.blocks)
    for (Index k = 0; k < block.n_cells(); ++k, ++c)
      for (Index node : block.cell(k)) {
        int& owner = partition.node_owner[static_cast<std::size_t>(node)];
        owner = std::min(owner, cell_part[static_cast<std::size_t>(c)]);
      }
  for (int& owner : partition.node_owner)
    if (owner == n_parts) owner = 0;
  partition.cell_part = std::move(cell_part);
  return partition;
}

SubMesh extract_cells(const Mesh& mesh, std::span<const Index> cells) {
  const std::vector<Index> first = block_cell_offsets(mesh);
  SubMesh sub;
  sub.cells.assign(cells.begin(), cells.end());
  std::vector<Index> local(static_cast<std::size_t>(mesh.n_nodes()), -1);
  std::size_t k = 0;
  for (std::size_t b = 0; b < mesh.blocks.size(); ++b) {
    const Block& block = mesh.blocks[b];
    Block part{block.name, block.id, block.type, {}};
    for (; k < cells.size() && cells[k] < first[b + 1]; ++k) {
      MORTISE_CHECK(cells[k] >= first[b] && (k == 0 || cells[k] > cells[k - 1]),
                    "extract_cells: cell numbers must be ascending and unique (cell {})", cells[k]);
      for (Index node : block.cell(cells[k] - first[b])) {
        local[static_cast<std::size_t>(node)] = 0;  // used; numbered below
        part.connectivity.push_back(node);
      }
    }
    sub.mesh.blocks.push_back(std::move(part));
  }
  MORTISE_CHECK(k == cells.size(), "extract_cells: cell {} is not in the mesh of {} cells",
                cells[k], first.back());
  for (Index n = 0; n < mesh.n_nodes(); ++n)
    if (local[static_cast<std::size_t>(n)] == 0) {
      local[static_cast<std::size_t>(n)] = static_cast<Index>(sub.nodes.size());
      sub.nodes.push_back(n);
      const auto x = mesh.node(n);
      sub.mesh.coordinates.insert(sub.mesh.coordinates.end(), {x.x(), x.y(), x.z()});
    }
  for (Block& block : sub.mesh.blocks)
    for (Index& node : block.connectivity) node = local[static_cast<std::size_t>(node)];
  return sub;
}

}  // namespace mortise::mesh
