#pragma once
// One evaluation of a contact interface at the current configuration (ContactGeometry, see
// contact_geometry.h): segment-based integration of the surface rows (mortar/pair_integrals.h,
// face_matrices.h) face by face, in threads and, with several processes, over a share of the
// faces; the line and point rows (feature_coupling.h) added after. In phases: the slave nodal
// normals and tangent frames, the faces to linearise, the search and integration points, the
// face loop (values, or values with derivatives by one of two paths: fixed-size derivatives for
// linear pairs, contracted with the multipliers; dynamic ones otherwise), the merge in face
// order (and the exchange between processes), the assembly into D, M, the gaps and their rows.
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mortise/contact/contact_geometry.h"

namespace mortise::contact {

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
    struct SlipEntry {
      Index row;  ///< local slave node
      Index dof;
      int component;
      double value;
    };
    std::vector<Triplet> td, tm, K_c;
    std::vector<GapShare> gap;  ///< the faces' shares of the weighted gaps
    std::vector<GapEntry> dgap;
    std::vector<SlipEntry> dslip;  ///< friction: the slip rows' geometric part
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

/// The mortar matrices of the reference configuration of the weighted slip (friction: the last
/// converged one), D^N (untransformed_D) and M.
struct SlipReference {
  RowMatrix DN, M;
};

struct ContactGeometryOptions {
  mortar::InterfacePointsOptions points;  ///< search (radius as `search.gap`), segment rule
  double sliver_fraction = 1e-6;
  /// Friction: the weighted slip against this reference is evaluated (ContactGeometry::slip;
  /// formulation mortar only). The linear faces' derivatives are then not contracted with z.
  const SlipReference* slip_reference = nullptr;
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
