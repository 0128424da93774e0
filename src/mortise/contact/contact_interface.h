#pragma once
// One frictionless mortar contact interface: the state-dependent constraint of the semi-smooth
// Newton method (primal-dual active set; Hueber & Wohlmuth 2005, Popp et al. 2009/2010).
//
// Per slave node j: weighted gap g_j, multiplier z_j (a traction: slave traction = -z),
// D_jj the node's covered mortar integral, nodal normal n_j and tangents t1, t2. KKT:
//   g_j >= 0, z_n,j >= 0, z_n,j g_j = 0, t . z_j = 0;   NCP: active  <=>  D_jj z_n - c_n g_j > 0.
// Active nodes impose the linearised weighted gap (c_n dg Delta d = -c_n g) and the linearised
// tangential conditions; inactive ones z_j = 0. Geometry and active set are iterated together.
//
// Two ways into the linear system (input: `solution`):
//  * condensation (dual multipliers): z is eliminated with the slave rows,
//      z_j = -(1 / D_jj) sum_i T_ji (R + K^ dd)_i   over the active slave rows i (T: the
//      quadratic basis transformation, identity on linear faces),
//    the master rows receive (M_jl / D_jj) times that combination, the active slave rows are
//    replaced by the gap and tangential conditions (RowOperator), and z is recovered after the
//    solve (recover()). The system stays displacement-only.
//    point_line_surface: the slave force of node i is sum_j F_ij z_j with F = D^N^T (surface
//    rows reach the line and point nodes of their faces, line rows the vertices at the ends of
//    their segments, crossing rows the other node of their slave segment; line rows of a partly
//    covered segment are not diagonal), so z_A = -F_AA^-1 y_A is solved block by block
//    (condense_multipliers()); inactive slave rows receive -F_iA F_AA^-1 y_A.
//  * saddle point (any multiplier): z (3 per slave node) are unknowns (SaddleBlocks).
// Slave dofs prescribed by Dirichlet conditions (symmetry planes) keep their rows; the nodal
// normal's matching component is zeroed and that direction becomes a tangent, so z has no
// component there.
#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mortise/contact/contact_evaluation.h"
#include "mortise/contact/contact_settings.h"
#include "mortise/contact/geometric_gap.h"
#include "mortise/fem/sparsity.h"
#include "mortise/mesh/mesh.h"
#include "mortise/solver/constraint_solution.h"

