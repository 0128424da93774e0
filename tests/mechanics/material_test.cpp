// Material laws: S = dW/dE and C = dS/dE by finite differences, exact uniaxial nominal stresses,
// objectivity, Hooke's law for uniaxial stress, consistency of the laws at small strain.
#include "mortise/mechanics/material.h"
#include "mortise/mechanics/material_registry.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <random>

#include "mortise/base/error.h"

namespace mortise::mechanics {
namespace {

constexpr int voigt_i[6] = {0, 1, 2, 0, 1, 0};
constexpr int voigt_j[6] = {0, 1, 2, 1, 2, 2};

Material make(std::string_view model, double E = 210.0, double nu = 0.3) {
  return make_material(model, {{"E", E}, {"nu", nu}});
}

Mat3 random_deformation(std::mt19937& rng, double amplitude) {
  std::uniform_real_distribution<double> d(-amplitude, amplitude);
  Mat3 F = Mat3::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) F(i, j) += d(rng);
  return F;
}

/// The symmetric stretch U = sqrt(2 E + I); W and S of SVK/NH depend on F only through C = U^2.
Mat3 stretch_from_green_strain(const Mat3& E) {
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(2.0 * E + Mat3::Identity());
  return eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().asDiagonal() *
         eig.eigenvectors().transpose();
}

double max_abs(const Eigen::MatrixXd& m) {
  return m.cwiseAbs().maxCoeff();
}

TEST(Material, LameParametersAndRanges) {
  const Material m = make("neo_hooke", 100.0, 0.25);
  EXPECT_NEAR(m.constants[1], 40.0, 1e-12);  // mu
  EXPECT_NEAR(m.constants[0], 40.0, 1e-12);  // lambda = 100*0.25/(1.25*0.5)
  EXPECT_EQ(m.parameter("E"), 100.0);
  EXPECT_EQ(m.law->reference_modulus(m), 100.0);
  EXPECT_THROW(make("neo_hooke", 1.0, 0.5), Error);
  EXPECT_THROW(make("neo_hooke", -1.0, 0.3), Error);
  EXPECT_THROW(make_material("neo_hooke", {{"E", 1.0}}), Error);                 // nu missing
  EXPECT_THROW(make_material("neo_hooke", {{"E", 1.0}, {"mu", 1.0}}), Error);    // unknown key
  EXPECT_THROW(make_material("no_such_law", {{"E", 1.0}, {"nu", 0.0}}), Error);  // unknown law
  EXPECT_THROW(m.parameter("mu"), Error);
}

// Every registered law declares what the rest of Mortise relies on.
TEST(Material, RegistryDescribesEveryLaw) {
  ASSERT_GE(material_laws().size(), 3u);
  for (const MaterialLaw* law : material_laws()) {
    EXPECT_EQ(find_material_law(law->name()), law);
    EXPECT_FALSE(law->description().empty()) << law->name();
    EXPECT_FALSE(law->parameters().empty()) << law->name();
    EXPECT_LE(law->parameters().size(), static_cast<std::size_t>(max_material_parameters));
  }
  EXPECT_FALSE(find_material_law("linear_elastic")->finite_strain());
  EXPECT_TRUE(find_material_law("neo_hooke")->barrier());
  EXPECT_FALSE(find_material_law("saint_venant_kirchhoff")->barrier());
}

// A law that declares a constant isotropic tangent returns exactly that C at every F (the solid
// kernel's closed-form tangent relies on it); the others declare none.
TEST(Material, ConstantIsotropicTangentIsTheTangent) {
  std::mt19937 rng(12);
  for (const MaterialLaw* law : material_laws()) {
    const Material m = make(law->name(), 150.0, 0.27);
    const std::optional<LameParameters> lame = law->constant_isotropic_tangent(m);
    if (law->name() == "neo_hooke") {
      EXPECT_FALSE(lame);
    }
    if (law->name() == "saint_venant_kirchhoff" || law->name() == "linear_elastic") {
      ASSERT_TRUE(lame) << law->name();
    }
    if (!lame) continue;
    EXPECT_EQ(lame->lambda, m.constants[0]) << law->name();
    EXPECT_EQ(lame->mu, m.constants[1]) << law->name();
    Mat6 expected = Mat6::Zero();
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) expected(a, b) = lame->lambda;
      expected(a, a) += 2.0 * lame->mu;
      expected(a + 3, a + 3) = lame->mu;
    }
    for (int trial = 0; trial < 5; ++trial) {
      Voigt6 S;
      Mat6 C;
      material_response(m, random_deformation(rng, 0.3), S, &C);
      EXPECT_EQ(C, expected) << law->name();
    }
  }
}

