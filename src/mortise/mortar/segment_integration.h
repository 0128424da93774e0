#pragma once
// Segment-based mortar integration of one slave/master face pair (Puso & Laursen 2004; Popp et
// al. 2010; quadratic faces: Puso, Laursen & Solberg 2008). docs/theory.md §4.
//
// Pipeline, per pair of linear integration sub-faces (split_face):
//  1. auxiliary plane through the slave sub-face centre x0 (vertex average) with normal n0 = the
//     unit normal of the slave SUB-FACE at its centre (tri3: plane normal; quad4: cross product
//     of the diagonals). Chosen over the parent normal because it is the plane the sub-face
//     polygon best lies in, and its derivatives are cheap;
//  2. both sub-faces projected onto it along n0, clipped (clipping.h; slave = clip polygon);
//     overlaps below area_tolerance * slave sub-face area give no cell;
//  3. centroid-fan triangulation, Gauss points of a triangle rule of `degree` on every triangle,
//     each point p mapped to the slave and master PARENT faces by x(xi) = p + alpha n0
//     (project_along); weight = rule weight * triangle area on the plane / |n_s . n0|, n_s the
//     slave face's unit normal at the point: the weight measures the SLAVE SURFACE area (the
//     factor is 1 on flat faces and makes curved quadratic faces integrate with their own area).
//     Near the edges of curved faces the parameters may lie slightly outside the reference
//     element (the flat sub-faces approximate the curved edges); shape functions are then
//     evaluated there (a consistent extrapolation whose error falls with the mesh size).
// Templated on the scalar: with T = AD (faces from seed_face) every output carries its
// derivatives with respect to all slave and master nodal coordinates. Instantiated for double
// and AD in segment_integration.cpp.
#include <array>
#include <span>

#include "mortise/mortar/face.h"
#include "mortise/mortar/projection.h"

namespace mortise::mortar {

struct SegmentOptions {
  int degree = 5;                 ///< triangle rule exactness (5 = 7 points per triangle)
  double merge_tolerance = 1e-9;  ///< clip on-line / merge distance, x min edge length
  double area_tolerance = 1e-12;  ///< minimum cell area, x slave sub-face area
  ProjectionOptions projection;
};

enum class SegmentStatus : unsigned char {
  ok,                 ///< at least one point written, all points projected
  no_overlap,         ///< no cell: the faces do not overlap on the auxiliary plane
  projection_failed,  ///< some points could not be projected and were dropped
  degenerate,         ///< a sub-face has no normal / no area on the plane; the pair was skipped
  buffer_too_small,   ///< `out` was full; the result is incomplete
};

/// One mortar integration point.
template <typename T>
struct MortarPoint {
  T xi_slave[2];   ///< slave PARENT face parameters
  T xi_master[2];  ///< master PARENT face parameters
  T weight;        ///< rule weight times the cell's slave-surface area (see above)
};

/// A linear integration sub-face (tri3 or quad4 geometry) of a face and the parent parameters of
/// its vertices (the sub-face map to parent parameters is the linear / bilinear interpolation of
/// those).
template <typename T>
struct SubFace {
  int n_vertices = 0;
  std::array<Vec3T<T>, 4> x;
  std::array<std::array<double, 2>, 4> xi_parent;
};

/// Splits a face into linear sub-faces: tri3/quad4 -> itself; tri6 -> 4 tri3 (corner and
/// mid-edge nodes); quad8 -> 4 quad4 (mid-edge nodes and the parent map at xi = 0);
/// quad9 -> 4 quad4 (with the centre node). Returns the count (1 or 4).
template <typename T>
int split_face(const Face<T>& face, std::array<SubFace<T>, 4>& out);

/// Upper bound on the points integrate_pair writes for faces of these types.
int max_points(const SegmentOptions& options, fem::CellType slave, fem::CellType master);
/// Upper bound over all face types.
int max_points(const SegmentOptions& options);

/// Integration points of the pair into `out` (which should hold max_points(options, ...));
/// returns the number written (0 when there is no overlap). `status`, if given, says why.
template <typename T>
int integrate_pair(const Face<T>& slave, const Face<T>& master, const SegmentOptions& options,
                   std::span<MortarPoint<T>> out, SegmentStatus* status = nullptr);

/// The same for a pair of linear faces (tri3, quad4) seeded with fixed-size derivatives
/// (seed_face_fixed: slave at 0, master at 3 n_s): the plane, clipping and cell triangles are
/// computed in AD24 as in integrate_pair, but each point's derivatives are written out by hand
/// (the point on the plane as the barycentric combination of its triangle's vertices, the
/// parameters by the implicit function theorem of the converged projections, the slave normal's
/// cosine for quad4 in closed form), with no derivative arithmetic per Newton step. Equal to
/// integrate_pair<AD24> to round-off, with the same statuses. Faces with an affine map (tri3,
/// quad4 parallelograms to round-off) are projected in closed form (J^-1 once per cell) instead
/// of by the Newton iteration. `known`: optionally the points
/// of the same pair from integrate_pair<double> (the value pass), whose parameters then replace
/// the projections' Newton iterations where they are converged for the point of the same index
/// (a point order that differs only costs the iterations).
int integrate_pair_linear(const Face<AD24>& slave, const Face<AD24>& master,
                          const SegmentOptions& options, std::span<MortarPoint<AD24>> out,
                          SegmentStatus* status = nullptr,
                          std::span<const MortarPoint<double>> known = {});

/// The number of integration cells integrate_pair would fill for this pair (clipped polygons
/// above the area tolerance), without computing points; `status` (optional) as integrate_pair's
/// except that projections are not attempted (ok when there is a cell).
int count_cells(const Face<double>& slave, const Face<double>& master,
                const SegmentOptions& options, SegmentStatus* status = nullptr);

/// Area of the overlap of the pair on the auxiliary planes (sum over sub-face pairs).
double overlap_area(const Face<double>& slave, const Face<double>& master,
                    const SegmentOptions& options = {});

}  // namespace mortise::mortar
