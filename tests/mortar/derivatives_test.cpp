// Derivatives of the mortar integration points (xi_slave, xi_master, weight) with respect to
// every slave and master nodal coordinate: AD (the same templated code with T = AD) against
// central finite differences of the double code.
//
// Configurations are generic: the master is rotated by an irrational-looking angle, shifted and
// randomly perturbed, so no clip vertex is within ~1e-3 of a switch (vertex on an edge,
// coincident vertices); the test asserts that the point count does not change under the
// finite-difference perturbations (h = 1e-6), which would reveal a topological switch.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "mortise/fem/reference_cell.h"
#include "mortise/mortar/segment_integration.h"

namespace mortise::mortar {
namespace {

using fem::CellType;

/// A curved, distorted face of `type`: nodes on a smooth map of the reference coordinates
/// (curved mid nodes for quadratic types) plus random perturbations.
Face<double> make_face(CellType type, bool master, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const std::span<const double> ref = fem::reference_nodes(type);
  const bool tri = fem::is_simplex(type);
  const bool quadratic = fem::order(type) == 2;
  Face<double> f;
  f.type = type;
  const int perm_quad[9] = {0, 3, 2, 1, 7, 6, 5, 4, 8};
  const int perm_tri[6] = {0, 2, 1, 5, 4, 3};
  for (int i = 0; i < f.n_nodes(); ++i) {
    const int r = master ? (tri ? perm_tri[i] : perm_quad[i]) : i;  // master: reversed normal
    double s = ref[2 * r];
    double t = ref[2 * r + 1];
    if (tri) {
      s = 2.2 * s - 0.7;
      t = 2.2 * t - 0.7;
    }
    double x = 0.5 * s + 0.05 * s * t;
    double y = 0.5 * t - 0.04 * s * s;
    double z = (quadratic ? 0.08 : 0.0) * (s * s + 0.5 * t * t) + 0.02 * s * t;
    if (master) {
      const double a = 0.3137;
      const double X = 0.83 * (std::cos(a) * x - std::sin(a) * y) + 0.113;
      const double Y = 0.83 * (std::sin(a) * x + std::cos(a) * y) - 0.061;
      x = X;
      y = Y;
      z = 0.04 - 0.7 * z;
    }
    f.x[i] = Vec3(x + 0.02 * unit(rng), y + 0.02 * unit(rng), z + 0.01 * unit(rng));
  }
  return f;
}

/// The points of one pair in AD over the slave's then the master's coordinates.
struct AdRun {
  std::vector<MortarPoint<AD>> points;
  int n = 0;
  SegmentStatus status = SegmentStatus::ok;
};

AdRun integrate_ad(const Face<double>& slave, const Face<double>& master,
                   const SegmentOptions& options) {
  const int n_s = slave.n_nodes();
  const int n_d = 3 * (n_s + master.n_nodes());
  AdRun run;
  run.points.resize(static_cast<std::size_t>(max_points(options, slave.type, master.type)));
  run.n = integrate_pair(seed_face(slave, 0, n_d), seed_face(master, 3 * n_s, n_d), options,
                         std::span(run.points), &run.status);
  return run;
}

void check_pair(CellType slave_type, CellType master_type) {
  SCOPED_TRACE(std::string(fem::name(slave_type)) + " / " + std::string(fem::name(master_type)));
  const Face<double> slave = make_face(slave_type, false, 3);
  const Face<double> master = make_face(master_type, true, 7);
  const SegmentOptions options;
  const int capacity = max_points(options, slave_type, master_type);
  const int n_s = slave.n_nodes();
  const int n_d = 3 * (n_s + master.n_nodes());

  const AdRun ad = integrate_ad(slave, master, options);
  ASSERT_EQ(ad.status, SegmentStatus::ok);
  ASSERT_GT(ad.n, 20);
  const std::vector<MortarPoint<AD>>& ad_points = ad.points;
  const int n = ad.n;

  // values of the AD run equal the double run
  std::vector<MortarPoint<double>> points(capacity);
  ASSERT_EQ(integrate_pair(slave, master, options, std::span(points)), n);
  for (int q = 0; q < n; ++q) {
    EXPECT_NEAR(ad_points[q].weight.value(), points[q].weight, 1e-15);
    EXPECT_NEAR(ad_points[q].xi_slave[0].value(), points[q].xi_slave[0], 1e-13);
    EXPECT_NEAR(ad_points[q].xi_master[1].value(), points[q].xi_master[1], 1e-13);
  }

  // fd[q][quantity][k], quantities: xi_s0, xi_s1, xi_m0, xi_m1, weight
  const double h = 1e-6;
  std::vector<std::array<std::vector<double>, 5>> fd(n);
  for (auto& a : fd)
    for (auto& v : a) v.assign(n_d, 0.0);
  std::vector<MortarPoint<double>> plus(capacity), minus(capacity);
  for (int k = 0; k < n_d; ++k) {
    Face<double> sp = slave, sm = slave, mp = master, mm = master;
    if (k < 3 * n_s) {
      sp.x[k / 3][k % 3] += h;
      sm.x[k / 3][k % 3] -= h;
    } else {
      mp.x[(k - 3 * n_s) / 3][k % 3] += h;
      mm.x[(k - 3 * n_s) / 3][k % 3] -= h;
    }
    ASSERT_EQ(integrate_pair(sp, mp, options, std::span(plus)), n) << "switch at variable " << k;
    ASSERT_EQ(integrate_pair(sm, mm, options, std::span(minus)), n) << "switch at variable " << k;
    for (int q = 0; q < n; ++q) {
      const double p[5] = {plus[q].xi_slave[0], plus[q].xi_slave[1], plus[q].xi_master[0],
                           plus[q].xi_master[1], plus[q].weight};
      const double m[5] = {minus[q].xi_slave[0], minus[q].xi_slave[1], minus[q].xi_master[0],
                           minus[q].xi_master[1], minus[q].weight};
      for (int c = 0; c < 5; ++c) fd[q][c][k] = (p[c] - m[c]) / (2 * h);
    }
  }
  double worst = 0.0;
  for (int q = 0; q < n; ++q) {
    const AD* values[5] = {&ad_points[q].xi_slave[0], &ad_points[q].xi_slave[1],
                           &ad_points[q].xi_master[0], &ad_points[q].xi_master[1],
                           &ad_points[q].weight};
    for (int c = 0; c < 5; ++c) {
      double scale = 0.0, err = 0.0;
      for (int k = 0; k < n_d; ++k) {
        scale = std::max(scale, std::abs(fd[q][c][k]));
        err = std::max(err, std::abs(derivative(*values[c], k) - fd[q][c][k]));
      }
      ASSERT_GT(scale, 1e-6) << "point " << q << " quantity " << c;
      worst = std::max(worst, err / scale);
      EXPECT_LT(err / scale, 1e-6) << "point " << q << " quantity " << c;
    }
  }
  std::printf("  %s/%s: %d points, %d variables, worst relative error %.2e\n",
              std::string(fem::name(slave_type)).c_str(),
              std::string(fem::name(master_type)).c_str(), n, n_d, worst);
}

TEST(Derivatives, LinearDistortedFaces) {
  check_pair(CellType::quad4, CellType::quad4);
  check_pair(CellType::tri3, CellType::quad4);
  check_pair(CellType::quad4, CellType::tri3);
}

void check_linear_points(const Face<double>& slave, const Face<double>& master,
                         const SegmentOptions& options,
                         const std::vector<MortarPoint<AD>>& ad_points, int n, SegmentStatus status,
                         std::span<const MortarPoint<double>> known) {
  const int capacity = static_cast<int>(ad_points.size());
  const int n_s = slave.n_nodes();
  const int n_d = 3 * (n_s + master.n_nodes());
  std::vector<MortarPoint<AD24>> points(capacity);
  SegmentStatus linear_status;
  ASSERT_EQ(integrate_pair_linear(seed_face_fixed<linear_pair_derivatives>(slave, 0),
                                  seed_face_fixed<linear_pair_derivatives>(master, 3 * n_s),
                                  options, std::span(points), &linear_status, known),
            n);
  EXPECT_EQ(linear_status, status);
  double worst = 0.0;
  for (int q = 0; q < n; ++q) {
    const AD* expected[5] = {&ad_points[q].xi_slave[0], &ad_points[q].xi_slave[1],
                             &ad_points[q].xi_master[0], &ad_points[q].xi_master[1],
                             &ad_points[q].weight};
    const AD24* got[5] = {&points[q].xi_slave[0], &points[q].xi_slave[1], &points[q].xi_master[0],
                          &points[q].xi_master[1], &points[q].weight};
    for (int c = 0; c < 5; ++c) {
      EXPECT_NEAR(got[c]->value(), expected[c]->value(), 1e-14) << "point " << q << " " << c;
      double scale = 0.0, err = 0.0;
      for (int k = 0; k < n_d; ++k) {
        scale = std::max(scale, std::abs(derivative(*expected[c], k)));
        err = std::max(err, std::abs(got[c]->derivatives()[k] - derivative(*expected[c], k)));
      }
      for (int k = n_d; k < linear_pair_derivatives; ++k) EXPECT_EQ(got[c]->derivatives()[k], 0.0);
      worst = std::max(worst, err / scale);
      EXPECT_LT(err / scale, 1e-12) << "point " << q << " quantity " << c;
    }
  }
  std::printf(
      "  %s/%s linear (%zu known points): %d points, worst relative difference to AD %.2e\n",
      std::string(fem::name(slave.type)).c_str(), std::string(fem::name(master.type)).c_str(),
      known.size(), n, worst);
}

/// integrate_pair_linear (points' derivatives by hand) against integrate_pair in AD (checked
/// against finite differences above), on the same distorted (warped, non-parallelogram) faces.
void check_linear_pair(CellType slave_type, CellType master_type) {
  SCOPED_TRACE(std::string(fem::name(slave_type)) + " / " + std::string(fem::name(master_type)));
  const Face<double> slave = make_face(slave_type, false, 3);
  const Face<double> master = make_face(master_type, true, 7);
  const SegmentOptions options;
  const AdRun ad = integrate_ad(slave, master, options);
  ASSERT_EQ(ad.status, SegmentStatus::ok);
  ASSERT_GT(ad.n, 20);
  const int n = ad.n;
  // Without the value pass's points, with them, and with them shifted by one point (wrong
  // guesses: the Newton iterations must take over).
  std::vector<MortarPoint<double>> values(ad.points.size());
  ASSERT_EQ(integrate_pair(slave, master, options, std::span(values)), n);
  const std::span<const MortarPoint<double>> known(values.data(), static_cast<std::size_t>(n));
  for (int variant = 0; variant < 3; ++variant) {
    SCOPED_TRACE("variant " + std::to_string(variant));
    check_linear_points(slave, master, options, ad.points, n, ad.status,
                        variant == 0   ? std::span<const MortarPoint<double>>()
                        : variant == 1 ? known
                                       : known.subspan(1));
  }
}

TEST(Derivatives, LinearPairByHandEqualsAD) {
  check_linear_pair(CellType::quad4, CellType::quad4);
  check_linear_pair(CellType::tri3, CellType::quad4);
  check_linear_pair(CellType::quad4, CellType::tri3);
  check_linear_pair(CellType::tri3, CellType::tri3);
}

TEST(Derivatives, CurvedQuadraticFaces) {
  check_pair(CellType::quad8, CellType::quad9);
  check_pair(CellType::quad9, CellType::tri6);
  check_pair(CellType::tri6, CellType::quad8);
  check_pair(CellType::tri6, CellType::tri6);
}

}  // namespace
}  // namespace mortise::mortar
