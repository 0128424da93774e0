// A generated corpus of contact problems (issue 25, item 7): two blocks of one footprint pressed
// together, with random element types (hex8, hex20, tet4, tet10), non-matching mesh ratios,
// stiffness ratios 1 .. 1e3, either block as the slave, an initial gap, one or two steps,
// displacement-driven (under a random rigid rotation and offset) or load-driven, Poisson's ratio
// 0 (a uniform uniaxial state: the patch test, exact) or 0.3 (bulging, frictionless sliding: not
// uniform). Every run must satisfy the invariants a user relies on:
//   - it completes with the default settings (formulation, tolerances, solver);
//   - loads and reactions balance to 1e-10 of its forces;
//   - no slave node lies deeper than 0.01 x its face size behind the master side (geometric);
//   - nu = 0: the exact answer (von Mises stress = contact pressure = the uniaxial stress at every
//     point, every slave node in contact), checked by the run's own checks;
//   - displacement-driven: the same answers under a rigid rotation and offset (the contact force's
//     magnitude, the active set and the penetration of the unrotated twin).
// `make test` runs the first MORTISE_CORPUS_CASES (default 16) cases; `make corpus` runs 200.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

#include "run_text.h"

namespace mortise {
namespace {

struct Case {
  int index = 0;
  std::string element;
  int n_lower = 2, n_upper = 3, nz_lower = 1, nz_upper = 1;
  double width = 1, h_lower = 0.5, h_upper = 0.5;
  double e_lower = 1000, e_upper = 1000, nu = 0;
  bool slave_upper = true;
  bool load_driven = false;
  double gap = 0;         ///< initial distance between the blocks
  double closure = 0.01;  ///< displacement-driven: how far the upper top moves down
  double pressure = 1;    ///< load-driven: the pressure on the upper top
  int n_steps = 1;
  Vec3 axis = Vec3::UnitZ();
  double angle = 0;  ///< degrees; 0 for the unrotated twin
  Vec3 offset = Vec3::Zero();

  std::string name() const {
    return fmt::format("case{}_{}{}", index, element, angle != 0 ? "_rotated" : "");
  }
  double slave_h() const {
    const int n = slave_upper ? n_upper : n_lower;
    return width / n;
  }
};

Case make_case(int index) {
  std::mt19937 rng(static_cast<unsigned>(1000 + index));
  const auto uniform = [&](double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(rng);
  };
  const auto pick = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  Case c;
  c.index = index;
  const char* elements[] = {"hex8", "hex20", "tet4", "tet10"};
  c.element = elements[pick(0, 3)];
  const bool quadratic = c.element == "hex20" || c.element == "tet10";
  c.n_lower = pick(2, quadratic ? 3 : 5);
  do c.n_upper = pick(2, quadratic ? 3 : 5);
  while (c.n_upper == c.n_lower);  // non-matching
  c.width = uniform(0.5, 2.0);
  c.h_lower = c.width * uniform(0.3, 0.6);
  c.h_upper = c.width * uniform(0.3, 0.6);
  c.e_lower = 1000.0;
  c.e_upper = 1000.0 * std::pow(10.0, pick(-3, 3) * 1.0);  // stiffness ratios 1e-3 .. 1e3
  if (pick(0, 1)) std::swap(c.e_lower, c.e_upper);
  c.nu = pick(0, 2) == 0 ? 0.3 : 0.0;
  c.slave_upper = pick(0, 1) == 1;
  c.load_driven = pick(0, 2) == 0;
  c.n_steps = pick(1, 2);
  const double soft = std::min(c.e_lower, c.e_upper);
  if (c.load_driven) {
    c.pressure = soft * uniform(0.002, 0.02);  // strains of a few per mille to 2 %
  } else {
    c.gap = pick(0, 1) ? 0.0 : c.width * uniform(1e-3, 1e-2);
    c.closure = c.gap + (c.h_lower + c.h_upper) * uniform(0.002, 0.02) * 0.5;
    c.axis = Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)).normalized();
    c.angle = uniform(10, 170);
    c.offset = Vec3(uniform(-3, 3), uniform(-3, 3), uniform(-3, 3));
  }
  return c;
}

