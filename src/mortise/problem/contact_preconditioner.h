#pragma once
// A symmetric preconditioner for the condensed contact system (docs/contact.md, "Solving the
// condensed system").
//
// The condensed tangent A = (I + dL)(K_r + K_c) + E (contact_interface.h, RowOperator) is not
// symmetric: the normal rows of the active slave nodes are replaced by the linearised weighted
// gap, their tangential rows by the tangential force, and the master rows receive M / D times
// the slave rows. With the geometry held fixed (K_c and the derivatives of D, M and the normals
// dropped) the same system is the saddle point of the structure with the constraints
// B u = n_j . (u_j - sum_m w_jm u_m) = g_j, and it is solved exactly in the constraints' null
// space: u = P v + u_0 with P = I + Delta (the active normal components follow the master
// nodes; v's own normal component is a dummy fixed by N = n n^T), so
//
//   (P^T K_r P + N) v = P^T (f - K_r u_0)
//
// with a symmetric positive definite matrix: CHOLMOD (or CG with AMG) instead of an LU of the
// unsymmetric system. P^T K_r P = K_r + Y with a small Y (the interface rows and columns), kept
// in a pattern that only grows. FGMRES on A with this preconditioner gives the exact Newton
// correction, in one iteration where the geometric terms vanish (a flat patch test) and a few
// otherwise.
#include <memory>
#include <span>
#include <vector>

#include "mortise/contact/contact_interface.h"
#include "mortise/fem/pattern_sum.h"
#include "mortise/solver/linear_solver.h"
#include "mortise/solver/nonlinear_problem.h"

namespace mortise::problem {

class ContactPreconditioner final : public solver::Preconditioner {
 public:
  /// One active slave node in the system's unknowns: its three dofs and its masters' dofs.
  struct Row {
    std::array<Index, 3> dof{};
    contact::ContactInterface::RowFrame frame;  ///< normal, tangents, row slots, gap scale
    std::vector<std::pair<std::array<Index, 3>, double>> masters;  ///< (dofs, w)
  };

  /// Sets up the preconditioner of the system whose structural part is K_r (n x n, symmetric),
  /// with the prescribed dofs `is_prescribed` (their rows and columns the identity, as Newton
  /// imposes them on A) and the active rows `rows`; factorises P^T K_r P + N with `linear`.
  ///
  /// Prescribed components (symmetry planes) drop out of the constraints as their columns drop
  /// out of A: the normal row constrains n_F . du_j with n_F the normal's free part, and the
  /// tangential rows that are not prescribed hold the free part of t . f_j. The inverse is exact
  /// where the normals have no component along prescribed directions, and approximate
  /// otherwise. Returns false (nothing factorised) where the form does not apply: a node active
  /// twice, a master node that is an active slave node itself, a normal nearly along prescribed
  /// directions (|n_F|^2 < 0.1), or tangential rows that do not determine the node's force.
  bool setup(const fem::SparseMatrix& K_r, std::vector<Row> rows,
             std::span<const char> is_prescribed, solver::LinearSolver& linear);

  void apply(const fem::Vector& r, fem::Vector& y) const override;
  std::string_view name() const override { return "symmetric contact null space"; }

 private:
  const fem::SparseMatrix* K_r_ = nullptr;
  solver::LinearSolver* linear_ = nullptr;
  std::vector<Row> rows_;
  /// Per row: the inverse of [t_a restricted to the free components (free tangential rows);
  /// n_F] (prescribed components: identity), giving the node's force from its rows.
  std::vector<Mat3> force_map_;
  std::vector<char> prescribed_;
  fem::SparseMatrix Delta_, Delta_t_;  ///< P = I + Delta
  fem::SparseMatrix S_;                ///< P^T K_r P + N, prescribed rows and columns identity
  fem::Pattern pattern_;               ///< S_'s pattern, the union of those so far
  mutable fem::Vector f_, u0_, w_, v_;
};

}  // namespace mortise::problem
