#pragma once
// Triangulation of a clip polygon into integration cells (centroid fan) and the Gauss points of
// one cell triangle, in 2D plane coordinates. Templated on the scalar; header-only (small).
#include <span>

#include "mortise/fem/quadrature.h"
#include "mortise/mortar/clipping.h"

namespace mortise::mortar {

/// One integration triangle in plane coordinates, with its (positive) area.
template <typename T>
struct CellTriangle {
  T u[3];
  T v[3];
  T area;
};

/// Centroid fan of a convex counter-clockwise polygon: the polygon itself if it is a triangle,
/// else n triangles (centroid = vertex average, v_i, v_i+1). Triangles whose area is not
/// positive (double value) are skipped. `out` needs max_polygon_vertices entries.
/// Returns the number of triangles written.
template <typename T>
int triangulate(const Polygon2<T>& p, std::span<CellTriangle<T>> out) {
  auto area_of = [](const T& u0, const T& v0, const T& u1, const T& v1, const T& u2,
                    const T& v2) -> T {  // "-> T": an AD expression must not outlive its operands
    return T(0.5) * ((u1 - u0) * (v2 - v0) - (u2 - u0) * (v1 - v0));
  };
  if (p.n < 3) return 0;
  if (p.n == 3) {
    CellTriangle<T>& t = out[0];
    for (int k = 0; k < 3; ++k) {
      t.u[k] = p.u[k];
      t.v[k] = p.v[k];
    }
    t.area = area_of(p.u[0], p.v[0], p.u[1], p.v[1], p.u[2], p.v[2]);
    return value_of(t.area) > 0.0 ? 1 : 0;
  }
  T cu = p.u[0];
  T cv = p.v[0];
  for (int i = 1; i < p.n; ++i) {
    cu = cu + p.u[i];
    cv = cv + p.v[i];
  }
  const T inv_n(1.0 / p.n);
  cu = cu * inv_n;
  cv = cv * inv_n;
  int n_out = 0;
  for (int i = 0; i < p.n; ++i) {
    const int j = (i + 1 == p.n) ? 0 : i + 1;
    CellTriangle<T>& t = out[n_out];
    t.u[0] = cu;
    t.v[0] = cv;
    t.u[1] = p.u[i];
    t.v[1] = p.v[i];
    t.u[2] = p.u[j];
    t.v[2] = p.v[j];
    t.area = area_of(cu, cv, p.u[i], p.v[i], p.u[j], p.v[j]);
    if (value_of(t.area) > 0.0) ++n_out;
  }
  return n_out;
}

/// Plane coordinates of Gauss point q of `rule` (a triangle rule on the unit simplex) mapped to
/// triangle t, and its weight (rule weight * area / (1/2)).
template <typename T>
void triangle_gauss_point(const CellTriangle<T>& t, const fem::QuadratureRule& rule, int q, T* uv,
                          T& weight) {
  const double r = rule.points[2 * q];
  const double s = rule.points[2 * q + 1];
  const double l0 = 1.0 - r - s;
  uv[0] = l0 * t.u[0] + r * t.u[1] + s * t.u[2];
  uv[1] = l0 * t.v[0] + r * t.v[1] + s * t.v[2];
  weight = (2.0 * rule.weights[q]) * t.area;
}

}  // namespace mortise::mortar
