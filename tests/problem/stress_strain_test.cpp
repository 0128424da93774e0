// Nodal recovery of stresses and strains (problem/stress_strain.h, fem/nodal_projection.h).
//
// The L2 projection reproduces every field of the nodal space exactly: a linear stress field on
// quadratic cells (tet10, hex20, hex27 on a sheared, affine mesh) and on hex8 (u trilinear on an
// axis-aligned grid), a constant one on tet4. The average of cell means does not (its error is
// asserted to be large, so the exactness test means something). Cell values are volume
// averages: sigma at the centroid for a linear field on affine cells. "Exactly": to 1e-11
// relative, the conjugate-gradient solves stop at a residual of 1e-13 (tet10 reaches 8e-13).
#include "mortise/problem/stress_strain.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>

#include "mortise/mechanics/material_registry.h"
#include "mortise/mesh/box_generator.h"

namespace mortise::problem {
namespace {

using fem::CellType;

struct Case {
  CellType type;
  bool sheared;     ///< an affine shear of the box (cells stay affine)
  int field_order;  ///< 0: constant stress, 1: linear stress
};

/// Displacement whose small strain is constant (order 0) or linear (order 1) in x.
Vec3 displacement(const Vec3& x, int order) {
  const Vec3 linear(0.01 * x.x() + 0.02 * x.y(), -0.03 * x.z() + 0.005 * x.x(), 0.04 * x.z());
  if (order == 0) return linear;
  if (order == 1)  // trilinear (products of two coordinates): in hex8's space on a grid
    return linear + Vec3(0.1 * x.x() * x.y(), 0.05 * x.y() * x.z(), -0.07 * x.z() * x.x());
  // general quadratic (squares as well): in the space of the quadratic cells
  return linear + Vec3(0.1 * x.x() * x.y() + 0.03 * x.y() * x.y(),
                       0.05 * x.y() * x.z() - 0.02 * x.x() * x.x(),
                       -0.07 * x.z() * x.x() + 0.06 * x.z() * x.z());
}

/// Small-strain tensor of displacement(x, order), from its exact gradient H (rows: u components).
Mat3 strain_at(const Vec3& p, int order) {
  const double x = p.x(), y = p.y(), z = p.z();
  Mat3 H;
  H << 0.01, 0.02, 0, 0.005, 0, -0.03, 0, 0, 0.04;
  if (order >= 1) {
    Mat3 Q;
    Q << 0.1 * y, 0.1 * x, 0, 0, 0.05 * z, 0.05 * y, -0.07 * z, 0, -0.07 * x;
    H += Q;
  }
  if (order == 2) {
    Mat3 S;
    S << 0, 0.06 * y, 0, -0.04 * x, 0, 0, 0, 0, 0.12 * z;
    H += S;
  }
  return 0.5 * (H + H.transpose());
}

struct Problem {
  mesh::Mesh mesh;
  std::unique_ptr<SolidModel> model;
  fem::Vector u;
  double E = 100, nu = 0.3;

  Problem(CellType type, bool sheared, int order) {
    mesh::BoxSpec spec;
    spec.max = Vec3(1.0, 2.0, 1.5);
    spec.divisions = {2, 3, 2};
    spec.type = type;
    mesh = mesh::generate_box(spec);
    if (sheared)
      for (Index n = 0; n < mesh.n_nodes(); ++n) {
        double* X = &mesh.coordinates[3 * n];
        const Vec3 p(X[0], X[1], X[2]);
        X[0] = p.x() + 0.3 * p.y() + 0.1 * p.z();
        X[1] = p.y() + 0.2 * p.z();
        X[2] = p.z() + 0.15 * p.x();
      }
    SolidModelDescription d;
    d.blocks.push_back({0, mechanics::make_material("linear_elastic", {{"E", E}, {"nu", nu}}), 0});
    model = std::make_unique<SolidModel>(mesh, d);
    u.resize(3 * mesh.n_nodes());
    for (Index n = 0; n < mesh.n_nodes(); ++n)
      u.segment<3>(3 * n) = displacement(Eigen::Map<const Vec3>(&mesh.coordinates[3 * n]), order);
  }

