#include "mortise/fem/nodal_projection.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <Eigen/IterativeLinearSolvers>

#include "mortise/base/error.h"
#include "mortise/fem/shape_functions.h"

namespace mortise::fem {

const QuadratureRule& projection_rule(CellType type) {
  switch (type) {
    case CellType::tet4:
      return quadrature(Shape::tetrahedron, 2);
    case CellType::tet10:
      return quadrature(Shape::tetrahedron, 4);
    case CellType::hex8:
      return tensor_gauss(Shape::hexahedron, 2);
    case CellType::hex20:
    case CellType::hex27:
      return tensor_gauss(Shape::hexahedron, 3);
    default:
      break;
  }
  fail("projection_rule: {} is not a volume cell", name(type));
}

NodalProjection::NodalProjection(std::span<const double> coordinates, Index n_nodes,
                                 std::vector<ProjectionBlock> blocks)
    : n_nodes_(n_nodes), blocks_(std::move(blocks)) {
  MORTISE_CHECK(coordinates.size() == 3 * static_cast<std::size_t>(n_nodes),
                "NodalProjection: {} coordinates for {} nodes", coordinates.size(), n_nodes);
  cells_at_node_.assign(n_nodes, 0);
  std::vector<Eigen::Triplet<double, int>> triplets;
  for (const ProjectionBlock& block : blocks_) {
    MORTISE_CHECK(
        dimension(block.type) == 3 && block.rule && block.rule->shape == shape(block.type),
        "NodalProjection: block of {} cells needs a volume rule of its shape", name(block.type));
    const int n = fem::n_nodes(block.type);
    const int nq = block.rule->n_points();
    MORTISE_CHECK(block.connectivity.size() % n == 0,
                  "NodalProjection: connectivity of {} values is not a multiple of {}",
                  block.connectivity.size(), n);
    const std::size_t n_cells = block.connectivity.size() / n;
    std::vector<double> N(static_cast<std::size_t>(nq) * n);
    std::vector<double> dN(static_cast<std::size_t>(nq) * n * 3);
    for (int q = 0; q < nq; ++q) {
      shape_values(block.type, block.rule->point(q).data(), &N[static_cast<std::size_t>(q) * n]);
      shape_gradients(block.type, block.rule->point(q).data(),
                      &dN[static_cast<std::size_t>(q) * n * 3]);
    }
    std::vector<double> volumes(n_cells * nq);
    triplets.reserve(triplets.size() + n_cells * n * n);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_cell_nodes, max_cell_nodes> Me(n,
                                                                                                n);
    for (std::size_t c = 0; c < n_cells; ++c) {
      const Index* nodes = &block.connectivity[c * n];
      Me.setZero();
      for (int q = 0; q < nq; ++q) {
        Mat3 J = Mat3::Zero();
        const double* g = &dN[static_cast<std::size_t>(q) * n * 3];
        for (int i = 0; i < n; ++i)
          for (int r = 0; r < 3; ++r)
            for (int s = 0; s < 3; ++s) J(r, s) += coordinates[3 * nodes[i] + r] * g[3 * i + s];
        const double det = J.determinant();
        if (!(det > 0.0))
          fail("nodal projection: {} cell with first node {} has reference Jacobian determinant {}",
               name(block.type), nodes[0], det);
        const double w = block.rule->weights[q] * det;
        volumes[c * nq + q] = w;
        const double* Nq = &N[static_cast<std::size_t>(q) * n];
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) Me(i, j) += w * Nq[i] * Nq[j];
      }
      for (int i = 0; i < n; ++i) {
        ++cells_at_node_[nodes[i]];
        for (int j = 0; j < n; ++j) triplets.emplace_back(nodes[i], nodes[j], Me(i, j));
      }
    }
    volumes_.push_back(std::move(volumes));
    N_.push_back(std::move(N));
  }
  // Nodes in no cell: an identity row (their value is 0).
  for (Index a = 0; a < n_nodes_; ++a)
    if (cells_at_node_[a] == 0) triplets.emplace_back(a, a, 1.0);
  mass_.resize(n_nodes_, n_nodes_);
  mass_.setFromTriplets(triplets.begin(), triplets.end());
}

