#pragma once
// Settings of one frictionless contact interface (input: `interfaces[i]` with `type: contact`;
// docs/input.md). Lengths are in the mesh's units; `h` is the mean edge length of the slave
// faces.
#include <array>
#include <optional>
#include <string_view>

namespace mortise::contact {

/// How a contact interface discretises the contact constraint (input: `formulation`;
/// docs/contact.md).
enum class Formulation : unsigned char {
  /// The default: point_line_surface where the slave surface has feature edges (edges of the
  /// body sharper than `feature_angle`), ignoring those on symmetry planes and those at slave
  /// faces that lie on the master (face contact: their nodes are surface nodes); mortar
  /// elsewhere. Resolved once, at set-up (configure_formulation).
  automatic,
  mortar,              ///< surface multipliers at every slave node (classical mortar)
  point_line_surface,  ///< vertex, edge and surface nodes with point, line, surface multipliers
  node_to_segment,     ///< every slave node a point multiplier (single-pass node-to-segment)
};
inline constexpr std::array all_formulations = {Formulation::automatic, Formulation::mortar,
                                                Formulation::point_line_surface,
                                                Formulation::node_to_segment};
/// Input names: "auto", "mortar", "point_line_surface", "node_to_segment".
inline std::string_view name(Formulation f) {
  switch (f) {
    case Formulation::automatic:
      return "auto";
    case Formulation::mortar:
      return "mortar";
    case Formulation::point_line_surface:
      return "point_line_surface";
    case Formulation::node_to_segment:
      return "node_to_segment";
  }
  return "?";
}

struct ContactSettings {
  Formulation formulation = Formulation::automatic;
  /// point_line_surface (and auto): a slave edge is a feature edge where the normals of the two
  /// boundary faces meeting there differ by more than this angle (degrees).
  double feature_angle = 45.0;
  /// Complementarity constant of the NCP function C_j = D_jj z_n - max(0, D_jj z_n - c_n g_j)
  /// (units stress / length). It changes the path of the semi-smooth Newton method, not the
  /// solution. Default: E* / h with the contact modulus E* = (1/E_s + 1/E_m)^-1 of the two
  /// sides' reference moduli (the softer body dominates).
  std::optional<double> c_n;
  /// At the start of the run, slave nodes whose averaged gap g_j / D_jj is at most this are
  /// active (touching bodies start in contact). Default: 1e-6 h.
  std::optional<double> initial_active_gap;
  /// Candidate pairs are searched this far beyond touching (absolute length). Default: h (bodies
  /// farther apart than that count as separated at the start of an iteration).
  std::optional<double> search_radius;
  /// An initial penetration (negative averaged gap, or a slave node behind the master side)
  /// deeper than this is refused as bad input, naming the node. Default: 0.1 h.
  std::optional<double> max_initial_penetration;
  /// A step that ends with a slave node deeper than this behind the master side (its geometric
  /// gap, geometric_gap.h) has failed: the bodies overlap (they passed through each other, or
  /// the search missed them); it is cut back. Default: 0.1 h.
  std::optional<double> max_penetration;
  /// A step that ends with a slave node deeper than this behind the master side is reported
  /// (a warning naming the node). Default: 0.01 h.
  std::optional<double> penetration_warning;
};

}  // namespace mortise::contact