namespace mortise::contact {

struct ContactSpec {
  std::string name;
  std::vector<const mesh::SideSet*> slave, master;
  mortar::MultiplierKind multiplier = mortar::MultiplierKind::dual;
  solver::ConstraintSolution solution = solver::ConstraintSolution::condensation;
  ContactSettings settings;
  double reference_modulus = 1.0;  ///< for the default c_n = E / h
  /// point_line_surface: nodes forced into a class (global ids; override feature detection).
  std::vector<Index> vertex_nodes, edge_nodes, surface_nodes;
  int integration_degree = 0;  ///< 0 = the exact degree for flat faces
};

/// K_sys = K^ + dL K^ + E,  R_sys = R^ + dL R^ + e  (global dofs; rows replaced by setting
/// dL(r, r) = -1 and adding the new row).
struct RowOperator {
  std::vector<Triplet> dL;  ///< (target row, source row, coefficient)
  std::vector<Triplet> E;   ///< (row, column, value)
  std::vector<std::pair<Index, double>> e;
};

/// The saddle-point blocks of an interface with multipliers z (3 per slave node, x y z) as
/// unknowns: rows/columns of the multipliers are local (0 .. 3 n_slave).
struct SaddleBlocks {
  std::vector<Triplet> Bt;  ///< (global dof, multiplier): the contact force D^N^T z - M^T z
  std::vector<Triplet> Cu;  ///< (multiplier row, global dof)
  std::vector<Triplet> Cz;  ///< (multiplier row, multiplier)
  std::vector<std::pair<Index, double>> r_u;  ///< B^T z added to the displacement residual
  std::vector<double> r_z;                    ///< constraint residual, 3 per slave node
};

/// Condensation of point, line and surface multipliers (point_line_surface with dual multipliers,
/// docs/contact.md). The contact force on slave node i is sum_j F_ij z_j with F = D^N^T: surface
/// rows reach the line and point nodes of their faces, line rows the vertices at the ends of
/// their segments, a crossing edge-to-edge row the other nodes of its slave segment, and the line
/// rows of a partly covered segment are not diagonal. The multipliers of the active set A follow
/// from their own slave rows, z_A = -F_AA^-1 y_A (y = R^ + K^ dd, per component).
struct MultiplierCondensation {
  using SparseVector = std::vector<std::pair<Index, double>>;
  /// Per slave node i: (j, F_ij) over the active j; off-diagonal D entries at round-off (1e-12 of
  /// the row's largest) are dropped.
  std::vector<SparseVector> force_rows;
  /// Per component c, per active slave node j with c free: z_j[c] = -sum (k, w) of w y_k[c].
  std::array<std::vector<SparseVector>, 3> weights;
};

/// Builds F and W = F_AA^-1 per component (components prescribed at a node: z has none there),
/// block by block: the strongly connected components of F_AA, dependencies first (mostly 1 x 1,
/// D is triangular across the classes surface -> line -> point). Throws mortise::Error naming
/// interface `name` and the nodes if a block is singular.
MultiplierCondensation condense_multipliers(const ContactSurfaces& s, const ContactGeometry& g,
                                            std::span<const char> active,
                                            std::span<const unsigned char> prescribed,
                                            std::string_view name);

/// Slot order (normal, t1, t2) of a slave node's three rows: prescribed components keep their
/// rows; the normal row goes to the free component most aligned with n, t1 to a prescribed one
/// if any, else the free one most aligned with t1.
std::array<int, 3> row_slots(const Vec3& n, const Vec3& t1, unsigned char prescribed);

/// The row operator of the condensation with `mc` (see RowOperator): active normal rows
/// c (g + dg dd) = 0, tangential rows D t . W y - D z . dt dd = 0, master rows + M W y, inactive
/// slave rows - F_iA W y.
void condensed_rows(const ContactSurfaces& s, const ContactGeometry& g,
                    const MultiplierCondensation& mc, std::span<const char> active,
                    std::span<const unsigned char> prescribed, std::span<const double> c_node,
                    std::span<const Vec3> z, RowOperator& out);

/// What the interface looks like at a state (for output and summary.json).
struct ContactState {
  std::vector<Index> slave_nodes;  ///< global
  std::vector<Vec3> multiplier;    ///< z per slave node
  /// The traction at every slave node, whatever carries its force: its contact force over its
  /// tributary area int Ntilde_k dA that sees the master side (the surface rows' column sum of
  /// D; the whole area in the current configuration where no surface row reaches the node;
  /// Ntilde: the edge-transformed basis of quadratic faces), the traction the slave exerts on the
  /// master. A constant pressure gives it at every node, edge and vertex nodes included, for
  /// every formulation.
  std::vector<Vec3> traction;
  std::vector<double> pressure;     ///< traction . normal (positive in compression)
  std::vector<char> carries_force;  ///< 1 where the node is active or takes a contact force
  /// Surface multipliers alone: (D^T z)_k / sum_j D_jk (constant pressure -> the pressure at
  /// every node the surface multipliers reach).
  std::vector<Vec3> surface_traction;
  std::vector<Vec3> line_traction;  ///< line multipliers: nodal force / tributary edge length
  std::vector<Vec3> point_force;    ///< point multipliers: the nodal force (vertex nodes)
  std::vector<unsigned char> multiplier_class;  ///< MultiplierClass per slave node
  std::vector<Vec3> slave_force;     ///< nodal contact force on the slave nodes (D^N^T z)
  std::vector<double> weighted_gap;  ///< g_j = int Phi_j g dA (what the constraint enforces)
  std::vector<double> mortar_gap;    ///< weighted gap / D_jj (a length; 0 if uncovered)
  /// The geometric gap (geometric_gap.h): the node's signed distance to the master surface at
  /// its closest point, whatever the formulation enforces; NaN where the node is not over the
  /// master side.
  std::vector<double> normal_gap;
  std::vector<Vec3> normal;  ///< unit nodal normal (outward from the slave body)
  std::vector<char> active;
  std::vector<char> covered;  ///< the node's D_jj is not zero (it sees the master side)
  Vec3 total_slave_force = Vec3::Zero();
  Vec3 total_master_force = Vec3::Zero();
  Index n_active = 0;
  /// The largest geometric penetration, -normal_gap over the slave nodes that can take a contact
  /// force (not prescribed in every direction; >= 0), and the node (local slave index, -1 if none
  /// penetrates).
  double max_penetration = 0;
  Index deepest = -1;
  /// The same over the slave nodes prescribed in every direction (they take no contact force).
  double max_prescribed_penetration = 0;
  Index deepest_prescribed = -1;
  double max_mortar_penetration = 0;  ///< largest -mortar_gap over the active nodes (>= 0)
  /// Largest -mortar_gap over the covered line and point nodes, active or not (>= 0).
  double max_feature_penetration = 0;
};

class ContactInterface {
 public:
  /// `prescribed`: per global node, bit c set if displacement component c is prescribed.
  /// Throws InputError-style mortise::Error naming the interface for bad set-ups (a slave node
  /// prescribed in every direction is dropped with a warning), and for an initial penetration
  /// deeper than the tolerance (naming the node and where it is).
  ContactInterface(const mesh::Mesh& mesh, const ContactSpec& spec,
                   std::span<const unsigned char> prescribed);

