#pragma once
// The vocabulary of a contact interface's mortar quantities (docs/theory.md §3, §4, §6): the
// surfaces and their numbering (ContactSurfaces, fixed), and what one evaluation at the current
// configuration gives (ContactGeometry):
//   D_jk = int Phi_j Ntilde_k,  M_jl = int Phi_j N_l,  g_j = int Phi_j g,  g = n_h . (x_m - x_s)
// over the slave surface with the averaged nodal normals of the slave surface (masked on
// symmetry planes); for the slave nodes asked for, also the linearisation: the derivative rows
// of the weighted gaps and the contact stiffness K_c = d(D^N^T z - M^T z)/du at fixed
// multipliers z, all in global dofs. The evaluation itself is contact_evaluation.h; the line
// and point rows it adds are feature_coupling.h; what a node's multiplier must satisfy is
// contact_law.h.
#include <array>
#include <span>
#include <string>
#include <vector>

#include <Eigen/SparseCore>

#include "mortise/contact/contact_settings.h"
#include "mortise/contact/tangent_frame.h"
#include "mortise/mortar/face.h"
#include "mortise/mortar/face_matrices.h"
#include "mortise/mortar/interface_points.h"
#include "mortise/mortar/mortar_matrices.h"

namespace mortise::contact {

using Triplet = Eigen::Triplet<double, Index>;
using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, Index>;

/// A sparse row over global dofs, accumulated unsorted (compress() merges duplicates).
struct SparseRow {
  std::vector<Index> dof;
  std::vector<double> value;
  void add(Index d, double v) {
    dof.push_back(d);
    value.push_back(v);
  }
  void clear() {
    dof.clear();
    value.clear();
  }
  /// Sorts by dof and sums duplicates.
  void compress();
};

/// Multiplier class of a slave node (output `multiplier_class`).
enum class MultiplierClass : unsigned char { none = 0, surface = 1, line = 2, point = 3 };

/// One segment of a slave feature edge: local slave indices [end0, end1, mid].
struct LineSegment {
  int n_nodes = 2;
  std::array<Index, 3> nodes{-1, -1, -1};
};

/// What stays fixed: the surfaces and their numbering.
struct ContactSurfaces {
  std::vector<mortar::FaceNodes> slave_faces, master_faces;
  std::vector<Index> slave_nodes;   ///< global ids, sorted (local slave index = position)
  std::vector<Index> master_nodes;  ///< global ids, sorted
  /// Per slave node: bit c set = normal component c is zeroed (a symmetry plane normal to e_c).
  std::vector<unsigned char> normal_mask;
  /// Dual quadratic faces: the transformed edge nodes (local slave indices).
  std::vector<mortar::EdgeTransformation> edges;
  mortar::MultiplierKind kind = mortar::MultiplierKind::dual;
  double h = 0;  ///< mean slave edge length (reference configuration)
  Formulation formulation = Formulation::mortar;
  /// Per slave node: its MultiplierClass (surface everywhere for `mortar`, point everywhere for
  /// `node_to_segment`).
  std::vector<unsigned char> node_class;
  /// The feature-edge segments (point_line_surface).
  std::vector<LineSegment> segments;
  /// The master side's feature-edge segments (global node ids), for edge-to-edge contact.
  std::vector<LineSegment> master_segments;
  /// Per master segment (empty: the master faces' averaged normals are used): the boundary faces
  /// of the master body that define the ridge's normal field on it, those sharing the segment
  /// and those sharing the segments that continue its feature line at its end nodes (not at a
  /// vertex). They may lie outside the master side: a master side made of one face beside a
  /// ridge still gets the ridge's bisector (configure_formulation).
  std::vector<std::vector<mortar::FaceNodes>> master_ridge_faces;
  /// Per slave face: the nodes without a surface multiplier (line and point nodes).
  std::vector<mortar::NodeMask> face_removed;
  /// Per slave face (point_line_surface; empty otherwise): -1, or, for a face whose nodes are all
  /// line or point nodes, the local slave index of the surface node that carries its traction.
  /// Such a face is integrated with its unmodified basis and all its rows go to that node, so
  /// the node's multiplier function is 1 on the face and the surface multipliers still sum to 1
  /// everywhere (a constant traction stays exact).
  std::vector<Index> face_target;

