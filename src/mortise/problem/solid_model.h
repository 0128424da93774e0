#pragma once
// SolidModel: the quasi-static finite-strain problem of several elastic bodies on one mesh, as a
// solver::NonlinearProblem. Internal forces from the volume blocks, external forces from surface
// and body loads, prescribed displacements from Dirichlet conditions.
//
// Built once per mesh structure: the sparsity pattern, the scatter maps and the cell colouring
// (for a deterministic, threaded element loop) are computed in the constructor; assemble() then
// runs without allocation.
#include <array>
#include <memory>
#include <vector>

#include "mortise/fem/quadrature.h"
#include "mortise/fem/sparsity.h"
#include "mortise/input/problem_config.h"
#include "mortise/mechanics/material.h"
#include "mortise/mesh/mesh.h"
#include "mortise/solver/nonlinear_problem.h"

namespace mortise::problem {

/// A volume block with its material (a body is one or more of these).
struct SolidBlock {
  Index block = 0;  ///< into mesh.blocks
  mechanics::Material material;
  int body = 0;  ///< index of the body it belongs to (for outputs and checks)
};

/// Faces of one type carrying a surface load.
struct FaceGroup {
  fem::CellType face_type = fem::CellType::quad4;
  std::vector<Index> connectivity;  ///< n_faces * n_nodes(face_type), facet ordering
};

struct SurfaceLoad {
  enum class Kind { pressure, traction } kind = Kind::pressure;
  std::vector<FaceGroup> groups;
  bool follower = false;                        ///< pressure only
  std::array<input::PrescribedValue, 3> value;  ///< pressure: value[0]; traction: the vector
  std::string label;                            ///< for messages
};

struct BodyLoad {
  int body = 0;
  std::array<input::PrescribedValue, 3> value;
};

/// Dirichlet condition on nodes: u_c = value for every constrained component c.
struct DisplacementCondition {
  std::vector<Index> nodes;
  std::array<bool, 3> components = {false, false, false};
  input::PrescribedValue value;
};

struct SolidModelDescription {
  std::vector<SolidBlock> blocks;
  std::vector<SurfaceLoad> surface_loads;
  std::vector<BodyLoad> body_loads;
  std::vector<DisplacementCondition> conditions;  ///< later ones override earlier ones
  double end_time = 1.0;                          ///< for the load factor t / end_time
};

class SolidModel final : public solver::NonlinearProblem {
 public:
  SolidModel(const mesh::Mesh& mesh, SolidModelDescription description);
  ~SolidModel() override;

  Index n_dofs() const override { return 3 * mesh_.n_nodes(); }
  /// The tangent's sparsity pattern (values zero); assemble() gives K this structure. Built on
  /// first use; after distribute() it holds the couplings of this process's cells only. Not
  /// kept once an assembled K has the structure: the reference is valid until the next
  /// assemble(), and a later call builds the pattern again.
  const fem::SparseMatrix& pattern();
  bool tangent_is_symmetric() const override { return symmetric_; }
  void assemble(double t, const fem::Vector& u, fem::Vector& R, fem::SparseMatrix* K) override;
  void prescribed(double t, solver::PrescribedDofs& out) const override;
  double coordinate_scale() const override { return coordinate_scale_; }

  const mesh::Mesh& mesh() const { return mesh_; }
  const SolidModelDescription& description() const { return description_; }

  /// Cauchy stress at every quadrature point of solid block b: sigma (6 per point, Voigt) and the
  /// reference positions of the points (3 per point).
  void quadrature_stresses(std::size_t b, const fem::Vector& u, std::vector<double>& sigma,
                           std::vector<double>& points) const;
  /// Cauchy stress, strain (mechanics::PointOutputs) and reference positions at the points of
  /// `rule` in every cell of solid block b, cell-major; null outputs are skipped. Threaded.
  /// Distributed: each process computes the cells whose first node it owns and the values are
  /// summed over the processes (collective; every process gets all of them).
  void point_values(std::size_t b, const fem::Vector& u, const fem::QuadratureRule& rule,
                    std::vector<double>* sigma, std::vector<double>* strain,
                    std::vector<double>* points = nullptr) const;
  /// The external forces f_ext(u, t) of the surface and body loads (3 per node; follower
  /// pressures on the configuration u). Collective when distributed, like assemble().
  fem::Vector external_forces(double t, const fem::Vector& u);
  /// Reaction forces of the structure alone: R = f_int - f_ext at the prescribed dofs, 0
  /// elsewhere (without the forces of interfaces: problem/step_results.h adds them).
  fem::Vector reactions(double t, const fem::Vector& u);
  /// The same from an already assembled residual R(u, t).
  fem::Vector reactions_from_residual(double t, const fem::Vector& R) const;
  /// Nodes attached to no cell of any body (they are held fixed).
  const std::vector<Index>& orphan_nodes() const { return orphan_nodes_; }

  /// Distributed assembly on several processes (the mesh replicated on each): this process owns
  /// the nodes with owned[node] != 0 and computes only the cells touching a node with
  /// complete[node] != 0 (its own nodes and any others whose rows it needs: a layer of ghost
  /// cells), so that the tangent's rows of those nodes are complete and the others are not;
  /// the residual is summed over the processes (each row from its owner), complete on every
  /// one. An element failure on any process fails the assembly on all, with the same message.
  /// Collective: every process calls assemble() alike. Loads on faces are computed on the faces
  /// touching a complete node, body forces whole. The tangent's pattern then holds only the
  /// couplings of the computed cells (its memory shrinks with the number of processes).
  /// `complete` must contain `owned`.
  void distribute(std::vector<char> owned, const std::vector<char>& complete);
  bool distributed() const { return !owned_.empty(); }

 private:
  struct Workspace;
  const mesh::Mesh& mesh_;
  SolidModelDescription description_;
  /// The tangent's structure: built with the scatter maps, released once a K has it (the
  /// caller keeps K), built again if asked for.
  fem::SparseMatrix pattern_;
  Index pattern_rows_ = 0, pattern_nonzeros_ = 0;
  bool structure_built_ = false;  ///< the scatter maps (and pattern_ with them)
  bool symmetric_ = true;
  std::vector<fem::ScatterMap> block_scatter_;                  ///< per solid block
  std::vector<std::vector<std::vector<Index>>> block_colours_;  ///< per solid block
  std::vector<const fem::QuadratureRule*> block_rules_;
  /// per surface load, per face group: scatter map (follower pressure only) and colours
  std::vector<std::vector<fem::ScatterMap>> load_scatter_;
  std::vector<std::vector<std::vector<std::vector<Index>>>> load_colours_;
  std::vector<Index> orphan_nodes_;
  double coordinate_scale_ = 0;  ///< the largest |X| of the mesh's nodes
  std::vector<char> owned_;      ///< per node, distributed assembly only
  std::unique_ptr<Workspace> workspace_;

  /// The pattern and scatter maps of the cells and load faces in the colours.
  void build_structure();

  /// assemble(), or with `internal` false only the loads' part (-f_ext and its tangent).
  void assemble_parts(double t, const fem::Vector& u, fem::Vector& R, fem::SparseMatrix* K,
                      bool internal);
  void assemble_here(double t, const fem::Vector& u, fem::Vector& R, fem::SparseMatrix* K,
                     bool internal);
};

}  // namespace mortise::problem
