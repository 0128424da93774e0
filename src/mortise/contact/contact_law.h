#pragma once
// The contact law at one slave node, the one place that says what a node's multiplier must
// satisfy. From what the geometry gives the node (its covered integral D_jj, weighted gap g_j,
// normal and tangent frame, and their derivatives) and its multiplier z_j, the law decides the
// node's status and writes its three constraint rows, linearised at the current state:
//     R_k + a_k . dz_j + b_k . du = 0,   k = 0 (normal), 1 (t1), 2 (t2),
// dz_j the node's multiplier increment, du the displacement increments (global dofs). Every way
// into the linear system is built from these rows: the condensations (dual multipliers, with or
// without point and line multipliers) and the saddle point (ContactInterface). A frictional law
// is a second law with the same rows.
//
// Frictionless (Hueber & Wohlmuth 2005, Popp et al. 2009), with z_n = z . n:
//   status:  active <=> D z_n - c g > 0 (the NCP; a round-off band keeps the previous state),
//            at the first evaluation g / D <= the initial-gap tolerance;
//   active:  k = 0: c g = 0           (a = 0,   b = c dg/du,        a gap row),
//            k = 1, 2: t_k . z = 0    (a = t_k, b = z^T dt_k/du,    multiplier rows);
//   open:    z_c = 0 per component c  (a = e_c, b = 0,              multiplier rows).
// Gap rows are forces already (c has the units of a stiffness per area, g of a volume); the
// multiplier rows are tractions, which the consumers scale by D_jj (or h^2) to forces.
#include <array>
#include <span>

#include "mortise/base/types.h"
#include "mortise/contact/contact_geometry.h"

namespace mortise::contact {

/// One linearised constraint row of a node: R + a . dz + b . du = 0.
struct LawRow {
  enum class Kind : unsigned char {
    gap,        ///< a condition on the displacements, a force (scaled by c already)
    multiplier  ///< a condition on the multiplier, a traction (consumers scale it to a force)
  };
  Kind kind = Kind::multiplier;
  double R = 0;           ///< the row's value at the current state
  Vec3 a = Vec3::Zero();  ///< d R / d z_j
  SparseRow b;            ///< d R / du, global dofs (any order; duplicates are summed)
};

/// A node's three rows in the order normal, t1, t2 (open nodes: x, y, z). Kept by the caller
/// between nodes: the rows' memory is reused.
struct NodeRows {
  std::array<LawRow, 3> row;
};

/// What the law reads of a node at the current state.
struct NodeState {
  double D = 0;    ///< D_jj (covered)
  double gap = 0;  ///< weighted gap g_j
  Vec3 normal = Vec3::Zero();
  Vec3 z = Vec3::Zero();  ///< multiplier
  double c = 0;           ///< the node's c_n
};

/// The frictionless law (see the header comment).
class FrictionlessLaw {
 public:
  /// The status at the first evaluation of a step sequence: active iff g / D <= initial_gap.
  static bool initially_active(const NodeState& s, double initial_gap) {
    return s.gap / s.D <= initial_gap;
  }

  /// The status from the NCP value D z_n - c g, with the node's previous status kept inside a
  /// band of 1e-10 of a pressure c h on D (gap and pressure both ~0: the node just touches, and
  /// either status solves the conditions; deciding on the sign of round-off made the active set
  /// cycle when bodies close a gap exactly at the end of a step).
  static bool active(const NodeState& s, double h, bool previously_active) {
    const double ncp = s.D * s.z.dot(s.normal) - s.c * s.gap;
    const double band = 1e-10 * s.c * h * s.D;
    return ncp > band || (previously_active && ncp >= -band);
  }

  /// The rows of local slave node j of geometry g (its derivative rows evaluated: g.dgap[j],
  /// g.dframe[j]) with multiplier z and coefficient c.
  static void rows(const ContactGeometry& g, Index j, const Vec3& z, double c, bool active,
                   NodeRows& out);
};

}  // namespace mortise::contact