  const std::string& name() const { return name_; }
  solver::ConstraintSolution solution() const { return solution_; }
  const ContactSurfaces& surfaces() const { return surfaces_; }
  Index n_slave() const { return surfaces_.n_slave(); }
  /// Multiplier unknowns this interface adds to the system (saddle point only).
  Index n_multipliers() const {
    return solution_ == solver::ConstraintSolution::saddle_point ? 3 * n_slave() : 0;
  }
  double c_n() const { return c_n_; }
  contact::Formulation formulation() const { return surfaces_.formulation; }
  /// Slave nodes per MultiplierClass (index 1 surface, 2 line, 3 point).
  std::array<Index, 4> class_counts() const;

  /// Several processes evaluate the interface together from now on (FaceShare): evaluate() is
  /// then collective, and its results are the same on every process.
  void share_evaluation(FaceShare share) { options_.share = std::move(share); }
  /// Evaluates the geometry at displacements u (3 per mesh node) and decides the active set.
  /// `z_unknowns`: the current multipliers when they are unknowns (saddle point), else empty.
  void evaluate(std::span<const double> u, std::span<const double> z_unknowns);
  /// The contact stiffness at the multipliers of the last evaluate() (global dofs).
  const std::vector<Triplet>& stiffness() const { return geometry_.K_c; }
  /// Condensation (dual): the row operator of the last evaluation. Rows of prescribed slave
  /// dofs are left alone (the solver imposes them).
  void condensation(RowOperator& out) const;
  /// After the solve: z from y = R^ + K^ dd at the slave dofs (global dof indexing).
  void recover(std::span<const double> y);
  /// The condensed rows of an active slave node with the geometry held fixed (K_c, the
  /// derivatives of D, M and the frame dropped), for a preconditioner of the condensed system
  /// (problem/contact_preconditioner.h): the normal row (slot[0]) is
  /// gap_scale (n . du_j - sum_m w_m n . du_m), the tangential rows (slot[1], slot[2]) are
  /// t1 . and t2 . the node's force rows, and master m's rows receive w_m times the node's.
  struct RowFrame {
    Vec3 n = Vec3::Zero(), t1 = Vec3::Zero(), t2 = Vec3::Zero();
    std::array<int, 3> slot{};
    std::array<bool, 3> free{true, true, true};  ///< components not prescribed
    double gap_scale = 0;
  };
  struct FixedGeometryRow {
    Index node = 0;  ///< global
    RowFrame frame;
    std::vector<std::pair<Index, double>> masters;  ///< (global node, w_m = M_jm / D_jj)
  };
  /// The rows of the active nodes of the last evaluation. False if the condensed rows have
  /// another form: point_line_surface, quadratic edge transformations, or a saddle point.
  bool fixed_geometry_rows(std::vector<FixedGeometryRow>& out) const;
  /// Saddle point: the blocks at the last evaluation.
  void saddle_blocks(SaddleBlocks& out) const;

  /// Slave nodes that lie deeper than `max_penetration` behind the master side at
  /// displacements u (3 per mesh node; geometric gap): empty if none, else a message naming how
  /// many, the deepest with its position and depth, and what to change. The bodies overlap: the
  /// step that led there has failed (InterfaceSystem::accept_step).
  std::string overlap(std::span<const double> u) const;
  /// A converged step whose deepest slave node lies deeper than this behind the master side is
  /// reported (settings `penetration_warning`, default 0.01 h).
  double penetration_warning() const { return penetration_warning_; }
  /// "slave node N at (x, y, z) lies d behind the master side ... (its closest master point ...)".
  std::string behind_message(Index j, const GeometricGap& gap, std::span<const double> x) const;

