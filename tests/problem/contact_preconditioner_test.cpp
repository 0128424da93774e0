#include "mortise/problem/contact_preconditioner.h"

#include "mortise/solver/gmres.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace mortise::problem {
namespace {

// A symmetric positive definite "structure" on n_nodes nodes (3 dofs each), banded like a
// mesh's stiffness.
fem::SparseMatrix structure(Index n_nodes, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const Index n = 3 * n_nodes;
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index j = std::max<Index>(0, i - 7); j <= i; ++j) G(i, j) = u(rng);
  const Eigen::MatrixXd K = G * G.transpose() + Eigen::MatrixXd::Identity(n, n);
  return K.sparseView();
}

Vec3 unit(const Vec3& v) {
  return v.normalized();
}

// The condensed contact system with the geometry held fixed, written out densely from its
// definition (contact_interface.cpp, condensation()): A = L K + G, then the prescribed rows and
// columns replaced by the identity, as Newton does. Prescribed slave components keep their
// rows and are not passed to the masters.
Eigen::MatrixXd fixed_geometry_system(const fem::SparseMatrix& K,
                                      const std::vector<char>& prescribed,
                                      const std::vector<ContactPreconditioner::Row>& rows) {
  const Index n = K.rows();
  Eigen::MatrixXd L = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n);
  for (const auto& row : rows) {
    const Index rn = row.dof[row.frame.slot[0]];
    L.row(rn).setZero();
    for (int a = 1; a <= 2; ++a) {
      const Vec3& t = a == 1 ? row.frame.t1 : row.frame.t2;
      const Index r = row.dof[row.frame.slot[a]];
      if (prescribed[r]) continue;
      L.row(r).setZero();
      for (int c = 0; c < 3; ++c)
        if (!prescribed[row.dof[c]]) L(r, row.dof[c]) = t[c];
    }
    for (const auto& [dofs, w] : row.masters)
      for (int c = 0; c < 3; ++c)
        if (!prescribed[row.dof[c]]) L(dofs[c], row.dof[c]) += w;
    for (int c = 0; c < 3; ++c) {
      G(rn, row.dof[c]) += row.frame.gap_scale * row.frame.n[c];
      for (const auto& [dofs, w] : row.masters)
        G(rn, dofs[c]) -= row.frame.gap_scale * w * row.frame.n[c];
    }
  }
  Eigen::MatrixXd A = L * Eigen::MatrixXd(K) + G;
  for (Index d = 0; d < n; ++d)
    if (prescribed[d]) {
      A.row(d).setZero();
      A.col(d).setZero();
      A(d, d) = 1.0;
    }
  return A;
}

std::vector<ContactPreconditioner::Row> two_active_nodes() {
  // Slave nodes 2 and 3, masters 5, 6, 7 (weights like M / D of a non-matching mesh); slots
  // permuted as row_slots() may choose them.
  std::vector<ContactPreconditioner::Row> rows(2);
  const auto frame = [](ContactPreconditioner::Row& r, const Vec3& n) {
    r.frame.n = unit(n);
    r.frame.t1 = unit(r.frame.n.cross(Vec3(0.3, 1, 0.2)));
    r.frame.t2 = r.frame.n.cross(r.frame.t1);
  };
  const auto node = [](Index k) { return std::array<Index, 3>{3 * k, 3 * k + 1, 3 * k + 2}; };
  rows[0].dof = node(2);
  frame(rows[0], Vec3(0.1, -0.2, 1.0));
  rows[0].frame.slot = {2, 0, 1};
  rows[0].frame.gap_scale = -35.0;
  rows[0].masters = {{node(5), 0.6}, {node(6), 0.5}, {node(7), -0.1}};
  rows[1].dof = node(3);
  frame(rows[1], Vec3(0.9, 0.3, -0.2));
  rows[1].frame.slot = {0, 2, 1};
  rows[1].frame.gap_scale = 12.0;
  rows[1].masters = {{node(6), 0.7}, {node(7), 0.3}};
  return rows;
}

