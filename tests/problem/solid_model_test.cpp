#include "mortise/problem/solid_model.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <random>

#include "mortise/fem/reference_cell.h"
#include "mortise/mesh/box_generator.h"
#include "mortise/mesh/merge.h"
#include "mortise/mesh/topology.h"
#include "mortise/solver/newton.h"

namespace mortise::problem {
namespace {

/// Two bodies (hex20 and tet10) with a follower pressure, a traction and a body force.
struct Fixture {
  mesh::Mesh mesh;
  SolidModelDescription description;

  Fixture() {
    mesh::BoxSpec a;
    a.divisions = {2, 1, 2};
    a.type = fem::CellType::hex20;
    mesh::BoxSpec b;
    b.min = Vec3(0, 0, 1.5);
    b.max = Vec3(1, 1, 2.5);
    b.divisions = {1, 2, 1};
    b.type = fem::CellType::tet10;
    mesh::append_mesh(mesh, mesh::generate_box(a), "a.");
    mesh::append_mesh(mesh, mesh::generate_box(b), "b.");
    description.blocks.push_back(
        {0, mechanics::make_material("neo_hooke", {{"E", 100.0}, {"nu", 0.3}}), 0});
    description.blocks.push_back(
        {1, mechanics::make_material("saint_venant_kirchhoff", {{"E", 50.0}, {"nu", 0.2}}), 1});
    auto faces = [&](const char* name) {
      FaceGroup g;
      const mesh::SideSet& set = *mesh.find_side_set(name);
      const mesh::Block& block = mesh.blocks[set.sides[0].block];
      g.face_type = fem::face_type(block.type, set.sides[0].face);
      for (const mesh::Side& s : set.sides)
        for (int local : fem::face_nodes(block.type, s.face))
          g.connectivity.push_back(block.cell(s.cell)[local]);
      return g;
    };
    SurfaceLoad pressure;
    pressure.kind = SurfaceLoad::Kind::pressure;
    pressure.follower = true;
    pressure.groups = {faces("a.zmax")};
    pressure.value[0].function = ScalarFunction::expression("3 + x*y");
    description.surface_loads.push_back(pressure);
    SurfaceLoad traction;
    traction.kind = SurfaceLoad::Kind::traction;
    traction.groups = {faces("b.xmax")};
    traction.value[0].function = ScalarFunction::constant(1.0);
    traction.value[2].function = ScalarFunction::constant(-2.0);
    description.surface_loads.push_back(traction);
    BodyLoad body;
    body.body = 1;
    body.value[1].function = ScalarFunction::expression("0.5*z");
    description.body_loads.push_back(body);
    DisplacementCondition fixed;
    fixed.nodes = mesh.side_set_nodes(*mesh.find_side_set("a.zmin"));
    fixed.components = {true, true, true};
    description.conditions.push_back(fixed);
  }
};

fem::Vector random_state(Index n, double scale, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-scale, scale);
  fem::Vector u(n);
  for (Index i = 0; i < n; ++i) u[i] = d(rng);
  return u;
}

TEST(SolidModel, AssembledTangentMatchesFiniteDifferencesOfTheResidual) {
  Fixture f;
  SolidModel model(f.mesh, f.description);
  EXPECT_FALSE(model.tangent_is_symmetric());  // follower pressure
  const fem::Vector u = random_state(model.n_dofs(), 0.02, 7);
  fem::Vector R, Rp, Rm;
  fem::SparseMatrix K = model.pattern();
  model.assemble(0.7, u, R, &K);
  const Eigen::MatrixXd dense(K);
  const double h = 1e-6;
  double worst = 0;
  for (Index j = 0; j < model.n_dofs(); ++j) {
    fem::Vector up = u, um = u;
    up[j] += h;
    um[j] -= h;
    model.assemble(0.7, up, Rp, nullptr);
    model.assemble(0.7, um, Rm, nullptr);
    worst = std::max(worst, ((Rp - Rm) / (2 * h) - dense.col(j)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst / dense.cwiseAbs().maxCoeff(), 1e-7);
}

TEST(SolidModel, AssemblyIsIdenticalForAnyThreadCount) {
  Fixture f;
  SolidModel model(f.mesh, f.description);
  const fem::Vector u = random_state(model.n_dofs(), 0.02, 11);
  const int threads = omp_get_max_threads();
  fem::Vector R1, R2;
  fem::SparseMatrix K1 = model.pattern(), K2 = model.pattern();
  omp_set_num_threads(1);
  model.assemble(0.3, u, R1, &K1);
  omp_set_num_threads(std::max(2, threads));
  model.assemble(0.3, u, R2, &K2);
  omp_set_num_threads(threads);
  EXPECT_EQ((R1 - R2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((K1.coeffs() - K2.coeffs()).cwiseAbs().maxCoeff(), 0.0);
}

// The distributed assembly (here on one process: the collectives do nothing): with the nodes
// of x < 0.5 owned, only the cells and load faces touching them are computed, the tangent's
// pattern holds only their couplings (smaller than the whole), and the owned nodes' rows and
// columns of K and their entries of R are those of the whole assembly, follower pressure
// included; R is zero at the other nodes (their owners contribute those rows).
TEST(SolidModel, DistributedAssemblyHoldsTheComputedCellsOnlyAndCompletesTheOwnedRows) {
  Fixture f;
  SolidModel whole(f.mesh, f.description), part(f.mesh, f.description);
  const Index n_nodes = f.mesh.n_nodes();
  std::vector<char> owned(static_cast<std::size_t>(n_nodes), 0);
  for (Index n = 0; n < n_nodes; ++n) owned[static_cast<std::size_t>(n)] = f.mesh.node(n)[0] < 0.5;
  const Index whole_nonzeros = whole.pattern().nonZeros();
  part.distribute(owned, owned);
  ASSERT_TRUE(part.distributed());
  EXPECT_LT(part.pattern().nonZeros(), whole_nonzeros * 9 / 10);
  const fem::Vector u = random_state(whole.n_dofs(), 0.02, 5);
  fem::Vector R_whole, R_part;
  fem::SparseMatrix K_whole, K_part;
  whole.assemble(0.6, u, R_whole, &K_whole);
  part.assemble(0.6, u, R_part, &K_part);
  EXPECT_EQ(K_part.nonZeros(), part.pattern().nonZeros());
  const Eigen::MatrixXd A(K_whole), B(K_part);
  double scale = A.cwiseAbs().maxCoeff(), worst_K = 0, worst_R = 0, others = 0;
  for (Index n = 0; n < n_nodes; ++n)
    for (int c = 0; c < 3; ++c) {
      const Index d = 3 * n + c;
      if (owned[static_cast<std::size_t>(n)]) {
        worst_K = std::max(worst_K, (A.row(d) - B.row(d)).cwiseAbs().maxCoeff());
        worst_K = std::max(worst_K, (A.col(d) - B.col(d)).cwiseAbs().maxCoeff());
        worst_R = std::max(worst_R, std::abs(R_whole[d] - R_part[d]));
      } else {
        others = std::max(others, std::abs(R_part[d]));
      }
    }
  EXPECT_LT(worst_K, 1e-13 * scale);
  EXPECT_LT(worst_R, 1e-13 * R_whole.cwiseAbs().maxCoeff());
  EXPECT_EQ(others, 0.0);
  EXPECT_GT(B.cwiseAbs().maxCoeff(), 0.0);
  // Stresses at the quadrature points: the cells whose first node is owned are computed here,
  // exactly as in the whole model; the others are left to their processes (zero here, summed).
  Index computed = 0, left = 0;
  for (std::size_t b = 0; b < f.description.blocks.size(); ++b) {
    std::vector<double> sigma_whole, sigma_part, points_whole, points_part;
    whole.quadrature_stresses(b, u, sigma_whole, points_whole);
    part.quadrature_stresses(b, u, sigma_part, points_part);
    ASSERT_EQ(sigma_whole.size(), sigma_part.size());
    const mesh::Block& block = f.mesh.blocks[f.description.blocks[b].block];
    const std::size_t per_cell = sigma_whole.size() / static_cast<std::size_t>(block.n_cells());
    for (Index c = 0; c < block.n_cells(); ++c) {
      const bool mine = owned[static_cast<std::size_t>(block.cell(c)[0])] != 0;
      (mine ? computed : left) += 1;
      for (std::size_t k = c * per_cell; k < (c + 1) * per_cell; ++k)
        EXPECT_EQ(sigma_part[k], mine ? sigma_whole[k] : 0.0) << "block " << b << " cell " << c;
    }
  }
  EXPECT_GT(computed, 0);
  EXPECT_GT(left, 0);
}

TEST(SolidModel, ReactionsBalanceTheExternalLoadsAtEquilibrium) {
  // Dead loads only; both bodies clamped at their bottoms. Internal forces are self-equilibrated,
  // so at the converged state the reactions sum to minus the total external force.
  Fixture f;
  f.description.surface_loads[0].follower = false;
  DisplacementCondition fixed_b;
  fixed_b.nodes = f.mesh.side_set_nodes(*f.mesh.find_side_set("b.zmin"));
  fixed_b.components = {true, true, true};
  f.description.conditions.push_back(fixed_b);
  SolidModel model(f.mesh, f.description);
  fem::Vector R0;
  model.assemble(1.0, fem::Vector::Zero(model.n_dofs()), R0, nullptr);  // f_int(0) = 0: R0 = -f_ext
  Vec3 external = Vec3::Zero();
  for (Index n = 0; n < f.mesh.n_nodes(); ++n) external -= R0.segment<3>(3 * n);
  EXPECT_GT(external.norm(), 1.0);
  fem::Vector u = fem::Vector::Zero(model.n_dofs());
  solver::LinearSolver linear;
  ASSERT_TRUE(solver::newton_solve(model, 1.0, u, {}, linear).converged);
  const fem::Vector reactions = model.reactions(1.0, u);
  Vec3 total = Vec3::Zero();
  for (Index n = 0; n < f.mesh.n_nodes(); ++n) total += reactions.segment<3>(3 * n);
  EXPECT_LT((total + external).norm(), 1e-9 * external.norm());
}

TEST(SolidModel, OrphanNodesAreHeldFixed) {
  Fixture f;
  f.mesh.coordinates.insert(f.mesh.coordinates.end(), {5.0, 5.0, 5.0});  // a node no cell uses
  SolidModel model(f.mesh, f.description);
  ASSERT_EQ(model.orphan_nodes().size(), 1u);
  solver::PrescribedDofs p;
  model.prescribed(1.0, p);
  const Index last = f.mesh.n_nodes() - 1;
  for (int c = 0; c < 3; ++c)
    EXPECT_TRUE(std::binary_search(p.dofs.begin(), p.dofs.end(), 3 * last + c));
}

}  // namespace
}  // namespace mortise::problem
