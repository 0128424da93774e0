#include "mortise/contact/friction_law.h"

#include <algorithm>
#include <cmath>

namespace mortise::contact {
namespace {

/// A scalar of the node's state with its linearisation: value + a . dz + b . du.
struct Form {
  double value = 0;
  Vec3 a = Vec3::Zero();
  SparseRow b;

  /// this += s f
  void add(const Form& f, double s) {
    value += s * f.value;
    a += s * f.a;
    for (std::size_t k = 0; k < f.b.dof.size(); ++k) b.add(f.b.dof[k], s * f.b.value[k]);
  }
};

/// q . z with q a unit vector of the frame (q = n, t1 or t2; `which` selects its derivative
/// blocks): a = q, b = z^T dq.
Form projected_multiplier(const ContactGeometry& g, Index j, const Vec3& q, int which,
                          const Vec3& z) {
  Form f;
  f.value = q.dot(z);
  f.a = q;
  for (const ContactGeometry::FrameDerivative& d : g.dframe[j]) {
    const Mat3& dq = which == 0 ? d.dn : which == 1 ? d.dt1 : d.dt2;
    const Eigen::RowVector3d zdq = z.transpose() * dq;
    for (int c = 0; c < 3; ++c)
      if (zdq[c] != 0.0) f.b.add(3 * d.node + c, zdq[c]);
  }
  return f;
}

/// t_k . w (k = 1, 2): b = t_k^T dw + w^T dt_k.
Form projected_slip(const ContactGeometry& g, Index j, int k, const SlipState& slip) {
  const Vec3& t = k == 1 ? g.frame[j].t1 : g.frame[j].t2;
  Form f;
  f.value = t.dot(slip.w);
  for (int c = 0; c < 3; ++c)
    if (t[c] != 0.0)
      for (std::size_t m = 0; m < slip.dw[c].dof.size(); ++m)
        f.b.add(slip.dw[c].dof[m], t[c] * slip.dw[c].value[m]);
  for (const ContactGeometry::FrameDerivative& d : g.dframe[j]) {
    const Mat3& dt = k == 1 ? d.dt1 : d.dt2;
    const Eigen::RowVector3d wdt = slip.w.transpose() * dt;
    for (int c = 0; c < 3; ++c)
      if (wdt[c] != 0.0) f.b.add(3 * d.node + c, wdt[c]);
  }
  return f;
}

/// v_k = t_k . z + c_t t_k . w.
std::array<Form, 2> trial(const ContactGeometry& g, Index j, const Vec3& z, const SlipState& slip,
                          double c_t) {
  std::array<Form, 2> v;
  for (int k = 1; k <= 2; ++k) {
    Form& f = v[k - 1];
    f = projected_multiplier(g, j, k == 1 ? g.frame[j].t1 : g.frame[j].t2, k, z);
    f.add(projected_slip(g, j, k, slip), c_t);
  }
  return v;
}

void write(const Form& f, LawRow::Kind kind, LawRow& row) {
  row.kind = kind;
  row.R = f.value;
  row.a = f.a;
  row.b = f.b;
  row.b.compress();
}

}  // namespace

FrictionStatus FrictionLaw::status(const ContactGeometry& g, Index j, const Vec3& z,
                                   const SlipState& slip) const {
  const double xi = bound(z, g.normal[j], g.gap[j]);
  if (!(xi > 0.0)) return FrictionStatus::slip;
  const std::array<Form, 2> v = trial(g, j, z, slip, p_.c_t);
  const double length = std::hypot(v[0].value, v[1].value);
  return length < xi ? FrictionStatus::stick : FrictionStatus::slip;
}

void FrictionLaw::rows(const ContactGeometry& g, Index j, const Vec3& z, double c,
                       const SlipState& slip, FrictionStatus status, NodeRows& out) const {
  const double xi = bound(z, g.normal[j], g.gap[j]);
  // Open, or no tangential resistance (mu = 0, a zero bound, or a normal multiplier in tension
  // during the iterations: xi = max(0, .) = 0): the frictionless rows.
  if (status == FrictionStatus::open || !(xi > 0.0)) {
    FrictionlessLaw::rows(g, j, z, c, status != FrictionStatus::open, out);
    return;
  }
  FrictionlessLaw::rows(g, j, z, c, true, out);  // the normal row
  if (status == FrictionStatus::stick) {
    // c u_k = 0: no slip in the step.
    for (int k = 1; k <= 2; ++k) {
      Form u;
      u.add(projected_slip(g, j, k, slip), c);
      write(u, LawRow::Kind::gap, out.row[k]);
    }
    return;
  }
  // Slip: z_k - xi e_k = 0, e = v / |v|, de = (I - e e^T) / |v| dv.
  const std::array<Form, 2> v = trial(g, j, z, slip, p_.c_t);
  const double length = std::hypot(v[0].value, v[1].value);
  const double e[2] = {v[0].value / length, v[1].value / length};
  Form dxi;  // d xi (Coulomb: mu (dz_n - c_hat dg); Tresca: 0)
  if (p_.kind == FrictionParameters::Kind::coulomb) {
    dxi.add(projected_multiplier(g, j, g.normal[j], 0, z), p_.mu);
    Form gap;
    gap.value = g.gap[j];
    gap.b = g.dgap[j];
    dxi.add(gap, -p_.mu * p_.c_hat);
  }
  for (int k = 1; k <= 2; ++k) {
    Form r = projected_multiplier(g, j, k == 1 ? g.frame[j].t1 : g.frame[j].t2, k, z);
    r.value -= xi * e[k - 1];
    // - e_k dxi
    Form scaled_dxi;
    scaled_dxi.add(dxi, -e[k - 1]);
    scaled_dxi.value = 0.0;
    r.add(scaled_dxi, 1.0);
    // - xi de_k = - xi / |v| sum_l (delta_kl - e_k e_l) dv_l
    for (int l = 0; l < 2; ++l) {
      const double coefficient = -xi / length * ((k - 1 == l ? 1.0 : 0.0) - e[k - 1] * e[l]);
      Form dv = v[l];
      dv.value = 0.0;
      r.add(dv, coefficient);
    }
    write(r, LawRow::Kind::multiplier, out.row[k]);
  }
}

}  // namespace mortise::contact
