#pragma once
// Material laws in the total-Lagrangian form the solid kernels need: second Piola-Kirchhoff
// stress S and its material tangent C = dS/dE at a deformation gradient F.
//
// A law is one class implementing MaterialLaw in its own file under materials/, listed once in
// material_registry.cpp; the input reader, the kernels and the docs take everything else (name,
// parameters with their admissible ranges, whether it is small-strain, whether an inverted point
// is inadmissible) from the law itself. CONTRIBUTING.md has the recipe.
//
// Voigt conventions (base/types.h): stresses XX YY ZZ XY YZ XZ; strains in the same order with
// ENGINEERING shears (2 E_XY, 2 E_YZ, 2 E_XZ), so that S = C * E_voigt and C is symmetric.
// Units are the caller's (moduli and stresses share one unit, e.g. Pa).
#include <array>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "mortise/base/types.h"

namespace mortise::mechanics {

inline constexpr int max_material_parameters = 8;

/// One parameter of a law as written in the input file. Admissible: lower < value < upper
/// (bounds included where the flags say so).
struct MaterialParameter {
  std::string_view key;      ///< input key, e.g. "E"
  std::string_view meaning;  ///< e.g. "Young's modulus"
  double lower;
  double upper;
  bool lower_included = false;
  bool upper_included = false;
  bool admits(double value) const;
  /// "(0, inf)", "(-1, 0.5)", ...
  std::string range() const;
  /// "must be positive", "must lie in (-1, 0.5)", ...
  std::string requirement() const;
};

class MaterialLaw;

/// The Lame parameters of Hooke's isotropic tangent C = lambda 1 (x) 1 + 2 mu I_sym.
struct LameParameters {
  double lambda;
  double mu;
};

/// A law with its parameter values (in the law's parameters() order) and the constants the law
/// derives from them once (e.g. the Lame parameters). A small value: copy it freely.
struct Material {
  const MaterialLaw* law = nullptr;
  std::array<double, max_material_parameters> values{};
  std::array<double, max_material_parameters> constants{};

  std::string_view name() const;
  /// The value of parameter `key`; throws mortise::Error if the law has no such parameter.
  double parameter(std::string_view key) const;
};

/// The interface of a material law. Implementations are stateless singletons.
class MaterialLaw {
 public:
  virtual ~MaterialLaw() = default;
  /// The name used in input files (`model: <name>`).
  virtual std::string_view name() const = 0;
  /// One line for docs and `mortise help materials`.
  virtual std::string_view description() const = 0;
  virtual std::span<const MaterialParameter> parameters() const = 0;
  /// False for small-strain laws: S is then the small-strain stress of eps = sym(F - I), the
  /// kernels use the linear strain operator, and Cauchy stress = S.
  virtual bool finite_strain() const = 0;
  /// True if the energy has a barrier at det F -> 0: an inverted point is inadmissible (the step
  /// is cut back) instead of merely unphysical.
  virtual bool barrier() const = 0;
  /// Fills m.constants from m.values (already checked against the ranges); throws mortise::Error
  /// for inadmissible combinations.
  virtual void prepare(Material& m) const = 0;
  /// A representative small-strain modulus (e.g. Young's modulus) for stiffness-scaled defaults
  /// such as the contact constant c_n.
  virtual double reference_modulus(const Material& m) const = 0;
  /// Strain energy per reference volume W(F).
  virtual double energy(const Material& m, const Mat3& F) const = 0;
  /// S and, if C is non-null, C = dS/dE (6x6 Voigt, symmetric) at F.
  virtual void response(const Material& m, const Mat3& F, Voigt6& S, Mat6* C) const = 0;
  /// If C = dS/dE is Hooke's isotropic tensor with the SAME Lame parameters at every F (St.
  /// Venant-Kirchhoff; linear_elastic, whose C is the small-strain one), those parameters;
  /// otherwise std::nullopt (the default). The solid kernel then builds its tangent in closed
  /// form instead of as B^T C B and asks response() for S only, so a law that answers here must
  /// return exactly isotropic::tangent(lambda, mu) as its C.
  virtual std::optional<LameParameters> constant_isotropic_tangent(const Material& m) const {
    (void)m;
    return std::nullopt;
  }
};

/// A material of the named law with the given parameter values (every parameter of the law
/// required, each in its range). Throws mortise::Error naming the law, the parameter and its
/// range otherwise. Example: make_material("neo_hooke", {{"E", 1000}, {"nu", 0.3}}).
Material make_material(std::string_view law,
                       std::initializer_list<std::pair<std::string_view, double>> values);

/// Strain energy per reference volume W(F). Throws mortise::Error for a barrier law at det F <= 0.
double strain_energy_density(const Material& material, const Mat3& F);

/// S and, if C is non-null, C = dS/dE at F. Throws mortise::Error for a barrier law at
/// det F <= 0 (an inverted point; the element kernel checks first and reports it as a status).
void material_response(const Material& material, const Mat3& F, Voigt6& S, Mat6* C);

/// Cauchy stress sigma = F S F^T / J (Voigt); small-strain laws: sigma = S.
Voigt6 cauchy_stress(const Material& material, const Mat3& F);

/// Von Mises equivalent stress of a Voigt stress (XX YY ZZ XY YZ XZ).
double von_mises(const Voigt6& s);

/// Voigt vector <-> symmetric 3x3 tensor (stress-like: no factor 2 on the shears).
Mat3 voigt_to_tensor(const Voigt6& v);
Voigt6 tensor_to_voigt(const Mat3& m);

}  // namespace mortise::mechanics
