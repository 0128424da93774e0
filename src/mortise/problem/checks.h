#pragma once
// Evaluation of an input file's `checks` after a run: the input is also a regression test.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mortise/contact/contact_interface.h"
#include "mortise/fem/sparsity.h"
#include "mortise/input/problem_config.h"
#include "mortise/problem/solid_model.h"
#include "mortise/problem/step_results.h"

namespace mortise::problem {

struct CheckResult {
  std::string name;
  std::string description;  ///< e.g. "stress zz at quadrature_points of body 'beam' (all)"
  double measured = 0;      ///< the reduced value; for reduction `all` the value farthest off
  double expect = 0;
  double tolerance = 0;      ///< max(abs_tol, rel_tol * |expect|)
  std::size_t n_values = 0;  ///< how many values were reduced
  bool passed = false;
};

/// What the checks see of one interface at the final converged state.
struct InterfaceCheckData {
  std::vector<double> jumps;                     ///< tying: u_s - P u per multiplier node (3 each)
  std::optional<contact::ContactState> contact;  ///< contact: the interface's state
};

/// Everything a check may look at, at the final converged state.
struct CheckContext {
  const input::ProblemConfig& config;
  const mesh::Mesh& mesh;
  SolidModel& model;
  const fem::Vector& u;
  const fem::Vector& reactions;
  double time = 0;
  /// Per interface, in the order of the input's `interfaces`.
  std::span<const InterfaceCheckData> interfaces = {};
  /// The force balance of the final state (quantity `equilibrium`).
  Equilibrium equilibrium = {};
};

CheckResult evaluate_check(const input::Check& check, const CheckContext& context);

/// Nodes of a node set or side set named `name` (sorted); throws if neither exists.
std::vector<Index> nodes_of_set(const mesh::Mesh& mesh, const input::Reference& set);

}  // namespace mortise::problem
