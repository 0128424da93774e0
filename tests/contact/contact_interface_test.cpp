// ContactInterface on its own (no run, no solver): a 0.6 x 0.6 block (2 x 2 hex8 faces, the
// slave) over or pressed into a 1 x 1 block (3 x 3 faces, the master). What the interface
// decides and hands to the system, against what the constraint means:
//   - the active set (open above the master, closed when pressed), the nodal and weighted gaps;
//   - the saddle-point blocks: the normal rows impose c (g + dg du) with g_j = -delta D_jj, the
//     D_jj summing to the covered area, and a rigid translation of both bodies leaves every
//     gap unchanged (dg sums to zero per direction);
//   - the condensed rows: one normal row per active node with the same c g;
//   - forces: a uniform multiplier gives a slave force of p times the area and a master force
//     that balances it (sum rule D = M);
//   - recover(), commit() / reset(), snapshot() / restore(), and the overlap test.
#include "mortise/contact/contact_interface.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "mortise/mesh/box_generator.h"
#include "mortise/mesh/merge.h"

namespace mortise::contact {
namespace {

constexpr double area = 0.36;  // the slave face, all of it over the master

/// The two blocks, the upper one `gap` above the lower one's top.
mesh::Mesh two_blocks(double gap) {
  mesh::Mesh m;
  mesh::BoxSpec lower;
  lower.min = Vec3(0, 0, -0.5);
  lower.max = Vec3(1, 1, 0);
  lower.divisions = {3, 3, 1};
  mesh::append_mesh(m, mesh::generate_box(lower), "lower.");
  mesh::BoxSpec upper;
  upper.min = Vec3(0.2, 0.2, gap);
  upper.max = Vec3(0.8, 0.8, gap + 0.5);
  upper.divisions = {2, 2, 1};
  mesh::append_mesh(m, mesh::generate_box(upper), "upper.");
  return m;
}

const mesh::SideSet* side(const mesh::Mesh& m, const std::string& name) {
  for (const mesh::SideSet& s : m.side_sets)
    if (s.name == name) return &s;
  ADD_FAILURE() << "no side set " << name;
  return nullptr;
}

ContactSpec spec_of(const mesh::Mesh& m, solver::ConstraintSolution solution) {
  ContactSpec spec;
  spec.name = "c";
  spec.slave = {side(m, "upper.zmin")};
  spec.master = {side(m, "lower.zmax")};
  spec.solution = solution;
  spec.settings.formulation = Formulation::mortar;
  spec.reference_modulus = 1000.0;
  return spec;
}

/// Displacements moving the upper block (the nodes after the lower block's 4 x 4 x 2) by dz.
std::vector<double> upper_moved(const mesh::Mesh& m, double dz) {
  std::vector<double> u(m.coordinates.size(), 0.0);
  for (Index n = 32; n < m.n_nodes(); ++n) u[3 * n + 2] = dz;
  return u;
}

struct Fixture {
  mesh::Mesh mesh;
  std::vector<unsigned char> prescribed;
  ContactInterface contact;
  Fixture(double gap, solver::ConstraintSolution solution)
      : mesh(two_blocks(gap)),
        prescribed(static_cast<std::size_t>(mesh.n_nodes()), 0),
        contact(mesh, spec_of(mesh, solution), prescribed) {}
  bool is_slave(Index node) const {
    const std::vector<Index>& s = contact.surfaces().slave_nodes;
    return std::find(s.begin(), s.end(), node) != s.end();
  }
};

TEST(ContactInterface, OpenAboveTheMasterClosedWhenPressed) {
  const double gap = 0.05, delta = 0.01;
  Fixture f(gap, solver::ConstraintSolution::condensation);
  ASSERT_EQ(f.contact.n_slave(), 9);
  EXPECT_EQ(f.contact.formulation(), Formulation::mortar);
  f.contact.evaluate(std::vector<double>(f.mesh.coordinates.size(), 0.0), {});
  EXPECT_EQ(f.contact.last_change().n_active, 0);
  const ContactState open = f.contact.state();
  for (Index j = 0; j < 9; ++j) {
    EXPECT_NEAR(open.normal_gap[j], gap, 1e-13);
    EXPECT_NEAR(open.mortar_gap[j], gap, 1e-13);
    EXPECT_FALSE(open.active[j]);
  }
  EXPECT_EQ(open.total_slave_force.norm(), 0.0);

  f.contact.evaluate(upper_moved(f.mesh, -(gap + delta)), {});
  const ContactInterface::ActiveSetChange change = f.contact.last_change();
  EXPECT_EQ(change.n_active, 9);
  EXPECT_EQ(change.added, 9);
  EXPECT_TRUE(f.contact.active_set_changed());
  const ContactState pressed = f.contact.state();
  double weighted = 0.0;
  for (Index j = 0; j < 9; ++j) {
    EXPECT_NEAR(pressed.normal_gap[j], -delta, 1e-13);
    EXPECT_NEAR(pressed.mortar_gap[j], -delta, 1e-13);
    EXPECT_NEAR(pressed.normal[j].z(), -1.0, 1e-14);  // outward from the slave body
    weighted += pressed.weighted_gap[j];
  }
  EXPECT_NEAR(weighted, -delta * area, 1e-14);
  EXPECT_NEAR(pressed.max_penetration, delta, 1e-13);
}

TEST(ContactInterface, SaddleBlocksImposeTheWeightedGapAndAreTranslationInvariant) {
  const double delta = 0.01;
  Fixture f(0.0, solver::ConstraintSolution::saddle_point);
  EXPECT_EQ(f.contact.n_multipliers(), 27);
  f.contact.evaluate(upper_moved(f.mesh, -delta), std::vector<double>(27, 0.0));
  ASSERT_EQ(f.contact.last_change().n_active, 9);
  SaddleBlocks b;
  f.contact.saddle_blocks(b);
  ASSERT_EQ(b.r_z.size(), 27u);
  const double c = f.contact.c_n();  // surface nodes: c_n itself
  double sum_gap = 0.0;
  for (Index j = 0; j < 9; ++j) {
    sum_gap += b.r_z[3 * j] / c;
    EXPECT_NEAR(b.r_z[3 * j + 1], 0.0, 1e-14);  // z = 0: no tangential residual
    EXPECT_NEAR(b.r_z[3 * j + 2], 0.0, 1e-14);
  }
  EXPECT_NEAR(sum_gap, -delta * area, 1e-13);
  // Per normal row: the derivative summed over the z dofs of the slave is D_jj (the gap grows
  // as the slave moves up, g = n_master . (x_s - x_m)), over all z dofs zero (both bodies
  // moved together), and over the x and y dofs zero (flat faces: sliding changes no gap).
  std::vector<double> slave_z(9, 0.0);
  std::vector<Vec3> all(9, Vec3::Zero());
  for (const Triplet& t : b.Cu) {
    if (t.row() % 3 != 0) continue;
    const Index j = t.row() / 3;
    const Index node = t.col() / 3;
    all[j][t.col() % 3] += t.value() / c;
    if (t.col() % 3 == 2 && f.is_slave(node)) slave_z[j] += t.value() / c;
  }
  const double D_sum = std::accumulate(slave_z.begin(), slave_z.end(), 0.0);
  EXPECT_NEAR(D_sum, area, 1e-13);
  for (Index j = 0; j < 9; ++j) {
    EXPECT_GT(slave_z[j], 0.0) << j;
    EXPECT_NEAR(all[j].norm(), 0.0, 1e-13) << j;
  }
}

TEST(ContactInterface, AUniformMultiplierGivesBalancedForces) {
  const double p = 2.5;
  Fixture f(0.0, solver::ConstraintSolution::saddle_point);
  std::vector<double> z(27, 0.0);
  for (Index j = 0; j < 9; ++j) z[3 * j + 2] = -p;  // the slave is pushed up: z = -traction
  f.contact.evaluate(upper_moved(f.mesh, -1e-3), z);
  std::vector<double> r(f.mesh.coordinates.size(), 0.0);
  f.contact.add_residual_forces(r);
  Vec3 slave = Vec3::Zero(), master = Vec3::Zero();
  for (Index n = 0; n < f.mesh.n_nodes(); ++n) {
    const Vec3 v(r[3 * n], r[3 * n + 1], r[3 * n + 2]);
    (f.is_slave(n) ? slave : master) += v;
  }
  // The residual carries +B^T z: D^T z on the slave nodes, -M^T z on the master nodes.
  EXPECT_NEAR(slave.z(), -p * area, 1e-12);
  EXPECT_NEAR((slave + master).norm(), 0.0, 1e-12);
  const ContactState s = f.contact.state();
  EXPECT_NEAR(s.total_slave_force.z(), p * area, 1e-12);
  EXPECT_NEAR((s.total_slave_force + s.total_master_force).norm(), 0.0, 1e-12);
  for (Index j = 0; j < 9; ++j) EXPECT_NEAR(s.pressure[j], p, 1e-12) << j;  // compression
}

TEST(ContactInterface, CondensedNormalRowsAndRecoveredMultipliers) {
  const double delta = 0.01, p = 3.0;
  Fixture f(0.0, solver::ConstraintSolution::condensation);
  EXPECT_EQ(f.contact.n_multipliers(), 0);
  f.contact.evaluate(upper_moved(f.mesh, -delta), {});
  ASSERT_EQ(f.contact.last_change().n_active, 9);
  RowOperator rows;
  f.contact.condensation(rows);
  ASSERT_EQ(rows.e.size(), 9u);  // one normal row per active node
  double sum = 0.0;
  for (const auto& [row, value] : rows.e) {
    EXPECT_EQ(row % 3, 2) << "the normal row is the z row";
    sum += value / f.contact.c_n();
  }
  EXPECT_NEAR(sum, -delta * area, 1e-13);
  // recover(): z_j = -(1 / D_jj) y_j with y = R + K du at the slave dofs; y_j = p D_jj gives
  // z = -p at every node.
  const ContactState before = f.contact.state();
  std::vector<double> D(9, 0.0);
  for (Index j = 0; j < 9; ++j) D[j] = before.weighted_gap[j] / -delta;
  std::vector<double> y(f.mesh.coordinates.size(), 0.0);
  for (Index j = 0; j < 9; ++j) y[3 * f.contact.surfaces().slave_nodes[j] + 2] = p * D[j];
  f.contact.recover(y);
  const ContactState after = f.contact.state();
  for (Index j = 0; j < 9; ++j) {
    EXPECT_NEAR(after.multiplier[j].z(), -p, 1e-12) << j;
    EXPECT_NEAR(after.multiplier[j].head<2>().norm(), 0.0, 1e-14) << j;
  }
}

TEST(ContactInterface, ResetReturnsToTheCommittedStepAndASnapshotRestoresIt) {
  const double delta = 0.01;
  Fixture f(0.0, solver::ConstraintSolution::condensation);
  f.contact.evaluate(upper_moved(f.mesh, -delta), {});
  ASSERT_EQ(f.contact.last_change().n_active, 9);
  f.contact.commit();
  const ContactInterface::Snapshot snapshot = f.contact.snapshot();
  f.contact.evaluate(upper_moved(f.mesh, 0.05), {});  // lifted off: every node opens
  EXPECT_EQ(f.contact.last_change().n_active, 0);
  EXPECT_EQ(f.contact.last_change().removed, 9);
  f.contact.reset();
  EXPECT_EQ(f.contact.last_change().n_active, 9);

  Fixture g(0.0, solver::ConstraintSolution::condensation);
  EXPECT_EQ(g.contact.last_change().n_active, 0);
  g.contact.restore(snapshot);
  EXPECT_EQ(g.contact.last_change().n_active, 9);
  const ContactInterface::Snapshot again = g.contact.snapshot();
  EXPECT_EQ(again.active, snapshot.active);
  EXPECT_EQ(again.evaluated, snapshot.evaluated);
  ContactInterface::Snapshot wrong = snapshot;
  wrong.z.pop_back();
  EXPECT_THROW(g.contact.restore(wrong), Error);
}

TEST(ContactInterface, OverlapNamesTheDeepestNode) {
  Fixture f(0.0, solver::ConstraintSolution::condensation);
  EXPECT_TRUE(f.contact.overlap(upper_moved(f.mesh, -0.01)).empty());  // within 0.1 h
  const std::string message = f.contact.overlap(upper_moved(f.mesh, -0.2));
  EXPECT_NE(message.find("9 slave node(s) deeper than"), std::string::npos) << message;
  EXPECT_NE(message.find("lies 0.2 behind the master side 'lower.zmax'"), std::string::npos)
      << message;
}

}  // namespace
}  // namespace mortise::contact
