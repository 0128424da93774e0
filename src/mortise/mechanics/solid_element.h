#pragma once
// Total-Lagrangian solid element kernel: internal force and tangent stiffness of one volume cell
// (tet4, tet10, hex8, hex20, hex27), plus Cauchy stresses at the quadrature points.
//
// Dofs are node-major (3 i + c). Inputs X (reference coordinates) and u (displacements) are 3n
// values; outputs are raw caller-owned buffers: f (3n), K (3n x 3n, ROW-major). The residual
// contribution is R = f_int - f_ext and K = df_int/du. The kernel allocates nothing; it is
// thread-safe with one SolidScratch per thread.
#include <span>

#include "mortise/base/types.h"
#include "mortise/fem/cell_type.h"
#include "mortise/fem/quadrature.h"
#include "mortise/mechanics/material.h"

namespace mortise::mechanics {

/// Fixed-capacity work buffers for one cell of up to fem::max_cell_nodes nodes. Construct once
/// per thread and reuse; the contents between calls are meaningless.
struct SolidScratch {
  static constexpr int capacity = fem::max_cell_nodes;
  double N[capacity];           ///< shape values at one point
  double dN_dxi[3 * capacity];  ///< reference gradients at one point
  double dN_dX[3 * capacity];   ///< physical (reference-configuration) gradients
  double B[18 * capacity];      ///< per node a 6x3 strain-displacement block
  double CB[18 * capacity];     ///< per node C * B * (w det J)
  double S_grad[3 * capacity];  ///< per node S * dN/dX * (w det J)
  // Closed-form tangent of laws with a constant isotropic C (MaterialLaw::
  // constant_isotropic_tangent): quadrature points are gathered in batches of `batch`.
  static constexpr int batch = 27;
  static constexpr int n_pairs = capacity * (capacity + 1) / 2;
  double H[3 * capacity * batch];   ///< column q: h_i = F dN_i/dX of every node (3n x batch)
  double Hw[3 * capacity * batch];  ///< the same times w det J
  double G[3 * capacity];           ///< dN/dX by component: G[c * n + i]
  double SG[3 * capacity];          ///< S dN/dX (w det J) by component
  double T[6 * n_pairs];            ///< per node pair i <= j the tangent part that is a
                                    ///< multiple of F F^T or of I (6 symmetric components)
};

/// Outcome of an element evaluation. Geometric trouble in the CURRENT configuration is a status
/// (a Newton solver cuts the step back); a degenerate REFERENCE cell throws mortise::Error.
enum class ElementStatus {
  ok,
  /// det F <= 0 at some quadrature point. Barrier laws (MaterialLaw::barrier(), e.g. neo_hooke):
  /// f and K are NOT valid. Others (saint_venant_kirchhoff):
  /// f and K are still the exact derivatives of its energy (it has no barrier).
  inverted,
};

/// Internal force f (3n) and, if K is non-null, K = df/du (3n x 3n, row-major, symmetric) of one
/// volume cell. Both outputs are overwritten (not accumulated).
///   type      tet4, tet10, hex8, hex20 or hex27 (throws mortise::Error otherwise)
///   rule      quadrature on the cell's reference shape (see default_rule)
///   X, u      3 n_nodes(type) values each, node-major
/// Small-strain laws (linear_elastic) use the linear strain operator: K is constant and f = K u.
ElementStatus solid_element(fem::CellType type, const fem::QuadratureRule& rule,
                            const Material& material, std::span<const double> X,
                            std::span<const double> u, double* f, double* K, SolidScratch& scratch);

/// Outputs of solid_point_values, per quadrature point q; a null pointer skips that output.
struct PointOutputs {
  double* sigma = nullptr;   ///< Cauchy stress, sigma[6 q + k] (Voigt XX YY ZZ XY YZ XZ)
  double* strain = nullptr;  ///< strain[6 q + k], tensor (not engineering) shear components: the
                             ///< small strain for small-strain laws, else Green-Lagrange
  double* volume = nullptr;  ///< w_q det J0: the point's share of the reference volume
  double* points = nullptr;  ///< reference position points[3 q + c]
};

/// Stress, strain, volume weight and position at every quadrature point of one cell. For
/// small-strain laws sigma is the small-strain stress. Returns inverted (sigma of those points
/// NaN for barrier laws) if det F <= 0 somewhere; throws on a degenerate reference cell.
ElementStatus solid_point_values(fem::CellType type, const fem::QuadratureRule& rule,
                                 const Material& material, std::span<const double> X,
                                 std::span<const double> u, const PointOutputs& out,
                                 SolidScratch& scratch);

/// Cauchy stress at every quadrature point and, if `points` is non-null, their reference
/// positions (solid_point_values with these two outputs).
ElementStatus solid_cauchy_stress(fem::CellType type, const fem::QuadratureRule& rule,
                                  const Material& material, std::span<const double> X,
                                  std::span<const double> u, double* sigma, double* points,
                                  SolidScratch& scratch);

/// The default (full-integration) rule of a cell or face type:
///   tet4   degree 1 (1 point): F is constant on an affine tet, so this is exact for every law;
///   tet10  degree 4: exact for f and K of SVK on straight-sided tet10 (F linear, S quadratic);
///   hex8   2x2x2,  hex20 and hex27  3x3x3 Gauss;
///   faces (for surface loads): tri3 degree 2, tri6 degree 4, quad4 2x2, quad8/quad9 3x3 Gauss,
///   exact for pressure loads on flat and curved faces (the integrand N_i (a1 x a2) is polynomial).
/// Throws mortise::Error for line types.
const fem::QuadratureRule& default_rule(fem::CellType type);

}  // namespace mortise::mechanics
