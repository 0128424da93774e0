#include "mortise/problem/checks.h"

#include <algorithm>
#include <cmath>

#include "mortise/base/error.h"
#include "mortise/problem/stress_strain.h"

namespace mortise::problem {
namespace {

double stress_component(const double* s, input::CheckComponent component) {
  if (component == input::CheckComponent::von_mises)
    return mechanics::von_mises(Eigen::Map<const Voigt6>(s));
  return s[input::component_index(component)];
}

double vector_component(const double* v, input::CheckComponent component) {
  if (component == input::CheckComponent::magnitude)
    return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return v[input::component_index(component)];
}

/// Blocks (indices into the model's solid blocks) a check's body/block target covers.
std::vector<std::size_t> target_solid_blocks(const input::Check& check, const CheckContext& ctx) {
  std::vector<std::size_t> out;
  const auto& blocks = ctx.model.description().blocks;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const bool hit = check.target_kind == input::CheckTargetKind::body
                         ? blocks[b].body == static_cast<int>(check.body_index)
                         : ctx.mesh.blocks[blocks[b].block].name == check.target.name;
    if (hit) out.push_back(b);
  }
  if (out.empty())
    throw InputError(check.target.where, check.target.key_path,
                     fmt::format("no block of the model matches '{}'", check.target.name));
  return out;
}

/// Nodes of the check's target (a set, or all nodes of the target's cells).
std::vector<Index> target_nodes(const input::Check& check, const CheckContext& ctx) {
  if (check.target_kind == input::CheckTargetKind::set) return nodes_of_set(ctx.mesh, check.target);
  std::vector<Index> nodes;
  for (std::size_t b : target_solid_blocks(check, ctx)) {
    const auto& c = ctx.mesh.blocks[ctx.model.description().blocks[b].block].connectivity;
    nodes.insert(nodes.end(), c.begin(), c.end());
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

std::string target_text(const input::Check& check) {
  switch (check.target_kind) {
    case input::CheckTargetKind::body:
      return fmt::format("body '{}'", check.target.name);
    case input::CheckTargetKind::block:
      return fmt::format("block '{}'", check.target.name);
    case input::CheckTargetKind::set:
      return fmt::format("set '{}'", check.target.name);
    case input::CheckTargetKind::interface:
      return fmt::format("interface '{}'", check.target.name);
    case input::CheckTargetKind::model:
      return "the model";
  }
  return "?";
}

}  // namespace

std::vector<Index> nodes_of_set(const mesh::Mesh& mesh, const input::Reference& set) {
  if (const mesh::NodeSet* ns = mesh.find_node_set(set.name)) {
    std::vector<Index> nodes = ns->nodes;
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    return nodes;
  }
  if (const mesh::SideSet* ss = mesh.find_side_set(set.name)) return mesh.side_set_nodes(*ss);
  throw InputError(set.where, set.key_path,
                   fmt::format("no node set or side set named '{}' in the mesh", set.name));
}

CheckResult evaluate_check(const input::Check& check, const CheckContext& ctx) {
  CheckResult result;
  result.name = check.name;
  result.expect = check.expect;
  result.tolerance = std::max(check.abs_tol, check.rel_tol * std::abs(check.expect));
  std::vector<double> values;

  switch (check.quantity) {
    case input::CheckQuantity::displacement: {
      for (Index n : target_nodes(check, ctx))
        values.push_back(vector_component(ctx.u.data() + 3 * n, check.component));
      result.description = fmt::format("displacement {} at nodes of {}",
                                       input::name(check.component), target_text(check));
      break;
    }
    case input::CheckQuantity::reaction: {
      double sum[3] = {0, 0, 0};
      for (Index n : target_nodes(check, ctx))
        for (int c = 0; c < 3; ++c) sum[c] += ctx.reactions[3 * n + c];
      values.push_back(vector_component(sum, check.component));
      result.description = fmt::format("reaction force {} summed over {}",
                                       input::name(check.component), target_text(check));
      break;
    }
    case input::CheckQuantity::contact_traction:
    case input::CheckQuantity::line_traction:
    case input::CheckQuantity::slave_contact_force:
    case input::CheckQuantity::master_contact_force:
    case input::CheckQuantity::normal_gap:
    case input::CheckQuantity::mortar_gap:
    case input::CheckQuantity::penetration:
    case input::CheckQuantity::active_nodes: {
      MORTISE_CHECK(check.interface_index < ctx.interfaces.size() &&
                        ctx.interfaces[check.interface_index].contact,
                    "internal error: no contact data for interface '{}'", check.target.name);
      const contact::ContactState& s = *ctx.interfaces[check.interface_index].contact;
      const std::string what = check.component == input::CheckComponent::value
                                   ? std::string()
                                   : std::string(input::name(check.component)) + " ";
      if (check.quantity == input::CheckQuantity::contact_traction) {
        // The nodes that carry a contact force (contact_status 1).
        for (std::size_t j = 0; j < s.slave_nodes.size(); ++j) {
          if (!s.carries_force[j]) continue;
          values.push_back(check.component == input::CheckComponent::normal
                               ? s.pressure[j]
                               : vector_component(s.traction[j].data(), check.component));
        }
        result.description = fmt::format("contact traction {}at the slave nodes in contact of {}",
                                         what, target_text(check));
      } else if (check.quantity == input::CheckQuantity::line_traction) {
        for (std::size_t j = 0; j < s.slave_nodes.size(); ++j) {
          if (!s.active[j] || s.multiplier_class[j] != 2) continue;
          values.push_back(check.component == input::CheckComponent::normal
                               ? s.line_traction[j].dot(s.normal[j])
                               : vector_component(s.line_traction[j].data(), check.component));
        }
        result.description =
            fmt::format("line traction {}at the active line nodes of {}", what, target_text(check));
      } else if (check.quantity == input::CheckQuantity::normal_gap) {
        for (double g : s.normal_gap)
          if (std::isfinite(g)) values.push_back(g);
        result.description =
            fmt::format("geometric normal gap at the slave nodes over the master side of {}",
                        target_text(check));
      } else if (check.quantity == input::CheckQuantity::mortar_gap) {
        for (std::size_t j = 0; j < s.slave_nodes.size(); ++j)
          if (s.covered[j]) values.push_back(s.mortar_gap[j]);
        result.description = fmt::format(
            "mortar gap (weighted gap / D) at the covered slave "
            "nodes of {}",
            target_text(check));
      } else if (check.quantity == input::CheckQuantity::penetration) {
        values.push_back(s.max_penetration);
        result.description =
            fmt::format("largest geometric penetration of a slave node of {}", target_text(check));
      } else if (check.quantity == input::CheckQuantity::active_nodes) {
        values.push_back(static_cast<double>(s.n_active));
        result.description = fmt::format("active slave nodes of {}", target_text(check));
      } else {
        const bool slave = check.quantity == input::CheckQuantity::slave_contact_force;
        const Vec3& f = slave ? s.total_slave_force : s.total_master_force;
        values.push_back(vector_component(f.data(), check.component));
        result.description = fmt::format("total contact force {}on the {} side of {}", what,
                                         slave ? "slave" : "master", target_text(check));
      }
      break;
    }
    case input::CheckQuantity::equilibrium: {
      values.push_back(ctx.equilibrium.error);
      result.description =
          fmt::format("|sum of loads + sum of reactions| / forces ({:.6g}) of the whole model",
                      ctx.equilibrium.force_scale);
      break;
    }
    case input::CheckQuantity::interface_jump: {
      MORTISE_CHECK(check.interface_index < ctx.interfaces.size(),
                    "internal error: no jump data for interface '{}'", check.target.name);
      const std::vector<double>& jumps = ctx.interfaces[check.interface_index].jumps;
      for (std::size_t k = 0; 3 * k < jumps.size(); ++k)
        values.push_back(vector_component(&jumps[3 * k], check.component));
      result.description = fmt::format("jump u_s - P u {} at the multiplier nodes of {}",
                                       input::name(check.component), target_text(check));
      break;
    }
    case input::CheckQuantity::stress: {
      if (check.at == input::CheckLocation::quadrature_points) {
        std::vector<double> sigma, points;
        for (std::size_t b : target_solid_blocks(check, ctx)) {
          ctx.model.quadrature_stresses(b, ctx.u, sigma, points);
          for (std::size_t q = 0; q * 6 < sigma.size(); ++q)
            values.push_back(stress_component(&sigma[6 * q], check.component));
        }
      } else {
        // The nodal stress of the output (output.stress_recovery).
        StressStrainFields fields;
        StressStrainRecovery(ctx.model, ctx.config.output.stress_recovery)
            .compute(ctx.u, fields, false);
        for (Index n : target_nodes(check, ctx))
          values.push_back(stress_component(&fields.nodal_stress[6 * n], check.component));
      }
      result.description = fmt::format("Cauchy stress {} at {} of {}", input::name(check.component),
                                       input::name(check.at), target_text(check));
      break;
    }
  }
  result.description += fmt::format(" ({})", input::name(check.reduction));
  result.n_values = values.size();
  if (values.empty()) {
    result.passed = false;
    result.measured = std::nan("");
    return result;
  }

  double measured = 0;
  switch (check.reduction) {
    case input::CheckReduction::all: {
      measured = values[0];
      for (double v : values)
        if (!(std::abs(v - check.expect) <= std::abs(measured - check.expect))) measured = v;
      break;
    }
    case input::CheckReduction::max:
      measured = *std::max_element(values.begin(), values.end());
      break;
    case input::CheckReduction::min:
      measured = *std::min_element(values.begin(), values.end());
      break;
    case input::CheckReduction::max_abs:
      for (double v : values) measured = std::max(measured, std::abs(v));
      break;
    case input::CheckReduction::mean:
    case input::CheckReduction::sum:
      for (double v : values) measured += v;
      if (check.reduction == input::CheckReduction::mean)
        measured /= static_cast<double>(values.size());
      break;
    case input::CheckReduction::spread: {
      const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
      const double scale = std::max(std::abs(*lo), std::abs(*hi));
      measured = scale > 0 ? (*hi - *lo) / scale : 0.0;
      break;
    }
  }
  result.measured = measured;
  result.passed = std::isfinite(measured) && std::abs(measured - check.expect) <= result.tolerance;
  return result;
}

}  // namespace mortise::problem
