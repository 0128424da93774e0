#pragma once
// Edge-to-edge contact and the vertices at the ends of edges integrated along a master ridge
// (part of the feature couplings, feature_coupling.h; internal to contact/).
#include <map>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "mortise/contact/feature_coupling.h"
#include "mortise/contact/feature_support.h"
#include "mortise/mortar/nodal_normals.h"

namespace mortise::contact::feature {

/// Edge-to-edge contact of slave feature segments with master feature edges (the master's ridge
/// lines), for segments that see no master face (a slave edge over a convex master ridge
/// projects outside both faces next to it):
///  * nearly parallel edges (angle below 17.5 degrees): line integration along the part of the
///    slave segment whose closest master-edge point lies on the edge, with the gap along the
///    master's averaged normal field on the edge (the ridge's bisector), into the line rows;
///  * crossing edges: the closest points of the two lines inside both; the constraint
///    g = n_c . (x_s - x_m) along the common normal n_c = t_s x t_m (pointing out of the master)
///    goes to the slave node nearest to the crossing (D_jk = N_k(eta), M_jl = N_l(theta)), one
///    crossing per node, only at nodes without other point or line rows.
struct Crossing {
  Index segment = -1, edge = -1;
  double distance = INFINITY;
};

class RidgeNormals;

/// Candidate (slave segment, master edge) pairs by boxes (CSR over slave segments).
Candidates edge_candidates(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                           double radius);

/// Crossings of slave segments with master edges (angle above 17.5 degrees, closest points
/// inside both, within the search radius), per slave node: the nearest crossing whose nearest
/// segment node it is. Nodes with point rows (`has_row`) and surface nodes take none.
std::vector<Crossing> find_crossings(const ContactSurfaces& surfaces,
                                     std::span<const double> coordinates,
                                     const Candidates& candidates, std::span<const char> has_row,
                                     double radius);

/// The (slave segment, master edge) pairs that are nearly parallel (angle below 17.5 degrees)
/// with an overlap (the slave segment's closest-point parameters on the edge reach into [-1, 1])
/// and within the search radius. Such segments are integrated along that edge instead of
/// against the master faces (edge-to-edge contact over a ridge).
std::vector<std::pair<Index, Index>> parallel_pairs(const ContactSurfaces& surfaces,
                                                    std::span<const double> coordinates,
                                                    const Candidates& candidates, double radius);

/// Point-to-edge, for a vertex node at the end of a slave segment that is integrated along a
/// master ridge (parallel_pairs): if its closest point on one of those ridges (`edges`) lies on
/// it, the vertex is measured against the ridge as the segment's line rows are,
///   D_jj = 1,  M_jl = N_l(theta),  g_j = n(theta) . (x_j - x_m(theta)),
/// with n the master's averaged normal field on the edge (the ridge's bisector) and the node's
/// normal -n. Measured against the faces beside the ridge instead (point-to-segment), a vertex
/// that has passed the ridge by delta had a gap of about delta / 2 along a tilted normal, and
/// none at all while it was over a convex ridge outside both faces. Returns false (the vertex
/// keeps its point-to-segment row) when no ridge holds it.
bool add_point_to_edge(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                       Index j, std::span<const std::pair<Index, Index>> edges, const Vec3& z_j,
                       bool linearize_j, const Vec3& reference_axis, RidgeNormals& ridges,
                       ContactGeometry& g, std::vector<Triplet>& td, std::vector<Triplet>& tm);

/// The edge-to-edge rows: the nearly parallel segments (`parallel`) integrated along their
/// master ridges (line rows), and the crossings (`crossing`, per slave node) as point rows.
void add_edge_couplings(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                        std::span<const Vec3> z, std::span<const char> linearize,
                        std::span<const Vec3> reference_axes, const FeatureCouplingOptions& options,
                        const mortar::NodalNormals& master_normals, RidgeNormals& ridges,
                        std::span<const char> parallel, const Candidates& candidates,
                        std::span<const Crossing> crossing, ContactGeometry& g,
                        std::vector<Triplet>& td, std::vector<Triplet>& tm);

/// The normal field on a master segment for the couplings along it (nearly parallel slave
/// segments, vertices over it), from the master *body* (ContactSurfaces::master_ridge_faces:
/// the body's two faces at the segment and those at the segments continuing its line), so that
/// it does not depend on which of those faces the master side holds:
///  * edge to edge (two ridges): the averaged normals of all those faces, the ridge's bisector;
///  * face to face along the rim (a slave face beside the slave segment and a body face F at the
///    master segment are opposed, within 17.5 degrees, and extend from their edges to the same
///    side: a block on a block with coincident edges): the averaged normals of F and of the
///    faces continuing it along the line (those of the list within 17.5 degrees of F).
/// The master faces' averaged normals for a segment without ridge faces. Each field is computed
/// once per evaluation, with derivatives.
class RidgeNormals {
 public:
  RidgeNormals(const ContactSurfaces& surfaces, std::span<const double> coordinates,
               const mortar::NodalNormals& master_normals)
      : surfaces_(surfaces), coordinates_(coordinates), master_normals_(master_normals) {}

  /// The field for slave segment `slave_segment` along master segment `segment`.
  const mortar::NodalNormals& of(Index segment, Index slave_segment);

 private:
  static constexpr double parallel_cosine = 0.9537169507482269;  // cos(17.5 degrees)

  /// The index (in the segment's ridge faces) of the body face at the master segment that a
  /// slave face beside the slave segment lies on face to face; -1 if none.
  Index opposed_face(Index segment, Index slave_segment) const;

  const ContactSurfaces& surfaces_;
  std::span<const double> coordinates_;
  const mortar::NodalNormals& master_normals_;
  std::map<std::pair<Index, Index>, std::unique_ptr<mortar::NodalNormals>> cache_;
};

}  // namespace mortise::contact::feature