  Index n_slave() const { return static_cast<Index>(slave_nodes.size()); }
  Index slave_local(Index global) const;
  Index master_local(Index global) const;
};

/// Builds the surfaces from face lists (global node ids); normal_mask all zero, edges from the
/// faces for dual multipliers, every node of class surface (formulation mortar). Throws
/// mortise::Error for unsupported face types.
ContactSurfaces make_contact_surfaces(std::vector<mortar::FaceNodes> slave_faces,
                                      std::vector<mortar::FaceNodes> master_faces,
                                      mortar::MultiplierKind kind,
                                      std::span<const double> coordinates);

/// Per local slave node: its tributary area int N_k dA over the slave faces at `coordinates` (3
/// per mesh node), each face with its own rule (mortar::face_rule).
std::vector<double> tributary_areas(const ContactSurfaces& surfaces,
                                    std::span<const double> coordinates);

/// One evaluation. Per local slave node j: D (dual: D_jj; standard: the row sum), weighted gap,
/// unit normal and tangent frame. D (standard multipliers: all entries) and M as local sparse
/// matrices. Derivative rows only for the slave nodes flagged in `linearize`.
struct ContactGeometry {
  std::vector<double> D, gap;
  std::vector<Vec3> normal;
  std::vector<Vec3> averaged_normal;  ///< the averaged slave normals (= normal at surface nodes)
  std::vector<TangentFrame> frame;
  RowMatrix D_matrix;  ///< n_slave x n_slave (Ntilde columns), local
  /// Line and point rows (point_line_surface, node_to_segment): n_slave x n_slave, columns in
  /// the untransformed slave basis N.
  RowMatrix D_feature;
  RowMatrix M;                  ///< n_slave x n_master, local
  std::vector<SparseRow> dgap;  ///< d gap_j / du (global dofs), flagged nodes
  /// dn_j/du and dt_j/du: for flagged nodes, per neighbour node m the 3x3 blocks (row =
  /// component of n, t1, t2; column = displacement component of m).
  struct FrameDerivative {
    Index node;  ///< global
    Mat3 dn, dt1, dt2;
  };
  std::vector<std::vector<FrameDerivative>> dframe;
  std::vector<Triplet> K_c;  ///< global dofs x global dofs, contracted with the given z
  /// The search and integration counts (the linearised faces: pairs with an integration cell;
  /// their projection failures counted by the face loop).
  mortar::InterfaceStatistics statistics;
  Index linearized_faces = 0;
  /// Friction (ContactGeometryOptions::slip_reference given; formulation mortar): per slave node
  /// the weighted slip increment since the reference configuration (the last converged one),
  /// objective (Gitterle et al. 2010):
  ///   w_j = sum_k (D^N_ref - D^N)_jk x_k - sum_l (M_ref - M)_jl x_l,
  /// D^N the D of the untransformed slave basis (untransformed_D), x the current positions; for
  /// the flagged nodes its derivative rows d w_j,c / du (c = x, y, z). Empty otherwise.
  std::vector<Vec3> slip;
  std::vector<std::array<SparseRow, 3>> dslip;
};

/// D^N = D T^-T in closed form per transformed edge (Ntilde = T N: quadratic dual faces): a D
/// entry of column i (Ntilde_i) is an entry of column i (N_i) scaled by 1 / (1 - 2 alpha) and,
/// where i is a transformed edge's mid node, -alpha / (1 - 2 alpha) times it in the columns of
/// the edge's two vertices. The identity on other faces.
class TransformedForces {
 public:
  explicit TransformedForces(const ContactSurfaces& s);
  /// Calls add(slave node, coefficient) for the D entry `value` of column i.
  template <class Add>
  void distribute(Index i, double value, Add&& add) const {
    add(i, value * scale_[i]);
    if (edge_of_[i] >= 0) {
      const mortar::EdgeTransformation& e = s_.edges[edge_of_[i]];
      const double c = -value * e.alpha / (1.0 - 2.0 * e.alpha);
      add(e.vertex[0], c);
      add(e.vertex[1], c);
    }
  }

 private:
  const ContactSurfaces& s_;
  std::vector<double> scale_;
  std::vector<int> edge_of_;
};

/// D^N of g's surface rows (n_slave x n_slave, local): sum_i D^N_ji x_i = int Phi_j x dA.
RowMatrix untransformed_D(const ContactSurfaces& s, const ContactGeometry& g);

}  // namespace mortise::contact
