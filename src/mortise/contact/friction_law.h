#pragma once
// Coulomb and Tresca friction at one slave node: the frictional contact law in the form of
// contact_law.h (a status and three linearised rows R + a . dz_j + b . du = 0), the second law
// beside FrictionlessLaw. Semi-smooth Newton on the complementarity function of Hueber, Stadler &
// Wohlmuth (2008) and Gitterle, Popp, Gee & Wall (2010), written in tractions:
//
//   z_n = n . z,   z_k = t_k . z,   u_k = t_k . w   (k = 1, 2),
//   v = z_tau + c_t u_tau,          xi = mu (z_n - c_hat g)  (Coulomb),  xi = tau_bound (Tresca),
//
// with w the node's weighted slip increment of the step (objective: the change of D x_s - M x_m
// against the last converged configuration, a vector in space; the caller provides it and its
// derivative rows), g the weighted gap, c_t and c_hat positive constants of the node (held fixed
// in a step: any positive values give the same solution). Status of an active node:
//   stick  |v| < xi:   rows k = 1, 2:  c u_k = 0                 (gap rows: no slip),
//   slip   otherwise:  rows k = 1, 2:  z_k - xi v_k / |v| = 0    (multiplier rows: the traction
//                                                               is xi along the slip),
// and the normal row c g = 0 as without friction; an open node has z = 0. With mu = 0 (or a zero
// bound) every active node slips with xi = 0 and the rows are FrictionlessLaw's, bit for bit.
// Linearised consistently in z (a), in the normal, tangents, gap and slip (b, through the
// geometry's derivative rows). Not yet wired into ContactInterface (issue 27); the evaluation
// gives the weighted slip and its rows for mortar surfaces (ContactGeometry::slip, dslip).
#include <array>

#include "mortise/contact/contact_law.h"

namespace mortise::contact {

/// What the frictional law reads of a node beyond the frictionless state.
struct SlipState {
  Vec3 w = Vec3::Zero();        ///< weighted slip increment (vector in space)
  std::array<SparseRow, 3> dw;  ///< d w_c / du, global dofs
};

enum class FrictionStatus : unsigned char { open = 0, stick = 1, slip = 2 };

struct FrictionParameters {
  enum class Kind : unsigned char { coulomb, tresca } kind = Kind::coulomb;
  double mu = 0.0;     ///< Coulomb coefficient
  double bound = 0.0;  ///< Tresca: the tangential traction limit
  double c_t = 1.0;    ///< tangential complementarity constant (traction per weighted slip)
  double c_hat = 1.0;  ///< xi's gap constant (traction per weighted gap)
};

class FrictionLaw {
 public:
  explicit FrictionLaw(FrictionParameters p) : p_(p) {}

  const FrictionParameters& parameters() const { return p_; }

  /// The slip bound xi at the state (Coulomb: mu (z_n - c_hat g), Tresca: the bound).
  double bound(const Vec3& z, const Vec3& n, double gap) const {
    return p_.kind == FrictionParameters::Kind::tresca ? p_.bound
                                                       : p_.mu * (z.dot(n) - p_.c_hat * gap);
  }

  /// The status of a node whose normal condition is active: stick when |v| < xi (xi > 0).
  FrictionStatus status(const ContactGeometry& g, Index j, const Vec3& z,
                        const SlipState& slip) const;

  /// The rows of local slave node j of geometry g (its derivative rows evaluated) with
  /// multiplier z, the normal condition's c and `status` (open: z = 0).
  void rows(const ContactGeometry& g, Index j, const Vec3& z, double c, const SlipState& slip,
            FrictionStatus status, NodeRows& out) const;

 private:
  FrictionParameters p_;
};

}  // namespace mortise::contact
