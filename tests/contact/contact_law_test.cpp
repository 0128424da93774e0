// FrictionlessLaw on its own, on the toy node of toy_node.h (one slave and one master node, a
// smooth geometry of the displacements with derivative rows by central differences): the law's
// rows must be their linearisation: a = dR/dz and b = dR/du against central differences
// of the rows' own values R, and the values themselves what the law says (c g, t_k . z, z_c).
// Also the status: the NCP D z_n - c g decides, the previous status is kept inside the round-off
// band, the first evaluation uses g / D.
#include "mortise/contact/contact_law.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "toy_node.h"

namespace mortise::contact {
namespace {

using toy::b_entry;
using toy::D;
using toy::geometry_at;

const std::array<double, 6> u0 = {0.01, -0.02, 0.03, -0.01, 0.02, 0.005};
const Vec3 z0(0.3, -0.4, 1.1);
constexpr double c = 250.0;

TEST(FrictionlessLaw, ActiveRowsAreTheConditionsAtTheState) {
  const ContactGeometry g = geometry_at(u0);
  NodeRows rows;
  FrictionlessLaw::rows(g, 0, z0, c, true, rows);
  EXPECT_EQ(rows.row[0].kind, LawRow::Kind::gap);
  EXPECT_EQ(rows.row[1].kind, LawRow::Kind::multiplier);
  EXPECT_EQ(rows.row[2].kind, LawRow::Kind::multiplier);
  EXPECT_DOUBLE_EQ(rows.row[0].R, c * g.gap[0]);
  EXPECT_DOUBLE_EQ(rows.row[1].R, g.frame[0].t1.dot(z0));
  EXPECT_DOUBLE_EQ(rows.row[2].R, g.frame[0].t2.dot(z0));
  // The rows are independent conditions: gap, and two tangents orthogonal to the normal.
  EXPECT_NEAR(g.frame[0].t1.dot(g.normal[0]), 0.0, 1e-15);
  EXPECT_NEAR(g.frame[0].t2.dot(g.normal[0]), 0.0, 1e-15);
}

TEST(FrictionlessLaw, RowsLineariseTheirValues) {
  const ContactGeometry g = geometry_at(u0);
  NodeRows rows;
  FrictionlessLaw::rows(g, 0, z0, c, true, rows);
  const double h = 1e-6;
  // a = dR/dz.
  for (int m = 0; m < 3; ++m) {
    NodeRows p, q;
    FrictionlessLaw::rows(g, 0, z0 + h * Vec3::Unit(m), c, true, p);
    FrictionlessLaw::rows(g, 0, z0 - h * Vec3::Unit(m), c, true, q);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(rows.row[k].a[m], (p.row[k].R - q.row[k].R) / (2 * h), 1e-8)
          << "row " << k << " multiplier component " << m;
  }
  // b = dR/du, against the rows of the geometry at perturbed displacements.
  double largest = 0.0;
  for (int k = 0; k < 3; ++k)
    for (double v : rows.row[k].b.value) largest = std::max(largest, std::abs(v));
  ASSERT_GT(largest, 0.0);
  for (int d = 0; d < 6; ++d) {
    std::array<double, 6> up = u0, um = u0;
    up[d] += 1e-5;
    um[d] -= 1e-5;
    NodeRows p, q;
    FrictionlessLaw::rows(geometry_at(up), 0, z0, c, true, p);
    FrictionlessLaw::rows(geometry_at(um), 0, z0, c, true, q);
    for (int k = 0; k < 3; ++k) {
      const double fd = (p.row[k].R - q.row[k].R) / 2e-5;
      EXPECT_NEAR(b_entry(rows.row[k], d), fd, 1e-6 * std::max(1.0, std::abs(fd)))
          << "row " << k << " dof " << d;
    }
  }
}

TEST(FrictionlessLaw, OpenRowsSetTheMultiplierToZero) {
  const ContactGeometry g = geometry_at(u0);
  NodeRows rows;
  FrictionlessLaw::rows(g, 0, z0, c, true, rows);  // rows in use: the open rows clear them
  FrictionlessLaw::rows(g, 0, z0, c, false, rows);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(rows.row[k].kind, LawRow::Kind::multiplier);
    EXPECT_EQ(rows.row[k].a, Vec3::Unit(k));
    EXPECT_EQ(rows.row[k].R, z0[k]);
    EXPECT_TRUE(rows.row[k].b.dof.empty());
  }
}

TEST(FrictionlessLaw, StatusFollowsTheComplementarityFunction) {
  const double h = 0.1;
  NodeState s;
  s.D = D;
  s.normal = Vec3::UnitZ();
  s.c = c;
  // Pressed (positive pressure, zero gap) and penetrating (negative gap): active.
  s.z = Vec3(0, 0, 1.0);
  s.gap = 0.0;
  EXPECT_TRUE(FrictionlessLaw::active(s, h, false));
  s.z.setZero();
  s.gap = -1e-3 * D;
  EXPECT_TRUE(FrictionlessLaw::active(s, h, false));
  // Open gap, no pressure; tension with closed gap: inactive.
  s.gap = 1e-3 * D;
  EXPECT_FALSE(FrictionlessLaw::active(s, h, true));
  s.gap = 0.0;
  s.z = Vec3(0, 0, -1.0);
  EXPECT_FALSE(FrictionlessLaw::active(s, h, true));
  // Inside the round-off band (NCP ~ 1e-12 of c h D): the previous status stays.
  s.z.setZero();
  s.gap = 1e-13 * h * D;  // NCP = -1e-13 c h D, |NCP| < 1e-10 c h D
  EXPECT_TRUE(FrictionlessLaw::active(s, h, true));
  EXPECT_FALSE(FrictionlessLaw::active(s, h, false));
  s.gap = -1e-13 * h * D;
  EXPECT_TRUE(FrictionlessLaw::active(s, h, true));
  EXPECT_FALSE(FrictionlessLaw::active(s, h, false));
  // Just outside it the NCP decides.
  s.gap = 1e-9 * h * D;
  EXPECT_FALSE(FrictionlessLaw::active(s, h, true));
  // First evaluation: the gap over D against the initial-gap tolerance.
  s.gap = 0.5e-3 * D;
  EXPECT_TRUE(FrictionlessLaw::initially_active(s, 1e-3));
  EXPECT_FALSE(FrictionlessLaw::initially_active(s, 1e-4));
}

}  // namespace
}  // namespace mortise::contact