  /// Voigt Cauchy stress of the exact strain at x.
  Voigt6 stress_at(const Vec3& x, int order) const {
    const Mat3 eps = strain_at(x, order);
    const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
    const Mat3 s = lambda * eps.trace() * Mat3::Identity() + 2 * mu * eps;
    Voigt6 v;
    v << s(0, 0), s(1, 1), s(2, 2), s(0, 1), s(1, 2), s(0, 2);
    return v;
  }
};

class Recovery : public ::testing::TestWithParam<Case> {};

TEST_P(Recovery, ProjectionReproducesFieldsOfTheNodalSpace) {
  const Case c = GetParam();
  const int order = c.field_order == 0 ? 0 : (fem::n_nodes(c.type) > 8 ? 2 : 1);
  Problem p(c.type, c.sheared, order);
  StressStrainFields exact_fields, averaged;
  StressStrainRecovery(*p.model, fem::NodalRecovery::l2_projection).compute(p.u, exact_fields);
  StressStrainRecovery(*p.model, fem::NodalRecovery::cell_average).compute(p.u, averaged);
  double scale = 0, err_stress = 0, err_strain = 0, err_average = 0;
  for (Index n = 0; n < p.mesh.n_nodes(); ++n) {
    const Vec3 x = Eigen::Map<const Vec3>(&p.mesh.coordinates[3 * n]);
    const Voigt6 s = p.stress_at(x, order);
    const Mat3 e = strain_at(x, order);
    const Voigt6 ev = (Voigt6() << e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(1, 2), e(0, 2)).finished();
    scale = std::max(scale, s.cwiseAbs().maxCoeff());
    for (int k = 0; k < 6; ++k) {
      err_stress = std::max(err_stress, std::abs(exact_fields.nodal_stress[6 * n + k] - s[k]));
      err_strain = std::max(err_strain, std::abs(exact_fields.nodal_strain[6 * n + k] - ev[k]));
      err_average = std::max(err_average, std::abs(averaged.nodal_stress[6 * n + k] - s[k]));
    }
  }
  std::printf("%s: L2 projection error %.2e, cell-average error %.2e (of |sigma| %.3g)\n",
              std::string(fem::name(c.type)).c_str(), err_stress, err_average, scale);
  EXPECT_LT(err_stress, 1e-11 * scale) << fem::name(c.type);
  EXPECT_LT(err_strain, 1e-11 * scale / p.E) << fem::name(c.type);
  if (c.field_order == 0)
    EXPECT_LT(err_average, 1e-12 * scale);
  else
    EXPECT_GT(err_average, 1e-3 * scale) << "the cell average would pass too";
  EXPECT_LT(exact_fields.projection_residual, 1e-10);

  // Cell values: the volume average, sigma at the centroid of an affine cell.
  const mesh::Block& block = p.mesh.blocks[0];
  const int nv = c.type == CellType::tet4 || c.type == CellType::tet10 ? 4 : 8;
  double err_cell = 0;
  for (Index cell = 0; cell < block.n_cells(); ++cell) {
    Vec3 centroid = Vec3::Zero();
    for (int i = 0; i < nv; ++i)
      centroid += Eigen::Map<const Vec3>(&p.mesh.coordinates[3 * block.cell(cell)[i]]) / nv;
    const Voigt6 s = p.stress_at(centroid, order);
    for (int k = 0; k < 6; ++k)
      err_cell = std::max(err_cell, std::abs(exact_fields.cell_stress[6 * cell + k] - s[k]));
  }
  // hex8 on trilinear fields: the volume average is the centroid value as well (symmetric cell).
  EXPECT_LT(err_cell, 1e-12 * scale) << fem::name(c.type);
}

INSTANTIATE_TEST_SUITE_P(
    Cells, Recovery,
    ::testing::Values(Case{CellType::tet4, true, 0}, Case{CellType::hex8, true, 0},
                      Case{CellType::hex8, false, 1}, Case{CellType::tet10, true, 1},
                      Case{CellType::hex20, true, 1}, Case{CellType::hex27, true, 1}),
    [](const ::testing::TestParamInfo<Case>& param) {
      return std::string(fem::name(param.param.type)) +
             (param.param.field_order == 0 ? "_constant" : "_linear");
    });

// Finite strain: a homogeneous deformation F gives Green-Lagrange E = (F^T F - I) / 2 and the
// Cauchy stress of the law at every node, whatever the recovery.
TEST(Recovery, HomogeneousFiniteStrainIsExact) {
  mesh::BoxSpec spec;
  spec.divisions = {2, 2, 2};
  spec.type = CellType::hex20;
  mesh::Mesh mesh = mesh::generate_box(spec);
  SolidModelDescription d;
  d.blocks.push_back({0, mechanics::make_material("neo_hooke", {{"E", 10.0}, {"nu", 0.3}}), 0});
  SolidModel model(mesh, d);
  Mat3 F;
  F << 1.2, 0.1, 0.05, -0.08, 0.9, 0.1, 0.02, 0.03, 1.1;
  fem::Vector u(3 * mesh.n_nodes());
  for (Index n = 0; n < mesh.n_nodes(); ++n) {
    const Vec3 X = Eigen::Map<const Vec3>(&mesh.coordinates[3 * n]);
    u.segment<3>(3 * n) = (F - Mat3::Identity()) * X;
  }
  const Mat3 E = 0.5 * (F.transpose() * F - Mat3::Identity());
  const Voigt6 sigma = mechanics::cauchy_stress(d.blocks[0].material, F);
  for (fem::NodalRecovery method : fem::all_nodal_recoveries) {
    StressStrainFields f;
    StressStrainRecovery(model, method).compute(u, f);
    for (Index n = 0; n < mesh.n_nodes(); ++n) {
      const double* e = &f.nodal_strain[6 * n];
      EXPECT_NEAR(e[0], E(0, 0), 1e-12);
      EXPECT_NEAR(e[1], E(1, 1), 1e-12);
      EXPECT_NEAR(e[2], E(2, 2), 1e-12);
      EXPECT_NEAR(e[3], E(0, 1), 1e-12);
      EXPECT_NEAR(e[4], E(1, 2), 1e-12);
      EXPECT_NEAR(e[5], E(0, 2), 1e-12);
      for (int k = 0; k < 6; ++k)
        EXPECT_NEAR(f.nodal_stress[6 * n + k], sigma[k], 1e-11 * sigma.norm());
    }
  }
}

}  // namespace
}  // namespace mortise::problem
