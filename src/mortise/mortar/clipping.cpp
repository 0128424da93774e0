// GCC 12 reports false "maybe-uninitialized" warnings inside Eigen for the AD scalar's
// fixed-capacity derivative vectors (it cannot bound their runtime size).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "mortise/mortar/clipping.h"

#include <cmath>
#include <utility>

namespace mortise::mortar {

template <typename T>
T signed_area(const Polygon2<T>& p) {
  T twice(0.0);
  for (int i = 0; i < p.n; ++i) {
    const int j = (i + 1 == p.n) ? 0 : i + 1;
    twice = twice + (p.u[i] * p.v[j] - p.u[j] * p.v[i]);
  }
  return T(0.5) * twice;
}

template <typename T>
double signed_area_value(const Polygon2<T>& p) {
  // The value part of signed_area, operation for operation.
  double twice = 0.0;
  for (int i = 0; i < p.n; ++i) {
    const int j = (i + 1 == p.n) ? 0 : i + 1;
    twice = twice + (value_of(p.u[i]) * value_of(p.v[j]) - value_of(p.u[j]) * value_of(p.v[i]));
  }
  return 0.5 * twice;
}

template <typename T>
void make_counter_clockwise(Polygon2<T>& p) {
  if (signed_area_value(p) >= 0.0) return;
  for (int i = 0, j = p.n - 1; i < j; ++i, --j) {
    std::swap(p.u[i], p.u[j]);
    std::swap(p.v[i], p.v[j]);
  }
}

template <typename T>
double min_edge_length(const Polygon2<T>& p) {
  double m = INFINITY;
  for (int i = 0; i < p.n; ++i) {
    const int j = (i + 1 == p.n) ? 0 : i + 1;
    m = std::min(
        m, std::hypot(value_of(p.u[j]) - value_of(p.u[i]), value_of(p.v[j]) - value_of(p.v[i])));
  }
  return m;
}

namespace {

enum class Side : signed char { outside = -1, on = 0, inside = 1 };

/// Clips `in` against the line through (au, av) -> (bu, bv); the left side is inside.
template <typename T>
bool clip_against_line(const Polygon2<T>& in, const T& au, const T& av, const T& bu, const T& bv,
                       double tolerance, Polygon2<T>& out) {
  out.n = 0;
  // The signed distances in double (the values of the T expressions, operation for operation);
  // in T (with derivatives) only where an edge crosses the line.
  const double eu = value_of(bu) - value_of(au);
  const double ev = value_of(bv) - value_of(av);
  const double e_length = std::hypot(eu, ev);
  const auto distance_t = [&](int i) -> T {
    return (bu - au) * (in.v[i] - av) - (bv - av) * (in.u[i] - au);
  };
  std::array<double, max_polygon_vertices> d;
  std::array<Side, max_polygon_vertices> side;
  for (int i = 0; i < in.n; ++i) {
    d[i] = eu * (value_of(in.v[i]) - value_of(av)) - ev * (value_of(in.u[i]) - value_of(au));
    const double distance = d[i] / e_length;
    side[i] =
        distance > tolerance ? Side::inside : (distance < -tolerance ? Side::outside : Side::on);
  }
  for (int i = 0; i < in.n; ++i) {
    const int j = (i + 1 == in.n) ? 0 : i + 1;
    if (side[i] != Side::outside && !out.push(in.u[i], in.v[i])) return false;
    const bool crosses = (side[i] == Side::inside && side[j] == Side::outside) ||
                         (side[i] == Side::outside && side[j] == Side::inside);
    if (crosses) {
      const T di = distance_t(i);
      const T dj = distance_t(j);
      const T t = di / (di - dj);
      if (!out.push(in.u[i] + t * (in.u[j] - in.u[i]), in.v[i] + t * (in.v[j] - in.v[i])))
        return false;
    }
  }
  return true;
}

}  // namespace

template <typename T>
ClipStatus clip_polygons(const Polygon2<T>& clip, const Polygon2<T>& subject, double tolerance,
                         Polygon2<T>& out) {
  // Two buffers used in turn (no copies of whole polygons).
  Polygon2<T> buffers[2];
  Polygon2<T>* a = &buffers[0];
  Polygon2<T>* b = &buffers[1];
  for (int i = 0; i < subject.n; ++i) a->push(subject.u[i], subject.v[i]);
  for (int k = 0; k < clip.n && a->n > 0; ++k) {
    const int l = (k + 1 == clip.n) ? 0 : k + 1;
    if (!clip_against_line(*a, clip.u[k], clip.v[k], clip.u[l], clip.v[l], tolerance, *b))
      return ClipStatus::overflow;
    std::swap(a, b);
  }
  // Merge vertices closer than the tolerance (keep the first of a cluster).
  out.n = 0;
  const double tol2 = tolerance * tolerance;
  auto close = [&](const T& u0, const T& v0, const T& u1, const T& v1) {
    const double du = value_of(u1) - value_of(u0);
    const double dv = value_of(v1) - value_of(v0);
    return du * du + dv * dv <= tol2;
  };
  for (int i = 0; i < a->n; ++i) {
    if (out.n > 0 && close(out.u[out.n - 1], out.v[out.n - 1], a->u[i], a->v[i])) continue;
    out.push(a->u[i], a->v[i]);
  }
  while (out.n > 1 && close(out.u[out.n - 1], out.v[out.n - 1], out.u[0], out.v[0])) --out.n;
  return out.n >= 3 ? ClipStatus::ok : ClipStatus::empty;
}

#define MORTISE_INSTANTIATE_CLIPPING(T)                  \
  template T signed_area(const Polygon2<T>&);            \
  template double signed_area_value(const Polygon2<T>&); \
  template void make_counter_clockwise(Polygon2<T>&);    \
  template double min_edge_length(const Polygon2<T>&);   \
  template ClipStatus clip_polygons(const Polygon2<T>&, const Polygon2<T>&, double, Polygon2<T>&);

MORTISE_INSTANTIATE_CLIPPING(double)
MORTISE_INSTANTIATE_CLIPPING(AD)
MORTISE_INSTANTIATE_CLIPPING(AD24)

}  // namespace mortise::mortar
