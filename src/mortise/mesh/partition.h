#pragma once
// A mesh split into parts, one per process: which cells each part owns, the cell graph a
// partitioner splits, and the sub-mesh of one part (its cells and the nodes they use).
//
// Cells are numbered as in output::Field: block after block, the cells of a block in order.
#include <span>
#include <vector>

#include "mortise/base/types.h"
#include "mortise/mesh/mesh.h"

namespace mortise::mesh {

/// The dual graph of the volume cells in compressed rows (vertices = cells; an edge between two
/// cells that share a face). Cells of bodies that only touch or are tied share no face.
struct CellGraph {
  std::vector<Index> offsets = {0};
  std::vector<Index> adjacency;
};
CellGraph cell_dual_graph(const Mesh& mesh);

/// Cells per part and the owner of every node.
struct MeshPartition {
  int n_parts = 1;
  std::vector<int> cell_part;  ///< per cell: its part
  std::vector<int>
      node_owner;  ///< per node: the lowest part among its cells (0 for a node of no cell)

  /// Global numbers of the cells of part p, ascending.
  std::vector<Index> cells_of(int part) const;
  /// The number of cells of every part.
  std::vector<Index> cell_counts() const;
};

/// Checks `cell_part` (one entry per cell, in 0 .. n_parts - 1) and derives the node owners.
/// Throws mortise::Error when a part has no cell, naming it and the mesh's cell count (a mesh
/// with fewer cells than processes, or a partitioner that left a process empty).
MeshPartition make_partition(const Mesh& mesh, std::vector<int> cell_part, int n_parts);

/// The part of a mesh made of some of its cells: those cells (blocks kept, in the same order,
/// possibly empty) and the nodes they use, renumbered. Node and side sets are not carried.
struct SubMesh {
  Mesh mesh;
  std::vector<Index> nodes;  ///< per sub-mesh node: its number in the full mesh (ascending)
  std::vector<Index> cells;  ///< per sub-mesh cell: its number in the full mesh (ascending)
};
/// `cells`: global cell numbers, ascending, unique.
SubMesh extract_cells(const Mesh& mesh, std::span<const Index> cells);

}  // namespace mortise::mesh
