#pragma once
// One slave node (node 0) and one master node (node 1) with a smooth toy geometry of the
// displacements u (6 dofs), for the contact laws' tests: normal n(u) = normalise(x_m - x_s + w0),
// weighted gap g(u) = D n . (x_m - x_s), the tangent frame of n with a fixed axis, and a weighted
// slip increment w(u) = D (x_s - x_s^n) - 0.8 D (x_m - x_m^n) against fixed previous positions.
// The geometry's derivative rows (dg/du, dn, dt1, dt2, dw/du) come from central differences of
// those functions, so that a law's rows can be checked against central differences of its own
// values.
#include <array>

#include "mortise/contact/contact_geometry.h"
#include "mortise/contact/friction_law.h"

namespace mortise::contact::toy {

constexpr double D = 0.37;
inline const Vec3 axis = Vec3::UnitX();
using Displacement = std::array<double, 6>;

struct Values {
  Vec3 n;
  double gap;
  TangentFrame frame;
  Vec3 w;
};

inline Values values_at(const Displacement& u, double slip_scale = 1.0) {
  const Vec3 xs = Vec3(0.1, 0.2, 0.05) + Vec3(u[0], u[1], u[2]);
  const Vec3 xm = Vec3(0.15, 0.1, -0.02) + Vec3(u[3], u[4], u[5]);
  const Vec3 d = xm - xs;
  Values t;
  t.n = (d + Vec3(0.2, -0.1, 1.0)).normalized();
  t.gap = D * t.n.dot(d);
  t.frame = tangent_frame(t.n, axis);
  t.w = slip_scale * D * ((xs - Vec3(0.09, 0.21, 0.05)) - 0.8 * (xm - Vec3(0.16, 0.1, -0.02)));
  return t;
}

/// The geometry of the node at u with its derivative rows, and its slip state.
struct Node {
  ContactGeometry g;
  SlipState slip;
};

inline Node node_at(const Displacement& u, double slip_scale = 1.0) {
  const Values t = values_at(u, slip_scale);
  Node out;
  ContactGeometry& g = out.g;
  g.D = {D};
  g.gap = {t.gap};
  g.normal = {t.n};
  g.averaged_normal = {t.n};
  g.frame = {t.frame};
  g.dgap.resize(1);
  g.dframe.resize(1);
  out.slip.w = t.w;
  const double h = 1e-6;
  for (int node = 0; node < 2; ++node) {
    ContactGeometry::FrameDerivative fd;
    fd.node = node;
    for (int c = 0; c < 3; ++c) {
      Displacement up = u, um = u;
      up[3 * node + c] += h;
      um[3 * node + c] -= h;
      const Values p = values_at(up, slip_scale), m = values_at(um, slip_scale);
      g.dgap[0].add(3 * node + c, (p.gap - m.gap) / (2 * h));
      fd.dn.col(c) = (p.n - m.n) / (2 * h);
      fd.dt1.col(c) = (p.frame.t1 - m.frame.t1) / (2 * h);
      fd.dt2.col(c) = (p.frame.t2 - m.frame.t2) / (2 * h);
      for (int r = 0; r < 3; ++r) out.slip.dw[r].add(3 * node + c, (p.w[r] - m.w[r]) / (2 * h));
    }
    g.dframe[0].push_back(fd);
  }
  return out;
}

inline ContactGeometry geometry_at(const Displacement& u) {
  return node_at(u).g;
}

/// The entry of a row's b at dof (duplicates summed).
inline double b_entry(const LawRow& row, Index dof) {
  double v = 0.0;
  for (std::size_t k = 0; k < row.b.dof.size(); ++k)
    if (row.b.dof[k] == dof) v += row.b.value[k];
  return v;
}

}  // namespace mortise::contact::toy
