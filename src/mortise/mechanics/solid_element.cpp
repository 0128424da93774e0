#include "mortise/mechanics/solid_element.h"

#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/LU>

#include "mortise/base/error.h"
#include "mortise/fem/shape_functions.h"
#include "mortise/mechanics/isotropic_tangent.h"
#include "mortise/mechanics/kinematics.h"

namespace mortise::mechanics {

namespace {

using Mat63 = Eigen::Matrix<double, 6, 3>;

void check_inputs(fem::CellType type, const fem::QuadratureRule& rule, std::span<const double> X,
                  std::span<const double> u, const char* who) {
  MORTISE_CHECK(fem::dimension(type) == 3, "{}: cell type {} is not a volume cell", who,
                fem::name(type));
  const auto n = static_cast<std::size_t>(3 * fem::n_nodes(type));
  MORTISE_CHECK(X.size() == n && u.size() == n,
                "{}: {} needs {} coordinates and displacements, got X: {}, u: {}", who,
                fem::name(type), n, X.size(), u.size());
  MORTISE_CHECK(rule.shape == fem::shape(type) && rule.n_points() > 0,
                "{}: quadrature rule (shape {}, {} points) does not fit cell type {}", who,
                static_cast<int>(rule.shape), rule.n_points(), fem::name(type));
}

/// Reference gradients and physical gradients at point q; returns w * det J0 and throws on a
/// degenerate or inverted reference cell.
double point_geometry(fem::CellType type, const fem::QuadratureRule& rule, int q, int n,
                      const double* X, SolidScratch& s) {
  fem::shape_gradients(type, rule.point(q).data(), s.dN_dxi);
  const Mat3 J0 = reference_jacobian(n, X, s.dN_dxi);
  const double det = J0.determinant();
  if (!(det > 0.0))
    fail(
        "solid element {}: reference Jacobian determinant {} <= 0 at quadrature point {} "
        "(inverted or degenerate cell, first node at ({}, {}, {}))",
        fem::name(type), det, q, X[0], X[1], X[2]);
  physical_gradients(n, s.dN_dxi, J0.inverse(), s.dN_dX);
  return rule.weights[static_cast<std::size_t>(q)] * det;
}

/// f and K of an N-node cell. closed_form (K non-null, a law with a constant isotropic C of
/// Lame parameters `lame`): the closed-form tangent of isotropic_tangent.h; otherwise the generic
/// B^T C B (or no K). A template flag, not a run-time branch, and the closed form's pieces in
/// their own translation unit: with them in this file GCC stopped inlining the 1D bases into this
/// file's instance of fem::shape_gradients<double> (the one the linker kept), and the hex8
/// force-only path got 15 % slower.
template <int N, bool closed_form>
ElementStatus solid_element_n(fem::CellType type, const fem::QuadratureRule& rule,
                              const Material& material, const double* X, const double* u, double* f,
                              double* K, SolidScratch& s, const LameParameters& lame) {
  constexpr int n_dofs = 3 * N;
  using KMatrix = Eigen::Matrix<double, n_dofs, n_dofs, Eigen::RowMajor>;
  Eigen::Map<Eigen::Matrix<double, n_dofs, 1>> f_map(f);
  f_map.setZero();
  const bool small_strain = !material.law->finite_strain();
  const bool has_barrier = material.law->barrier();
  ElementStatus status = ElementStatus::ok;
  Voigt6 S;
  Mat6 C;
  Eigen::Map<KMatrix> K_storage(K);  // only touched when K is non-null
  if (K) K_storage.setZero();
  int batch_cols = 0;
  if constexpr (closed_form) isotropic_tangent_start<N>(s);

  for (int q = 0; q < rule.n_points(); ++q) {
    const double w_det = point_geometry(type, rule, q, N, X, s);
    const Mat3 F = deformation_gradient(N, u, s.dN_dX);
    if (!small_strain && !(F.determinant() > 0.0)) {
      status = ElementStatus::inverted;
      if (has_barrier) return status;
    }
    material_response(material, F, S, K && !closed_form ? &C : nullptr);
    // The kinematic F of the strain operator; small strain uses the linear B (F = I).
    const Mat3 F_kin = small_strain ? Mat3::Identity() : F;
    const Mat3 S_tensor = voigt_to_tensor(S);
    const Mat3 P = w_det * (F_kin * S_tensor);  // first Piola-Kirchhoff stress times w det J0

    for (int i = 0; i < N; ++i) {
      const Eigen::Map<const Vec3> g(s.dN_dX + 3 * i);
      f_map.template segment<3>(3 * i) += P * g;
    }
    if (!K) continue;

    if constexpr (closed_form) {
      isotropic_tangent_point<N>(F_kin, S_tensor, w_det, lame.mu, small_strain, batch_cols, s);
      if (++batch_cols == SolidScratch::batch) {
        isotropic_tangent_outer_products<N>(K, batch_cols, s);
        batch_cols = 0;
      }
      continue;
    }

    const Mat6 C_w = w_det * C;
    for (int j = 0; j < N; ++j) {
      Eigen::Map<Mat63> B(s.B + 18 * j);
      Eigen::Map<Mat63> CB(s.CB + 18 * j);
      B = strain_displacement(F_kin, s.dN_dX + 3 * j);
      CB.noalias() = C_w * B;
      if (!small_strain) {
        Eigen::Map<Vec3> Sg(s.S_grad + 3 * j);
        Sg.noalias() = w_det * (S_tensor * Eigen::Map<const Vec3>(s.dN_dX + 3 * j));
      }
    }
    // Upper block triangle: K_ij = B_i^T C B_j + (g_i . S g_j) I  (geometric part finite-strain
    // only); the lower triangle is mirrored after the loop.
    for (int i = 0; i < N; ++i) {
      const Eigen::Map<const Mat63> B_i(s.B + 18 * i);
      const Eigen::Map<const Vec3> g_i(s.dN_dX + 3 * i);
      for (int j = i; j < N; ++j) {
        const Eigen::Map<const Mat63> CB_j(s.CB + 18 * j);
        auto block = K_storage.template block<3, 3>(3 * i, 3 * j);
        block.noalias() += B_i.transpose() * CB_j;
        if (!small_strain) {
          const double geometric = g_i.dot(Eigen::Map<const Vec3>(s.S_grad + 3 * j));
          block(0, 0) += geometric;
          block(1, 1) += geometric;
          block(2, 2) += geometric;
        }
      }
    }
  }
  if constexpr (closed_form) {
    if (batch_cols > 0) isotropic_tangent_outer_products<N>(K, batch_cols, s);
    isotropic_tangent_finish<N>(K, s, lame);
  } else if (K) {
    for (int i = 0; i < N; ++i)
      for (int j = i + 1; j < N; ++j)
        K_storage.template block<3, 3>(3 * j, 3 * i) =
            K_storage.template block<3, 3>(3 * i, 3 * j).transpose();
  }
  return status;
}

template <int N>
ElementStatus solid_element_cell(fem::CellType type, const fem::QuadratureRule& rule,
                                 const Material& material, const double* X, const double* u,
                                 double* f, double* K, SolidScratch& s) {
  if (K) {
    if (const std::optional<LameParameters> lame =
            material.law->constant_isotropic_tangent(material))
      return solid_element_n<N, true>(type, rule, material, X, u, f, K, s, *lame);
  }
  return solid_element_n<N, false>(type, rule, material, X, u, f, K, s, LameParameters{});
}

}  // namespace

ElementStatus solid_element(fem::CellType type, const fem::QuadratureRule& rule,
                            const Material& material, std::span<const double> X,
                            std::span<const double> u, double* f, double* K,
                            SolidScratch& scratch) {
  check_inputs(type, rule, X, u, "solid_element");
  MORTISE_CHECK(f != nullptr, "solid_element: the internal force output f must not be null");
  switch (type) {
    case fem::CellType::tet4:
      return solid_element_cell<4>(type, rule, material, X.data(), u.data(), f, K, scratch);
    case fem::CellType::tet10:
      return solid_element_cell<10>(type, rule, material, X.data(), u.data(), f, K, scratch);
    case fem::CellType::hex8:
      return solid_element_cell<8>(type, rule, material, X.data(), u.data(), f, K, scratch);
    case fem::CellType::hex20:
      return solid_element_cell<20>(type, rule, material, X.data(), u.data(), f, K, scratch);
    case fem::CellType::hex27:
      return solid_element_cell<27>(type, rule, material, X.data(), u.data(), f, K, scratch);
    default:
      break;
  }
  fail("solid_element: unsupported cell type {}", fem::name(type));
}

ElementStatus solid_point_values(fem::CellType type, const fem::QuadratureRule& rule,
                                 const Material& material, std::span<const double> X,
                                 std::span<const double> u, const PointOutputs& out,
                                 SolidScratch& scratch) {
  check_inputs(type, rule, X, u, "solid_point_values");
  const int n = fem::n_nodes(type);
  const bool small_strain = !material.law->finite_strain();
  ElementStatus status = ElementStatus::ok;
  for (int q = 0; q < rule.n_points(); ++q) {
    const double w_det = point_geometry(type, rule, q, n, X.data(), scratch);
    const Mat3 F = deformation_gradient(n, u.data(), scratch.dN_dX);
    const bool inverted = !small_strain && !(F.determinant() > 0.0);
    if (inverted) status = ElementStatus::inverted;
    if (out.sigma) {
      Eigen::Map<Voigt6> sigma_q(out.sigma + 6 * q);
      if (inverted && material.law->barrier())
        sigma_q.setConstant(std::numeric_limits<double>::quiet_NaN());
      else
        sigma_q = cauchy_stress(material, F);
    }
    if (out.strain) {
      const Mat3 H = F - Mat3::Identity();
      const Mat3 E = small_strain ? Mat3(0.5 * (H + H.transpose())) : green_lagrange_strain(F);
      double* e = out.strain + 6 * q;
      e[0] = E(0, 0), e[1] = E(1, 1), e[2] = E(2, 2), e[3] = E(0, 1), e[4] = E(1, 2),
      e[5] = E(0, 2);
    }
    if (out.volume) out.volume[q] = w_det;
    if (out.points) {
      fem::shape_values(type, rule.point(q).data(), scratch.N);
      for (int c = 0; c < 3; ++c) {
        double x = 0.0;
        for (int i = 0; i < n; ++i) x += scratch.N[i] * X[static_cast<std::size_t>(3 * i + c)];
        out.points[3 * q + c] = x;
      }
    }
  }
  return status;
}

ElementStatus solid_cauchy_stress(fem::CellType type, const fem::QuadratureRule& rule,
                                  const Material& material, std::span<const double> X,
                                  std::span<const double> u, double* sigma, double* points,
                                  SolidScratch& scratch) {
  MORTISE_CHECK(sigma != nullptr, "solid_cauchy_stress: the stress output must not be null");
  return solid_point_values(type, rule, material, X, u, {.sigma = sigma, .points = points},
                            scratch);
}

const fem::QuadratureRule& default_rule(fem::CellType type) {
  using fem::CellType;
  using fem::Shape;
  switch (type) {
    case CellType::tet4:
      return fem::quadrature(Shape::tetrahedron, 1);
    case CellType::tet10:
      return fem::quadrature(Shape::tetrahedron, 4);
    case CellType::hex8:
      return fem::tensor_gauss(Shape::hexahedron, 2);
    case CellType::hex20:
    case CellType::hex27:
      return fem::tensor_gauss(Shape::hexahedron, 3);
    case CellType::tri3:
      return fem::quadrature(Shape::triangle, 2);
    case CellType::tri6:
      return fem::quadrature(Shape::triangle, 4);
    case CellType::quad4:
      return fem::tensor_gauss(Shape::quadrilateral, 2);
    case CellType::quad8:
    case CellType::quad9:
      return fem::tensor_gauss(Shape::quadrilateral, 3);
    case CellType::line2:
    case CellType::line3:
      break;
  }
  fail("default_rule: no default rule for cell type {}", fem::name(type));
}

}  // namespace mortise::mechanics
