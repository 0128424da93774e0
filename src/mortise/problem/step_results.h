#pragma once
// The results of a converged step, computed once and read by every output: the volume and
// interface files, globals.csv, summary.json and the checks.
//
// Reactions are the forces the supports exert: at each prescribed dof the residual of the whole
// system, R(u, t) + (what the interfaces add to it), i.e. f_int - f_ext plus the tying and contact
// forces acting on that dof. A support that holds a contact's master side (or a tied slave node
// at a crosspoint) therefore carries the interface's force, and in every run
//   sum(reactions) + sum(applied loads) = 0
// up to the free dofs' residual at convergence (Equilibrium below measures it).
#include <vector>

#include "mortise/contact/contact_interface.h"
#include "mortise/problem/interface_system.h"
#include "mortise/problem/solid_model.h"

namespace mortise::problem {

/// The global force balance of a converged step (sums over all nodes, 3 components).
struct Equilibrium {
  Vec3 applied = Vec3::Zero();     ///< sum of the external loads f_ext
  Vec3 reactions = Vec3::Zero();   ///< sum of the reactions
  Vec3 interfaces = Vec3::Zero();  ///< sum of the interface forces (action = reaction: about 0)
  /// The forces of this step: the larger of the sums of the nodal magnitudes of the loads and of
  /// the reactions (each term of the balance carries round-off of its magnitude).
  double force_scale = 0;
  /// The scale the error is relative to: the largest force_scale of the run so far (a step
  /// before anything touches or is loaded has forces of round-off only).
  double reference_scale = 0;
  double imbalance = 0;  ///< |applied + reactions|
  /// imbalance / reference_scale (0 when nothing is loaded or held).
  double error = 0;
};

struct StepResults {
  double time = 0;
  fem::Vector u;                     ///< displacements, 3 per mesh node
  fem::Vector residual;              ///< the structure's R(u, t) = f_int - f_ext, 3 per node
  fem::Vector interface_forces;      ///< what the interfaces add to R (tying G^T z, contact B^T z)
  fem::Vector reactions;             ///< R + interface_forces at the prescribed dofs, 0 elsewhere
  std::vector<InterfaceState> ties;  ///< per tying interface
  std::vector<contact::ContactState> contacts;  ///< per contact interface
  Equilibrium equilibrium;
};

/// The results at the converged solver state `x` of `system` at time t; `reference_scale` the
/// largest force scale of the run's earlier steps (Equilibrium). Assembles the structure's
/// residual and loads once (collective when distributed, like SolidModel::assemble).
StepResults evaluate_step(SolidModel& model, const InterfaceSystem& system, double t,
                          const fem::Vector& x, double reference_scale = 0);

/// The reference configuration before the first step (the t = 0 row and frames): zero
/// displacements, residual, reactions and interface forces, the ties with zero multipliers, the
/// contacts' reference states (ContactInterface::reference_state), the loads at t = 0.
StepResults reference_results(SolidModel& model, const InterfaceSystem& system);

/// The balance of reactions, loads and interface forces (3 per node each).
Equilibrium balance(const fem::Vector& reactions, const fem::Vector& applied,
                    const fem::Vector& interface_forces, double reference_scale = 0);

}  // namespace mortise::problem
