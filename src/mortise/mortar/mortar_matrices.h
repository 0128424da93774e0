#pragma once
// Mortar matrices D, M of one interface, the tying projection P = D^-1 M (dual) and the weighted
// gap (docs/theory.md §3, §5), assembled face by face from the pair integrals
// (pair_integrals.h, face_matrices.h):
//   D_jk = sum_p w_p Phi_j(xi_s) Ntilde_k(xi_s)    (n_slave x n_slave)
//   M_jl = sum_p w_p Phi_j(xi_s) N_l(xi_m)         (n_slave x n_master)
// scalar entries shared by the 3 displacement components, over interface-local node numbering
// (slave_nodes / master_nodes map to global ids). Ntilde is the slave displacement basis
// (transformed for dual tri6/quad8: the constraint is on the transformed dofs, d = T^T dtilde).
// Dual multipliers are the consistent ones (built on each face's covered part from the same
// points), so D is diagonal on the kept nodes whatever the coverage or curvature, with
// D_jj = int_covered Ntilde_j; sum_k D_jk = sum_l M_jl holds to round-off, so P reproduces
// constants exactly. Columns of removed slave nodes (crosspoint/crossline modification) are kept
// in D: they couple like master nodes.
#include <Eigen/SparseCore>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mortise/base/types.h"
#include "mortise/mortar/boundary_modification.h"
#include "mortise/mortar/face.h"
#include "mortise/mortar/face_matrices.h"
#include "mortise/mortar/interface_points.h"
#include "mortise/mortar/multiplier_basis.h"

namespace mortise::mortar {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, Index>;

/// One process's share of assemble_mortar_matrices' face loop: the D and M entries of its slave
/// faces and, per face of its range in order, what the face loop decides for it.
struct MortarFaceLoopOutput {
  using Triplet = Eigen::Triplet<double, Index>;
  std::vector<Triplet> td, tm;
  struct Face {
    FaceModification modification = FaceModification::unchanged;
    FaceStatus coverage = FaceStatus::uncovered;
    int n = 0;  ///< the basis coefficients A are n x n
    double A[fem::max_face_nodes * fem::max_face_nodes] = {};  ///< column-major, n x n
  };
  std::vector<Face> faces;
  /// Appends `o` (the faces that follow this output's).
  void append(const MortarFaceLoopOutput& o) {
    td.insert(td.end(), o.td.begin(), o.td.end());
    tm.insert(tm.end(), o.tm.begin(), o.tm.end());
    faces.insert(faces.end(), o.faces.begin(), o.faces.end());
  }
};

/// How several processes assemble one interface's matrices together: each integrates a
/// contiguous range of the slave faces, and `exchange` replaces each process's face-loop output
/// by every process's in rank order (the ranges are consecutive: the faces then come in face
/// order, and D and M are the one process's bit for bit).
struct MortarShare {
  FaceRange faces;  ///< this process's slave faces (all by default)
  /// Collective; see contact::FaceShare: returns the lowest-ranked process's failure if any
  /// process has one, else replaces `output` by the concatenation of every process's.
  std::function<std::optional<std::string>(const std::optional<std::string>& failure,
                                           MortarFaceLoopOutput& output)>
      exchange;
};

struct MortarMatricesOptions {
  MultiplierKind kind = MultiplierKind::dual;
  BoundaryDistribution distribution = BoundaryDistribution::uniform;
  double sliver_fraction = 1e-6;  ///< see face_matrices.h
  /// Several processes: this process's share (`pairs` need only be those of its faces).
  MortarShare share = {};
};

struct MortarMatrices {
  std::vector<Index> slave_nodes;    ///< local slave index -> global node id (sorted)
  std::vector<Index> master_nodes;   ///< local master index -> global node id (sorted)
  std::vector<char> has_multiplier;  ///< per local slave node: 0 for removed nodes (no row)
  SparseMatrix d;                    ///< n_slave x n_slave
  SparseMatrix m;                    ///< n_slave x n_master
  MultiplierKind kind = MultiplierKind::dual;
  std::vector<MultiplierBasis<double>> bases;  ///< per slave face, after the modification
  std::vector<FaceModification> face_status;   ///< per slave face
  std::vector<FaceStatus> coverage;            ///< per slave face
  std::vector<double> full_integrals;          ///< per local slave node: int Ntilde_j over all
                                               ///< its slave faces (covered or not)

  Index n_slave() const { return static_cast<Index>(slave_nodes.size()); }
  Index n_master() const { return static_cast<Index>(master_nodes.size()); }
  /// Local index of a global node, -1 if it is not a slave / master node of the interface.
  Index slave_local(Index global) const;
  Index master_local(Index global) const;
  /// Indices of the slave faces whose nodes were all removed (no multiplier contribution).
  std::vector<Index> faces_without_multiplier() const;
};

/// Assembles D and M. removed_nodes: global ids that carry no multiplier (any order; e.g.
/// find_removed_nodes(...).nodes). Throws mortise::Error for unknown face types, face indices out
/// of range, or points far outside their face's parameter domain (more than 0.05: an internal
/// error; points slightly outside curved faces are expected, segment_integration.h).
MortarMatrices assemble_mortar_matrices(std::span<const FaceNodes> slave_faces,
                                        std::span<const FaceNodes> master_faces,
                                        std::span<const double> coordinates,
                                        std::span<const PairPoints> pairs,
                                        std::span<const Index> removed_nodes,
                                        const MortarMatricesOptions& options = {});

/// P = D^-1 [M, -D_removed] for dual multipliers: n_slave x (n_master + n_slave). Row j (a slave
/// node with multiplier) gives d_j = sum_l P_jl d_master_l + sum_b P_j,(n_master + b) d_slave_b,
/// the removed slave nodes b acting like master nodes; removed rows are empty. Throws
/// mortise::Error if the matrices are not dual or a kept slave node has D_jj <= 0 (not covered).
SparseMatrix dual_projection(const MortarMatrices& mm);

/// Global slave basis transformation T (n_slave x n_slave, Ntilde_i = sum_k T_ik N_k, d = T^T
/// dtilde): identity except on dual tri6/quad8 faces.
SparseMatrix slave_transformation(const MortarMatrices& mm, std::span<const FaceNodes> slave_faces);

/// One transformed edge node of the slave surface (dual tri6 / quad8): Ntilde_mid =
/// (1 - 2 alpha) N_mid, Ntilde_v += alpha N_mid for its end vertices v, all local slave indices.
/// Its inverse is closed-form: N_mid = Ntilde_mid / (1 - 2 alpha), N_v = Ntilde_v - alpha /
/// (1 - 2 alpha) Ntilde_mid.
struct EdgeTransformation {
  Index mid = 0;
  Index vertex[2] = {0, 0};
  double alpha = 0.0;
};

/// The transformed edge nodes (empty unless dual tri6/quad8 faces). Throws mortise::Error if
/// faces sharing an edge node disagree on alpha (e.g. a surface mixing tri6 and quad9 faces).
std::vector<EdgeTransformation> edge_transformations(const MortarMatrices& mm,
                                                     std::span<const FaceNodes> slave_faces);

/// Weighted gap g_j = sum_p w_p Phi_j(xi_s) g_p per local slave node (0 for removed nodes).
/// gap_per_point: one value per point, the pairs' points concatenated in order.
std::vector<double> weighted_gap(const MortarMatrices& mm, std::span<const FaceNodes> slave_faces,
                                 std::span<const PairPoints> pairs,
                                 std::span<const double> gap_per_point);

}  // namespace mortise::mortar
