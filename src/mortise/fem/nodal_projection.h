#pragma once
// Recovery of nodal values from values at quadrature points (stresses, strains): the global L2
// projection onto the continuous nodal basis, or the plain average of cell means.
//
// L2 projection: find the nodal field v_h = sum_a N_a v_a with
//     sum_b M_ab v_b = b_a,   M_ab = int N_a N_b dV,   b_a = int N_a v dV,
// over the reference configuration, with the consistent mass matrix M (built once) and a
// Jacobi-preconditioned conjugate-gradient solve per component, started from the cell-average
// recovery. Any field of the nodal space (a constant, a linear field on affine cells, ...) is
// reproduced exactly, which the average of cell means does not do; values at material
// interfaces inside a body are smoothed (the projection is continuous).
#include <array>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/SparseCore>

#include "mortise/base/types.h"
#include "mortise/fem/cell_type.h"
#include "mortise/fem/quadrature.h"

namespace mortise::fem {

enum class NodalRecovery : unsigned char {
  l2_projection,  ///< global L2 projection (consistent mass matrix)
  cell_average,   ///< unweighted mean over the cells around a node of their volume averages
};
inline constexpr std::array all_nodal_recoveries = {NodalRecovery::l2_projection,
                                                    NodalRecovery::cell_average};
/// Input names: "l2_projection", "cell_average".
inline std::string_view name(NodalRecovery r) {
  return r == NodalRecovery::l2_projection ? "l2_projection" : "cell_average";
}

/// The rule a projection integrates on: exact for N_a N_b on affine cells (tet4 degree 2, tet10
/// degree 4, hex8 2x2x2, hex20 and hex27 3x3x3 Gauss).
const QuadratureRule& projection_rule(CellType type);

/// Cells of one type that take part in a projection: connectivity (n_cells * n_nodes(type)) and
/// the rule at whose points values are given.
struct ProjectionBlock {
  CellType type = CellType::hex8;
  std::span<const Index> connectivity;
  const QuadratureRule* rule = nullptr;  ///< usually &projection_rule(type)
};

class NodalProjection {
 public:
  /// Mass matrix, point volumes and shape values of every block (volume cells only). Throws
  /// mortise::Error on a degenerate or inverted reference cell.
  NodalProjection(std::span<const double> coordinates, Index n_nodes,
                  std::vector<ProjectionBlock> blocks);

  Index n_nodes() const { return n_nodes_; }
  std::size_t n_blocks() const { return blocks_.size(); }
  const ProjectionBlock& block(std::size_t b) const { return blocks_[b]; }
  /// w_q det J0 at every point of block b (cell-major).
  std::span<const double> point_volumes(std::size_t b) const { return volumes_[b]; }

  /// Cell values: the volume average of the point values, per cell of every block in block
  /// order (n_components per cell). `point_values[b]` holds block b's values, cell-major, then
  /// point, then component.
  void cell_averages(std::span<const std::span<const double>> point_values, int n_components,
                     std::span<double> cell_values) const;

  /// Nodal values (n_nodes * n_components) by `method`. Nodes in no cell get 0. Returns the
  /// largest relative residual of the conjugate-gradient solves (0 for cell_average).
  double recover(NodalRecovery method, std::span<const std::span<const double>> point_values,
                 int n_components, std::span<double> nodal_values) const;

  /// Relative residual the conjugate-gradient solves aim for.
  static constexpr double tolerance = 1e-13;

 private:
  Index n_nodes_ = 0;
  std::vector<ProjectionBlock> blocks_;
  std::vector<std::vector<double>> volumes_;  ///< per block, per cell and point
  std::vector<std::vector<double>> N_;        ///< per block: N_a at each point of its rule
  Eigen::SparseMatrix<double, Eigen::RowMajor, int> mass_;
  std::vector<int> cells_at_node_;  ///< for cell_average
};

}  // namespace mortise::fem
