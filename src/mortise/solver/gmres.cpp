#include "mortise/solver/gmres.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

namespace mortise::solver {

GmresResult fgmres(const LinearOperator& A, const LinearOperator& preconditioner,
                   const fem::Vector& b, fem::Vector& x, const GmresSettings& settings) {
  const Index n = b.size();
  if (x.size() != n) x = fem::Vector::Zero(n);
  const int m = std::max(1, settings.restart);
  GmresResult result;
  fem::Vector r(n), w(n);
  std::vector<fem::Vector> V(static_cast<std::size_t>(m) + 1), Z(static_cast<std::size_t>(m));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m + 1, m);
  Eigen::VectorXd cs(m), sn(m), g(m + 1);
  const auto residual = [&] {
    A(x, w);
    r = b - w;
    return r.norm();
  };
  double beta = residual();
  result.residual = beta;
  while (beta > settings.tolerance && result.iterations < settings.max_iterations) {
    V[0] = r / beta;
    g.setZero();
    g[0] = beta;
    H.setZero();
    int k = 0;
    for (; k < m && result.iterations < settings.max_iterations; ++k) {
      preconditioner(V[k], Z[k]);
      A(Z[k], w);
      for (int i = 0; i <= k; ++i) {
        H(i, k) = V[i].dot(w);
        w -= H(i, k) * V[i];
      }
      H(k + 1, k) = w.norm();
      ++result.iterations;
      // Apply the previous rotations, then eliminate H(k + 1, k).
      for (int i = 0; i < k; ++i) {
        const double a = H(i, k), c = H(i + 1, k);
        H(i, k) = cs[i] * a + sn[i] * c;
        H(i + 1, k) = -sn[i] * a + cs[i] * c;
      }
      const double h = std::hypot(H(k, k), H(k + 1, k));
      cs[k] = h > 0 ? H(k, k) / h : 1.0;
      sn[k] = h > 0 ? H(k + 1, k) / h : 0.0;
      const double h_next = H(k + 1, k);
      H(k, k) = h;
      H(k + 1, k) = 0.0;
      g[k + 1] = -sn[k] * g[k];
      g[k] = cs[k] * g[k];
      const bool breakdown = !(h_next > 1e-300 * h);
      if (std::abs(g[k + 1]) <= settings.tolerance || breakdown) {
        ++k;
        break;
      }
      V[k + 1] = w / h_next;
    }
    // x += Z y with H(0:k, 0:k) y = g(0:k) (a zero pivot: that direction gained nothing).
    while (k > 0 && H(k - 1, k - 1) == 0.0) --k;
    const Eigen::VectorXd y = H.topLeftCorner(k, k).triangularView<Eigen::Upper>().solve(g.head(k));
    for (int i = 0; i < k; ++i) x += y[i] * Z[i];
    const double previous = beta;
    beta = residual();
    result.residual = beta;
    if (!(beta < previous)) break;  // stagnation (or a NaN): the caller falls back
  }
  result.converged = beta <= settings.tolerance;
  return result;
}

}  // namespace mortise::solver
