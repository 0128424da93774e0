// FrictionLaw (Coulomb and Tresca) on its own, on the toy node of toy_node.h (smooth normal, gap,
// frame and weighted slip of the displacements, their derivative rows by central differences):
//   - the rows linearise their own values, a = dR/dz and b = dR/du against central differences,
//     for stick and slip, Coulomb and Tresca (the status held fixed);
//   - mu = 0 gives FrictionlessLaw's rows bit for bit;
//   - a state on the Coulomb cone (tangential traction mu z_n along the slip) solves the slip
//     rows to round-off, a state without slip inside the cone solves the stick rows, and the
//     status says so.
#include "mortise/contact/friction_law.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "toy_node.h"

namespace mortise::contact {
namespace {

using toy::b_entry;
using toy::Displacement;
using toy::node_at;

const Displacement u0 = {0.01, -0.02, 0.03, -0.01, 0.02, 0.005};
constexpr double c = 250.0;

FrictionParameters coulomb(double mu) {
  FrictionParameters p;
  p.mu = mu;
  p.c_t = 40.0;
  p.c_hat = 30.0;
  return p;
}

FrictionParameters tresca(double bound) {
  FrictionParameters p;
  p.kind = FrictionParameters::Kind::tresca;
  p.bound = bound;
  p.c_t = 40.0;
  return p;
}

/// Checks a and b of every row against central differences of R with the status fixed.
void expect_linearised(const FrictionLaw& law, const Vec3& z, double slip_scale,
                       FrictionStatus status, const std::string& what) {
  const toy::Node n0 = node_at(u0, slip_scale);
  NodeRows rows;
  law.rows(n0.g, 0, z, c, n0.slip, status, rows);
  const double h = 1e-6;
  for (int m = 0; m < 3; ++m) {
    NodeRows p, q;
    law.rows(n0.g, 0, z + h * Vec3::Unit(m), c, n0.slip, status, p);
    law.rows(n0.g, 0, z - h * Vec3::Unit(m), c, n0.slip, status, q);
    for (int k = 0; k < 3; ++k) {
      const double fd = (p.row[k].R - q.row[k].R) / (2 * h);
      EXPECT_NEAR(rows.row[k].a[m], fd, 1e-7 * std::max(1.0, std::abs(fd)))
          << what << ": row " << k << " multiplier component " << m;
    }
  }
  for (int d = 0; d < 6; ++d) {
    Displacement up = u0, um = u0;
    up[d] += 1e-5;
    um[d] -= 1e-5;
    const toy::Node np = node_at(up, slip_scale), nm = node_at(um, slip_scale);
    NodeRows p, q;
    law.rows(np.g, 0, z, c, np.slip, status, p);
    law.rows(nm.g, 0, z, c, nm.slip, status, q);
    for (int k = 0; k < 3; ++k) {
      const double fd = (p.row[k].R - q.row[k].R) / 2e-5;
      EXPECT_NEAR(b_entry(rows.row[k], d), fd, 1e-6 * std::max(1.0, std::abs(fd)))
          << what << ": row " << k << " dof " << d;
    }
  }
}

TEST(FrictionLaw, SlipRowsLineariseTheirValues) {
  const FrictionLaw law(coulomb(0.3));
  const Vec3 z(0.3, -0.4, 1.1);
  expect_linearised(law, z, 1.0, FrictionStatus::slip, "coulomb slip");
  expect_linearised(FrictionLaw(tresca(0.2)), z, 1.0, FrictionStatus::slip, "tresca slip");
}

TEST(FrictionLaw, StickRowsLineariseTheirValues) {
  const Vec3 z(0.3, -0.4, 1.1);
  expect_linearised(FrictionLaw(coulomb(0.3)), z, 1.0, FrictionStatus::stick, "coulomb stick");
  expect_linearised(FrictionLaw(tresca(0.2)), z, 1.0, FrictionStatus::stick, "tresca stick");
  const toy::Node n0 = node_at(u0);
  NodeRows rows;
  FrictionLaw(coulomb(0.3)).rows(n0.g, 0, z, c, n0.slip, FrictionStatus::stick, rows);
  for (int k = 1; k <= 2; ++k) {
    EXPECT_EQ(rows.row[k].kind, LawRow::Kind::gap);
    const Vec3& t = k == 1 ? n0.g.frame[0].t1 : n0.g.frame[0].t2;
    EXPECT_NEAR(rows.row[k].R, c * t.dot(n0.slip.w), 1e-14);
    EXPECT_EQ(rows.row[k].a, Vec3::Zero());
  }
}

TEST(FrictionLaw, WithoutFrictionTheRowsAreTheFrictionlessOnes) {
  const toy::Node n0 = node_at(u0);
  const Vec3 z(0.3, -0.4, 1.1);
  for (const FrictionParameters& p : {coulomb(0.0), tresca(0.0)})
    for (bool active : {true, false}) {
      NodeRows frictionless, frictional;
      FrictionlessLaw::rows(n0.g, 0, z, c, active, frictionless);
      const FrictionLaw law(p);
      const FrictionStatus status = active ? law.status(n0.g, 0, z, n0.slip) : FrictionStatus::open;
      EXPECT_EQ(status, active ? FrictionStatus::slip : FrictionStatus::open);
      law.rows(n0.g, 0, z, c, n0.slip, status, frictional);
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(frictional.row[k].kind, frictionless.row[k].kind);
        EXPECT_EQ(frictional.row[k].R, frictionless.row[k].R);
        EXPECT_EQ(frictional.row[k].a, frictionless.row[k].a);
        EXPECT_EQ(frictional.row[k].b.dof, frictionless.row[k].b.dof);
        EXPECT_EQ(frictional.row[k].b.value, frictionless.row[k].b.value);
      }
    }
}

TEST(FrictionLaw, AStateOnTheCoulombConeSolvesTheSlipRows) {
  const toy::Node n0 = node_at(u0);
  const ContactGeometry& g = n0.g;
  const double mu = 0.3;
  const FrictionLaw law(coulomb(mu));
  // Normal traction 2, tangential traction xi along the slip's tangential direction.
  const Vec3& n = g.normal[0];
  const Vec3 w_tau = n0.slip.w - n.dot(n0.slip.w) * n;
  ASSERT_GT(w_tau.norm(), 1e-3);
  const double xi = mu * (2.0 - law.parameters().c_hat * g.gap[0]);
  ASSERT_GT(xi, 0.0);
  const Vec3 z = 2.0 * n + xi * w_tau.normalized();
  EXPECT_EQ(law.status(g, 0, z, n0.slip), FrictionStatus::slip);
  NodeRows rows;
  law.rows(g, 0, z, c, n0.slip, FrictionStatus::slip, rows);
  EXPECT_NEAR(rows.row[1].R, 0.0, 1e-14);
  EXPECT_NEAR(rows.row[2].R, 0.0, 1e-14);
  // The same traction with a smaller coefficient exceeds the cone: the rows are not solved.
  NodeRows less;
  FrictionLaw(coulomb(0.5 * mu)).rows(g, 0, z, c, n0.slip, FrictionStatus::slip, less);
  EXPECT_GT(std::hypot(less.row[1].R, less.row[2].R), 0.1 * xi);
}

TEST(FrictionLaw, NoSlipInsideTheConeSticks) {
  const toy::Node n0 = node_at(u0, 0.0);  // w = 0: the node has not moved in the step
  const ContactGeometry& g = n0.g;
  const FrictionLaw law(coulomb(0.3));
  const Vec3& n = g.normal[0];
  const double xi = law.bound(2.0 * n, n, g.gap[0]);
  const Vec3 inside = 2.0 * n + 0.5 * xi * g.frame[0].t1;
  EXPECT_EQ(law.status(g, 0, inside, n0.slip), FrictionStatus::stick);
  NodeRows rows;
  law.rows(g, 0, inside, c, n0.slip, FrictionStatus::stick, rows);
  EXPECT_EQ(rows.row[1].R, 0.0);
  EXPECT_EQ(rows.row[2].R, 0.0);
  const Vec3 outside = 2.0 * n + 1.5 * xi * g.frame[0].t1;
  EXPECT_EQ(law.status(g, 0, outside, n0.slip), FrictionStatus::slip);
  // Tresca: the bound alone decides.
  const FrictionLaw bounded(tresca(0.2));
  EXPECT_EQ(bounded.status(g, 0, 2.0 * n + 0.19 * g.frame[0].t2, n0.slip), FrictionStatus::stick);
  EXPECT_EQ(bounded.status(g, 0, 2.0 * n + 0.21 * g.frame[0].t2, n0.slip), FrictionStatus::slip);
}

}  // namespace
}  // namespace mortise::contact
