#include "mortise/mesh/partition.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "mortise/base/error.h"
#include "mortise/mesh/box_generator.h"
#include "mortise/mesh/merge.h"

namespace mortise::mesh {
namespace {

using fem::CellType;

Mesh box(CellType type, std::array<Index, 3> n, Vec3 min = Vec3::Zero()) {
  BoxSpec spec;
  spec.divisions = n;
  spec.type = type;
  spec.min = min;
  spec.max = min + Vec3(1.0, 1.0, 1.0);
  return generate_box(spec);
}

/// Neighbours of cell c.
std::vector<Index> neighbours(const CellGraph& g, Index c) {
  return {g.adjacency.begin() + g.offsets[c], g.adjacency.begin() + g.offsets[c + 1]};
}

TEST(CellDualGraph, FaceNeighboursOfABoxAreItsGridNeighbours) {
  const Mesh mesh = box(CellType::hex8, {3, 2, 2});
  const CellGraph g = cell_dual_graph(mesh);
  ASSERT_EQ(g.offsets.size(), 13u);
  // Cell (i, j, k) has a neighbour across each interior face: 3 + 2 + 2 - ... counted directly.
  std::size_t edges = 0;
  for (Index c = 0; c < 12; ++c) {
    const std::vector<Index> n = neighbours(g, c);
    EXPECT_TRUE(std::is_sorted(n.begin(), n.end()));
    for (Index other : n) {  // symmetric, no self loops
      EXPECT_NE(other, c);
      const std::vector<Index> back = neighbours(g, other);
      EXPECT_TRUE(std::binary_search(back.begin(), back.end(), c)) << c << " - " << other;
    }
    edges += n.size();
  }
  // Interior faces of a 3 x 2 x 2 grid: 2*2*2 (x) + 3*1*2 (y) + 3*2*1 (z) = 20, each twice.
  EXPECT_EQ(edges, 40u);
}

TEST(CellDualGraph, TetrahedraAndSeparateBodies) {
  // Two boxes that share no face (one beside the other, separate nodes): no edge between them.
  Mesh both;
  append_mesh(both, box(CellType::tet4, {2, 2, 2}), "a.");
  const Index cells_a = both.n_cells();
  append_mesh(both, box(CellType::hex8, {2, 2, 2}, Vec3(1.0, 0.0, 0.0)), "b.");
  const CellGraph g = cell_dual_graph(both);
  ASSERT_EQ(static_cast<Index>(g.offsets.size()), both.n_cells() + 1);
  for (Index c = 0; c < both.n_cells(); ++c)
    for (Index other : neighbours(g, c)) EXPECT_EQ(c < cells_a, other < cells_a) << c;
  // Every tetrahedron of a box's 6-tet split has at least one face neighbour.
  for (Index c = 0; c < cells_a; ++c) EXPECT_FALSE(neighbours(g, c).empty()) << c;
}

TEST(MeshPartition, NodeOwnersAndCellsOfEachPart) {
  const Mesh mesh = box(CellType::hex8, {2, 1, 1});  // cells 0 and 1 share the face x = 0.5
  const MeshPartition p = make_partition(mesh, {1, 0}, 2);
  EXPECT_EQ(p.cells_of(0), std::vector<Index>{1});
  EXPECT_EQ(p.cells_of(1), std::vector<Index>{0});
  EXPECT_EQ(p.cell_counts(), (std::vector<Index>{1, 1}));
  // Nodes of the shared face belong to the lower part (0, the part of cell 1).
  for (Index n = 0; n < mesh.n_nodes(); ++n) {
    const double x = mesh.node(n).x();
    EXPECT_EQ(p.node_owner[n], x < 0.25 ? 1 : 0) << "node " << n << " at x = " << x;
  }
}

TEST(MeshPartition, AnEmptyPartIsAClearError) {
  const Mesh mesh = box(CellType::hex8, {1, 1, 1});
  try {
    make_partition(mesh, {0}, 2);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("leaves process 1 of 2 without cells"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("the mesh has 1 cells"));
  }
  EXPECT_THROW(make_partition(mesh, {2}, 2), Error);     // part out of range
  EXPECT_THROW(make_partition(mesh, {0, 0}, 1), Error);  // one part per cell
}

TEST(ExtractCells, SubMeshKeepsBlocksAndRenumbersNodes) {
  Mesh both;
  append_mesh(both, box(CellType::hex8, {2, 2, 1}), "a.");
  append_mesh(both, box(CellType::tet4, {1, 1, 1}, Vec3(0.0, 0.0, 1.0)), "b.");
  // Cell 3 of block a and cells 0 and 5 of block b (global 4 and 9).
  const std::vector<Index> cells = {3, 4, 9};
  const SubMesh sub = extract_cells(both, cells);
  ASSERT_EQ(sub.mesh.blocks.size(), 2u);
  EXPECT_EQ(sub.mesh.blocks[0].n_cells(), 1);
  EXPECT_EQ(sub.mesh.blocks[1].n_cells(), 2);
  EXPECT_EQ(sub.mesh.blocks[1].name, both.blocks[1].name);
  EXPECT_EQ(sub.cells, cells);
  EXPECT_TRUE(std::is_sorted(sub.nodes.begin(), sub.nodes.end()));
  // Every sub-mesh cell is the full mesh's cell, node for node, at the same coordinates.
  const auto global_cell = [&](Index g) {
    return g < both.blocks[0].n_cells() ? both.blocks[0].cell(g)
                                        : both.blocks[1].cell(g - both.blocks[0].n_cells());
  };
  std::size_t k = 0;
  std::set<Index> used;
  for (const Block& block : sub.mesh.blocks)
    for (Index c = 0; c < block.n_cells(); ++c, ++k) {
      const auto local = block.cell(c);
      const auto global = global_cell(cells[k]);
      ASSERT_EQ(local.size(), global.size());
      for (std::size_t i = 0; i < local.size(); ++i) {
        EXPECT_EQ(sub.nodes[local[i]], global[i]);
        EXPECT_EQ(sub.mesh.node(local[i]), both.node(global[i]));
        used.insert(local[i]);
      }
    }
  EXPECT_EQ(static_cast<Index>(used.size()), sub.mesh.n_nodes());  // only nodes of its cells
  EXPECT_THROW(extract_cells(both, std::vector<Index>{4, 3}), Error);
  EXPECT_THROW(extract_cells(both, std::vector<Index>{both.n_cells()}), Error);
}

}  // namespace
}  // namespace mortise::mesh
