// Small-strain Hooke: sigma = lambda tr(eps) I + 2 mu eps, eps = sym(F - I), W = 1/2 eps:C:eps.
// Not objective: for small displacements and rotations only.
#include "mortise/mechanics/materials/linear_elastic.h"

#include "mortise/mechanics/materials/isotropic.h"

namespace mortise::mechanics {
namespace {

class LinearElastic final : public MaterialLaw {
 public:
  std::string_view name() const override { return "linear_elastic"; }
  std::string_view description() const override {
    return "small-strain Hooke's law (linear kinematics: small displacements and rotations only)";
  }
  std::span<const MaterialParameter> parameters() const override { return isotropic::parameters; }
  bool finite_strain() const override { return false; }
  bool barrier() const override { return false; }
  void prepare(Material& m) const override { isotropic::prepare(m); }
  double reference_modulus(const Material& m) const override { return m.values[0]; }
  double energy(const Material& m, const Mat3& F) const override {
    const Mat3 eps = 0.5 * (F + F.transpose()) - Mat3::Identity();
    const double tr = eps.trace();
    return 0.5 * isotropic::lambda(m) * tr * tr + isotropic::mu(m) * eps.squaredNorm();
  }
  void response(const Material& m, const Mat3& F, Voigt6& S, Mat6* C) const override {
    const Mat3 eps = 0.5 * (F + F.transpose()) - Mat3::Identity();
    const double tr = eps.trace();
    S = tensor_to_voigt(2.0 * isotropic::mu(m) * eps);
    for (int a = 0; a < 3; ++a) S[a] += isotropic::lambda(m) * tr;
    if (C) *C = isotropic::tangent(isotropic::lambda(m), isotropic::mu(m));
  }
  std::optional<LameParameters> constant_isotropic_tangent(const Material& m) const override {
    return LameParameters{isotropic::lambda(m), isotropic::mu(m)};
  }
};

}  // namespace

const MaterialLaw& linear_elastic_law() {
  static const LinearElastic law;
  return law;
}

}  // namespace mortise::mechanics