// P = F S must equal dW/dF (central differences on F).
TEST(Material, StressIsDerivativeOfEnergy) {
  std::mt19937 rng(7);
  for (std::string_view model : {"linear_elastic", "saint_venant_kirchhoff", "neo_hooke"}) {
    const Material mat = make(model);
    for (int trial = 0; trial < 5; ++trial) {
      const Mat3 F = random_deformation(rng, 0.3);
      Voigt6 S;
      material_response(mat, F, S, nullptr);
      // linear_elastic: S is the small-strain stress, dW/dF = sigma (symmetric), no F factor.
      const Mat3 P = model == "linear_elastic" ? voigt_to_tensor(S) : Mat3(F * voigt_to_tensor(S));
      Mat3 P_fd;
      const double h = 1e-6;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          Mat3 Fp = F, Fm = F;
          Fp(i, j) += h;
          Fm(i, j) -= h;
          P_fd(i, j) =
              (strain_energy_density(mat, Fp) - strain_energy_density(mat, Fm)) / (2.0 * h);
        }
      EXPECT_LT(max_abs(P - P_fd), 1e-6 * max_abs(P)) << "model " << model << "\n"
                                                      << P << "\n"
                                                      << P_fd;
    }
  }
}

// C = dS/dE with engineering shears: column c is dS / d(E_voigt[c]).
TEST(Material, TangentIsDerivativeOfStress) {
  std::mt19937 rng(11);
  for (std::string_view model : {"saint_venant_kirchhoff", "neo_hooke"}) {
    const Material mat = make(model);
    for (int trial = 0; trial < 5; ++trial) {
      const Mat3 F = random_deformation(rng, 0.3);
      const Mat3 E = 0.5 * (F.transpose() * F - Mat3::Identity());
      Voigt6 S;
      Mat6 C;
      material_response(mat, F, S, &C);
      // S depends on C = F^T F only: the stretch U gives the same S.
      Voigt6 S_from_U;
      material_response(mat, stretch_from_green_strain(E), S_from_U, nullptr);
      EXPECT_LT((S - S_from_U).cwiseAbs().maxCoeff(), 1e-10 * S.cwiseAbs().maxCoeff());

      Mat6 C_fd;
      const double h = 1e-6;
      for (int c = 0; c < 6; ++c) {
        Mat3 dE = Mat3::Zero();
        // an engineering shear gamma = 2 E_kl: E_kl and E_lk each move by h/2
        const double step = c < 3 ? h : 0.5 * h;
        dE(voigt_i[c], voigt_j[c]) += step;
        if (c >= 3) dE(voigt_j[c], voigt_i[c]) += step;
        Voigt6 Sp, Sm;
        material_response(mat, stretch_from_green_strain(E + dE), Sp, nullptr);
        material_response(mat, stretch_from_green_strain(E - dE), Sm, nullptr);
        C_fd.col(c) = (Sp - Sm) / (2.0 * h);
      }
      EXPECT_LT(max_abs(C - C_fd), 1e-6 * max_abs(C)) << "model " << model << "\n"
                                                      << C << "\n"
                                                      << C_fd;
      EXPECT_LT(max_abs(C - C.transpose()), 1e-12 * max_abs(C));
    }
  }
}

// nu = 0: uniaxial stretch lam along X with the other stretches 1 is a uniaxial stress state.
TEST(Material, UniaxialNominalStressExact) {
  const double E = 7.0;
  const double mu = E / 2.0;
  for (double lam : {0.6, 0.9, 1.0, 1.2, 1.7}) {
    Mat3 F = Mat3::Identity();
    F(0, 0) = lam;
    {
      Voigt6 S;
      material_response(make("saint_venant_kirchhoff", E, 0.0), F, S, nullptr);
      const Mat3 P = F * voigt_to_tensor(S);
      EXPECT_NEAR(P(0, 0), E * lam * (lam * lam - 1.0) / 2.0, 1e-13 * E);
      EXPECT_NEAR(P.norm() - std::abs(P(0, 0)), 0.0, 1e-13 * E);
    }
    {
      Voigt6 S;
      material_response(make("neo_hooke", E, 0.0), F, S, nullptr);
      const Mat3 P = F * voigt_to_tensor(S);
      EXPECT_NEAR(P(0, 0), mu * (lam - 1.0 / lam), 1e-13 * E);
      EXPECT_NEAR(P.norm() - std::abs(P(0, 0)), 0.0, 1e-13 * E);
    }
  }
}

// sigma(Q F) = Q sigma(F) Q^T for the finite-strain laws.
TEST(Material, CauchyStressIsObjective) {
  std::mt19937 rng(3);
  for (std::string_view model : {"saint_venant_kirchhoff", "neo_hooke"}) {
    const Material mat = make(model);
    for (int trial = 0; trial < 5; ++trial) {
      const Mat3 F = random_deformation(rng, 0.3);
      const Mat3 Q = Eigen::AngleAxisd(0.3 + trial, Vec3(1.0, 2.0 - trial, 0.5).normalized())
                         .toRotationMatrix();
      const Mat3 sigma = voigt_to_tensor(cauchy_stress(mat, F));
      const Mat3 sigma_rotated = voigt_to_tensor(cauchy_stress(mat, Q * F));
      EXPECT_LT(max_abs(sigma_rotated - Q * sigma * Q.transpose()), 1e-12 * max_abs(sigma));
      // and it is not trivially invariant: the unrotated stress differs
      EXPECT_GT(max_abs(sigma_rotated - sigma), 1e-3 * max_abs(sigma));
    }
  }
}

