#include "mortise/mechanics/solid_element.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/LU>

#include "mortise/base/error.h"
#include "mortise/fem/shape_functions.h"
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

/// Start of row i of the packed upper triangle of node pairs (i <= j) of an n-node cell: the pair
/// (i, j) has index pair_row(n, i) + j - i.
constexpr int pair_row(int n, int i) {
  return i * n - i * (i - 1) / 2;
}

/// The part of the closed-form tangent of one quadrature point that is a multiple of A or of I,
/// for every node pair i <= j: T_ij += (g_i . g_j) A + (g_i . S g_j) I (the second term only
/// `geometric`), A symmetric; T holds the six components xx yy zz xy yz xz, each packed by pairs.
template <int N>
void accumulate_pair_scalars(const double* G, const double* SG, bool geometric, const Mat3& A,
                             double* T) {
  constexpr int n_pairs = N * (N + 1) / 2;
  double* __restrict t0 = T;
  double* __restrict t1 = T + n_pairs;
  double* __restrict t2 = T + 2 * n_pairs;
  double* __restrict t3 = T + 3 * n_pairs;
  double* __restrict t4 = T + 4 * n_pairs;
  double* __restrict t5 = T + 5 * n_pairs;
  const double* __restrict gx = G;
  const double* __restrict gy = G + N;
  const double* __restrict gz = G + 2 * N;
  const double* __restrict sx = SG;
  const double* __restrict sy = SG + N;
  const double* __restrict sz = SG + 2 * N;
  const double a00 = A(0, 0), a11 = A(1, 1), a22 = A(2, 2), a01 = A(0, 1), a12 = A(1, 2),
               a02 = A(0, 2);
  for (int i = 0; i < N; ++i) {
    const int o = pair_row(N, i) - i;
    const double xi = gx[i], yi = gy[i], zi = gz[i];
    if (geometric) {
      for (int j = i; j < N; ++j) {
        const double gg = xi * gx[j] + yi * gy[j] + zi * gz[j];
        const double gs = xi * sx[j] + yi * sy[j] + zi * sz[j];
        t0[o + j] += a00 * gg + gs;
        t1[o + j] += a11 * gg + gs;
        t2[o + j] += a22 * gg + gs;
        t3[o + j] += a01 * gg;
        t4[o + j] += a12 * gg;
        t5[o + j] += a02 * gg;
      }
    } else {
      for (int j = i; j < N; ++j) {
        const double gg = xi * gx[j] + yi * gy[j] + zi * gz[j];
        t0[o + j] += a00 * gg;
        t1[o + j] += a11 * gg;
        t2[o + j] += a22 * gg;
        t3[o + j] += a01 * gg;
        t4[o + j] += a12 * gg;
        t5[o + j] += a02 * gg;
      }
    }
  }
}

// The closed-form helpers below are kept out of line (gnu::noinline): inlined into
// solid_element_n they made its force-only path (K null) 7-13 % slower (hex8, hex27).

/// One quadrature point of the closed-form tangent: column `col` of H and Hw (h_i = F g_i), and
/// the multiples of F F^T and I into T.
template <int N>
[[gnu::noinline]] void closed_form_point(const Mat3& F, const Mat3& S_tensor, double w_det,
                                         double mu, bool small_strain, int col, SolidScratch& s) {
  double* h = s.H + 3 * N * col;
  double* hw = s.Hw + 3 * N * col;
  for (int i = 0; i < N; ++i) {
    const Eigen::Map<const Vec3> g(s.dN_dX + 3 * i);
    const Vec3 h_i = F * g;
    for (int c = 0; c < 3; ++c) {
      h[3 * i + c] = h_i[c];
      hw[3 * i + c] = w_det * h_i[c];
      s.G[c * N + i] = g[c];
    }
    if (!small_strain) {
      const Vec3 Sg = w_det * (S_tensor * g);
      for (int c = 0; c < 3; ++c) s.SG[c * N + i] = Sg[c];
    }
  }
  const Mat3 A = (w_det * mu) * (F * F.transpose());
  accumulate_pair_scalars<N>(s.G, s.SG, !small_strain, A, s.T);
}

/// Upper triangle of K (3n x 3n, row-major) += Hw H^T over `cols` quadrature points.
template <int N>
[[gnu::noinline]] void accumulate_outer_products(double* K, const double* H, const double* Hw,
                                                 int cols) {
  constexpr int n_dofs = 3 * N;
  using HMatrix = Eigen::Matrix<double, n_dofs, Eigen::Dynamic>;
  using KMatrix = Eigen::Matrix<double, n_dofs, n_dofs, Eigen::RowMajor>;
  const Eigen::Map<const HMatrix> H_map(H, n_dofs, cols);
  const Eigen::Map<const HMatrix> Hw_map(Hw, n_dofs, cols);
  Eigen::Map<KMatrix> K_map(K);
  K_map.template triangularView<Eigen::Upper>() += Hw_map * H_map.transpose();
}

