#pragma once
// The mortar quantities of one contact interface at the current configuration, for one Newton
// iteration (docs/theory.md §3, §4, §6):
//   D_jk = int Phi_j Ntilde_k,  M_jl = int Phi_j N_l,  g_j = int Phi_j g,  g = n_h . (x_m - x_s)
// over the slave surface, segment-based (mortar/pair_integrals.h, face_matrices.h), with the
// averaged nodal normals of the slave surface (masked on symmetry planes). For the slave nodes
// asked for, also the linearisation: the derivative rows of the weighted gaps (through the
// projections, clip vertices, cell Jacobians, consistent dual coefficients and the normals) and
// the contact stiffness K_c = d(D^N^T z - M^T z)/du at fixed multipliers z, all in global dofs.
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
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
};

/// The buffers of evaluate_contact that a caller keeps between evaluations (ContactInterface:
/// across Newton iterations), so that the large outputs (the K_c triplets, the integration
/// points) reuse their memory instead of being fresh pages every evaluation. Contents are
/// scratch: only their capacity carries over.
struct ContactWorkspace {
  /// One thread's share of the face loop, in face order.
  struct ThreadOutput {
    struct GapEntry {
      Index row;  ///< local slave node
      Index dof;
      double value;
    };
    struct GapShare {
      Index row;  ///< local slave node
      double value;
    };
    std::vector<Triplet> td, tm, K_c;
    std::vector<GapShare> gap;  ///< the faces' shares of the weighted gaps
    std::vector<GapEntry> dgap;
    Index linearized_faces = 0;
    Index projection_failures = 0;  ///< pairs of linearised faces
    void clear();
    /// Appends `o`'s entries after this output's (faces after this output's faces) and adds
    /// its counts.
    void append(const ThreadOutput& o);
  };
  std::vector<ThreadOutput> threads;
  mortar::InterfacePoints points;
  std::vector<char> linearized_face;  ///< per slave face
  std::vector<Triplet> tf;
};

/// How several processes evaluate one interface together (ContactInterface::share_evaluation):
/// each integrates a contiguous range of the slave faces (search against every master face: the
/// mesh is whole on every process), and `exchange` replaces each process's face-loop output by
/// every process's, in rank order, so that all processes merge the same outputs into the same
/// geometry (and decide the same active set). The ranges are consecutive in rank order, so the
/// merged outputs are those of one process's face loop, in face order: the geometry is the one
/// process's, bit for bit.
struct FaceShare {
  mortar::FaceRange faces;  ///< this process's slave faces
  /// Collective (every process calls it once per evaluation, with its own failure if its face
  /// loop failed). Returns the lowest-ranked process's failure if any process has one (`output`
  /// is then left alone); otherwise replaces `output` by every process's (the buffers
  /// concatenated, the counts summed) and sums `statistics` (the counts of this process's faces)
  /// over the processes.
  std::function<std::optional<std::string>(const std::optional<std::string>& failure,
                                           ContactWorkspace::ThreadOutput& output,
                                           mortar::InterfaceStatistics& statistics)>
      exchange;
};

struct ContactGeometryOptions {
  mortar::InterfacePointsOptions points;  ///< search (radius as `search.gap`), segment rule
  double sliver_fraction = 1e-6;
  /// Several processes: this process's share of the face loop (no exchange: one process).
  FaceShare share = {};
};

/// Evaluates the interface at `coordinates` (3 per mesh node, current configuration). `z`: the
/// multipliers per local slave node (for K_c), `linearize`: per local slave node, whether its
/// derivative rows are needed (faces touching such a node, or a node with z != 0, are
/// linearised). `reference_axes`: per slave node the fixed axis of its tangent frame.
ContactGeometry evaluate_contact(const ContactSurfaces& surfaces,
                                 std::span<const double> coordinates, std::span<const Vec3> z,
                                 std::span<const char> linearize,
                                 std::span<const Vec3> reference_axes,
                                 const ContactGeometryOptions& options);

/// The same into `g` (overwritten; its K_c and gap rows keep their memory) with the caller's
/// `workspace`: the result is identical to the version above.
void evaluate_contact(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                      std::span<const Vec3> z, std::span<const char> linearize,
                      std::span<const Vec3> reference_axes, const ContactGeometryOptions& options,
                      ContactWorkspace& workspace, ContactGeometry& g);

}  // namespace mortise::contact