/// Rotation of `c` as a matrix (its transforms: rotate about the origin, then translate).
Mat3 rotation(const Case& c) {
  return Eigen::AngleAxisd(c.angle * M_PI / 180.0, c.axis).toRotationMatrix();
}

/// The uniform uniaxial state of nu = 0 (neo-Hooke, lateral stretches 1: the Cauchy stress is the
/// nominal one, P = mu (lambda - 1 / lambda), mu = E / 2): the pressure that closes `closure`
/// minus the gap over the two heights.
double uniaxial_pressure(const Case& c) {
  const auto stretch = [](double p, double E) {  // lambda with mu (lambda - 1 / lambda) = -p
    const double q = -p / (E / 2);
    return 0.5 * (q + std::sqrt(q * q + 4));
  };
  const double target = -(c.closure - c.gap);
  double lo = 0, hi = std::max(c.e_lower, c.e_upper);
  for (int i = 0; i < 200; ++i) {
    const double p = 0.5 * (lo + hi);
    const double shortening =
        c.h_lower * (stretch(p, c.e_lower) - 1) + c.h_upper * (stretch(p, c.e_upper) - 1);
    (shortening > target ? lo : hi) = p;
  }
  return 0.5 * (lo + hi);
}

std::string yaml(const Case& c) {
  const bool quadratic = c.element == "hex20" || c.element == "tet10";
  const int nz_lower = std::max(1, c.n_lower / 2), nz_upper = std::max(1, c.n_upper / 2);
  std::string transforms;
  if (c.angle != 0)
    transforms = fmt::format(
        "\n    transforms: [{{rotate: {{axis: [{:.17g}, {:.17g}, {:.17g}], angle: {:.17g}}}}}, "
        "{{translate: [{:.17g}, {:.17g}, {:.17g}]}}]",
        c.axis.x(), c.axis.y(), c.axis.z(), c.angle, c.offset.x(), c.offset.y(), c.offset.z());
  std::string text = fmt::format(
      R"(title: "{0}"
mesh:
  - name: lower
    box: {{min: [0, 0, 0], max: [{1}, {1}, {2}], divisions: [{3}, {3}, {4}], element: {5}}}{6}
  - name: upper
    box: {{min: [0, 0, {7}], max: [{1}, {1}, {8}], divisions: [{9}, {9}, {10}], element: {5}}}{6}
materials:
  a: {{model: neo_hooke, E: {11}, nu: {13}}}
  b: {{model: neo_hooke, E: {12}, nu: {13}}}
bodies:
  lower: {{blocks: [lower.box], material: a}}
  upper: {{blocks: [upper.box], material: b}}
boundary_conditions:
  - {{set: lower.zmin, components: [x, y, z], value: 0}}
)",
      c.name(), c.width, c.h_lower, c.n_lower, nz_lower, c.element, transforms, c.h_lower + c.gap,
      c.h_lower + c.gap + c.h_upper, c.n_upper, nz_upper, c.e_lower, c.e_upper, c.nu);
  (void)quadratic;
  if (c.load_driven) {
    text += "  - {set: upper.zmax, components: [x, y], value: 0}\n";
    text += fmt::format("loads:\n  - {{type: pressure, side_set: upper.zmax, value: {:.17g}}}\n",
                        c.pressure);
  } else {
    const Vec3 d = rotation(c) * Vec3(0, 0, -c.closure);
    text += fmt::format("  - {{set: upper.zmax, components: [x], value: {:.17g}}}\n", d.x());
    text += fmt::format("  - {{set: upper.zmax, components: [y], value: {:.17g}}}\n", d.y());
    text += fmt::format("  - {{set: upper.zmax, components: [z], value: {:.17g}}}\n", d.z());
  }
  text += fmt::format(
      "interfaces:\n  - {{name: contact, type: contact, slave: {}, master: {}}}\nsteps: "
      "{{n_steps: {}}}\n",
      c.slave_upper ? "upper.zmin" : "lower.zmax", c.slave_upper ? "lower.zmax" : "upper.zmin",
      c.n_steps);
  text += "checks:\n  - {name: balance, quantity: equilibrium, expect: 0, abs_tol: 1.0e-10}\n";
  text += fmt::format(
      "  - {{name: penetration, quantity: penetration, interface: contact, expect: 0, abs_tol: "
      "{:.17g}}}\n",
      0.01 * c.slave_h());
  if (c.nu == 0) {
    const double p = c.load_driven ? c.pressure : uniaxial_pressure(c);
    for (const char* body : {"lower", "upper"})
      text += fmt::format(
          "  - {{name: von_mises_{0}, quantity: stress, component: von_mises, body: {0}, expect: "
          "{1:.17g}, rel_tol: 1.0e-8}}\n",
          body, p);
    text += fmt::format(
        "  - {{name: pressure, quantity: contact_traction, component: normal, interface: contact, "
        "expect: {:.17g}, rel_tol: 1.0e-8}}\n",
        p);
  }
  return text;
}

