#include "mortise/problem/step_results.h"

#include <algorithm>

namespace mortise::problem {

Equilibrium balance(const fem::Vector& reactions, const fem::Vector& applied,
                    const fem::Vector& interface_forces, double reference_scale) {
  Equilibrium e;
  double reaction_magnitude = 0, load_magnitude = 0;
  for (Eigen::Index n = 0; 3 * n < reactions.size(); ++n) {
    const Vec3 r = reactions.segment<3>(3 * n), f = applied.segment<3>(3 * n);
    e.reactions += r;
    e.applied += f;
    e.interfaces += interface_forces.segment<3>(3 * n);
    reaction_magnitude += r.norm();
    load_magnitude += f.norm();
  }
  e.force_scale = std::max(reaction_magnitude, load_magnitude);
  e.reference_scale = std::max(e.force_scale, reference_scale);
  e.imbalance = (e.applied + e.reactions).norm();
  e.error = e.reference_scale > 0 ? e.imbalance / e.reference_scale : 0.0;
  return e;
}

StepResults evaluate_step(SolidModel& model, const InterfaceSystem& system, double t,
                          const fem::Vector& x, double reference_scale) {
  StepResults s;
  s.time = t;
  s.u = system.displacement(x);
  model.assemble(t, s.u, s.residual, nullptr);
  s.ties = system.evaluate(x, s.residual, s.interface_forces);
  for (const auto& ci : system.contact_interfaces()) s.contacts.push_back(ci->state());
  solver::PrescribedDofs prescribed;
  model.prescribed(t, prescribed);
  s.reactions = fem::Vector::Zero(s.residual.size());
  for (Index d : prescribed.dofs) s.reactions[d] = s.residual[d] + s.interface_forces[d];
  s.equilibrium =
      balance(s.reactions, model.external_forces(t, s.u), s.interface_forces, reference_scale);
  return s;
}

StepResults reference_results(SolidModel& model, const InterfaceSystem& system) {
  StepResults s;
  s.u = fem::Vector::Zero(model.n_dofs());
  s.residual = s.interface_forces = s.reactions = s.u;
  s.ties.resize(system.tying_interfaces().size());
  for (std::size_t i = 0; i < s.ties.size(); ++i) {
    const std::size_t n = 3 * system.tying_interfaces()[i].kept.size();
    s.ties[i].jumps.assign(n, 0.0);
    s.ties[i].multipliers.assign(n, 0.0);
  }
  for (const auto& ci : system.contact_interfaces()) s.contacts.push_back(ci->reference_state());
  s.equilibrium = balance(s.reactions, model.external_forces(0.0, s.u), s.interface_forces);
  return s;
}

}  // namespace mortise::problem
