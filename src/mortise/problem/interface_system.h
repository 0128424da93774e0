#pragma once
// InterfaceSystem: the system Newton solves, the solid model with its interfaces.
//
// Unknowns x = [u_r; z_t; z_c]: u_r the displacements left after condensing the tied slave dofs
// of the tying interfaces solved by condensation (u = T u_r, solver/tie_condensation.h), z_t the
// multipliers of the tying interfaces solved as a saddle point, z_c those of the contact
// interfaces solved as a saddle point. Each interface chooses its `solution`; condensed and
// saddle-point interfaces can be mixed.
//
// Tying constraints are constant (built once). Contact interfaces are state-dependent: every
// assembly re-evaluates them on the current configuration, adds their stiffness K_c, and either
// condenses their multipliers with a row operator (dual) or appends their saddle-point blocks;
// the tangent's pattern then changes with the active set. update() recovers the condensed
// multipliers, state_converged() asks whether the active sets settled, commit/reset keep the
// step history for cutbacks.
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "mortise/contact/contact_interface.h"
#include "mortise/fem/pattern_sum.h"
#include "mortise/input/problem_config.h"
#include "mortise/problem/contact_preconditioner.h"
#include "mortise/problem/interface_specs.h"
#include "mortise/problem/solid_model.h"
#include "mortise/solver/constraint_solution.h"
#include "mortise/solver/nonlinear_problem.h"
#include "mortise/solver/tie_condensation.h"
#include "mortise/tying/tying_interface.h"

namespace mortise::problem {

/// What a tying interface looks like at a converged state.
struct InterfaceState {
  std::vector<double> jumps;        ///< u_s - P u per multiplier node (3 per node)
  std::vector<double> multipliers;  ///< z per multiplier node (3 per node)
  Vec3 slave_force = Vec3::Zero();  ///< total tying force on the slave side
  double max_jump = 0;              ///< max |jump| component
};

class InterfaceSystem final : public solver::NonlinearProblem {
 public:
  /// Builds every interface (throws mortise::Error / InputError naming the interface).
  InterfaceSystem(const input::ProblemConfig& config, const mesh::Mesh& mesh, SolidModel& model);

  Index n_dofs() const override { return n_reduced_ + n_saddle_ + n_contact_; }
  bool tangent_is_symmetric() const override;
  void assemble(double t, const fem::Vector& x, fem::Vector& R, fem::SparseMatrix* K) override;
  void prescribed(double t, solver::PrescribedDofs& out) const override;
  void update(const fem::Vector& dx, fem::Vector& x) override;
  bool state_converged() const override;
  std::string iteration_note() const override;
  /// Refuses a converged state in which bodies overlap: a contact slave node deeper than its
  /// interface's `max_penetration` behind the master side (ContactInterface::overlap).
  std::string accept_step(double t, const fem::Vector& x) override;
  double coordinate_scale() const override { return solid_.coordinate_scale(); }
  void commit_step() override;
  void reset_step() override;
  /// Condensed contact on a symmetric structure: the symmetric null-space preconditioner
  /// (contact_preconditioner.h) of the last assembly's system, or nullptr where it does not
  /// apply (saddle points, point_line_surface, quadratic edges, prescribed dofs at active
  /// nodes, an unsymmetric structure, or after two FGMRES failures in a row).
  const solver::Preconditioner* preconditioner(std::span<const char> is_prescribed,
                                               solver::LinearSolver& linear) override;
  void preconditioner_result(bool converged) override;

  fem::Vector initial_state() const { return fem::Vector::Zero(n_dofs()); }
  /// The rigid-body modes of the mesh in the solver's unknowns (zero on the multipliers), with
  /// block size 3 where the unknowns are whole nodal triples: the near-null space for AMG.
  solver::NearNullSpace near_null_space() const;
  /// Distributed assembly on several processes (SolidModel::distribute()): the process `rank`
  /// owns the nodes with node_owner[node] == rank, the rows of the solver's unknowns at them, and
  /// the multiplier rows of its slave nodes (saddle-point tying and contact). Besides its own
  /// nodes it completes the rows of
  ///  - the tied slave nodes whose displacement depends on one of its nodes, so that its rows of
  ///    T^T K T are complete;
  ///  - every contact slave node, whose rows the contact condensation moves into the rows of its
  ///    masters (dL K_r) and from which the multipliers are recovered: the contact evaluation
  ///    itself is replicated (every process evaluates whole interfaces, identically), so every
  ///    process's rows of the condensed system and of the saddle-point blocks are complete.
  /// Returns the owner of every unknown for the linear solver.
  solver::RowOwnership distribute(std::span<const int> node_owner, int rank);
  /// Several processes (any linear solver): the contact interfaces are evaluated together from
  /// now on, process `rank` of `count` integrating the `rank`-th of `count` consecutive ranges of
  /// each interface's slave faces (contact::FaceShare); the face-loop outputs are exchanged, so
  /// that every process holds the same, whole interface state (and active set) as one process
  /// would, bit for bit. Collective from then on: every assembly. The constructor calls it when
  /// solver::process_count() > 1 (and sets the ties up together the same way).
  void share_contact_evaluation(int rank, int count);
  /// Distributed: w = K v from this process's complete rows, summed over the processes.
  void multiply(const fem::SparseMatrix& K, const fem::Vector& v, fem::Vector& w) const override;
  /// Displacements of all mesh nodes (3 per node) from the solver's state.
  fem::Vector displacement(const fem::Vector& x) const;

