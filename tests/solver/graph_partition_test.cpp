// Graph partitioning (PT-Scotch through PETSc): balanced parts, none empty, few cut edges, the
// same parts every time. In a build without PETSc, more than one part is a clear error.
#include "mortise/solver/graph_partition.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "../support/asan_mpi_options.h"
#include "mortise/base/error.h"

namespace mortise::solver {
namespace {

/// The n x n x n grid graph (6-neighbour stencil), as the dual graph of a box of hex cells.
Graph grid(Index n) {
  Graph g;
  const auto id = [n](Index i, Index j, Index k) { return i + n * (j + n * k); };
  for (Index k = 0; k < n; ++k)
    for (Index j = 0; j < n; ++j)
      for (Index i = 0; i < n; ++i) {
        for (int axis = 0; axis < 3; ++axis)
          for (int side : {-1, 1}) {
            Index c[3] = {i, j, k};
            c[axis] += side;
            if (c[axis] >= 0 && c[axis] < n) g.adjacency.push_back(id(c[0], c[1], c[2]));
          }
        g.offsets.push_back(static_cast<Index>(g.adjacency.size()));
      }
  return g;
}

Index cut_edges(const Graph& g, const std::vector<int>& part) {
  Index cut = 0;
  for (Index v = 0; v < g.n_vertices(); ++v)
    for (Index k = g.offsets[v]; k < g.offsets[v + 1]; ++k)
      cut += part[static_cast<std::size_t>(v)] != part[static_cast<std::size_t>(g.adjacency[k])];
  return cut / 2;
}

TEST(PartitionGraph, OnePartNeedsNoPartitioner) {
  const Graph g = grid(3);
  EXPECT_EQ(partition_graph(g, 1), std::vector<int>(27, 0));
}

TEST(PartitionGraph, BalancedDeterministicAndFewCutEdges) {
  if (!graph_partitioner_available()) GTEST_SKIP() << "this build has no PETSc";
  const Index n = 12;
  const Graph g = grid(n);
  for (int parts : {2, 3, 4}) {
    const std::vector<int> part = partition_graph(g, parts);
    ASSERT_EQ(part.size(), static_cast<std::size_t>(n * n * n));
    std::vector<Index> count(static_cast<std::size_t>(parts), 0);
    for (int p : part) {
      ASSERT_GE(p, 0);
      ASSERT_LT(p, parts);
      ++count[static_cast<std::size_t>(p)];
    }
    const double ideal = static_cast<double>(n * n * n) / parts;
    for (Index c : count) EXPECT_LE(std::abs(c - ideal), 0.05 * ideal) << parts << " parts";
    // A slab cut (the natural split of a cube) cuts n^2 edges per plane; a graph partitioner
    // does at least about as well. Numbering the vertices in order and cutting the range
    // would also give slabs, so this is a check of quality, not of cleverness.
    EXPECT_LE(cut_edges(g, part), (parts - 1) * n * n * 3 / 2) << parts << " parts";
    EXPECT_EQ(partition_graph(g, parts), part) << "not deterministic";
  }
}

TEST(PartitionGraph, WithoutPetscMorePartsAreAnError) {
  if (graph_partitioner_available()) GTEST_SKIP() << "this build has PETSc";
  try {
    partition_graph(grid(2), 2);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("needs Scotch"));
  }
}

TEST(PartitionGraph, MalformedGraphIsAnError) {
  Graph g = grid(2);
  g.offsets.back() += 1;
  EXPECT_THROW(partition_graph(g, 2), Error);
}

}  // namespace
}  // namespace mortise::solver