TEST(ContactPreconditioner, IsTheExactInverseOfTheFixedGeometrySystem) {
  const Index n_nodes = 10, n = 3 * n_nodes;
  const fem::SparseMatrix K = structure(n_nodes, 11);
  std::vector<char> prescribed(n, 0);
  prescribed[0] = prescribed[1] = prescribed[29] = 1;  // nodes 0 and 9, away from the contact
  const auto rows = two_active_nodes();
  const Eigen::MatrixXd A = fixed_geometry_system(K, prescribed, rows);
  solver::LinearSolver linear(solver::LinearSolverKind::cholmod);
  ContactPreconditioner pc;
  ASSERT_TRUE(pc.setup(K, rows, prescribed, linear));
  EXPECT_EQ(linear.backend(), "cholmod");  // P^T K P + N is symmetric positive definite
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 3; ++trial) {
    fem::Vector r(n);
    for (Index i = 0; i < n; ++i) r[i] = u(rng);
    fem::Vector y;
    pc.apply(r, y);
    EXPECT_LT((A * y - r).norm(), 1e-11 * r.norm()) << "trial " << trial;
  }
}

TEST(ContactPreconditioner, ExactWithComponentsPrescribedAcrossTheNormal) {
  // A symmetry plane through the slave nodes and a master node: u_x = 0 there, the normals
  // in the y-z plane.
  const Index n_nodes = 10, n = 3 * n_nodes;
  const fem::SparseMatrix K = structure(n_nodes, 15);
  auto rows = two_active_nodes();
  rows[0].frame.n = unit(Vec3(0, -0.2, 1.0));
  rows[1].frame.n = unit(Vec3(0, 0.9, -0.3));
  for (auto& row : rows) {
    row.frame.t1 =
        Vec3(1, 0, 0);  // the tangent in the plane's normal direction holds a prescribed row
    row.frame.t2 = row.frame.n.cross(row.frame.t1);
    row.frame.slot = {2, 0, 1};
  }
  rows[1].frame.slot = {1, 0, 2};
  std::vector<char> prescribed(n, 0);
  for (Index node : {2, 3, 6}) prescribed[3 * node] = 1;
  prescribed[29] = 1;
  const Eigen::MatrixXd A = fixed_geometry_system(K, prescribed, rows);
  solver::LinearSolver linear(solver::LinearSolverKind::cholmod);
  ContactPreconditioner pc;
  ASSERT_TRUE(pc.setup(K, rows, prescribed, linear));
  const fem::Vector r = fem::Vector::LinSpaced(n, -1, 3);
  fem::Vector y;
  pc.apply(r, y);
  EXPECT_LT((A * y - r).norm(), 1e-11 * r.norm());
}

TEST(ContactPreconditioner, ApproximateWhenTheNormalHasAPrescribedComponent) {
  // The normal of node 2 leans into its prescribed direction: not the exact inverse, but FGMRES
  // with it converges in a few iterations.
  const Index n_nodes = 10, n = 3 * n_nodes;
  const fem::SparseMatrix K = structure(n_nodes, 16);
  auto rows = two_active_nodes();
  std::vector<char> prescribed(n, 0);
  prescribed[3 * 2 + 0] = 1;  // node 2, x: n_x = 0.1
  rows[0].frame.slot = {2, 0, 1};
  const Eigen::MatrixXd A = fixed_geometry_system(K, prescribed, rows);
  solver::LinearSolver linear(solver::LinearSolverKind::cholmod);
  ContactPreconditioner pc;
  ASSERT_TRUE(pc.setup(K, rows, prescribed, linear));
  const fem::Vector b = fem::Vector::LinSpaced(n, 1, -2);
  fem::Vector x;
  solver::GmresSettings s;
  s.tolerance = 1e-12 * b.norm();
  const solver::GmresResult g =
      solver::fgmres([&](const fem::Vector& v, fem::Vector& w) { w = A * v; },
                     [&](const fem::Vector& v, fem::Vector& w) { pc.apply(v, w); }, b, x, s);
  EXPECT_TRUE(g.converged);
  EXPECT_GT(g.iterations, 1);
  EXPECT_LE(g.iterations, 6);
  EXPECT_LT((A * x - b).norm(), 1e-12 * b.norm());
}

