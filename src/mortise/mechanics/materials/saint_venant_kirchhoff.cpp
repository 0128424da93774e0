// St. Venant-Kirchhoff: W = lambda/2 (tr E)^2 + mu E:E, S = lambda tr(E) I + 2 mu E, C constant.
// No barrier: an inverted point still has a finite energy and exact derivatives.
#include "mortise/mechanics/materials/saint_venant_kirchhoff.h"

#include "mortise/mechanics/materials/isotropic.h"

namespace mortise::mechanics {
namespace {

class SaintVenantKirchhoff final : public MaterialLaw {
 public:
  std::string_view name() const override { return "saint_venant_kirchhoff"; }
  std::string_view description() const override {
    return "St. Venant-Kirchhoff (Hooke's law in Green-Lagrange strain; large rotations, "
           "moderate strains)";
  }
  std::span<const MaterialParameter> parameters() const override { return isotropic::parameters; }
  bool finite_strain() const override { return true; }
  bool barrier() const override { return false; }
  void prepare(Material& m) const override { isotropic::prepare(m); }
  double reference_modulus(const Material& m) const override { return m.values[0]; }
  double energy(const Material& m, const Mat3& F) const override {
    const Mat3 E = 0.5 * (F.transpose() * F - Mat3::Identity());
    const double tr = E.trace();
    return 0.5 * isotropic::lambda(m) * tr * tr + isotropic::mu(m) * E.squaredNorm();
  }
  void response(const Material& m, const Mat3& F, Voigt6& S, Mat6* C) const override {
    const Mat3 E = 0.5 * (F.transpose() * F - Mat3::Identity());
    const double tr = E.trace();
    S = tensor_to_voigt(2.0 * isotropic::mu(m) * E);
    for (int a = 0; a < 3; ++a) S[a] += isotropic::lambda(m) * tr;
    if (C) *C = isotropic::tangent(isotropic::lambda(m), isotropic::mu(m));
  }
  std::optional<LameParameters> constant_isotropic_tangent(const Material& m) const override {
    return LameParameters{isotropic::lambda(m), isotropic::mu(m)};
  }
};

}  // namespace

const MaterialLaw& saint_venant_kirchhoff_law() {
  static const SaintVenantKirchhoff law;
  return law;
}

}  // namespace mortise::mechanics
