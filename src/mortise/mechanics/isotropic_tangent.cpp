// The closed-form tangent of the solid element for laws with a constant isotropic C
// (isotropic_tangent.h has the formula).
#include "mortise/mechanics/isotropic_tangent.h"

#include <algorithm>

namespace mortise::mechanics {

namespace {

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

}  // namespace

template <int N>
void isotropic_tangent_start(SolidScratch& s) {
  std::fill_n(s.T, 6 * (N * (N + 1) / 2), 0.0);
}

template <int N>
void isotropic_tangent_point(const Mat3& F, const Mat3& S_tensor, double w_det, double mu,
                             bool small_strain, int col, SolidScratch& s) {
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

template <int N>
void isotropic_tangent_outer_products(double* K, int cols, const SolidScratch& s) {
  constexpr int n_dofs = 3 * N;
  using HMatrix = Eigen::Matrix<double, n_dofs, Eigen::Dynamic>;
  using KMatrix = Eigen::Matrix<double, n_dofs, n_dofs, Eigen::RowMajor>;
  const Eigen::Map<const HMatrix> H_map(s.H, n_dofs, cols);
  const Eigen::Map<const HMatrix> Hw_map(s.Hw, n_dofs, cols);
  Eigen::Map<KMatrix> K_map(K);
  K_map.template triangularView<Eigen::Upper>() += Hw_map * H_map.transpose();
}

template <int N>
void isotropic_tangent_finish(double* K, const SolidScratch& s, const LameParameters& lame) {
  const double* T = s.T;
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

#define MORTISE_ISOTROPIC_TANGENT(N)                                                            \
  template void isotropic_tangent_start<N>(SolidScratch&);                                      \
  template void isotropic_tangent_point<N>(const Mat3&, const Mat3&, double, double, bool, int, \
                                           SolidScratch&);                                      \
  template void isotropic_tangent_outer_products<N>(double*, int, const SolidScratch&);         \
  template void isotropic_tangent_finish<N>(double*, const SolidScratch&, const LameParameters&);
MORTISE_ISOTROPIC_TANGENT(4)
MORTISE_ISOTROPIC_TANGENT(8)
MORTISE_ISOTROPIC_TANGENT(10)
MORTISE_ISOTROPIC_TANGENT(20)
MORTISE_ISOTROPIC_TANGENT(27)
#undef MORTISE_ISOTROPIC_TANGENT

}  // namespace mortise::mechanics
