#pragma once
// The automatic-differentiation scalar of the mortar engine and helpers to move between it and
// double.
//
// Forward mode (Eigen's AutoDiffScalar) with a stack-allocated derivative vector of at most
// max_derivatives entries: all coordinates of one slave and one master face and the slave
// nodal normals (3 x 9 nodes x 3).
// Derivative index convention of a seeded pair: slave node i, component c -> 3 i + c; master
// node i, component c -> 3 n_slave_nodes + 3 i + c; slave nodal normal i, component c (when
// seeded, pair_integrals.h) -> 3 (n_slave_nodes + n_master_nodes) + 3 i + c.
#include <algorithm>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "mortise/fem/cell_type.h"

namespace mortise::mortar {

inline constexpr int max_derivatives = 3 * fem::max_face_nodes * 3;

using ADVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, max_derivatives, 1>;
using AD = Eigen::AutoDiffScalar<ADVector>;

/// Fixed-size forward mode: N derivative directions known at compile time (unrolled, no size
/// checks, no copies of unused capacity). Used where the face types fix the variable count.
template <int N>
using FixedAD = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;

/// The integration points of a pair of linear faces (tri3, quad4): derivatives with respect to
/// the slave and master coordinates only (at most 3 x (4 + 4); fewer used for triangles, the
/// rest stay zero). Index convention as for AD: slave node i, component c -> 3 i + c; master
/// node i -> 3 n_slave_nodes + 3 i + c.
inline constexpr int linear_pair_derivatives = 24;
using AD24 = FixedAD<linear_pair_derivatives>;

/// A fixed-size variable: value x, derivative = unit vector `index`.
template <int N>
FixedAD<N> fixed_ad_variable(double x, int index) {
  FixedAD<N> out(x);
  out.derivatives()[index] = 1.0;
  return out;
}

/// The value of a scalar (identity for double).
inline double value_of(double x) {
  return x;
}
inline double value_of(const AD& x) {
  return x.value();
}
template <int N>
double value_of(const FixedAD<N>& x) {
  return x.value();
}

/// A variable: value x, derivative = unit vector `index` of length `n_derivatives`.
inline AD ad_variable(double x, int n_derivatives, int index) {
  return AD(x, n_derivatives, index);
}

/// A constant with as many (zero) derivatives as the longer of `a` and `b`. Eigen's
/// AutoDiffScalar resizes an empty derivative vector only when it is a stored value, not inside
/// an expression: a constant that enters products (T(s) * T(t) * x) must carry the full size.
inline double constant_like(double v, double, double = 0.0) {
  return v;
}
inline AD constant_like(double v, const AD& a, const AD& b = AD(0.0)) {
  const auto n = std::max(a.derivatives().size(), b.derivatives().size());
  return AD(v, ADVector::Zero(n));
}

template <int N>
FixedAD<N> constant_like(double v, const FixedAD<N>&, const FixedAD<N>& = FixedAD<N>(0.0)) {
  return FixedAD<N>(v);
}

/// d(x)/d(variable k), 0 if x carries no derivatives (a constant).
inline double derivative(const AD& x, int k) {
  return k < x.derivatives().size() ? x.derivatives()[k] : 0.0;
}

}  // namespace mortise::mortar
