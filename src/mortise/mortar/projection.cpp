// GCC 12 reports false "maybe-uninitialized" warnings inside Eigen for the AD scalar's
// fixed-capacity derivative vectors (it cannot bound their runtime size).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "mortise/mortar/projection.h"

#include <cmath>
#include <type_traits>

#include <Eigen/LU>

namespace mortise::mortar {

template <typename T>
AuxiliaryPlane<T> make_plane(const Vec3T<T>& centre, const Vec3T<T>& normal,
                             const Vec3T<T>& first_direction) {
  using std::sqrt;
  AuxiliaryPlane<T> plane;
  plane.centre = centre;
  const T n_length = sqrt(normal.dot(normal));
  plane.normal = normal / n_length;
  const Vec3T<T> t = first_direction - plane.normal * plane.normal.dot(first_direction);
  const T t_length = sqrt(t.dot(t));
  plane.t1 = t / t_length;
  plane.t2 = plane.normal.cross(plane.t1);
  return plane;
}

template <typename T>
void plane_coordinates(const AuxiliaryPlane<T>& plane, const Vec3T<T>& x, T* uv) {
  const Vec3T<T> d = x - plane.centre;
  uv[0] = d.dot(plane.t1);
  uv[1] = d.dot(plane.t2);
}

template <typename T>
Vec3T<T> plane_point(const AuxiliaryPlane<T>& plane, const T* uv) {
  return plane.centre + plane.t1 * uv[0] + plane.t2 * uv[1];
}

template <typename T>
ProjectionStatus project_along(const Face<T>& face, const Vec3T<T>& point,
                               const Vec3T<T>& direction, T* xi, T& alpha,
                               const ProjectionOptions& options) {
  // Newton on double values.
  Face<double> fd;
  if constexpr (std::is_same_v<T, double>) {
    fd = face;
  } else {
    fd = face_values(face);
  }
  const Vec3 p = vec_values(point);
  const Vec3 d = vec_values(direction);
  double s[2] = {value_of(xi[0]), value_of(xi[1])};
  double a = 0.0;
  Mat3 J;
  Vec3 x, a1, a2;
  bool converged = false;
  for (int it = 0; it < options.max_iterations; ++it) {
    face_point_tangents(fd, s, x, a1, a2);
    const Vec3 r = x - a * d - p;
    // Cramer's rule for [a1 a2 -d] delta = r.
    const Vec3 b = -d;
    const Vec3 a2b = a2.cross(b);
    const double det = a1.dot(a2b);
    if (!(std::abs(det) > 1e-300)) return ProjectionStatus::singular;
    const Vec3 delta(r.dot(a2b) / det, a1.dot(r.cross(b)) / det, a1.dot(a2.cross(r)) / det);
    s[0] -= delta[0];
    s[1] -= delta[1];
    a -= delta[2];
    if (!(std::abs(s[0]) < options.max_parameter && std::abs(s[1]) < options.max_parameter))
      return ProjectionStatus::not_converged;
    if (std::abs(delta[0]) + std::abs(delta[1]) < options.tolerance) {
      converged = true;
      break;
    }
  }
  if (!converged) return ProjectionStatus::not_converged;
  if constexpr (std::is_same_v<T, double>) {
    xi[0] = s[0];
    xi[1] = s[1];
    alpha = a;
  } else {
    // One Newton step in T at the converged point: value change ~ round-off, derivatives
    // -J^{-1} dr/d(coordinates) (implicit function theorem).
    face_point_tangents(fd, s, x, a1, a2);
    J.col(0) = a1;
    J.col(1) = a2;
    J.col(2) = -d;
    const Mat3 Jinv = J.inverse();
    // The residual in T at the converged (constant) parameters: double shape values times the
    // T coordinates (no derivative arithmetic on constants).
    double N[fem::max_face_nodes];
    fem::shape_values(fd.type, s, N);
    T r[3];
    for (int c = 0; c < 3; ++c) {
      T xc = face.x[0][c] * N[0];
      for (int i = 1; i < fd.n_nodes(); ++i) xc += face.x[i][c] * N[i];
      r[c] = xc - direction[c] * a - point[c];
    }
    const double start[3] = {s[0], s[1], a};
    T out[3];
    for (int i = 0; i < 3; ++i)
      out[i] = start[i] - (Jinv(i, 0) * r[0] + Jinv(i, 1) * r[1] + Jinv(i, 2) * r[2]);
    xi[0] = out[0];
    xi[1] = out[1];
    alpha = out[2];
  }
  return ProjectionStatus::converged;
}

namespace {

/// Position, tangents and second derivatives a_ab of a face at xi (double).
void face_geometry_2(const Face<double>& f, const double* xi, Vec3& x, Vec3& a1, Vec3& a2,
                     Vec3& a11, Vec3& a12, Vec3& a22) {
  std::array<double, 4 * fem::max_face_nodes> d2N{};
  face_point_tangents(f, xi, x, a1, a2);
  fem::shape_hessians(f.type, xi, d2N.data());
  a11.setZero();
  a12.setZero();
  a22.setZero();
  for (int i = 0; i < f.n_nodes(); ++i) {
    a11 += f.x[i] * d2N[4 * i + 0];
    a12 += f.x[i] * d2N[4 * i + 1];
    a22 += f.x[i] * d2N[4 * i + 3];
  }
}

}  // namespace

template <typename T>
ProjectionStatus closest_point(const Face<T>& face, const Vec3T<T>& point, T* xi,
                               const ProjectionOptions& options) {
  Face<double> fd;
  if constexpr (std::is_same_v<T, double>) {
    fd = face;
  } else {
    fd = face_values(face);
  }
  const Vec3 p = vec_values(point);
  double s[2] = {value_of(xi[0]), value_of(xi[1])};
  Vec3 x, a1, a2, a11, a12, a22;
  Mat2 J;
  bool converged = false;
  for (int it = 0; it < options.max_iterations; ++it) {
    face_geometry_2(fd, s, x, a1, a2, a11, a12, a22);
    const Vec3 r = x - p;
    const Vec2 F(r.dot(a1), r.dot(a2));
    J(0, 0) = a1.dot(a1) + r.dot(a11);
    J(0, 1) = a1.dot(a2) + r.dot(a12);
    J(1, 0) = J(0, 1);
    J(1, 1) = a2.dot(a2) + r.dot(a22);
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-300)) return ProjectionStatus::singular;
    const Vec2 delta = J.inverse() * F;
    s[0] -= delta[0];
    s[1] -= delta[1];
    if (!(std::abs(s[0]) < options.max_parameter && std::abs(s[1]) < options.max_parameter))
      return ProjectionStatus::not_converged;
    if (std::abs(delta[0]) + std::abs(delta[1]) < options.tolerance) {
      converged = true;
      break;
    }
  }
  if (!converged) return ProjectionStatus::not_converged;
  if constexpr (std::is_same_v<T, double>) {
    xi[0] = s[0];
    xi[1] = s[1];
  } else {
    face_geometry_2(fd, s, x, a1, a2, a11, a12, a22);
    const Vec3 r = x - p;
    J(0, 0) = a1.dot(a1) + r.dot(a11);
    J(0, 1) = a1.dot(a2) + r.dot(a12);
    J(1, 0) = J(0, 1);
    J(1, 1) = a2.dot(a2) + r.dot(a22);
    const Mat2 Jinv = J.inverse();
    const T st[2] = {constant_like(s[0], point[0], face.x[0][0]),
                     constant_like(s[1], point[0], face.x[0][0])};
    Vec3T<T> xt, a1t, a2t;
    face_point_tangents(face, st, xt, a1t, a2t);
    const Vec3T<T> rt = xt - point;
    const T F0 = rt.dot(a1t);
    const T F1 = rt.dot(a2t);
    xi[0] = st[0] - (T(Jinv(0, 0)) * F0 + T(Jinv(0, 1)) * F1);
    xi[1] = st[1] - (T(Jinv(1, 0)) * F0 + T(Jinv(1, 1)) * F1);
  }
  return ProjectionStatus::converged;
}

#define MORTISE_INSTANTIATE_PROJECTION(T)                                                       \
  template AuxiliaryPlane<T> make_plane(const Vec3T<T>&, const Vec3T<T>&, const Vec3T<T>&);     \
  template void plane_coordinates(const AuxiliaryPlane<T>&, const Vec3T<T>&, T*);               \
  template Vec3T<T> plane_point(const AuxiliaryPlane<T>&, const T*);                            \
  template ProjectionStatus project_along(const Face<T>&, const Vec3T<T>&, const Vec3T<T>&, T*, \
                                          T&, const ProjectionOptions&);                        \
  template ProjectionStatus closest_point(const Face<T>&, const Vec3T<T>&, T*,                  \
                                          const ProjectionOptions&);

MORTISE_INSTANTIATE_PROJECTION(double)
MORTISE_INSTANTIATE_PROJECTION(AD)
MORTISE_INSTANTIATE_PROJECTION(AD24)

}  // namespace mortise::mortar