TEST(ContactPreconditioner, WithoutActiveNodesItSolvesTheStructure) {
  const Index n_nodes = 6, n = 3 * n_nodes;
  const fem::SparseMatrix K = structure(n_nodes, 12);
  std::vector<char> prescribed(n, 0);
  prescribed[4] = 1;
  solver::LinearSolver linear(solver::LinearSolverKind::cholmod);
  ContactPreconditioner pc;
  ASSERT_TRUE(pc.setup(K, {}, prescribed, linear));
  const Eigen::MatrixXd A = fixed_geometry_system(K, prescribed, {});
  const fem::Vector r = fem::Vector::LinSpaced(n, -1, 1);
  fem::Vector y;
  pc.apply(r, y);
  EXPECT_LT((A * y - r).norm(), 1e-12 * r.norm());
}

TEST(ContactPreconditioner, RefusesWhereTheFormDoesNotApply) {
  const Index n_nodes = 10, n = 3 * n_nodes;
  const fem::SparseMatrix K = structure(n_nodes, 13);
  solver::LinearSolver linear(solver::LinearSolverKind::cholmod);
  ContactPreconditioner pc;
  const std::vector<char> none(n, 0);
  // A master node that is an active slave node itself.
  auto rows = two_active_nodes();
  rows[1].masters.push_back({rows[0].dof, 0.2});
  EXPECT_FALSE(pc.setup(K, rows, none, linear));
  // A node active twice.
  rows = two_active_nodes();
  rows[1].dof = rows[0].dof;
  EXPECT_FALSE(pc.setup(K, rows, none, linear));
  // The normal row's component prescribed, or the normal nearly along prescribed directions.
  rows = two_active_nodes();
  std::vector<char> prescribed(n, 0);
  prescribed[rows[0].dof[rows[0].frame.slot[0]]] = 1;
  EXPECT_FALSE(pc.setup(K, rows, prescribed, linear));
  rows[0].frame.n = unit(Vec3(0.1, 1.0, 0.2));
  rows[0].frame.slot = {0, 1, 2};
  prescribed.assign(n, 0);
  prescribed[rows[0].dof[1]] = prescribed[rows[0].dof[2]] = 1;  // |n_F|^2 = 0.01
  EXPECT_FALSE(pc.setup(K, rows, prescribed, linear));
  EXPECT_TRUE(pc.setup(K, two_active_nodes(), none, linear));
}

TEST(ContactPreconditioner, KeepsItsPatternWhenTheActiveSetShrinks) {
  // A second set-up with fewer active nodes reuses the grown pattern (one symbolic analysis).
  const Index n_nodes = 10, n = 3 * n_nodes;
  const fem::SparseMatrix K = structure(n_nodes, 14);
  const std::vector<char> prescribed(n, 0);
  solver::LinearSolver linear(solver::LinearSolverKind::cholmod);
  ContactPreconditioner pc;
  auto rows = two_active_nodes();
  ASSERT_TRUE(pc.setup(K, rows, prescribed, linear));
  rows.pop_back();
  ASSERT_TRUE(pc.setup(K, rows, prescribed, linear));
  EXPECT_EQ(linear.times().n_symbolic, 1);
  EXPECT_EQ(linear.times().n_numeric, 2);
  const Eigen::MatrixXd A = fixed_geometry_system(K, prescribed, rows);
  const fem::Vector r = fem::Vector::LinSpaced(n, 2, -1);
  fem::Vector y;
  pc.apply(r, y);
  EXPECT_LT((A * y - r).norm(), 1e-11 * r.norm());
}

}  // namespace
}  // namespace mortise::problem