  const std::vector<tying::TyingInterface>& tying_interfaces() const { return ties_; }
  const std::vector<std::unique_ptr<contact::ContactInterface>>& contact_interfaces() const {
    return contacts_;
  }
  /// Names of the interfaces in input order, and whether each is a contact interface.
  const std::vector<std::string>& interface_names() const { return names_; }
  /// The interfaces at the converged state x, with the structure's residual R(u, t) there:
  /// every tying interface's jumps, multipliers and force (condensed ties' multipliers from R
  /// with the contact forces added, saddle-point ones from x), and in `forces` (3 per mesh node)
  /// what all interfaces add to R, tying G^T z and contact B^T z at their multipliers: R + forces
  /// vanishes at the free dofs (to Newton's tolerance) and is the reaction at prescribed ones.
  std::vector<InterfaceState> evaluate(const fem::Vector& x, const fem::Vector& R,
                                       fem::Vector& forces) const;
  /// Tying multipliers as a nodal field (3 per mesh node, 0 off the multiplier nodes).
  std::vector<double> multiplier_field(const std::vector<InterfaceState>& states) const;

  /// Restart (problem/restart.h): the union of the contact tangent's patterns seen so far, which
  /// decides the linear solver's ordering; restoring it makes a restarted run factorise the same
  /// matrices as the uninterrupted run, to the bit. Empty without contact.
  using PatternSnapshot = fem::Pattern;
  const PatternSnapshot& contact_pattern() const { return contact_pattern_; }
  void restore_contact_pattern(const PatternSnapshot& pattern);

  /// Where assemble() spends its time, summed over every call so far (seconds).
  struct AssemblyPhases {
    double solid = 0;         ///< element residuals and tangents (SolidModel::assemble)
    double interfaces = 0;    ///< contact evaluation: normals, search, integration, linearisation
    double condensation = 0;  ///< tie condensation T^T K T and the contact condensation/saddle
                              ///< blocks, the system's assembly into one matrix
  };
  const AssemblyPhases& phases() const { return phases_; }

 private:
  SolidModel& solid_;
  const mesh::Mesh& mesh_;
  std::vector<std::string> names_;
  std::vector<tying::TyingInterface> ties_;
  std::vector<solver::ConstraintSolution> tie_solution_;
  std::vector<Index> saddle_offset_;  ///< per tying interface: first multiplier unknown, or -1
  std::vector<std::unique_ptr<contact::ContactInterface>> contacts_;
  std::vector<Index> contact_offset_;  ///< per contact interface: first unknown, or -1
  solver::TieCondensation condensation_;
  Index n_reduced_ = 0, n_saddle_ = 0, n_contact_ = 0;
  /// Distributed: per unknown of the system, whether this process owns (completes) its row.
  std::vector<char> owned_rows_;
  fem::SparseMatrix B_reduced_;   ///< saddle-point tying rows on the reduced unknowns
  fem::Pattern contact_pattern_;  ///< contact: union of the system patterns so far
  fem::SparseMatrix B_reduced_t_;
  // Work buffers.
  fem::Vector u_, R_full_, R_reduced_;
  fem::SparseMatrix K_full_, K_reduced_;
  fem::SparseMatrix pattern_;          ///< the saddle-point tying system's pattern (no contact)
  std::vector<int> reduced_in_total_;  ///< K_reduced_ entry -> entry of the system tangent
  // Contact: the last K_c and R^ = R_r (+ saddle terms), for the multiplier recovery (with
  // K^ = K_r + K_c, K_r the structure's last tangent), and the buffers of the system's terms.
  fem::SparseMatrix Kc_;
  fem::Vector R_hat_;
  ContactPreconditioner contact_preconditioner_;
  int preconditioner_failures_ = 0;  ///< FGMRES failures in a row
  bool preconditioner_refusal_reported_ = false;
  std::vector<Eigen::Triplet<double>> kc_, dl_, e_rows_, saddle_, extra_;
  std::vector<std::pair<Index, double>> e_rhs_;
  AssemblyPhases phases_;

  /// Distributed with condensed ties and a symmetric T^T K T (no saddle points, no contact:
  /// the unknowns are the reduced ones): this process computes only its columns of T^T K T,
  /// which the linear solver reads as its rows.
  bool own_columns() const {
    return !owned_rows_.empty() && !condensation_.empty() && tangent_is_symmetric();
  }
  bool tie_structure_ready_ = false;
  /// Without contact: the tie condensation's products of the structure's pattern and, with
  /// saddle points, the system's pattern (at the first assembly with a tangent).
  void prepare_tie_structure();
  /// assemble() without the bookkeeping of the condensation's time.
  void assemble_parts(double t, const fem::Vector& x, fem::Vector& R, fem::SparseMatrix* K);
  void assemble_with_contact(double t, const fem::Vector& x, fem::Vector& R, fem::SparseMatrix* K);
  /// The structure's last tangent on the reduced unknowns, K_r: T^T K T with condensed ties,
  /// else K itself (contact).
  const fem::SparseMatrix& structure_tangent() const {
    return condensation_.empty() ? K_full_ : K_reduced_;
  }
  /// The constructor's parts: tying interface i, contact interface i (checked against the ties
  /// and the earlier contact interfaces: `tie_of_node` per node its tie or -1), then the
  /// unknowns (the tie condensation, the saddle-point rows, the contact multipliers).
  void add_tie(const input::InterfaceConfig& ic, std::size_t i, const InterfaceContext& context);
  void add_contact(const input::InterfaceConfig& ic, std::size_t i, const InterfaceContext& context,
                   std::span<const int> tie_of_node);
  void number_unknowns(Index n_full);
  /// Reduced index of a global dof that contact uses (never a tied slave dof).
  Index contact_index(Index dof) const;
  /// y (reduced) -> per global dof (0 on tied slave dofs), for contact recovery.
  std::vector<double> to_full(const fem::Vector& y_reduced) const;
};

}  // namespace mortise::problem
