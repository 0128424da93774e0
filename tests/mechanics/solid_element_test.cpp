// Solid element kernel: tangent vs central finite differences for every law and cell type on
// distorted cells, rigid-body invariance, single-element patch tests, moment balance, linear
// elasticity f = K u, the closed-form tangent of constant isotropic laws against the generic one,
// and failure modes.
#include "mortise/mechanics/solid_element.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <optional>
#include <random>
#include <vector>

#include "mortise/base/error.h"
#include "mortise/fem/reference_cell.h"

namespace mortise::mechanics {
namespace {

using fem::CellType;

constexpr CellType volume_types[] = {CellType::tet4, CellType::tet10, CellType::hex8,
                                     CellType::hex20, CellType::hex27};
constexpr std::string_view models[] = {"linear_elastic", "saint_venant_kirchhoff", "neo_hooke"};

const char* model_name(std::string_view m) {
  if (m == "linear_elastic") return "linear_elastic";
  if (m == "saint_venant_kirchhoff") return "svk";
  if (m == "neo_hooke") return "neo_hooke";
  return "?";
}

/// A fixed, non-trivial affine map (stretch + shear) applied to the reference cell.
Mat3 affine_map() {
  Mat3 A;
  A << 1.3, 0.2, -0.1,  //
      0.1, 0.9, 0.15,   //
      -0.05, 0.1, 1.1;
  return A;
}
const Vec3 offset(0.4, -0.7, 2.0);

/// Nodes X = A xi + offset (+ random perturbation of each node of size `distortion`).
std::vector<double> cell_nodes(CellType type, double distortion, std::mt19937& rng) {
  const auto ref = fem::reference_nodes(type);
  const int n = fem::n_nodes(type);
  std::uniform_real_distribution<double> d(-distortion, distortion);
  std::vector<double> X(3 * n);
  for (int i = 0; i < n; ++i) {
    const Vec3 xi(ref[3 * i], ref[3 * i + 1], ref[3 * i + 2]);
    const Vec3 x = affine_map() * xi + offset;
    for (int c = 0; c < 3; ++c) X[3 * i + c] = x[c] + d(rng);
  }
  return X;
}

std::vector<double> random_vector(int size, double amplitude, std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-amplitude, amplitude);
  std::vector<double> v(size);
  for (double& x : v) x = d(rng);
  return v;
}

double reference_volume(CellType type) {
  return fem::shape(type) == fem::Shape::hexahedron ? 8.0 : 1.0 / 6.0;
}

struct Evaluation {
  std::vector<double> f, K;
  ElementStatus status;
};

Evaluation evaluate(CellType type, const Material& material, const std::vector<double>& X,
                    const std::vector<double>& u, bool with_tangent = true) {
  static thread_local SolidScratch scratch;
  const int n = 3 * fem::n_nodes(type);
  Evaluation e{std::vector<double>(n), std::vector<double>(with_tangent ? n * n : 0),
               ElementStatus::ok};
  e.status = solid_element(type, default_rule(type), material, X, u, e.f.data(),
                           with_tangent ? e.K.data() : nullptr, scratch);
  return e;
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

const Material material_of(std::string_view model) {
  return make_material(model, {{"E", 100.0}, {"nu", 0.3}});
}

// K against central differences of f, for every law x cell type, distorted cell, random u.
TEST(SolidElement, TangentMatchesFiniteDifferences) {
  std::mt19937 rng(2024);
  for (CellType type : volume_types) {
    for (std::string_view model : models) {
      const Material material = material_of(model);
      const std::vector<double> X = cell_nodes(type, 0.08, rng);
      const std::vector<double> u = random_vector(3 * fem::n_nodes(type), 0.12, rng);
      const Evaluation e = evaluate(type, material, X, u);
      ASSERT_EQ(e.status, ElementStatus::ok);
      const int n = static_cast<int>(u.size());
      const double h = 1e-6;
      double max_error = 0.0;
      for (int j = 0; j < n; ++j) {
        std::vector<double> up = u, um = u;
        up[j] += h;
        um[j] -= h;
        const std::vector<double> fp = evaluate(type, material, X, up, false).f;
        const std::vector<double> fm = evaluate(type, material, X, um, false).f;
        for (int i = 0; i < n; ++i)
          max_error = std::max(max_error, std::abs((fp[i] - fm[i]) / (2.0 * h) - e.K[i * n + j]));
      }
      EXPECT_LT(max_error, 1e-6 * max_abs(e.K))
          << fem::name(type) << " " << model_name(model) << " |K| " << max_abs(e.K);
      // symmetric (hyperelastic, conservative)
      double asym = 0.0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          asym = std::max(asym, std::abs(e.K[i * n + j] - e.K[j * n + i]));
      EXPECT_LT(asym, 1e-13 * max_abs(e.K)) << fem::name(type) << " " << model_name(model);
    }
  }
}

// Rigid translation gives f = 0 for every law; a finite rigid rotation gives f = 0 for the
// finite-strain laws (and not for the small-strain one, which is the point of finite strain).
TEST(SolidElement, RigidBodyMotionIsStressFree) {
  std::mt19937 rng(1);
  const Mat3 Q = Eigen::AngleAxisd(0.7, Vec3(0.3, -1.0, 0.4).normalized()).toRotationMatrix();
  for (CellType type : volume_types) {
    const std::vector<double> X = cell_nodes(type, 0.08, rng);
    const int n = fem::n_nodes(type);
    std::vector<double> translation(3 * n), rotation(3 * n);
    for (int i = 0; i < n; ++i) {
      const Eigen::Map<const Vec3> Xi(X.data() + 3 * i);
      const Vec3 r = (Q - Mat3::Identity()) * (Xi - Vec3(1.0, 2.0, -0.5));
      for (int c = 0; c < 3; ++c) {
        translation[3 * i + c] = 0.3 * (c + 1);
        rotation[3 * i + c] = r[c];
      }
    }
    // force scale of a unit strain: E * volume^(2/3)
    const double scale = 100.0;
    for (std::string_view model : models) {
      const Material material = material_of(model);
      EXPECT_LT(max_abs(evaluate(type, material, X, translation, false).f), 1e-12 * scale)
          << fem::name(type) << " " << model_name(model);
      const double f_rot = max_abs(evaluate(type, material, X, rotation, false).f);
      if (model == "linear_elastic")
        EXPECT_GT(f_rot, 1e-2 * scale) << fem::name(type);
      else
        EXPECT_LT(f_rot, 1e-12 * scale) << fem::name(type) << " " << model_name(model);
    }
  }
}

// u = (F0 - I) X + c: every quadrature point sees F0 exactly, so the stress is the exact
// constant cauchy_stress(F0); nodal forces sum to zero; on an affine cell the first moment of the
// nodal forces is P V exactly (sum_i f_i (x) X_i = int P (sum_i grad N_i (x) X_i)^T = P V).
TEST(SolidElement, HomogeneousDeformationPatchTest) {
  std::mt19937 rng(99);
  Mat3 F0;
  F0 << 1.1, 0.15, -0.05,  //
      -0.1, 0.92, 0.2,     //
      0.05, 0.1, 1.05;
  for (CellType type : volume_types) {
    for (double distortion : {0.0, 0.08}) {
      const std::vector<double> X = cell_nodes(type, distortion, rng);
      const int n = fem::n_nodes(type);
      std::vector<double> u(3 * n);
      for (int i = 0; i < n; ++i) {
        const Vec3 ui = (F0 - Mat3::Identity()) * Eigen::Map<const Vec3>(X.data() + 3 * i) +
                        Vec3(0.1, -0.2, 0.3);
        for (int c = 0; c < 3; ++c) u[3 * i + c] = ui[c];
      }
      const fem::QuadratureRule& rule = default_rule(type);
      for (std::string_view model : models) {
        const Material material = material_of(model);
        SolidScratch scratch;
        std::vector<double> sigma(6 * rule.n_points()), points(3 * rule.n_points());
        ASSERT_EQ(
            solid_cauchy_stress(type, rule, material, X, u, sigma.data(), points.data(), scratch),
            ElementStatus::ok);
        const Voigt6 expected = cauchy_stress(material, F0);
        for (int q = 0; q < rule.n_points(); ++q) {
          const Eigen::Map<const Voigt6> s(sigma.data() + 6 * q);
          EXPECT_LT((s - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff())
              << fem::name(type) << " " << model_name(model) << " q " << q;
        }
        const Evaluation e = evaluate(type, material, X, u, false);
        Vec3 total = Vec3::Zero();
        Mat3 moment = Mat3::Zero();
        for (int i = 0; i < n; ++i) {
          const Eigen::Map<const Vec3> fi(e.f.data() + 3 * i);
          total += fi;
          moment += fi * Eigen::Map<const Vec3>(X.data() + 3 * i).transpose();
        }
        EXPECT_LT(total.cwiseAbs().maxCoeff(), 1e-12 * max_abs(e.f))
            << fem::name(type) << " " << model_name(model);
        if (distortion == 0.0) {
          Voigt6 S;
          material_response(material, F0, S, nullptr);
          const Mat3 P =
              model == "linear_elastic" ? voigt_to_tensor(S) : Mat3(F0 * voigt_to_tensor(S));
          const double volume = affine_map().determinant() * reference_volume(type);
          EXPECT_LT((moment - P * volume).cwiseAbs().maxCoeff(), 1e-12 * P.norm() * volume)
              << fem::name(type) << " " << model_name(model);
          // quadrature points map affinely: reference position = A xi + offset
          for (int q = 0; q < rule.n_points(); ++q) {
            const auto xi = rule.point(q);
            const Vec3 x = affine_map() * Vec3(xi[0], xi[1], xi[2]) + offset;
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(points[3 * q + c], x[c], 1e-13);
          }
        }
      }
    }
  }
}

// Symmetric Cauchy stress <=> the nodal forces carry no net moment about the CURRENT positions:
// sum_i x_i x f_i = 0 for any (non-homogeneous) deformation.
TEST(SolidElement, NodalForcesHaveNoNetMoment) {
  std::mt19937 rng(5);
  for (CellType type : volume_types) {
    for (std::string_view model : models) {
      const std::vector<double> X = cell_nodes(type, 0.08, rng);
      const std::vector<double> u = random_vector(3 * fem::n_nodes(type), 0.15, rng);
      const Evaluation e = evaluate(type, material_of(model), X, u, false);
      const bool small = model == "linear_elastic";
      Vec3 moment = Vec3::Zero();
      for (int i = 0; i < fem::n_nodes(type); ++i) {
        Vec3 x = Eigen::Map<const Vec3>(X.data() + 3 * i);
        if (!small) x += Eigen::Map<const Vec3>(u.data() + 3 * i);
        moment += x.cross(Eigen::Map<const Vec3>(e.f.data() + 3 * i));
      }
      EXPECT_LT(moment.norm(), 1e-12 * max_abs(e.f) * 5.0)
          << fem::name(type) << " " << model_name(model);
    }
  }
}

// Small strain: f = K u exactly, K does not depend on u and equals the finite-strain tangent at
// u = 0; K annihilates the six infinitesimal rigid modes.
TEST(SolidElement, LinearElasticityIsLinear) {
  std::mt19937 rng(17);
  for (CellType type : volume_types) {
    const std::vector<double> X = cell_nodes(type, 0.08, rng);
    const int n = 3 * fem::n_nodes(type);
    const std::vector<double> u = random_vector(n, 0.2, rng);
    const Material linear = material_of("linear_elastic");
    const Evaluation e = evaluate(type, linear, X, u);
    const Evaluation e0 = evaluate(type, linear, X, std::vector<double>(n, 0.0));
    const Evaluation svk0 =
        evaluate(type, material_of("saint_venant_kirchhoff"), X, std::vector<double>(n, 0.0));
    double residual = 0.0, k_change = 0.0, k_svk = 0.0;
    for (int i = 0; i < n; ++i) {
      double Ku = 0.0;
      for (int j = 0; j < n; ++j) {
        Ku += e.K[i * n + j] * u[j];
        k_change = std::max(k_change, std::abs(e.K[i * n + j] - e0.K[i * n + j]));
        k_svk = std::max(k_svk, std::abs(svk0.K[i * n + j] - e0.K[i * n + j]));
      }
      residual = std::max(residual, std::abs(Ku - e.f[i]));
    }
    EXPECT_LT(residual, 1e-13 * max_abs(e.K)) << fem::name(type);
    EXPECT_EQ(k_change, 0.0) << fem::name(type);
    EXPECT_LT(k_svk, 1e-13 * max_abs(e.K)) << fem::name(type);
    // rigid modes: 3 translations, 3 infinitesimal rotations about the origin
    for (int mode = 0; mode < 6; ++mode) {
      std::vector<double> r(n);
      for (int i = 0; i < n / 3; ++i) {
        const Eigen::Map<const Vec3> Xi(X.data() + 3 * i);
        Vec3 v = Vec3::Zero();
        if (mode < 3)
          v[mode] = 1.0;
        else
          v = Vec3::Unit(mode - 3).cross(Xi);
        for (int c = 0; c < 3; ++c) r[3 * i + c] = v[c];
      }
      double Kr = 0.0;
      for (int i = 0; i < n; ++i) {
        double row = 0.0;
        for (int j = 0; j < n; ++j) row += e.K[i * n + j] * r[j];
        Kr = std::max(Kr, std::abs(row));
      }
      EXPECT_LT(Kr, 1e-12 * max_abs(e.K) * 5.0) << fem::name(type) << " mode " << mode;
    }
  }
}

// Full integration leaves exactly six zero-energy modes (no hourglassing) on a distorted cell.
TEST(SolidElement, FullIntegrationHasOnlyRigidZeroModes) {
  std::mt19937 rng(8);
  for (CellType type : volume_types) {
    const std::vector<double> X = cell_nodes(type, 0.08, rng);
    const int n = 3 * fem::n_nodes(type);
    const Evaluation e =
        evaluate(type, material_of("linear_elastic"), X, std::vector<double>(n, 0.0));
    const Eigen::MatrixXd K = Eigen::Map<const Eigen::MatrixXd>(e.K.data(), n, n);
    const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(K).eigenvalues();
    int n_zero = 0;
    for (int k = 0; k < n; ++k) n_zero += std::abs(eig[k]) < 1e-10 * eig.cwiseAbs().maxCoeff();
    EXPECT_EQ(n_zero, 6) << fem::name(type);
    EXPECT_GT(eig.minCoeff(), -1e-10 * eig.cwiseAbs().maxCoeff()) << fem::name(type);
  }
}

TEST(SolidElement, InvertedAndDegenerateCells) {
  std::mt19937 rng(4);
  const CellType type = CellType::hex8;
  const std::vector<double> X = cell_nodes(type, 0.0, rng);
  const int n = fem::n_nodes(type);
  // collapse the cell through itself: u = -2 X_z e_z mirrors it (det F = -1)
  std::vector<double> u(3 * n, 0.0);
  for (int i = 0; i < n; ++i) u[3 * i + 2] = -2.0 * (X[3 * i + 2] - offset.z());
  EXPECT_EQ(evaluate(type, material_of("neo_hooke"), X, u).status, ElementStatus::inverted);
  EXPECT_EQ(evaluate(type, material_of("saint_venant_kirchhoff"), X, u).status,
            ElementStatus::inverted);
  EXPECT_EQ(evaluate(type, material_of("linear_elastic"), X, u).status, ElementStatus::ok);
  // an inside-out reference cell throws with the determinant in the message
  std::vector<double> mirrored = X;
  for (int i = 0; i < n; ++i) mirrored[3 * i + 2] *= -1.0;
  EXPECT_THROW(evaluate(type, material_of("neo_hooke"), mirrored, u), Error);
  // size and type mismatches
  SolidScratch scratch;
  std::vector<double> f(3 * n);
  EXPECT_THROW(solid_element(CellType::tet4, default_rule(type), material_of("neo_hooke"), X, u,
                             f.data(), nullptr, scratch),
               Error);
  EXPECT_THROW(solid_element(CellType::quad4, default_rule(CellType::quad4),
                             material_of("neo_hooke"), X, u, f.data(), nullptr, scratch),
               Error);
}

/// The same law without its constant_isotropic_tangent: the kernel then builds the tangent by
/// its generic path B^T C B from the C of response().
class GenericTangentLaw final : public MaterialLaw {
 public:
  explicit GenericTangentLaw(const MaterialLaw& law) : law_(law) {}
  std::string_view name() const override { return law_.name(); }
  std::string_view description() const override { return law_.description(); }
  std::span<const MaterialParameter> parameters() const override { return law_.parameters(); }
  bool finite_strain() const override { return law_.finite_strain(); }
  bool barrier() const override { return law_.barrier(); }
  void prepare(Material& m) const override { law_.prepare(m); }
  double reference_modulus(const Material& m) const override { return law_.reference_modulus(m); }
  double energy(const Material& m, const Mat3& F) const override { return law_.energy(m, F); }
  void response(const Material& m, const Mat3& F, Voigt6& S, Mat6* C) const override {
    law_.response(m, F, S, C);
  }

 private:
  const MaterialLaw& law_;
};

double max_abs_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, std::abs(a[k] - b[k]));
  return m;
}

// The closed-form tangent of laws with a constant isotropic C (SVK, linear elastic) equals the
// generic B^T C B to round-off, on distorted cells with random displacements; the force is the
// same computation. Also with a rule of more points than one batch of the closed form.
TEST(SolidElement, ClosedFormTangentEqualsGenericTangent) {
  std::mt19937 rng(31);
  for (std::string_view model : {"linear_elastic", "saint_venant_kirchhoff"}) {
    const Material fast = material_of(model);
    ASSERT_TRUE(fast.law->constant_isotropic_tangent(fast)) << model;
    const GenericTangentLaw generic_law(*fast.law);
    Material generic = fast;
    generic.law = &generic_law;
    ASSERT_FALSE(generic.law->constant_isotropic_tangent(generic));
    for (CellType type : volume_types) {
      for (int trial = 0; trial < 4; ++trial) {
        const std::vector<double> X = cell_nodes(type, 0.08, rng);
        const int n = 3 * fem::n_nodes(type);
        const std::vector<double> u =
            trial == 0 ? std::vector<double>(n, 0.0) : random_vector(n, 0.1, rng);
        const Evaluation a = evaluate(type, fast, X, u);
        const Evaluation b = evaluate(type, generic, X, u);
        ASSERT_EQ(a.status, ElementStatus::ok) << fem::name(type) << " " << model_name(model);
        ASSERT_EQ(b.status, ElementStatus::ok);
        EXPECT_EQ(a.f, b.f) << fem::name(type) << " " << model_name(model);
        EXPECT_LT(max_abs_difference(a.K, b.K), 1e-12 * max_abs(b.K))
            << fem::name(type) << " " << model_name(model) << " trial " << trial;
        double asym = 0.0;
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j)
            asym = std::max(asym, std::abs(a.K[i * n + j] - a.K[j * n + i]));
        EXPECT_EQ(asym, 0.0) << fem::name(type) << " " << model_name(model);
      }
    }
    // 64 and 125 points: more than SolidScratch::batch, so the outer products go in batches.
    for (int order : {4, 5}) {
      const CellType type = CellType::hex27;
      const fem::QuadratureRule& rule = fem::tensor_gauss(fem::Shape::hexahedron, order);
      ASSERT_GT(rule.n_points(), SolidScratch::batch);
      const std::vector<double> X = cell_nodes(type, 0.08, rng);
      const int n = 3 * fem::n_nodes(type);
      const std::vector<double> u = random_vector(n, 0.1, rng);
      std::vector<double> f_a(n), f_b(n), K_a(n * n), K_b(n * n);
      SolidScratch scratch;
      ASSERT_EQ(solid_element(type, rule, fast, X, u, f_a.data(), K_a.data(), scratch),
                ElementStatus::ok);
      ASSERT_EQ(solid_element(type, rule, generic, X, u, f_b.data(), K_b.data(), scratch),
                ElementStatus::ok);
      EXPECT_EQ(f_a, f_b);
      EXPECT_LT(max_abs_difference(K_a, K_b), 1e-12 * max_abs(K_b))
          << model_name(model) << " " << rule.n_points() << " points";
    }
  }
}

TEST(SolidElement, DefaultRules) {
  EXPECT_EQ(default_rule(CellType::hex8).n_points(), 8);
  EXPECT_EQ(default_rule(CellType::hex20).n_points(), 27);
  EXPECT_EQ(default_rule(CellType::hex27).n_points(), 27);
  EXPECT_GE(default_rule(CellType::tet4).degree, 1);
  EXPECT_GE(default_rule(CellType::tet10).degree, 4);
  EXPECT_GE(default_rule(CellType::tri6).degree, 4);
  EXPECT_THROW(default_rule(CellType::line2), Error);
}

}  // namespace
}  // namespace mortise::mechanics
