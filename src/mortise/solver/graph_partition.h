#pragma once
// Graph partitioning for distributing a mesh over processes: Scotch (Debian's libscotch, the
// library under PETSc's PT-Scotch partitioner; ParMETIS is not in Debian), in its deterministic
// mode. Available in builds with PETSc (without it there is one process only).
#include <span>
#include <vector>

#include "mortise/base/types.h"

namespace mortise::solver {

/// An undirected graph in compressed rows: the neighbours of vertex v are
/// adjacency[offsets[v] .. offsets[v + 1]), each edge listed from both ends, no self loops.
struct Graph {
  std::vector<Index> offsets = {0};
  std::vector<Index> adjacency;

  Index n_vertices() const { return static_cast<Index>(offsets.size()) - 1; }
};

/// Whether graphs can be split into more than one part in this build (built with PETSc).
bool graph_partitioner_available();

/// The part (0 .. n_parts - 1) of every vertex, balancing the vertex counts and cutting few
/// edges. n_parts == 1 gives all zeros without calling a partitioner. Deterministic: the same
/// graph gives the same parts. Local to the calling process (no communication). Throws
/// mortise::Error when n_parts > 1 and no partitioner is available, or when it fails.
std::vector<int> partition_graph(const Graph& graph, int n_parts);

}  // namespace mortise::solver
