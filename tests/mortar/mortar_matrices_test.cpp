// Tests of mortar_matrices.h on non-matching flat and curved interfaces: sum rules, linear-field
// reproduction of P = D^-1 M, the crosspoint modification, the weighted gap.
#include "mortise/mortar/mortar_matrices.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "../support/same_sparse.h"
#include "interface_fixtures.h"
#include "mortise/base/error.h"
#include "mortise/fem/quadrature.h"

namespace mortise::mortar {
namespace {

using fem::CellType;
using namespace mortise::mortar::testing;

struct Case {
  CellType slave;
  CellType master;
  bool curved;
  MultiplierKind kind;
};

struct Interface {
  std::vector<double> x;
  std::vector<FaceNodes> slave, master;
  ElementBasedPoints points;
};

Interface make_interface(const Case& c) {
  Interface in;
  const Surface surf = c.curved ? Surface(curved_surface) : Surface(tilted_plane);
  in.slave = structured_patch(c.slave, 3, 4, 0, 1, 0, 1, surf, 0.2, in.x);
  in.master = structured_patch(c.master, 4, 5, -0.2, 1.2, -0.15, 1.15, surf, 0.2, in.x);
  in.points = element_based_points(in.slave, in.master, in.x);
  return in;
}

/// int Phi_j over the slave surface with a fine rule (independent of the mortar points).
std::vector<double> phi_integrals(const MortarMatrices& mm, const Interface& in) {
  std::vector<double> out(mm.slave_nodes.size(), 0.0);
  for (std::size_t f = 0; f < in.slave.size(); ++f) {
    const CellType t = in.slave[f].type;
    const auto& rule = fem::shape(t) == fem::Shape::triangle
                           ? fem::quadrature(fem::Shape::triangle, fem::max_triangle_degree())
                           : fem::tensor_gauss(fem::Shape::quadrilateral, fem::max_gauss_points);
    std::vector<double> xf;
    for (int i = 0; i < fem::n_nodes(t); ++i)
      for (int c = 0; c < 3; ++c) xf.push_back(in.x[3 * in.slave[f].nodes[i] + c]);
    for (int q = 0; q < rule.n_points(); ++q) {
      const double* xi = rule.points.data() + 2 * q;
      double phi[9];
      multiplier_values(mm.bases[f], xi, phi);
      const double w = rule.weights[q] * face_jacobian<double>(t, xf, xi);
      for (int j = 0; j < fem::n_nodes(t); ++j)
        out[mm.slave_local(in.slave[f].nodes[j])] += w * phi[j];
    }
  }
  return out;
}

double linear_field(const double* p) {
  return 0.3 + 1.1 * p[0] - 0.7 * p[1] + 0.4 * p[2];
}

/// Nodes per lattice row of make_interface's slave patch (slave ids start at 0, id = j * lx + i).
int lattice_width(const Case& c) {
  return (fem::order(c.slave) == 2 ? 2 : 1) * 3 + 1;
}

/// The slave nodes on the parameter side u = 0 (i = 0), and with `and_v` also on v = 0 (j = 0).
std::vector<Index> side_nodes(const Interface& in, int lx, bool and_v) {
  std::vector<Index> nodes;
  for (const FaceNodes& f : in.slave)
    for (int i = 0; i < f.n_nodes(); ++i)
      if (f.nodes[i] % lx == 0 || (and_v && f.nodes[i] / lx == 0)) nodes.push_back(f.nodes[i]);
  return nodes;
}

class MortarMatricesCase : public ::testing::TestWithParam<Case> {};

TEST_P(MortarMatricesCase, SumRules) {
  const Case c = GetParam();
  const Interface in = make_interface(c);
  ASSERT_EQ(in.points.n_unprojected, 0);
  const MortarMatrices mm =
      assemble_mortar_matrices(in.slave, in.master, in.x, in.points.pairs, {}, {c.kind});
  const std::vector<double> ip = phi_integrals(mm, in);
  const double tol_int = c.curved ? 1e-4 : 1e-12;  // face-rule integration error when curved
  for (Index j = 0; j < mm.n_slave(); ++j) {
    const double d_sum = mm.d.row(j).sum(), m_sum = mm.m.row(j).sum();
    EXPECT_NEAR(d_sum, m_sum, 1e-12 * std::abs(d_sum)) << "slave node " << j;
    EXPECT_NEAR(d_sum, ip[j], tol_int * std::abs(ip[j])) << "slave node " << j;
    if (c.kind == MultiplierKind::dual) {
      EXPECT_GT(mm.d.coeff(j, j), 0.0);
      EXPECT_EQ(mm.d.row(j).nonZeros(), 1) << "dual D must be diagonal";
    }
  }
  // Total: sum of all D = slave area (flat: exact).
  EXPECT_NEAR(mm.d.sum(), mm.m.sum(), 1e-12 * mm.d.sum());
}

TEST_P(MortarMatricesCase, DualProjectionReproducesLinearFields) {
  const Case c = GetParam();
  if (c.kind != MultiplierKind::dual) GTEST_SKIP() << "P = D^-1 M is for dual multipliers";
  const Interface in = make_interface(c);
  const MortarMatrices mm =
      assemble_mortar_matrices(in.slave, in.master, in.x, in.points.pairs, {}, {c.kind});
  const SparseMatrix p = dual_projection(mm);
  Eigen::VectorXd u(mm.n_master() + mm.n_slave());
  u.setZero();
  for (Index l = 0; l < mm.n_master(); ++l) u[l] = linear_field(&in.x[3 * mm.master_nodes[l]]);
  Eigen::VectorXd ones = Eigen::VectorXd::Zero(u.size());
  ones.head(mm.n_master()).setOnes();
  const SparseMatrix t = slave_transformation(mm, in.slave);
  const Eigen::VectorXd dtilde = p * u;
  const Eigen::VectorXd d = SparseMatrix(t.transpose()) * dtilde;  // d = T^T dtilde
  const Eigen::VectorXd one_s = p * ones;
  const double tol = c.curved ? 1e-2 : 1e-12;  // curved: O(h^2) slave/master geometry gap
  for (Index j = 0; j < mm.n_slave(); ++j) {
    EXPECT_NEAR(one_s[j], 1.0, 1e-12) << "constant, slave node " << j;
    EXPECT_NEAR(d[j], linear_field(&in.x[3 * mm.slave_nodes[j]]), tol) << "slave node " << j;
  }
}

TEST_P(MortarMatricesCase, BoundaryModification) {
  const Case c = GetParam();
  const Interface in = make_interface(c);
  // Slave lattice nodes with i = 0 or j = 0 are "Dirichlet": a crossline along each side and a
  // crosspoint.
  const int lx = lattice_width(c);
  std::vector<Index> constrained = side_nodes(in, lx, true);
  // An interior node constrained elsewhere is NOT removed (not on the slave boundary).
  const Index interior = lx + 1;
  constrained.push_back(interior);
  const RemovedNodes removed = find_removed_nodes(in.slave, constrained);
  ASSERT_FALSE(removed.nodes.empty());
  EXPECT_FALSE(std::binary_search(removed.nodes.begin(), removed.nodes.end(), interior));
  EXPECT_EQ(removed.nodes.size(),
            static_cast<std::size_t>(fem::order(c.slave) == 2 ? 9 + 7 - 1 : 4 + 5 - 1));
  EXPECT_TRUE(removed.faces_without_multiplier.empty());
  const MortarMatrices mm =
      assemble_mortar_matrices(in.slave, in.master, in.x, in.points.pairs, removed.nodes, {c.kind});
  // Removed nodes have no row; kept nodes still satisfy the sum rule.
  for (Index g : removed.nodes) {
    const Index j = mm.slave_local(g);
    ASSERT_GE(j, 0);
    EXPECT_FALSE(mm.has_multiplier[j]);
    EXPECT_EQ(mm.d.row(j).nonZeros(), 0);
    EXPECT_EQ(mm.m.row(j).nonZeros(), 0);
  }
  // Modified functions still sum to 1 on every face.
  for (std::size_t f = 0; f < in.slave.size(); ++f)
    for (double a : {0.1, 0.4})
      for (double b : {0.2, 0.3}) {
        const double xi[2] = {a, b};
        double phi[9];
        multiplier_values(mm.bases[f], xi, phi);
        double sum = 0;
        for (int j = 0; j < fem::n_nodes(in.slave[f].type); ++j) sum += phi[j];
        EXPECT_NEAR(sum, 1.0, 1e-12) << "face " << f;
      }
  if (c.kind != MultiplierKind::dual) return;
  // P with the removed nodes as master-like columns: constants (and on flat interfaces linear
  // fields) are reproduced.
  const SparseMatrix p = dual_projection(mm);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(mm.n_master() + mm.n_slave());
  Eigen::VectorXd one = u;
  for (Index l = 0; l < mm.n_master(); ++l) {
    u[l] = linear_field(&in.x[3 * mm.master_nodes[l]]);
    one[l] = 1;
  }
  const SparseMatrix t = slave_transformation(mm, in.slave);
  // Removed slave columns take the transformed slave values (the dofs D acts on).
  Eigen::VectorXd u_slave(mm.n_slave());
  for (Index j = 0; j < mm.n_slave(); ++j) u_slave[j] = linear_field(&in.x[3 * mm.slave_nodes[j]]);
  const Eigen::MatrixXd tt = Eigen::MatrixXd(SparseMatrix(t.transpose()));
  const Eigen::VectorXd ut_slave = tt.partialPivLu().solve(u_slave);  // dtilde = T^-T d
  for (Index j = 0; j < mm.n_slave(); ++j)
    if (!mm.has_multiplier[j]) {
      u[mm.n_master() + j] = ut_slave[j];
      one[mm.n_master() + j] = 1;
    }
  const Eigen::VectorXd pu = p * u, p1 = p * one;
  const double tol = c.curved ? 1e-2 : 1e-12;  // curved: O(h^2) slave/master geometry gap
  for (Index j = 0; j < mm.n_slave(); ++j) {
    if (!mm.has_multiplier[j]) {
      EXPECT_EQ(p.row(j).nonZeros(), 0);
      continue;
    }
    EXPECT_NEAR(p1[j], 1.0, 1e-12) << "constant, slave node " << j;
    EXPECT_NEAR(pu[j], ut_slave[j], tol) << "linear, slave node " << j;
  }
}

TEST_P(MortarMatricesCase, WeightedGapOfConstantGap) {
  const Case c = GetParam();
  const Interface in = make_interface(c);
  const MortarMatrices mm =
      assemble_mortar_matrices(in.slave, in.master, in.x, in.points.pairs, {}, {c.kind});
  std::size_t n = 0;
  for (const auto& p : in.points.pairs) n += p.points.size();
  const std::vector<double> gap(n, 0.25);
  const std::vector<double> g = weighted_gap(mm, in.slave, in.points.pairs, gap);
  for (Index j = 0; j < mm.n_slave(); ++j)
    EXPECT_NEAR(g[j], 0.25 * mm.m.row(j).sum(), 1e-13) << j;  // g_j = g int Phi_j
  EXPECT_THROW(weighted_gap(mm, in.slave, in.points.pairs, std::vector<double>(n + 1)), Error);
}

/// The same matrices, bases and face states, bit for bit.
void expect_same_matrices(const MortarMatrices& one, const MortarMatrices& shared) {
  EXPECT_TRUE(test::same_sparse(one.d, shared.d));
  EXPECT_TRUE(test::same_sparse(one.m, shared.m));
  EXPECT_EQ(one.full_integrals, shared.full_integrals);
  ASSERT_EQ(one.bases.size(), shared.bases.size());
  bool any_modified = false;
  for (std::size_t f = 0; f < one.bases.size(); ++f) {
    EXPECT_EQ(one.face_status[f], shared.face_status[f]) << "face " << f;
    EXPECT_EQ(one.coverage[f], shared.coverage[f]) << "face " << f;
    EXPECT_EQ(one.bases[f].type, shared.bases[f].type);
    EXPECT_TRUE(one.bases[f].coefficients == shared.bases[f].coefficients) << "face " << f;
    any_modified = any_modified || one.face_status[f] == FaceModification::modified;
  }
  EXPECT_TRUE(any_modified);
}

// Three processes, played one after the other, each assembling its range of the slave faces
// (with the boundary modification, which changes the bases of the faces at the crosslines). The
// first round collects each process's output (its exchange then reports a failure, which is
// thrown); in the second every process's exchange returns the outputs concatenated in rank
// order, and every process's matrices, bases and face states are the one process's bit for bit.
TEST_P(MortarMatricesCase, SharedOverProcessesGivesTheOneProcessMatricesBitForBit) {
  const Case c = GetParam();
  const Interface in = make_interface(c);
  const RemovedNodes removed =
      find_removed_nodes(in.slave, side_nodes(in, lattice_width(c), false));
  ASSERT_FALSE(removed.nodes.empty());
  const MortarMatrices one =
      assemble_mortar_matrices(in.slave, in.master, in.x, in.points.pairs, removed.nodes, {c.kind});
  const int n_processes = 3;
  const Index n_faces = static_cast<Index>(in.slave.size());
  std::vector<MortarFaceLoopOutput> outputs(n_processes);
  for (const bool collect : {true, false})
    for (int rank = 0; rank < n_processes; ++rank) {
      MortarMatricesOptions o{c.kind};
      o.share.faces = {n_faces * rank / n_processes, n_faces * (rank + 1) / n_processes};
      int calls = 0;
      o.share.exchange = [&](const std::optional<std::string>& failure,
                             MortarFaceLoopOutput& out) -> std::optional<std::string> {
        ++calls;
        EXPECT_FALSE(failure.has_value());
        if (collect) {
          outputs[rank] = out;
          return "collected";
        }
        MortarFaceLoopOutput all;
        for (const MortarFaceLoopOutput& q : outputs) all.append(q);
        out = std::move(all);
        return std::nullopt;
      };
      if (collect) {
        EXPECT_THROW(
            assemble_mortar_matrices(in.slave, in.master, in.x, in.points.pairs, removed.nodes, o),
            Error);
        EXPECT_EQ(outputs[rank].faces.size(),
                  static_cast<std::size_t>(n_faces * (rank + 1) / n_processes -
                                           n_faces * rank / n_processes));
        EXPECT_EQ(calls, 1);
        continue;
      }
      const MortarMatrices shared =
          assemble_mortar_matrices(in.slave, in.master, in.x, in.points.pairs, removed.nodes, o);
      EXPECT_EQ(calls, 1);
      SCOPED_TRACE(::testing::Message() << "process " << rank);
      expect_same_matrices(one, shared);
    }
}

INSTANTIATE_TEST_SUITE_P(
    Interfaces, MortarMatricesCase,
    ::testing::Values(Case{CellType::quad4, CellType::tri3, false, MultiplierKind::dual},
                      Case{CellType::tri3, CellType::quad4, false, MultiplierKind::dual},
                      Case{CellType::quad8, CellType::quad4, false, MultiplierKind::dual},
                      Case{CellType::tri6, CellType::quad9, false, MultiplierKind::dual},
                      Case{CellType::quad9, CellType::tri6, false, MultiplierKind::dual},
                      Case{CellType::quad4, CellType::tri3, false, MultiplierKind::standard},
                      Case{CellType::tri6, CellType::quad8, false, MultiplierKind::standard},
                      Case{CellType::quad4, CellType::quad9, true, MultiplierKind::dual},
                      Case{CellType::tri6, CellType::quad8, true, MultiplierKind::dual},
                      Case{CellType::quad8, CellType::tri6, true, MultiplierKind::dual},
                      Case{CellType::quad9, CellType::quad9, true, MultiplierKind::dual}));

TEST(MortarMatrices, FaceLosingAllNodesIsReported) {
  Interface in = make_interface({CellType::quad4, CellType::quad4, false, MultiplierKind::dual});
  // Remove every node of face 0 explicitly.
  std::vector<Index> explicit_nodes(in.slave[0].nodes.begin(), in.slave[0].nodes.begin() + 4);
  const RemovedNodes r = find_removed_nodes(in.slave, {}, explicit_nodes);
  ASSERT_EQ(r.faces_without_multiplier.size(), 1u);
  EXPECT_EQ(r.faces_without_multiplier[0], 0);
  const MortarMatrices mm =
      assemble_mortar_matrices(in.slave, in.master, in.x, in.points.pairs, r.nodes);
  EXPECT_EQ(mm.faces_without_multiplier(), std::vector<Index>{0});
}

TEST(MortarMatrices, RejectsBadInput) {
  Interface in = make_interface({CellType::quad4, CellType::quad4, false, MultiplierKind::dual});
  std::vector<PairPoints> bad = in.points.pairs;
  bad[0].master_face = 10000;
  EXPECT_THROW(assemble_mortar_matrices(in.slave, in.master, in.x, bad, {}), Error);
  const MortarMatrices std_mm = assemble_mortar_matrices(in.slave, in.master, in.x, in.points.pairs,
                                                         {}, {MultiplierKind::standard});
  EXPECT_THROW(dual_projection(std_mm), Error);
  // An uncovered slave node: drop all points -> D_jj = 0 -> P refuses.
  const MortarMatrices empty = assemble_mortar_matrices(in.slave, in.master, in.x, {}, {});
  EXPECT_THROW(dual_projection(empty), Error);
}

}  // namespace
}  // namespace mortise::mortar