  bool active_set_changed() const { return changed_; }
  /// The last evaluation's active set: its size and the nodes that entered and left it.
  struct ActiveSetChange {
    Index n_active = 0;
    int added = 0, removed = 0;
    /// Changes ignored by the convergence test: nodes whose gap and multiplier both vanish (the
    /// limit case of point and line multipliers, docs/contact.md).
    int ignored = 0;
  };
  ActiveSetChange last_change() const;
  std::string note() const;
  void commit();
  void reset();

  /// The state at the last evaluation, with the multipliers z.
  ContactState state() const;
  /// The state in the reference configuration before any evaluation (no multipliers, no forces;
  /// active where the first evaluation would make nodes active): the t = 0 frame of the output.
  ContactState reference_state() const;
  /// Adds what the interface adds to the structure's residual at the last evaluation's
  /// multipliers, B^T z (D^N^T z on the slave nodes, -M^T z on the master nodes; the force the
  /// contact exerts on a node is its negative), to `f` (3 per mesh node).
  void add_residual_forces(std::span<double> f) const;

 private:
  std::string name_;
  solver::ConstraintSolution solution_;
  ContactSurfaces surfaces_;
  ContactGeometryOptions options_;
  const mesh::Mesh& mesh_;
  double c_n_ = 1.0;
  std::vector<double> c_node_;     ///< c_n scaled per multiplier class (units of D z / gap)
  std::vector<double> tributary_;  ///< per slave node: int N_k dA (reference), for NTS tractions
  std::vector<double> full_D_;     ///< per slave node: int Ntilde_k dA (reference): D when covered
  /// The edge transformation of quadratic slave faces for the nodal traction (dual's, whatever
  /// the multipliers), and the areas int N_k dA turned into int Ntilde_k dA by it.
  std::vector<mortar::EdgeTransformation> area_edges_;
  std::vector<double> transformed_areas(std::vector<double> area) const;
  /// The state at geometry g, coordinates x (3 per mesh node), multipliers z and active set;
  /// `with_forces`: the forces of the last evaluation (else zero).
  ContactState state_of(const ContactGeometry& g, std::span<const double> x,
                        std::span<const Vec3> z, std::span<const char> active_set,
                        bool with_forces) const;
  /// Whether node j with D_jj = D counts as covered (contact_interface.cpp, covered_fraction).
  bool covered(Index j, double D) const;
  double initial_gap_ = 0.0;
  double max_penetration_ = 0.0, penetration_warning_ = 0.0;
  std::string master_names_;               ///< the master side sets, for messages
  std::vector<unsigned char> prescribed_;  ///< per slave node: prescribed components
  std::vector<Vec3> axes_;                 ///< per slave node: tangent frame reference axis
  std::vector<char> excluded_;             ///< per slave node: fully prescribed, never active
  // State.
  std::vector<Vec3> z_, z_committed_;
  std::vector<char> active_, previous_active_, committed_active_;
  bool evaluated_ = false, committed_evaluated_ = false;
  bool changed_ = false;
  int n_added_ = 0, n_removed_ = 0, n_ignored_ = 0;
  ContactGeometry geometry_;
  ContactWorkspace workspace_;  ///< evaluate_contact's buffers, kept across Newton iterations
  std::vector<double> last_x_;  ///< coordinates of the last evaluation

  /// Condensation of point_line_surface (dual): built by evaluate() for that formulation.
  MultiplierCondensation condensed_;
  void recover_general(std::span<const double> y);

  /// Multiplier classes, feature segments and the modification masks of the formulation.
  void setup_formulation(const mesh::Mesh& mesh, const ContactSpec& spec);
  /// Slot order (normal, t1, t2) of slave node j's three rows.
  std::array<int, 3> slots(Index j) const;

  // ---- Restart (issue 13, docs/reliability.md) -------------------------------------------------
  // Kept apart from the rest of the class on purpose (merges). Everything evaluate() carries from
  // one step into the next, so that a run restarted from a committed step continues exactly as
  // the uninterrupted run: the committed multipliers, active set and evaluated flag, and the
  // tangent frames' reference axes (evaluate() may turn them for line and point nodes; they are
  // not part of commit()/reset()).
 public:
  struct Snapshot {
    std::vector<Vec3> z;       ///< committed multipliers, per slave node
    std::vector<char> active;  ///< committed active set, per slave node
    bool evaluated = false;    ///< whether the committed state had been evaluated
    std::vector<Vec3> axes;    ///< tangent frame reference axes, per slave node
  };
  /// The committed state (call after commit()).
  Snapshot snapshot() const;
  /// Makes `s` both the current and the committed state. Throws mortise::Error if its sizes do
  /// not match n_slave().
  void restore(const Snapshot& s);
};

}  // namespace mortise::contact
