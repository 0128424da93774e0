#pragma once
// Convex polygon clipping in 2D plane coordinates (Sutherland-Hodgman), in fixed-capacity stack
// buffers, templated on the scalar (double, AD; instantiated in clipping.cpp).
//
// Robustness: every in/out decision is made on double values with an absolute tolerance (callers
// pass a small multiple of the minimum edge length). A vertex within the tolerance of a clip line
// counts as ON it: it is kept, and no intersection point is created next to it, so coincident
// vertices and edges (conforming meshes) produce no slivers or duplicates. Finally vertices closer
// than the tolerance are merged. With T = AD the same decisions are replayed and the kept
// vertices / edge intersections are computed in T, so the derivatives are those of the smooth
// geometry for the fixed topology. Degeneracy is a status, never an exception.
#include <array>

#include "mortise/mortar/ad.h"

namespace mortise::mortar {

/// Capacity of a polygon buffer (clipping two sub-faces gives at most 8 vertices).
inline constexpr int max_polygon_vertices = 16;

/// A polygon in 2D plane coordinates: vertices u[i], v[i], i < n.
template <typename T>
struct Polygon2 {
  int n = 0;
  std::array<T, max_polygon_vertices> u;
  std::array<T, max_polygon_vertices> v;
  /// Appends a vertex; false (and unchanged) if full.
  bool push(const T& uu, const T& vv) {
    if (n == max_polygon_vertices) return false;
    u[n] = uu;
    v[n] = vv;
    ++n;
    return true;
  }
};

enum class ClipStatus : unsigned char {
  ok,        ///< out holds a polygon with >= 3 vertices (its area may still be tiny)
  empty,     ///< no overlap, or the overlap degenerated to a point or a segment
  overflow,  ///< more vertices than max_polygon_vertices (inputs not convex?)
};

/// Signed area (positive for counter-clockwise vertex order).
template <typename T>
T signed_area(const Polygon2<T>& p);

/// Reverses the vertex order if the signed area (double value) is negative.
/// The value of signed_area (the same bits), without derivatives.
template <typename T>
double signed_area_value(const Polygon2<T>& p);

template <typename T>
void make_counter_clockwise(Polygon2<T>& p);

/// Shortest edge length (double values).
template <typename T>
double min_edge_length(const Polygon2<T>& p);

/// Intersection of `subject` with the convex `clip` polygon; both counter-clockwise.
/// `tolerance` (absolute, plane units) decides on-line vertices and merges near-duplicates.
template <typename T>
ClipStatus clip_polygons(const Polygon2<T>& clip, const Polygon2<T>& subject, double tolerance,
                         Polygon2<T>& out);

}  // namespace mortise::mortar
