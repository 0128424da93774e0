#pragma once
// Mortar mesh tying of one interface: the constraint  int Phi_j (u_slave - u_master) dA = 0  for
// every slave node j that carries a multiplier, evaluated once in the reference configuration.
//
// In physical nodal dofs (the quadratic dual transformation d = T^T dtilde folded in) the
// constraint rows are  G_KK d_K + G_KR d_R - M_K d_M = 0  with G = D T^-T, K the slave nodes with
// a multiplier, R the removed slave nodes (crosspoints / crosslines: they act like master nodes)
// and M the master nodes. Condensation eliminates d_K = P [d_M; d_R]; it needs dual multipliers
// (G_KK diagonal, or triangular with the quadratic transformation, so P is sparse and local).
// Everything is built sparse, in time and memory linear in the interface size.
#include <string>
#include <vector>

#include "mortise/mesh/mesh.h"
#include "mortise/mortar/face.h"
#include "mortise/mortar/mortar_matrices.h"
#include "mortise/mortar/multiplier_basis.h"
#include "mortise/mortar/search.h"

namespace mortise::tying {

/// Treatment of slave-boundary nodes constrained elsewhere (crosspoints and crosslines).
enum class CrosspointTreatment : unsigned char {
  automatic,  ///< detect them, remove their multipliers, modify the neighbouring functions
  none        ///< keep every multiplier (over-constrains crossing interfaces; for comparison)
};
inline constexpr std::array all_crosspoint_treatments = {CrosspointTreatment::automatic,
                                                         CrosspointTreatment::none};
/// Input names: "auto", "none".
std::string_view name(CrosspointTreatment treatment);

struct TyingSpec {
  std::string name;
  std::vector<const mesh::SideSet*> slave;
  std::vector<const mesh::SideSet*> master;
  mortar::MultiplierKind multiplier = mortar::MultiplierKind::dual;
  CrosspointTreatment crosspoints = CrosspointTreatment::automatic;
  std::vector<Index> explicit_no_multiplier;  ///< global nodes that never carry a multiplier
  int integration_degree =
      0;  ///< triangle rule degree on the integration cells; 0 = exact_degree()
  mortar::SearchOptions search;  ///< margin: how far apart tied faces may be (search.h)
  bool condense = true;          ///< build the condensation ties (needs dual multipliers)
  /// Several processes set the interface up together (with `exchange`, collective): process
  /// `process` of `processes` searches and integrates the process-th of `processes` consecutive
  /// ranges of the slave faces (mortar::MortarShare); every process gets the whole interface.
  int process = 0, processes = 1;
  decltype(mortar::MortarShare::exchange) exchange;
};

/// u_slave = sum coefficient * u_other for every displacement component.
struct NodeTie {
  Index slave = 0;  ///< global node
  Index other = 0;  ///< global node (master or removed slave node)
  double coefficient = 0;
};

using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, Index>;

struct TyingInterface {
  std::string name;
  std::vector<mortar::FaceNodes> slave_faces, master_faces;
  mortar::MortarMatrices matrices;
  std::vector<Index> removed;  ///< global slave nodes without multiplier (sorted)
  std::vector<Index> kept;     ///< global slave nodes with multiplier, row order of G
  std::vector<Index> columns;  ///< global nodes of the constraint columns (slave, then master)
  RowMatrix G;                 ///< n_kept x n_columns: G d_columns = 0 (scalar per node)
  std::vector<NodeTie> ties;   ///< condensation: u_kept = sum c u_other (if spec.condense)
  double slave_area = 0;       ///< the tied area: sum of D over the kept rows (sum Phi~ = 1)
  std::vector<Index> faces_without_multiplier;
  double mean_slave_size = 0, mean_master_size = 0;  ///< mean face edge lengths

  /// Constraint residual per kept node, 3 per node: G d scaled by 1 / G_jj (a displacement
  /// jump u_s - P u).
  std::vector<double> jumps(std::span<const double> u) const;
  /// Multipliers z (3 per kept node) from the full residual R of the structure at equilibrium:
  /// R_K + G_KK^T z = 0.
  std::vector<double> multipliers(std::span<const double> R) const;
  /// Total force the tying exerts on the slave side: -(G^T z) summed over the slave nodes.
  Vec3 slave_force(std::span<const double> z) const;
  /// Adds what the tying adds to the structure's residual, G^T z (3 per kept node in z), to `f`
  /// (3 per mesh node): on the slave, removed and master nodes of the constraint columns. The
  /// force the tying exerts on a node is its negative.
  void add_residual_forces(std::span<const double> z, std::span<double> f) const;

  // Internal: the kept-kept block in solving order (triangular after this ordering).
  std::vector<Index> solve_order;  ///< rows of G in an order where each depends on earlier ones
  std::vector<Index> kept_column;  ///< per kept row: its column in G
};

/// Builds the interface. `constrained_elsewhere`: global nodes constrained by something else
/// (Dirichlet conditions, other interfaces), any order. Throws mortise::Error naming the
/// interface, the node and its coordinates if a slave node with a multiplier is not covered by
/// the master side, and if condensation is asked for with standard multipliers.
TyingInterface build_tying_interface(const mesh::Mesh& mesh, const TyingSpec& spec,
                                     std::span<const Index> constrained_elsewhere);

/// The cell-rule degree that integrates D and M exactly on flat faces with affine parametrisation:
/// deg(Phi) + max(deg N_slave, deg N_master), at least 5 (tri3/quad4 5, quad8 6, quad9 8).
int exact_degree(std::span<const mortar::FaceNodes> slave_faces,
                 std::span<const mortar::FaceNodes> master_faces);

/// Global nodes of the faces of some side sets (sorted, unique).
std::vector<Index> surface_nodes(const mesh::Mesh& mesh,
                                 std::span<const mesh::SideSet* const> sets);

/// The faces of some side sets, in set order (canonical facet ordering: outward normals).
std::vector<mortar::FaceNodes> faces_of(const mesh::Mesh& mesh,
                                        std::span<const mesh::SideSet* const> sets);

}  // namespace mortise::tying
