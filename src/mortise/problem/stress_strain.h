#pragma once
// Stress and strain of a solution for output and checks: volume averages per cell, and values at
// the nodes by the chosen recovery (fem::NodalProjection; the L2 projection by default).
#include <memory>
#include <vector>

#include "mortise/fem/nodal_projection.h"
#include "mortise/fem/sparsity.h"
#include "mortise/problem/solid_model.h"

namespace mortise::problem {

struct StressStrainFields {
  std::vector<double> cell_stress;   ///< Cauchy stress, 6 per cell (Voigt), mesh cell order
  std::vector<double> cell_strain;   ///< 6 per cell, tensor shear components
  std::vector<double> nodal_stress;  ///< 6 per node
  std::vector<double> nodal_strain;  ///< 6 per node
  double projection_residual = 0;    ///< largest relative residual of the projection solves
};

class StressStrainRecovery {
 public:
  /// The mass matrix of every solid block is built here, once.
  StressStrainRecovery(const SolidModel& model, fem::NodalRecovery method);
  ~StressStrainRecovery();

  fem::NodalRecovery method() const { return method_; }
  /// Stress (and strain if `with_strain`) of displacement u. Cells and nodes outside every solid
  /// block get 0.
  void compute(const fem::Vector& u, StressStrainFields& out, bool with_strain = true) const;

 private:
  const SolidModel& model_;
  fem::NodalRecovery method_;
  std::unique_ptr<fem::NodalProjection> projection_;
  std::vector<Index> first_cell_;     ///< per solid block, its first cell in mesh numbering
  std::vector<std::size_t> n_cells_;  ///< per solid block
};

}  // namespace mortise::problem
