#pragma once
// The per-pair mortar kernel: from the integration points of one slave/master face pair
// (integrate_pair), the pair's share of the slave face's integrals
//   Q_jk = sum_p w_p Ntilde_j(xi_s) Ntilde_k(xi_s)        (n_s x n_s)
//   R_jl = sum_p w_p Ntilde_j(xi_s) N_l(xi_m)              (n_s x n_m)
//   S_j  = sum_p w_p Ntilde_j(xi_s) g(p)                   (n_s, only with normals)
// with Ntilde the slave displacement basis (transformed for dual tri6/quad8) and the gap
// g = n_h . (x_m(xi_m) - x_s(xi_s)), n_h = normalised sum_k N_k(xi_s) n_k of the slave nodal
// normals n_k (positive when the master lies ahead of the slave along its outward normal).
// Everything a face's mortar matrices need is linear in these (face_matrices.h): D = A Q,
// M = A R, weighted gap = A S, the dual coefficients A = diag(Q 1) Q^-1.
//
// Templated on the scalar: with T = AD (faces from seed_face, normals from seed_normals) every
// output carries its derivatives with respect to the slave and master coordinates and the slave
// normals (ad.h). Instantiated for double and AD in pair_integrals.cpp.
#include <span>

#include "mortise/mortar/face.h"
#include "mortise/mortar/multiplier_basis.h"
#include "mortise/mortar/segment_integration.h"

namespace mortise::mortar {

/// n_s x n_m matrix (at most 9 x 9), fixed capacity.
template <typename T>
using CouplingMatrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                                     fem::max_face_nodes, fem::max_face_nodes>;

template <typename T>
struct PairIntegrals {
  FaceMatrix<T> Q;
  CouplingMatrix<T> R;
  FaceVector<T> S;  ///< empty without normals
  /// Only from pair_integrals_linear with a contraction y (rows a): Rz_al = sum_j y_aj R_jl,
  /// with derivatives; R then carries values only. Empty (0 x 0) otherwise.
  CouplingMatrix<T> Rz;
};

/// Rows y_a (n_rows x n_s, row-major) that R's derivatives are only needed contracted with:
/// for the contact stiffness, y_a = A'^T z_a (z_a: multiplier component a at the slave nodes,
/// A' the face's multiplier coefficients), since z_a^T dM = z_a^T dA' R + y_a^T dR.
struct LinearContraction {
  int n_rows = 0;
  std::span<const double> y;
};

/// Accumulates (overwrites) the pair integrals. `normals`: the slave face's nodal normals (one
/// per slave node, unit length) or empty for no gap.
template <typename T>
void pair_integrals(const Face<T>& slave, const Face<T>& master, MultiplierKind kind,
                    std::span<const MortarPoint<T>> points, std::span<const Vec3T<T>> normals,
                    PairIntegrals<T>& out);

/// The same for a pair of linear faces (tri3, quad4) from points with fixed-size derivatives
/// with respect to the coordinates only (AD24, integrate_pair on seed_face_fixed faces) and
/// double normals: the chain rule through the shape functions is written out, and the normal
/// derivatives are added by hand. `out` has the pair layout of the AD version (slave
/// coordinates, master coordinates, slave normals: 3 (2 n_s + n_m) derivatives), so it is
/// interchangeable with pair_integrals on seeded AD faces and normals (equal to round-off).
/// `contraction` (optional): R's derivatives only as out.Rz (see LinearContraction); R then
/// carries values only.
void pair_integrals_linear(const Face<AD24>& slave, const Face<AD24>& master, MultiplierKind kind,
                           std::span<const MortarPoint<AD24>> points, std::span<const Vec3> normals,
                           PairIntegrals<AD>& out, const LinearContraction* contraction = nullptr);

/// The values of pair_integrals_linear's Q for these points (the same operations, so the same
/// bits): for the multiplier coefficients before the pair integrals' derivatives.
void linear_pair_q(fem::CellType slave_type, std::span<const MortarPoint<AD24>> points,
                   FaceMatrix<double>& Q);

/// AD normals: normal i component c is variable offset + 3 i + c of n_derivatives.
void seed_normals(std::span<const Vec3> normals, int offset, int n_derivatives,
                  std::span<Vec3T<AD>> out);

}  // namespace mortise::mortar
