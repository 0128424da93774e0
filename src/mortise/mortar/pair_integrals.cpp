// GCC 12 reports false "maybe-uninitialized" warnings inside Eigen for the AD scalar's
// fixed-capacity derivative vectors (it cannot bound their runtime size).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "mortise/mortar/pair_integrals.h"

#include <cmath>

#include "mortise/base/error.h"
#include "mortise/fem/shape_functions.h"

namespace mortise::mortar {

template <typename T>
void pair_integrals(const Face<T>& slave, const Face<T>& master, MultiplierKind kind,
                    std::span<const MortarPoint<T>> points, std::span<const Vec3T<T>> normals,
                    PairIntegrals<T>& out) {
  const int ns = slave.n_nodes(), nm = master.n_nodes();
  const bool with_gap = !normals.empty();
  MORTISE_ASSERT(!with_gap || static_cast<int>(normals.size()) == ns, "one normal per slave node");
  out.Q.resize(ns, ns);
  out.R.resize(ns, nm);
  out.S.resize(with_gap ? ns : 0);
  out.Q.setConstant(T(0.0));
  out.R.setConstant(T(0.0));
  if (with_gap) out.S.setConstant(T(0.0));
  T Nt[fem::max_face_nodes], Ns[fem::max_face_nodes], Nm[fem::max_face_nodes];
  for (const MortarPoint<T>& p : points) {
    slave_shape_values(slave.type, kind, p.xi_slave, Nt);
    fem::shape_values(master.type, p.xi_master, Nm);
    T gap(0.0);
    if (with_gap) {
      using std::sqrt;
      fem::shape_values(slave.type, p.xi_slave, Ns);
      Vec3T<T> n = normals[0] * Ns[0];
      Vec3T<T> xs = slave.x[0] * Ns[0];
      for (int k = 1; k < ns; ++k) {
        n += normals[k] * Ns[k];
        xs += slave.x[k] * Ns[k];
      }
      Vec3T<T> xm = master.x[0] * Nm[0];
      for (int l = 1; l < nm; ++l) xm += master.x[l] * Nm[l];
      const T length = sqrt(n.dot(n));
      gap = (xm - xs).dot(n) / length;
    }
    for (int j = 0; j < ns; ++j) {
      const T wj = p.weight * Nt[j];
      for (int k = 0; k < ns; ++k) out.Q(j, k) += wj * Nt[k];
      for (int l = 0; l < nm; ++l) out.R(j, l) += wj * Nm[l];
      if (with_gap) out.S(j) += wj * gap;
    }
  }
}

void linear_pair_q(fem::CellType slave_type, std::span<const MortarPoint<AD24>> points,
                   FaceMatrix<double>& Q) {
  // The same operations, in the same order, as pair_integrals_linear's values of Q.
  const int ns = fem::n_nodes(slave_type);
  double Qv[4][4] = {};
  double N[4];
  for (const MortarPoint<AD24>& p : points) {
    const double s[2] = {p.xi_slave[0].value(), p.xi_slave[1].value()};
    fem::shape_values(slave_type, s, N);
    const double w = p.weight.value();
    double av[4];
    for (int j = 0; j < ns; ++j) av[j] = w * N[j];
    for (int j = 0; j < ns; ++j)
      for (int k = j; k < ns; ++k) Qv[j][k] += av[j] * N[k];
  }
  Q.resize(ns, ns);
  for (int j = 0; j < ns; ++j)
    for (int k = j; k < ns; ++k) Q(j, k) = Q(k, j) = Qv[j][k];
}

void pair_integrals_linear(const Face<AD24>& slave, const Face<AD24>& master, MultiplierKind kind,
                           std::span<const MortarPoint<AD24>> points, std::span<const Vec3> normals,
                           PairIntegrals<AD>& out, const LinearContraction* contraction) {
  using Der = Eigen::Matrix<double, linear_pair_derivatives, 1>;
  const int ns = slave.n_nodes(), nm = master.n_nodes();
  MORTISE_ASSERT(fem::order(slave.type) == 1 && fem::order(master.type) == 1 &&
                     !uses_transformation(kind, slave.type),
                 "pair_integrals_linear: linear faces only");
  static_cast<void>(kind);
  const bool with_gap = !normals.empty();
  MORTISE_ASSERT(!with_gap || static_cast<int>(normals.size()) == ns, "one normal per slave node");
  const int n_coordinates = 3 * (ns + nm);
  const int n_d = n_coordinates + 3 * ns;
  double xs_nodes[4][3], xm_nodes[4][3];
  for (int k = 0; k < ns; ++k)
    for (int c = 0; c < 3; ++c) xs_nodes[k][c] = slave.x[k][c].value();
  for (int l = 0; l < nm; ++l)
    for (int c = 0; c < 3; ++c) xm_nodes[l][c] = master.x[l][c].value();
  double Qv[4][4] = {}, Rv[4][4] = {}, Sv[4] = {};
  double Sn[4][12] = {};  // dS_j / d(normal k, component c) at 3 k + c
  // Contracted: R's derivatives only as Rz_al = sum_j y_aj R_jl.
  const int n_c = contraction != nullptr ? contraction->n_rows : 0;
  MORTISE_ASSERT(
      contraction == nullptr || (n_c <= 3 && static_cast<int>(contraction->y.size()) == n_c * ns),
      "pair_integrals_linear: one contraction value per row and slave node");
  Der Qd[4][4], Rd[4][4], Sd[4], Rzd[3][4];
  for (int j = 0; j < ns; ++j) {
    Sd[j].setZero();
    for (int k = 0; k < ns; ++k) Qd[j][k].setZero();
    if (contraction == nullptr)
      for (int l = 0; l < nm; ++l) Rd[j][l].setZero();
  }
  for (int a = 0; a < n_c; ++a)
    for (int l = 0; l < nm; ++l) Rzd[a][l].setZero();
  double N[4], dN[8], Nm[4], dNm[8];
  Der Nd[4], Nmd[4], ad[4];
  double av[4];
  for (const MortarPoint<AD24>& p : points) {
    const double s[2] = {p.xi_slave[0].value(), p.xi_slave[1].value()};
    const double m[2] = {p.xi_master[0].value(), p.xi_master[1].value()};
    fem::shape_values(slave.type, s, N);
    fem::shape_gradients(slave.type, s, dN);
    fem::shape_values(master.type, m, Nm);
    fem::shape_gradients(master.type, m, dNm);
    const Der& ds0 = p.xi_slave[0].derivatives();
    const Der& ds1 = p.xi_slave[1].derivatives();
    const Der& dm0 = p.xi_master[0].derivatives();
    const Der& dm1 = p.xi_master[1].derivatives();
    const double w = p.weight.value();
    const Der& dw = p.weight.derivatives();
    for (int k = 0; k < ns; ++k) Nd[k] = dN[2 * k] * ds0 + dN[2 * k + 1] * ds1;
    if (contraction == nullptr)
      for (int l = 0; l < nm; ++l) Nmd[l] = dNm[2 * l] * dm0 + dNm[2 * l + 1] * dm1;
    for (int j = 0; j < ns; ++j) {
      av[j] = w * N[j];
      ad[j] = N[j] * dw + w * Nd[j];
    }
    for (int j = 0; j < ns; ++j) {
      for (int k = j; k < ns; ++k) {
        Qv[j][k] += av[j] * N[k];
        Qd[j][k] += N[k] * ad[j] + av[j] * Nd[k];
      }
      for (int l = 0; l < nm; ++l) Rv[j][l] += av[j] * Nm[l];
      if (contraction == nullptr)
        for (int l = 0; l < nm; ++l) Rd[j][l] += Nm[l] * ad[j] + av[j] * Nmd[l];
    }
    for (int a = 0; a < n_c; ++a) {
      // sum_j y_aj (N_j dw + w dN_j) and sum_j y_aj w N_j.
      const double* y = contraction->y.data() + a * ns;
      double yN = 0.0, yN0 = 0.0, yN1 = 0.0, yav = 0.0;
      for (int j = 0; j < ns; ++j) {
        yN += y[j] * N[j];
        yN0 += y[j] * dN[2 * j];
        yN1 += y[j] * dN[2 * j + 1];
        yav += y[j] * av[j];
      }
      const Der yad = yN * dw + (w * yN0) * ds0 + (w * yN1) * ds1;
      for (int l = 0; l < nm; ++l)
        Rzd[a][l] += Nm[l] * yad + (yav * dNm[2 * l]) * dm0 + (yav * dNm[2 * l + 1]) * dm1;
    }
    if (!with_gap) continue;
    // n = sum N_k n_k (normals fixed here) and d = x_m - x_s. Their coordinate derivatives are
    // combinations of the parameters' derivatives (through the tangents of n, x_s and x_m) plus,
    // for d, the nodal unit directions -N_k (slave) and N_l (master); the gap's derivative
    // dg = (n . dd + d . dn) / L - g (n . dn) / L^2 is formed from those coefficients.
    Vec3 n = Vec3::Zero(), d = Vec3::Zero();
    Vec3 n_t[2] = {Vec3::Zero(), Vec3::Zero()};   // dn / dxi_s
    Vec3 xs_t[2] = {Vec3::Zero(), Vec3::Zero()};  // dx_s / dxi_s
    Vec3 xm_t[2] = {Vec3::Zero(), Vec3::Zero()};  // dx_m / dxi_m
    for (int k = 0; k < ns; ++k)
      for (int c = 0; c < 3; ++c) {
        n[c] += N[k] * normals[k][c];
        d[c] -= N[k] * xs_nodes[k][c];
        for (int r = 0; r < 2; ++r) {
          n_t[r][c] += dN[2 * k + r] * normals[k][c];
          xs_t[r][c] += dN[2 * k + r] * xs_nodes[k][c];
        }
      }
    for (int l = 0; l < nm; ++l)
      for (int c = 0; c < 3; ++c) {
        d[c] += Nm[l] * xm_nodes[l][c];
        for (int r = 0; r < 2; ++r) xm_t[r][c] += dNm[2 * l + r] * xm_nodes[l][c];
      }
    const double length = std::sqrt(n.dot(n));
    const double gap = d.dot(n) / length;
    const double g_l2 = gap / (length * length);
    double coefficient[4];
    for (int r = 0; r < 2; ++r) {
      coefficient[r] = (d.dot(n_t[r]) - n.dot(xs_t[r])) / length - g_l2 * n.dot(n_t[r]);
      coefficient[2 + r] = n.dot(xm_t[r]) / length;
    }
    Der dgap =
        coefficient[0] * ds0 + coefficient[1] * ds1 + coefficient[2] * dm0 + coefficient[3] * dm1;
    for (int k = 0; k < ns; ++k)
      for (int c = 0; c < 3; ++c) dgap[3 * k + c] -= N[k] * n[c] / length;
    for (int l = 0; l < nm; ++l)
      for (int c = 0; c < 3; ++c) dgap[3 * ns + 3 * l + c] += Nm[l] * n[c] / length;
    double g_normal[3];  // dg/dn_k = N_k (d / L - g n / L^2)
    for (int c = 0; c < 3; ++c) g_normal[c] = d[c] / length - gap * n[c] / (length * length);
    for (int j = 0; j < ns; ++j) {
      Sv[j] += av[j] * gap;
      Sd[j] += gap * ad[j] + av[j] * dgap;
      for (int k = 0; k < ns; ++k)
        for (int c = 0; c < 3; ++c) Sn[j][3 * k + c] += av[j] * N[k] * g_normal[c];
    }
  }
  // Into the pair layout (dynamic AD).
  const auto put = [&](double value, const Der& coordinates, const double* normal_part, AD& x) {
    x.value() = value;
    x.derivatives().setZero(n_d);
    x.derivatives().head(n_coordinates) = coordinates.head(n_coordinates);
    if (normal_part != nullptr)
      for (int i = 0; i < 3 * ns; ++i) x.derivatives()[n_coordinates + i] = normal_part[i];
  };
  out.Q.resize(ns, ns);
  out.R.resize(ns, nm);
  out.S.resize(with_gap ? ns : 0);
  for (int j = 0; j < ns; ++j) {
    for (int k = j; k < ns; ++k) {
      put(Qv[j][k], Qd[j][k], nullptr, out.Q(j, k));
      if (k != j) out.Q(k, j) = out.Q(j, k);
    }
    for (int l = 0; l < nm; ++l) {
      if (contraction == nullptr) {
        put(Rv[j][l], Rd[j][l], nullptr, out.R(j, l));
      } else {
        out.R(j, l).value() = Rv[j][l];
        out.R(j, l).derivatives().resize(0);
      }
    }
    if (with_gap) put(Sv[j], Sd[j], Sn[j], out.S(j));
  }
  out.Rz.resize(n_c, contraction != nullptr ? nm : 0);
  for (int a = 0; a < n_c; ++a)
    for (int l = 0; l < nm; ++l) {
      double v = 0.0;
      for (int j = 0; j < ns; ++j) v += contraction->y[a * ns + j] * Rv[j][l];
      put(v, Rzd[a][l], nullptr, out.Rz(a, l));
    }
}

void seed_normals(std::span<const Vec3> normals, int offset, int n_derivatives,
                  std::span<Vec3T<AD>> out) {
  MORTISE_ASSERT(out.size() >= normals.size(), "seed_normals: output too small");
  for (std::size_t i = 0; i < normals.size(); ++i)
    for (int c = 0; c < 3; ++c)
      out[i][c] = ad_variable(normals[i][c], n_derivatives, offset + 3 * static_cast<int>(i) + c);
}

template void pair_integrals(const Face<double>&, const Face<double>&, MultiplierKind,
                             std::span<const MortarPoint<double>>, std::span<const Vec3T<double>>,
                             PairIntegrals<double>&);
template void pair_integrals(const Face<AD>&, const Face<AD>&, MultiplierKind,
                             std::span<const MortarPoint<AD>>, std::span<const Vec3T<AD>>,
                             PairIntegrals<AD>&);

}  // namespace mortise::mortar
