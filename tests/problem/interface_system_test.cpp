// InterfaceSystem's distributed assembly (InterfaceSystem::distribute), here on one process,
// where the collectives do nothing: a process owning half of the nodes, the contact slave nodes
// among them split between it and the other, forms its rows of the condensed contact system
// exactly as the whole assembly does; the system's product multiply() gives those rows of K v;
// the structure's pattern holds only the couplings of its cells.
#include "mortise/problem/interface_system.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "mortise/input/input_reader.h"
#include "mortise/problem/run.h"

namespace mortise::problem {
namespace {

// The contact patch test of the scaling study, coarser, with a block tied on top (condensed), so
// that the contact rows, the tie's T^T K T and the prescribed dofs meet in the distributed rows.
constexpr const char* yaml = R"(
title: "contact and tying, distributed rows"
mesh:
  - name: lower
    box: {min: [0, 0, 0], max: [10, 10, 4], divisions: [6, 6, 3], element: hex8}
  - name: upper
    box: {min: [2, 2, 4], max: [8, 8, 8], divisions: [5, 5, 3], element: hex8}
  - name: cap
    box: {min: [2, 2, 8], max: [8, 8, 9], divisions: [4, 4, 1], element: hex8}
sets:
  - {name: lower.free_top, from: lower.zmax, outside: {min: [2, 2, 3], max: [8, 8, 5]}}
materials:
  elastic: {model: linear_elastic, E: 1000, nu: 0.0}
bodies:
  lower: {blocks: [lower.box], material: elastic}
  upper: {blocks: [upper.box], material: elastic}
  cap: {blocks: [cap.box], material: elastic}
boundary_conditions:
  - {set: lower.zmin, components: [x, y, z], value: 0}
  - {set: cap.zmax, components: [x, y], value: 0}
loads:
  - {type: pressure, side_set: cap.zmax, value: 1.0, follower: false}
interfaces:
  - {name: contact, type: contact, slave: upper.zmin, master: lower.zmax, formulation: mortar}
  - {name: tie, type: tying, slave: upper.zmax, master: cap.zmin, multiplier: dual, solution: condensation}
steps: {end_time: 1.0, n_steps: 1}
)";

struct Model {
  input::ProblemConfig config = input::parse_problem(yaml, "interface_system_test.yaml");
  mesh::Mesh mesh = build_mesh(config);
  SolidModel solid{mesh, describe_model(config, mesh)};
  InterfaceSystem system{config, mesh, solid};
};

TEST(InterfaceSystemDistributed, OwnedRowsOfTheCondensedContactSystemAreTheWholeSystems) {
  Model whole, part;
  const Index n_nodes = whole.mesh.n_nodes();
  // Process 0 owns the nodes with x < 5: half of the contact slave nodes and of the tie's.
  std::vector<int> node_owner(static_cast<std::size_t>(n_nodes));
  for (Index n = 0; n < n_nodes; ++n)
    node_owner[static_cast<std::size_t>(n)] = whole.mesh.node(n)[0] < 5.0 ? 0 : 1;
  const Index whole_nonzeros = whole.solid.pattern().nonZeros();
  const solver::RowOwnership ownership = part.system.distribute(node_owner, 0);
  ASSERT_EQ(static_cast<Index>(ownership.owner.size()), part.system.n_dofs());
  EXPECT_LT(part.solid.pattern().nonZeros(), whole_nonzeros);

  // A random state near the reference: about half of the slave nodes penetrate (active).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> noise(-1e-4, 1e-4);
  fem::Vector x = whole.system.initial_state();
  for (Index r = 0; r < x.size(); ++r) x[r] = noise(rng);
  fem::Vector R_whole, R_part;
  fem::SparseMatrix K_whole, K_part;
  whole.system.assemble(1.0, x, R_whole, &K_whole);
  part.system.assemble(1.0, x, R_part, &K_part);
  ASSERT_FALSE(whole.system.contact_interfaces().empty());
  ASSERT_EQ(K_whole.rows(), K_part.rows());

  const Eigen::MatrixXd A(K_whole), B(K_part);
  const double scale = A.cwiseAbs().maxCoeff();
  double worst = 0;
  Index owned_rows = 0;
  for (Index r = 0; r < A.rows(); ++r) {
    if (ownership.owner[static_cast<std::size_t>(r)] != 0) continue;
    ++owned_rows;
    worst = std::max(worst, (A.row(r) - B.row(r)).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(owned_rows, 0);
  EXPECT_LT(owned_rows, A.rows());
  EXPECT_LT(worst, 1e-12 * scale);

  // multiply(): this process's rows of K v (the other process adds its own), zero elsewhere.
  fem::Vector v(K_whole.cols());
  for (Index i = 0; i < v.size(); ++i) v[i] = noise(rng) * 1e4;
  fem::Vector w_whole, w_part;
  whole.system.multiply(K_whole, v, w_whole);
  part.system.multiply(K_part, v, w_part);
  double worst_product = 0, others = 0;
  for (Index r = 0; r < v.size(); ++r) {
    if (ownership.owner[static_cast<std::size_t>(r)] == 0)
      worst_product = std::max(worst_product, std::abs(w_whole[r] - w_part[r]));
    else
      others = std::max(others, std::abs(w_part[r]));
  }
  EXPECT_LT(worst_product, 1e-12 * w_whole.cwiseAbs().maxCoeff());
  EXPECT_EQ(others, 0.0);
  // Both kinds of slave rows were condensed: some nodes active, not all.
  const std::string note = whole.system.iteration_note();
  EXPECT_EQ(note, part.system.iteration_note());
  EXPECT_EQ(note.find("active 0 "), std::string::npos) << note;
}

}  // namespace
}  // namespace mortise::problem