int corpus_size() {
  const char* n = std::getenv("MORTISE_CORPUS_CASES");
  return n ? std::max(1, std::atoi(n)) : 16;
}

TEST(ContactCorpus, EveryRunSatisfiesTheInvariants) {
  const int n = corpus_size();
  int passed = 0, exact = 0, rotated = 0;
  for (int i = 0; i < n; ++i) {
    const Case c = make_case(i);
    SCOPED_TRACE(yaml(c));
    const run_text::Outcome o = run_text::run(c.name(), yaml(c));
    bool ok = o.result.exit_code == problem::exit_ok;
    EXPECT_EQ(o.result.exit_code, problem::exit_ok) << c.name() << ": " << o.result.failure;
    for (const auto& check : o.result.checks) {
      EXPECT_TRUE(check.passed) << c.name() << " " << check.name << ": " << check.description
                                << " measured " << check.measured << " expected " << check.expect
                                << " tol " << check.tolerance;
      ok = ok && check.passed;
    }
    if (c.nu == 0 && ok) ++exact;
    if (c.angle != 0 && o.result.exit_code == problem::exit_ok) {
      // The unrotated twin gives the same answers.
      Case twin = c;
      twin.angle = 0;
      const run_text::Outcome t = run_text::run(twin.name(), yaml(twin));
      ASSERT_EQ(t.result.exit_code, problem::exit_ok) << twin.name() << ": " << t.result.failure;
      const auto& a = o.summary["interfaces"][0];
      const auto& b = t.summary["interfaces"][0];
      const auto magnitude = [](const nlohmann::json& v) {
        return std::hypot(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
      };
      const double fa = magnitude(a["slave_contact_force"]),
                   fb = magnitude(b["slave_contact_force"]);
      EXPECT_NEAR(fa, fb, 1e-8 * fb) << c.name();
      EXPECT_EQ(a["active_nodes"], b["active_nodes"]) << c.name();
      EXPECT_NEAR(a["max_penetration"].get<double>(), b["max_penetration"].get<double>(),
                  1e-8 * c.slave_h())
          << c.name();
      ok = ok && std::abs(fa - fb) <= 1e-8 * fb && a["active_nodes"] == b["active_nodes"];
      if (ok) ++rotated;
    }
    if (ok) ++passed;
  }
  std::printf(
      "contact corpus: %d of %d runs satisfy every invariant (%d exact patch tests, %d "
      "rotated runs equal to their twins)\n",
      passed, n, exact, rotated);
  EXPECT_EQ(passed, n);
}

}  // namespace
}  // namespace mortise
