#pragma once
// Restarted, right-preconditioned flexible GMRES (FGMRES, Saad 1993): solves A x = b for an
// operator A given by its product, with a preconditioner that may itself be inexact or vary
// between applications (an inner Krylov solve). Used where a problem offers a structured
// approximate inverse of its tangent (NonlinearProblem::preconditioner(): the contact
// constraints' null space with a symmetric factorisation), so that a few iterations give the
// exact Newton correction of the unsymmetric tangent.
#include <functional>

#include "mortise/fem/sparsity.h"

namespace mortise::solver {

/// y = Op(x); y is sized by the callee.
using LinearOperator = std::function<void(const fem::Vector& x, fem::Vector& y)>;

struct GmresSettings {
  double tolerance = 1e-12;  ///< converged when |b - A x| <= tolerance (absolute)
  int max_iterations = 50;   ///< in total, over the restarts
  int restart = 30;          ///< Krylov vectors per cycle
};

struct GmresResult {
  bool converged = false;
  int iterations = 0;
  double residual = 0;  ///< |b - A x| at the end (recomputed, not the recurrence's estimate)
};

/// Solves A x = b starting from x (sized to b's size, zero if it is not). Modified Gram-Schmidt
/// with Givens rotations; the true residual is recomputed at every restart and at the end.
GmresResult fgmres(const LinearOperator& A, const LinearOperator& preconditioner,
                   const fem::Vector& b, fem::Vector& x, const GmresSettings& settings);

}  // namespace mortise::solver
