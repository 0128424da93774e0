#pragma once
// A surface face as a small value: its type and its node coordinates, templated on the scalar
// (double, or AD for derivatives with respect to the coordinates).
//
// Faces are tri3, tri6, quad4, quad8, quad9 in the canonical ordering (docs/elements.md); the
// normal a_1 x a_2 (right-hand rule on the node order) is the face's orientation.
#include <array>
#include <cmath>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mortise/base/types.h"
#include "mortise/fem/cell_type.h"
#include "mortise/fem/shape_functions.h"
#include "mortise/mesh/topology.h"
#include "mortise/mortar/ad.h"

namespace mortise::mortar {

template <typename T>
using Vec3T = Eigen::Matrix<T, 3, 1>;

/// Connectivity of one face of a surface: its type and global node ids (first n_nodes()), the
/// mesh's one surface-face representation (mesh/topology.h).
using FaceNodes = mesh::SurfaceFace;

/// Geometry of one face: type and node positions (first n_nodes() entries used).
template <typename T>
struct Face {
  fem::CellType type = fem::CellType::quad4;
  std::array<Vec3T<T>, fem::max_face_nodes> x;
  int n_nodes() const { return fem::n_nodes(type); }
};

/// True for the face types the mortar engine handles (tri3, tri6, quad4, quad8, quad9).
constexpr bool is_mortar_face_type(fem::CellType t) {
  return fem::shape(t) == fem::Shape::triangle || fem::shape(t) == fem::Shape::quadrilateral;
}

/// Gathers a face from connectivity and the flat coordinates array (3 per node).
Face<double> gather_face(const FaceNodes& nodes, std::span<const double> coordinates);

/// The double values of a face (drops derivatives).
template <typename T>
Face<double> face_values(const Face<T>& f) {
  Face<double> out;
  out.type = f.type;
  for (int i = 0; i < f.n_nodes(); ++i)
    for (int c = 0; c < 3; ++c) out.x[i][c] = value_of(f.x[i][c]);
  return out;
}

/// The double values of a vector.
template <typename T>
Vec3 vec_values(const Vec3T<T>& v) {
  return Vec3(value_of(v[0]), value_of(v[1]), value_of(v[2]));
}

/// An AD face whose coordinate (node i, component c) is variable offset + 3 i + c of
/// n_derivatives (see ad.h for the slave-then-master convention).
Face<AD> seed_face(const Face<double>& f, int offset, int n_derivatives);

/// The same with fixed-size derivatives (offset + 3 n_nodes <= N).
template <int N>
Face<FixedAD<N>> seed_face_fixed(const Face<double>& f, int offset) {
  Face<FixedAD<N>> out;
  out.type = f.type;
  for (int i = 0; i < f.n_nodes(); ++i)
    for (int c = 0; c < 3; ++c) out.x[i][c] = fixed_ad_variable<N>(f.x[i][c], offset + 3 * i + c);
  return out;
}

/// Position x(xi) on the face.
template <typename T>
Vec3T<T> face_point(const Face<T>& f, const T* xi) {
  std::array<T, fem::max_face_nodes> N{};
  fem::shape_values(f.type, xi, N.data());
  Vec3T<T> x = f.x[0] * N[0];
  for (int i = 1; i < f.n_nodes(); ++i) x += f.x[i] * N[i];
  return x;
}

/// Position and covariant tangents a_1 = dx/dxi_1, a_2 = dx/dxi_2 at xi.
template <typename T>
void face_point_tangents(const Face<T>& f, const T* xi, Vec3T<T>& x, Vec3T<T>& a1, Vec3T<T>& a2) {
  // Closed forms for the linear faces (the hot path of flat interfaces).
  if (f.type == fem::CellType::tri3) {
    a1 = f.x[1] - f.x[0];
    a2 = f.x[2] - f.x[0];
    x = f.x[0] + a1 * xi[0] + a2 * xi[1];
    return;
  }
  if (f.type == fem::CellType::quad4) {
    const T q(0.25);
    const T one(1.0);
    const T sm = one - xi[0], sp = one + xi[0], tm = one - xi[1], tp = one + xi[1];
    x = (f.x[0] * (sm * tm) + f.x[1] * (sp * tm) + f.x[2] * (sp * tp) + f.x[3] * (sm * tp)) * q;
    a1 = ((f.x[1] - f.x[0]) * tm + (f.x[2] - f.x[3]) * tp) * q;
    a2 = ((f.x[3] - f.x[0]) * sm + (f.x[2] - f.x[1]) * sp) * q;
    return;
  }
  std::array<T, fem::max_face_nodes> N{};
  std::array<T, 2 * fem::max_face_nodes> dN{};
  fem::shape_values(f.type, xi, N.data());
  fem::shape_gradients(f.type, xi, dN.data());
  x = f.x[0] * N[0];
  a1 = f.x[0] * dN[0];
  a2 = f.x[0] * dN[1];
  for (int i = 1; i < f.n_nodes(); ++i) {
    x += f.x[i] * N[i];
    a1 += f.x[i] * dN[2 * i];
    a2 += f.x[i] * dN[2 * i + 1];
  }
}

/// Unit normal (a_1 x a_2)/|a_1 x a_2| at xi.
template <typename T>
Vec3T<T> face_unit_normal(const Face<T>& f, const T* xi) {
  using std::sqrt;
  Vec3T<T> x, a1, a2;
  if (f.type == fem::CellType::quad4) {  // the tangents only (the hot path of flat interfaces)
    const T sm = 1.0 - xi[0], sp = 1.0 + xi[0], tm = 1.0 - xi[1], tp = 1.0 + xi[1];
    a1 = ((f.x[1] - f.x[0]) * tm + (f.x[2] - f.x[3]) * tp) * 0.25;
    a2 = ((f.x[3] - f.x[0]) * sm + (f.x[2] - f.x[1]) * sp) * 0.25;
  } else {
    face_point_tangents(f, xi, x, a1, a2);
  }
  const Vec3T<T> n = a1.cross(a2);
  const T length = sqrt(n.dot(n));
  return n / length;
}

}  // namespace mortise::mortar
