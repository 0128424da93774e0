#pragma once
// Sparsity pattern of a vector-valued (3 dofs per node) finite-element matrix, built once per
// mesh structure, and the scatter maps that let element loops add into it without searching.
//
// The pattern is node-blocked: node I couples with node J through a dense 3x3 block. In the
// column-major matrix the three columns of node J share one row list, so the entry
// (3I + a, 3J + b) lives at  base(I, J) + b * column_length(J) + a,  with base(I, J) the storage
// offset of (3I, 3J). Cells store base() for every local node pair; scatter is then pure
// arithmetic.
#include <Eigen/SparseCore>
#include <span>
#include <vector>

#include "mortise/base/types.h"

namespace mortise::fem {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
using Vector = Eigen::VectorXd;

/// Collects node-node couplings (cells, faces, interface stencils) and builds the pattern.
class SparsityBuilder {
 public:
  explicit SparsityBuilder(Index n_nodes);
  /// All nodes of `nodes` couple with each other.
  void add_clique(std::span<const Index> nodes);
  /// Each node of `rows` couples with each node of `cols` (and, for symmetry, vice versa).
  void add_coupling(std::span<const Index> rows, std::span<const Index> cols);
  /// A matrix with the final pattern and zero values, 3 dofs per node.
  SparseMatrix build() const;

 private:
  Index n_nodes_;
  std::vector<std::vector<Index>> neighbours_;
};

/// Storage offset of the (3I, 3J) entry of the node block (I, J); -1 if the block is absent.
Index block_offset(const SparseMatrix& matrix, Index node_i, Index node_j);

/// For a list of equally sized node groups (the cells of a block, the faces of a side set), the
/// block offsets of every local pair: offsets[(g * n + i) * n + j] = block_offset(nodes[i],
/// nodes[j]).
struct ScatterMap {
  int n_local = 0;             ///< nodes per group
  std::vector<Index> offsets;  ///< n_groups * n_local^2
  std::span<const Index> group(Index g) const {
    const std::size_t n2 = static_cast<std::size_t>(n_local) * n_local;
    return {offsets.data() + g * n2, n2};
  }
};
/// `groups` (optional, one flag per group): only the flagged groups are mapped (the others'
/// offsets are -1; their blocks need not be in the pattern).
ScatterMap make_scatter_map(const SparseMatrix& matrix, std::span<const Index> connectivity,
                            int n_local, std::span<const char> groups = {});

/// Adds the dense element matrix Ke (3n x 3n, row-major) of a group into the matrix values.
/// `values` is matrix.valuePtr(), `outer` matrix.outerIndexPtr().
inline void scatter_matrix(double* values, const int* outer, std::span<const Index> nodes,
                           std::span<const Index> offsets, const double* Ke) {
  const int n = static_cast<int>(nodes.size());
  const int n3 = 3 * n;
  for (int j = 0; j < n; ++j) {
    const Index col = 3 * nodes[j];
    const Index len = outer[col + 1] - outer[col];
    for (int i = 0; i < n; ++i) {
      const Index base = offsets[i * n + j];
      for (int b = 0; b < 3; ++b) {
        double* dst = values + base + b * len;
        const double* src = Ke + (3 * i) * n3 + 3 * j + b;
        dst[0] += src[0];
        dst[1] += src[n3];
        dst[2] += src[2 * n3];
      }
    }
  }
}

/// Adds the element vector fe (3n) of a group into the global vector.
inline void scatter_vector(double* global, std::span<const Index> nodes, const double* fe) {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    for (int c = 0; c < 3; ++c) global[3 * nodes[i] + c] += fe[3 * i + c];
}

/// Greedy colouring of node groups so that no two groups of one colour share a node; groups of
/// one colour may be assembled concurrently, and the result does not depend on the thread count.
/// Returns the groups of each colour, in increasing group order.
std::vector<std::vector<Index>> colour_groups(std::span<const Index> connectivity, int n_local,
                                              Index n_nodes);

}  // namespace mortise::fem
