#pragma once
// The couplings of the non-smooth parts of a slave surface (Farah, Wall & Popp 2018;
// docs/contact.md "Point, line and surface multipliers"):
//
//  * point-to-segment, for vertex nodes (and every slave node of the node-to-segment
//    formulation): the closest point xi of x_j on the master surface,
//      D_jj = 1,  M_jl = N_l(xi),  g_j = n_j . (x_m(xi) - x_j),  n_j = -n_master(xi);
//    the multiplier is a force.
//  * line-to-segment, for the nodes of feature edges: each edge segment (2 or 3 nodes, 1D shape
//    functions N^e) is clipped against the master faces in their auxiliary planes (exact roots
//    of the linear / quadratic crossing functions; line integration cells), and
//      D_jk = int Phi_j N^e_k ds,  M_jl = int Phi_j N_l(xi(s)) ds,  g_j = int Phi_j g ds,
//    with xi(s) the closest master point of x_s(s), g = -n_master . (x_m - x_s) and Phi the 1D
//    dual (or standard) multiplier basis of the segment; the multiplier is a line load. Vertex
//    nodes at a segment's end carry no line multiplier: their 1D functions are given to the
//    segment's other nodes (the modification of boundary_modification.h, in 1D).
//    The nodal normal of an edge node is -normalise(sum int N_j n_master ds) over its segments
//    and the master faces they cross (smooth where the node's own closest master point is not
//    unique: an edge in the groove it presses into a deformable master); -n_master at its own
//    closest master point where no segment of it is covered.
//
// Everything is evaluated at the current configuration with its complete linearisation by AD
// (per slave node or segment and master face: the closest-point projections, the clip points,
// the arc length and the master normals), written into the ContactGeometry of the interface:
// D entries of these rows go to ContactGeometry::D_feature (columns in the untransformed basis
// N), M, gap, normal and frame, the derivative rows and K_c as for the surface part.
#include <span>
#include <utility>
#include <vector>

#include "mortise/contact/contact_geometry.h"

namespace mortise::contact {

/// The closest point of a slave node on the master surface.
struct MasterPoint {
  Index face = -1;  ///< index into the master face list; -1: none found
  double xi[2] = {0.0, 0.0};
  bool inside = false;  ///< xi lies in the face's reference domain (with tolerance)
  double distance = 0;  ///< |x - x_m|
};

/// Nearest master point of x over the candidate faces `candidates` (indices into
/// master_faces): the nearest projection inside a face; if none is inside, the nearest one
/// outside (inside = false).
MasterPoint nearest_master_point(std::span<const mortar::FaceNodes> master_faces,
                                 std::span<const Index> candidates,
                                 std::span<const double> coordinates, const Vec3& x);

/// Edge-to-edge contact of nearly parallel edges (a slave feature segment integrated along a
/// master ridge): the (slave face, master face) pairs, sorted, that the surface part must not
/// integrate. They are the slave faces beside such a segment and the master faces beside the
/// ridge that extend from it to the other side (the directions in which the two faces leave
/// their edges, perpendicular to them, point apart). Such faces overlap only where the slave
/// edge has passed the ridge: a strip as wide as the penetration, whose weighted gap is
/// quadratic in it and has a gradient that vanishes at touching. As a surface row it is a
/// second, degenerate copy of the line rows' constraint (the saddle-point system became singular
/// and the cube inverted in the parallel edge-to-edge example, docs/contact.md).
std::vector<std::pair<Index, Index>> across_ridge_pairs(const ContactSurfaces& surfaces,
                                                        std::span<const double> coordinates,
                                                        double radius);

struct FeatureCouplingOptions {
  double search_radius = 0.0;  ///< as the surface part's search gap
  int line_points = 6;         ///< Gauss points per line integration cell
  /// A segment covered over less than this fraction of its length contributes nothing.
  double sliver_fraction = 1e-6;
};

/// Adds the point-to-segment rows of the slave nodes flagged in `point_nodes` and the
/// line-to-segment rows of the segments in `surfaces.feature_edges` to `g`. Triplets of D_feature
/// and M (local numbering) are appended to `td`, `tm`; the caller builds the matrices.
/// `across`: across_ridge_pairs of this configuration (the slave faces' other feature segments
/// are not integrated against those master faces either).
void add_feature_couplings(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                           std::span<const Vec3> z, std::span<const char> linearize,
                           std::span<const Vec3> reference_axes,
                           const FeatureCouplingOptions& options,
                           std::span<const std::pair<Index, Index>> across, ContactGeometry& g,
                           std::vector<Triplet>& td, std::vector<Triplet>& tm);

}  // namespace mortise::contact