void NodalProjection::cell_averages(std::span<const std::span<const double>> point_values,
                                    int n_components, std::span<double> cell_values) const {
  MORTISE_CHECK(point_values.size() == blocks_.size(),
                "NodalProjection: {} blocks of point values for {} blocks", point_values.size(),
                blocks_.size());
  std::size_t offset = 0;
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const int n = fem::n_nodes(blocks_[b].type);
    const int nq = blocks_[b].rule->n_points();
    const std::size_t n_cells = blocks_[b].connectivity.size() / n;
    MORTISE_CHECK(point_values[b].size() == n_cells * nq * n_components,
                  "NodalProjection: block {} has {} point values, expected {}", b,
                  point_values[b].size(), n_cells * nq * n_components);
    for (std::size_t c = 0; c < n_cells; ++c) {
      double* out = &cell_values[(offset + c) * n_components];
      std::fill(out, out + n_components, 0.0);
      double volume = 0;
      for (int q = 0; q < nq; ++q) {
        const double w = volumes_[b][c * nq + q];
        volume += w;
        const double* v = &point_values[b][(c * nq + q) * n_components];
        for (int k = 0; k < n_components; ++k) out[k] += w * v[k];
      }
      for (int k = 0; k < n_components; ++k) out[k] /= volume;
    }
    offset += n_cells;
  }
  MORTISE_CHECK(cell_values.size() == offset * n_components,
                "NodalProjection: {} cell values for {} cells", cell_values.size(), offset);
}

double NodalProjection::recover(NodalRecovery method,
                                std::span<const std::span<const double>> point_values,
                                int n_components, std::span<double> nodal_values) const {
  MORTISE_CHECK(nodal_values.size() == static_cast<std::size_t>(n_nodes_) * n_components,
                "NodalProjection: {} nodal values for {} nodes x {} components",
                nodal_values.size(), n_nodes_, n_components);
  std::size_t n_cells = 0;
  for (const ProjectionBlock& block : blocks_)
    n_cells += block.connectivity.size() / fem::n_nodes(block.type);
  std::vector<double> cells(n_cells * n_components);
  cell_averages(point_values, n_components, cells);

  // The average of cell means (also the projection's starting guess).
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::Map<Matrix> x(nodal_values.data(), n_nodes_, n_components);
  x.setZero();
  std::size_t offset = 0;
  for (const ProjectionBlock& block : blocks_) {
    const int n = fem::n_nodes(block.type);
    const std::size_t nc = block.connectivity.size() / n;
    for (std::size_t c = 0; c < nc; ++c)
      for (int i = 0; i < n; ++i)
        for (int k = 0; k < n_components; ++k)
          x(block.connectivity[c * n + i], k) += cells[(offset + c) * n_components + k];
    offset += nc;
  }
  for (Index a = 0; a < n_nodes_; ++a)
    if (cells_at_node_[a] > 0) x.row(a) /= cells_at_node_[a];
  if (method == NodalRecovery::cell_average) return 0.0;

  // b_a = int N_a v dV.
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n_nodes_, n_components);
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const ProjectionBlock& block = blocks_[b];
    const int n = fem::n_nodes(block.type);
    const int nq = block.rule->n_points();
    const std::size_t nc = block.connectivity.size() / n;
    for (std::size_t c = 0; c < nc; ++c)
      for (int q = 0; q < nq; ++q) {
        const double w = volumes_[b][c * nq + q];
        const double* v = &point_values[b][(c * nq + q) * n_components];
        const double* Nq = &N_[b][static_cast<std::size_t>(q) * n];
        for (int i = 0; i < n; ++i) {
          const Index a = block.connectivity[c * n + i];
          for (int k = 0; k < n_components; ++k) rhs(a, k) += w * Nq[i] * v[k];
        }
      }
  }
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double, Eigen::RowMajor, int>,
                           Eigen::Lower | Eigen::Upper, Eigen::DiagonalPreconditioner<double>>
      cg(mass_);
  cg.setTolerance(tolerance);
  cg.setMaxIterations(1000);
  double worst = 0;
  for (int k = 0; k < n_components; ++k) {
    if (rhs.col(k).squaredNorm() == 0.0) {
      x.col(k).setZero();
      continue;
    }
    const Eigen::VectorXd guess = x.col(k);
    const Eigen::VectorXd solution = cg.solveWithGuess(rhs.col(k), guess);
    x.col(k) = solution;
    const double relative =
        (rhs.col(k) - mass_ * solution).norm() / std::max(rhs.col(k).norm(), 1e-300);
    worst = std::max(worst, relative);
  }
  return worst;
}

}  // namespace mortise::fem
