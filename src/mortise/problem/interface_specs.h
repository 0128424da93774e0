#pragma once
// What an input interface becomes before it is built: the tying spec of a tying interface, the
// contact spec of a contact interface, from its configuration and what it reads of the model
// (the side sets, the supports, the other interfaces' nodes, the blocks' moduli). The
// InterfaceSystem builds the interfaces from these and checks how they meet.
#include <vector>

#include "mortise/contact/contact_interface.h"
#include "mortise/input/problem_config.h"
#include "mortise/mesh/mesh.h"
#include "mortise/problem/solid_model.h"
#include "mortise/tying/tying_interface.h"

namespace mortise::problem {

/// What the specs read of the model beyond an interface's own configuration.
struct InterfaceContext {
  std::vector<Index> dirichlet_nodes;          ///< nodes with a displacement condition
  std::vector<std::vector<Index>> touched;     ///< per interface: its slave and master nodes
  std::vector<unsigned char> prescribed_mask;  ///< per node: bit k = component k prescribed
  std::vector<double> block_modulus;           ///< per mesh block: its material's E
};

/// Throws InputError naming the key of a side set the mesh does not have.
InterfaceContext interface_context(const input::ProblemConfig& config, const mesh::Mesh& mesh,
                                   const SolidModel& model);

/// The side sets of `refs` (InputError naming the key of one the mesh does not have).
std::vector<const mesh::SideSet*> side_sets(const mesh::Mesh& mesh,
                                            const std::vector<input::Reference>& refs);

/// Tying interface `ic` (the process share and the constrained nodes left to the caller).
tying::TyingSpec tying_spec(const input::InterfaceConfig& ic, const mesh::Mesh& mesh);

/// The nodes tying interface `i` must not give a multiplier: the supported nodes and the nodes
/// of every other interface (sorted, unique).
std::vector<Index> constrained_nodes(const InterfaceContext& context, std::size_t i);

/// Contact interface `ic`: sides, multipliers, settings, forced node classes, and the reference
/// modulus of c_n's default, E* = (1/E_s + 1/E_m)^-1 of the two sides (each side's largest
/// modulus: dominated by the softer body, whose surface sets how far a pressure moves it).
contact::ContactSpec contact_spec(const input::InterfaceConfig& ic, const mesh::Mesh& mesh,
                                  const InterfaceContext& context);

}  // namespace mortise::problem
