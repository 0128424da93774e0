#include "mortise/problem/interface_specs.h"

#include <algorithm>
#include <utility>

#include "mortise/base/error.h"
#include "mortise/problem/checks.h"

namespace mortise::problem {

std::vector<const mesh::SideSet*> side_sets(const mesh::Mesh& mesh,
                                            const std::vector<input::Reference>& refs) {
  std::vector<const mesh::SideSet*> sets;
  for (const input::Reference& r : refs) {
    const mesh::SideSet* s = mesh.find_side_set(r.name);
    if (!s) throw InputError(r.where, r.key_path, fmt::format("no side set named '{}'", r.name));
    sets.push_back(s);
  }
  return sets;
}

InterfaceContext interface_context(const input::ProblemConfig& config, const mesh::Mesh& mesh,
                                   const SolidModel& model) {
  InterfaceContext c;
  for (const input::InterfaceConfig& ic : config.interfaces) {
    auto nodes = tying::surface_nodes(mesh, side_sets(mesh, ic.slave));
    const auto master = tying::surface_nodes(mesh, side_sets(mesh, ic.master));
    nodes.insert(nodes.end(), master.begin(), master.end());
    c.touched.push_back(std::move(nodes));
  }
  c.prescribed_mask.assign(mesh.n_nodes(), 0);
  for (const DisplacementCondition& d : model.description().conditions) {
    c.dirichlet_nodes.insert(c.dirichlet_nodes.end(), d.nodes.begin(), d.nodes.end());
    for (Index node : d.nodes)
      for (int k = 0; k < 3; ++k)
        if (d.components[k]) c.prescribed_mask[node] |= static_cast<unsigned char>(1u << k);
  }
  c.block_modulus.assign(mesh.blocks.size(), 0.0);
  for (const SolidBlock& b : model.description().blocks)
    c.block_modulus[b.block] = b.material.law->reference_modulus(b.material);
  return c;
}

tying::TyingSpec tying_spec(const input::InterfaceConfig& ic, const mesh::Mesh& mesh) {
  tying::TyingSpec spec;
  spec.name = ic.name;
  spec.slave = side_sets(mesh, ic.slave);
  spec.master = side_sets(mesh, ic.master);
  spec.multiplier = ic.multiplier;
  spec.crosspoints = ic.crosspoints;
  for (const input::Reference& r : ic.no_multiplier) {
    const auto nodes = nodes_of_set(mesh, r);
    spec.explicit_no_multiplier.insert(spec.explicit_no_multiplier.end(), nodes.begin(),
                                       nodes.end());
  }
  spec.integration_degree = ic.integration_degree;
  spec.search.relative_enlargement = ic.search_margin;
  spec.condense = ic.solution == solver::ConstraintSolution::condensation;
  return spec;
}

std::vector<Index> constrained_nodes(const InterfaceContext& context, std::size_t i) {
  std::vector<Index> constrained = context.dirichlet_nodes;
  for (std::size_t j = 0; j < context.touched.size(); ++j)
    if (j != i)
      constrained.insert(constrained.end(), context.touched[j].begin(), context.touched[j].end());
  std::sort(constrained.begin(), constrained.end());
  constrained.erase(std::unique(constrained.begin(), constrained.end()), constrained.end());
  return constrained;
}

contact::ContactSpec contact_spec(const input::InterfaceConfig& ic, const mesh::Mesh& mesh,
                                  const InterfaceContext& context) {
  contact::ContactSpec spec;
  spec.name = ic.name;
  spec.slave = side_sets(mesh, ic.slave);
  spec.master = side_sets(mesh, ic.master);
  spec.multiplier = ic.multiplier;
  spec.solution = ic.solution;
  spec.settings = ic.contact;
  spec.integration_degree = ic.integration_degree;
  for (const auto& [refs, out] : {std::pair{&ic.vertex_nodes, &spec.vertex_nodes},
                                  std::pair{&ic.edge_nodes, &spec.edge_nodes},
                                  std::pair{&ic.surface_nodes, &spec.surface_nodes}})
    for (const input::Reference& r : *refs) {
      const auto nodes = nodes_of_set(mesh, r);
      out->insert(out->end(), nodes.begin(), nodes.end());
    }
  double side_modulus[2] = {0.0, 0.0};
  for (int k = 0; k < 2; ++k)
    for (const mesh::SideSet* set : k == 0 ? spec.slave : spec.master)
      for (const mesh::Side& side : set->sides)
        side_modulus[k] = std::max(side_modulus[k], context.block_modulus[side.block]);
  if (side_modulus[0] > 0 && side_modulus[1] > 0)
    spec.reference_modulus = 1.0 / (1.0 / side_modulus[0] + 1.0 / side_modulus[1]);
  return spec;
}

}  // namespace mortise::problem