// Hooke: the strain of a uniaxial stress state (eps_xx = e, eps_yy = eps_zz = -nu e) gives
// sigma_xx = E e and zero elsewhere; a pure shear strain gamma gives tau = G gamma.
TEST(Material, LinearElasticIsHooke) {
  const double E = 210.0, nu = 0.3, e = 1e-3;
  const Material mat = make("linear_elastic", E, nu);
  Mat3 F = Mat3::Identity();
  F(0, 0) += e;
  F(1, 1) -= nu * e;
  F(2, 2) -= nu * e;
  Voigt6 S;
  Mat6 C;
  material_response(mat, F, S, &C);
  EXPECT_NEAR(S[0], E * e, 1e-12 * E * e);
  for (int k = 1; k < 6; ++k) EXPECT_NEAR(S[k], 0.0, 1e-12 * E * e);
  Mat3 G = Mat3::Identity();
  G(1, 2) = e;  // displacement gradient with only du_y/dZ: engineering shear gamma_YZ = e
  material_response(mat, G, S, nullptr);
  EXPECT_NEAR(S[4], E / (2.0 * (1.0 + nu)) * e, 1e-12 * E * e);
  // the tangent's inverse is the compliance: 1/E on the diagonal, -nu/E off it, 1/G on shears
  const Mat6 compliance = C.inverse();
  EXPECT_NEAR(compliance(0, 0), 1.0 / E, 1e-12);
  EXPECT_NEAR(compliance(0, 1), -nu / E, 1e-12);
  EXPECT_NEAR(compliance(3, 3), 2.0 * (1.0 + nu) / E, 1e-12);
  // linear: S(F) is linear in F - I, and invariant under adding a skew (infinitesimal rotation)
  Mat3 W = Mat3::Zero();
  W(0, 1) = 0.2;
  W(1, 0) = -0.2;
  Voigt6 S_rot;
  material_response(mat, Mat3::Identity() + W, S_rot, nullptr);
  EXPECT_LT(S_rot.cwiseAbs().maxCoeff(), 1e-14);
}

// All three laws agree at the reference state (same C) and to first order near it.
TEST(Material, FiniteStrainLawsReduceToHookeAtSmallStrain) {
  std::mt19937 rng(5);
  Mat6 C_lin, C_svk, C_nh;
  Voigt6 S;
  material_response(make("linear_elastic"), Mat3::Identity(), S, &C_lin);
  material_response(make("saint_venant_kirchhoff"), Mat3::Identity(), S, &C_svk);
  material_response(make("neo_hooke"), Mat3::Identity(), S, &C_nh);
  EXPECT_LT(max_abs(C_svk - C_lin), 1e-12 * max_abs(C_lin));
  EXPECT_LT(max_abs(C_nh - C_lin), 1e-12 * max_abs(C_lin));
  Mat3 H = random_deformation(rng, 1.0) - Mat3::Identity();
  H = 1e-6 * (H + H.transpose());  // small symmetric displacement gradient, no rotation
  Voigt6 S_lin, S_nh;
  material_response(make("linear_elastic"), Mat3::Identity() + H, S_lin, nullptr);
  material_response(make("neo_hooke"), Mat3::Identity() + H, S_nh, nullptr);
  EXPECT_LT((S_lin - S_nh).cwiseAbs().maxCoeff(), 1e-5 * S_lin.cwiseAbs().maxCoeff());
}

TEST(Material, NeoHookeRejectsInvertedPoint) {
  Mat3 F = Mat3::Identity();
  F(2, 2) = -0.5;
  Voigt6 S;
  EXPECT_THROW(material_response(make("neo_hooke"), F, S, nullptr), Error);
  EXPECT_NO_THROW(material_response(make("saint_venant_kirchhoff"), F, S, nullptr));
}

}  // namespace
}  // namespace mortise::mechanics

namespace mortise::mechanics {
namespace {

TEST(VonMises, UniaxialHydrostaticAndShear) {
  Voigt6 s = Voigt6::Zero();
  s[2] = -250.0;
  EXPECT_DOUBLE_EQ(von_mises(s), 250.0);  // uniaxial: |sigma|
  s << 7.0, 7.0, 7.0, 0, 0, 0;
  EXPECT_DOUBLE_EQ(von_mises(s), 0.0);  // hydrostatic
  s << 0, 0, 0, 0, 4.0, 0;
  EXPECT_NEAR(von_mises(s), std::sqrt(3.0) * 4.0, 1e-14);  // pure shear: sqrt(3) tau
}

}  // namespace
}  // namespace mortise::mechanics
