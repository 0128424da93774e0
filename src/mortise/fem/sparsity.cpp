#include "mortise/fem/sparsity.h"

#include <algorithm>
#include <cstdint>
#include <limits>

#include "mortise/base/error.h"

namespace mortise::fem {

SparsityBuilder::SparsityBuilder(Index n_nodes) : n_nodes_(n_nodes), neighbours_(n_nodes) {}

void SparsityBuilder::add_clique(std::span<const Index> nodes) {
  for (Index a : nodes) {
    MORTISE_ASSERT(a >= 0 && a < n_nodes_, "node {} out of range", a);
    auto& list = neighbours_[a];
    list.insert(list.end(), nodes.begin(), nodes.end());
  }
}

void SparsityBuilder::add_coupling(std::span<const Index> rows, std::span<const Index> cols) {
  for (Index a : rows) neighbours_[a].insert(neighbours_[a].end(), cols.begin(), cols.end());
  for (Index b : cols) neighbours_[b].insert(neighbours_[b].end(), rows.begin(), rows.end());
}

SparseMatrix SparsityBuilder::build() const {
  // Node graph, sorted and unique, then expanded to 3x3 blocks in CSC form.
  std::vector<std::vector<Index>> graph(neighbours_);
  std::size_t nnz = 0;
  for (Index j = 0; j < n_nodes_; ++j) {
    auto& list = graph[j];
    list.push_back(j);  // every node couples with itself (keeps the diagonal in the pattern)
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    nnz += 9 * list.size();
  }
  const Index n = 3 * n_nodes_;
  MORTISE_CHECK(nnz < static_cast<std::size_t>(std::numeric_limits<int>::max()),
                "matrix too large for 32-bit indices ({} nonzeros)", nnz);
  SparseMatrix matrix(n, n);
  matrix.resizeNonZeros(static_cast<Index>(nnz));
  int* outer = matrix.outerIndexPtr();
  int* inner = matrix.innerIndexPtr();
  double* values = matrix.valuePtr();
  Index position = 0;
  for (Index j = 0; j < n_nodes_; ++j) {
    for (int b = 0; b < 3; ++b) {
      outer[3 * j + b] = position;
      for (Index i : graph[j])
        for (int a = 0; a < 3; ++a) {
          inner[position] = 3 * i + a;
          values[position] = 0.0;
          ++position;
        }
    }
  }
  outer[n] = position;
  return matrix;
}

Index block_offset(const SparseMatrix& matrix, Index node_i, Index node_j) {
  const int* outer = matrix.outerIndexPtr();
  const int* inner = matrix.innerIndexPtr();
  const int* begin = inner + outer[3 * node_j];
  const int* end = inner + outer[3 * node_j + 1];
  const int* it = std::lower_bound(begin, end, 3 * node_i);
  if (it == end || *it != 3 * node_i) return -1;
  return static_cast<Index>(it - inner);
}

ScatterMap make_scatter_map(const SparseMatrix& matrix, std::span<const Index> connectivity,
                            int n_local, std::span<const char> groups) {
  ScatterMap map;
  map.n_local = n_local;
  const std::size_t n_groups = connectivity.size() / n_local;
  MORTISE_CHECK(groups.empty() || groups.size() == n_groups,
                "internal error: {} group flags for {} groups", groups.size(), n_groups);
  map.offsets.assign(n_groups * n_local * n_local, -1);
  bool outside = false;
#pragma omp parallel for schedule(static) reduction(|| : outside)
  for (std::ptrdiff_t g = 0; g < static_cast<std::ptrdiff_t>(n_groups); ++g) {
    if (!groups.empty() && !groups[static_cast<std::size_t>(g)]) continue;
    const Index* nodes = connectivity.data() + g * n_local;
    Index* out = map.offsets.data() + g * n_local * n_local;
    for (int i = 0; i < n_local; ++i)
      for (int j = 0; j < n_local; ++j) {
        out[i * n_local + j] = block_offset(matrix, nodes[i], nodes[j]);
        outside = outside || out[i * n_local + j] < 0;
      }
  }
  MORTISE_CHECK(!outside, "internal error: scatter map refers to a block outside the pattern");
  return map;
}

std::vector<std::vector<Index>> colour_groups(std::span<const Index> connectivity, int n_local,
                                              Index n_nodes) {
  const Index n_groups = static_cast<Index>(connectivity.size()) / n_local;
  // Per node: bitmask (n_words x 64 bits) of the colours already used by groups touching it;
  // more words are added when a group needs a colour beyond them (high node valence).
  std::size_t n_words = 1;
  std::vector<std::uint64_t> used(static_cast<std::size_t>(n_nodes), 0);
  std::vector<std::uint64_t> mask;
  std::vector<std::vector<Index>> colours;
  for (Index g = 0; g < n_groups; ++g) {
    const Index* nodes = connectivity.data() + static_cast<std::size_t>(g) * n_local;
    mask.assign(n_words, 0);
    for (int i = 0; i < n_local; ++i)
      for (std::size_t w = 0; w < n_words; ++w) mask[w] |= used[nodes[i] * n_words + w];
    std::size_t colour = 0;
    while (colour < 64 * n_words && (mask[colour / 64] >> (colour % 64) & 1u)) ++colour;
    if (colour == 64 * n_words) {  // every colour taken: widen the masks by one word
      std::vector<std::uint64_t> wider(static_cast<std::size_t>(n_nodes) * (n_words + 1), 0);
      for (Index n = 0; n < n_nodes; ++n)
        for (std::size_t w = 0; w < n_words; ++w)
          wider[n * (n_words + 1) + w] = used[n * n_words + w];
      used.swap(wider);
      ++n_words;
    }
    if (colour >= colours.size()) colours.resize(colour + 1);
    colours[colour].push_back(g);
    for (int i = 0; i < n_local; ++i)
      used[nodes[i] * n_words + colour / 64] |= std::uint64_t{1} << (colour % 64);
  }
  return colours;
}

}  // namespace mortise::fem