/// K from M = sum_q w h h^T (upper triangle, in K) and T: for every node pair
/// K_ij = lambda M_ij + mu M_ij^T + T_ij, and K_ji = K_ij^T.
template <int N>
[[gnu::noinline]] void combine_closed_form(double* K, const double* T, const LameParameters& lame) {
  constexpr int n_dofs = 3 * N;
  constexpr int n_pairs = N * (N + 1) / 2;
  constexpr int component[3][3] = {{0, 3, 5}, {3, 1, 4}, {5, 4, 2}};
  for (int i = 0; i < N; ++i) {
    for (int j = i; j < N; ++j) {
      const int p = pair_row(N, i) + j - i;
      double* b = K + 3 * i * n_dofs + 3 * j;
      if (i == j) {
        for (int a = 0; a < 3; ++a)
          for (int c = a; c < 3; ++c) {
            const double v =
                (lame.lambda + lame.mu) * b[a * n_dofs + c] + T[component[a][c] * n_pairs + p];
            b[a * n_dofs + c] = v;
            b[c * n_dofs + a] = v;
          }
        continue;
      }
      double m[3][3];
      for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c) m[a][c] = b[a * n_dofs + c];
      double* b_t = K + 3 * j * n_dofs + 3 * i;
      for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c) {
          const double v =
              lame.lambda * m[a][c] + lame.mu * m[c][a] + T[component[a][c] * n_pairs + p];
          b[a * n_dofs + c] = v;
          b_t[c * n_dofs + a] = v;
        }
    }
  }
}

template <int N>
ElementStatus solid_element_n(fem::CellType type, const fem::QuadratureRule& rule,
                              const Material& material, const double* X, const double* u, double* f,
                              double* K, SolidScratch& s) {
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
  // Constant isotropic C = lambda 1 (x) 1 + 2 mu I_sym, in closed form. Node i's displacement
  // d gives dE = sym(F^T d g_i^T), so d^T (B_i^T C B_j) e = lambda tr dE_i tr dE_j +
  // 2 mu dE_i : dE_j with tr dE_i = d . h_i (h_i = F g_i) and 2 sym(a g_i^T) : sym(b g_j^T) =
  // (a . b)(g_i . g_j) + (a . g_j)(b . g_i), a = F^T d, b = F^T e. Hence
  //   K_ij = sum_q w [lambda h_i h_j^T + mu h_j h_i^T + mu (g_i . g_j) F F^T + (g_i . S g_j) I]:
  // M = sum_q w h h^T (h: all nodes' h_i, 3n) is one matrix product over the points, the
  // multiples of F F^T and I are accumulated per pair in T, and K_ij = lambda M_ij +
  // mu M_ij^T + T_ij at the end. About 20 multiply-adds per pair and point instead of ~60.
  const std::optional<LameParameters> lame =
      K ? material.law->constant_isotropic_tangent(material) : std::nullopt;
  int batch_cols = 0;
  if (lame) std::fill_n(s.T, 6 * (N * (N + 1) / 2), 0.0);

  for (int q = 0; q < rule.n_points(); ++q) {
    const double w_det = point_geometry(type, rule, q, N, X, s);
    const Mat3 F = deformation_gradient(N, u, s.dN_dX);
    if (!small_strain && !(F.determinant() > 0.0)) {
      status = ElementStatus::inverted;
      if (has_barrier) return status;
    }
    material_response(material, F, S, K && !lame ? &C : nullptr);
    // The kinematic F of the strain operator; small strain uses the linear B (F = I).
    const Mat3 F_kin = small_strain ? Mat3::Identity() : F;
    const Mat3 S_tensor = voigt_to_tensor(S);
    const Mat3 P = w_det * (F_kin * S_tensor);  // first Piola-Kirchhoff stress times w det J0

    for (int i = 0; i < N; ++i) {
      const Eigen::Map<const Vec3> g(s.dN_dX + 3 * i);
      f_map.template segment<3>(3 * i) += P * g;
    }
    if (!K) continue;

    if (lame) {
      closed_form_point<N>(F_kin, S_tensor, w_det, lame->mu, small_strain, batch_cols, s);
      if (++batch_cols == SolidScratch::batch) {
        accumulate_outer_products<N>(K, s.H, s.Hw, batch_cols);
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
  if (lame) {
    if (batch_cols > 0) accumulate_outer_products<N>(K, s.H, s.Hw, batch_cols);
    combine_closed_form<N>(K, s.T, *lame);
  } else if (K) {
    for (int i = 0; i < N; ++i)
      for (int j = i + 1; j < N; ++j)
        K_storage.template block<3, 3>(3 * j, 3 * i) =
            K_storage.template block<3, 3>(3 * i, 3 * j).transpose();
  }
  return status;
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
      return solid_element_n<4>(type, rule, material, X.data(), u.data(), f, K, scratch);
    case fem::CellType::tet10:
      return solid_element_n<10>(type, rule, material, X.data(), u.data(), f, K, scratch);
    case fem::CellType::hex8:
      return solid_element_n<8>(type, rule, material, X.data(), u.data(), f, K, scratch);
    case fem::CellType::hex20:
      return solid_element_n<20>(type, rule, material, X.data(), u.data(), f, K, scratch);
    case fem::CellType::hex27:
      return solid_element_n<27>(type, rule, material, X.data(), u.data(), f, K, scratch);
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
