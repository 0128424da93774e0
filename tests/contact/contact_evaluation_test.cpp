// The contact mortar quantities at a configuration and their linearisation: sum rules on
// touching and offset surfaces, and the derivative rows of the weighted gaps and the contact
// stiffness K_c = d(D^N^T z - M^T z)/du against central finite differences, on distorted,
// non-matching, partly overlapping (rim) slave/master patches of every face type.
#include "mortise/contact/contact_evaluation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include <omp.h>
#include <Eigen/Geometry>

#include "../mortar/test_surfaces.h"
#include "../support/same_sparse.h"

namespace mortise::contact {
namespace {

using fem::CellType;

struct Patch {
  std::vector<double> x;
  ContactSurfaces surfaces;
};

/// Slave n x n patch (normal +z, bumpy) below a master m x m patch (normal -z) shifted by
/// `shift` in x and y and lifted by `gap`; both randomly distorted.
Patch make_patch(CellType slave_type, CellType master_type, int n, int m, double shift, double gap,
                 mortar::MultiplierKind kind) {
  mortar::testing::Surface s = mortar::testing::grid_surface(slave_type, n, n, 0.25, 11, 0.0);
  mortar::testing::Surface t =
      mortar::testing::grid_surface(master_type, m, m, 0.25, 12, gap, true);
  for (std::size_t i = 0; i < s.coordinates.size(); i += 3) {
    const double u = s.coordinates[i], v = s.coordinates[i + 1];
    s.coordinates[i + 2] += 0.03 * std::sin(3.1 * u + 0.4) * std::cos(2.3 * v);
  }
  for (std::size_t i = 0; i < t.coordinates.size(); i += 3) {
    const double u = t.coordinates[i], v = t.coordinates[i + 1];
    t.coordinates[i] += shift;
    t.coordinates[i + 1] += 0.7 * shift;
    t.coordinates[i + 2] += 0.02 * std::cos(2.7 * u) * std::sin(1.9 * v + 0.3);
  }
  Patch p;
  p.x = s.coordinates;
  const Index offset = static_cast<Index>(p.x.size() / 3);
  p.x.insert(p.x.end(), t.coordinates.begin(), t.coordinates.end());
  for (auto& f : t.faces)
    for (int i = 0; i < f.n_nodes(); ++i) f.nodes[i] += offset;
  p.surfaces = make_contact_surfaces(s.faces, t.faces, kind, p.x);
  return p;
}

ContactGeometryOptions options_for(const ContactSurfaces& s) {
  ContactGeometryOptions o;
  o.points.segment.degree = mortar::exact_cell_degree(s.slave_faces, s.master_faces);
  o.points.search.gap = 0.5;
  return o;
}

std::vector<Vec3> axes_of(const Patch& p) {
  return std::vector<Vec3>(p.surfaces.n_slave(), Vec3::UnitX());
}

/// Contact force D^N^T z - M^T z per global dof.
std::vector<double> contact_force(const Patch& p, const ContactGeometry& g,
                                  const std::vector<Vec3>& z) {
  const ContactSurfaces& s = p.surfaces;
  std::vector<double> f(p.x.size(), 0.0);
  std::vector<double> scale(s.n_slave(), 1.0);
  std::vector<int> edge_of(s.n_slave(), -1);
  for (std::size_t e = 0; e < s.edges.size(); ++e) {
    scale[s.edges[e].mid] = 1.0 / (1.0 - 2.0 * s.edges[e].alpha);
    edge_of[s.edges[e].mid] = static_cast<int>(e);
  }
  for (Index j = 0; j < s.n_slave(); ++j) {
    for (RowMatrix::InnerIterator it(g.D_matrix, j); it; ++it) {
      const Index i = it.col();
      for (int c = 0; c < 3; ++c) f[3 * s.slave_nodes[i] + c] += it.value() * scale[i] * z[j][c];
      if (edge_of[i] >= 0) {
        const auto& e = s.edges[edge_of[i]];
        const double w = -it.value() * e.alpha / (1.0 - 2.0 * e.alpha);
        for (Index v : e.vertex)
          for (int c = 0; c < 3; ++c) f[3 * s.slave_nodes[v] + c] += w * z[j][c];
      }
    }
    for (RowMatrix::InnerIterator it(g.M, j); it; ++it)
      for (int c = 0; c < 3; ++c) f[3 * s.master_nodes[it.col()] + c] -= it.value() * z[j][c];
  }
  return f;
}

struct Case {
  CellType slave, master;
  mortar::MultiplierKind kind;
};

class ContactGeometryCase : public ::testing::TestWithParam<Case> {};

// Touching surfaces: sum_j D_jj = covered area = sum M; a uniform lift changes every weighted
// gap by the lift times its D (flat, parallel patches).
TEST_P(ContactGeometryCase, SumRulesOnFlatPatches) {
  const Case c = GetParam();
  for (double lift : {0.0, 0.05}) {
    mortar::testing::Surface s = mortar::testing::grid_surface(c.slave, 3, 3, 0.25, 1, 0.0);
    mortar::testing::Surface t = mortar::testing::grid_surface(c.master, 4, 4, 0.25, 2, lift, true);
    std::vector<double> x = s.coordinates;
    const Index offset = static_cast<Index>(x.size() / 3);
    x.insert(x.end(), t.coordinates.begin(), t.coordinates.end());
    for (auto& f : t.faces)
      for (int i = 0; i < f.n_nodes(); ++i) f.nodes[i] += offset;
    const ContactSurfaces surf = make_contact_surfaces(s.faces, t.faces, c.kind, x);
    const Index ns = surf.n_slave();
    const ContactGeometry g =
        evaluate_contact(surf, x, std::vector<Vec3>(ns, Vec3::Zero()), std::vector<char>(ns, 0),
                         std::vector<Vec3>(ns, Vec3::UnitX()), options_for(surf));
    double sum_D = 0, sum_M = 0;
    for (Index j = 0; j < ns; ++j) {
      sum_D += g.D_matrix.row(j).sum();
      sum_M += g.M.row(j).sum();
      EXPECT_NEAR(g.gap[j], lift * g.D_matrix.row(j).sum(), 1e-13) << "node " << j;
      EXPECT_NEAR(g.normal[j].z(), 1.0, 1e-13);
    }
    EXPECT_NEAR(sum_D, 1.0, 1e-12);
    EXPECT_NEAR(sum_M, 1.0, 1e-12);
  }
}

// dgap and K_c against central differences of the values, on a partly covered, distorted,
// bumpy configuration (every node linearised, random multipliers).
TEST_P(ContactGeometryCase, LinearisationMatchesFiniteDifferences) {
  const Case c = GetParam();
  Patch p = make_patch(c.slave, c.master, 3, 4, 0.2137, 0.013, c.kind);
  const ContactSurfaces& s = p.surfaces;
  const Index ns = s.n_slave();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  std::vector<Vec3> z(ns);
  for (Vec3& v : z) v = Vec3(d(rng), d(rng), 1.0 + d(rng));
  const std::vector<char> all(ns, 1);
  const ContactGeometryOptions options = options_for(s);
  const ContactGeometry g = evaluate_contact(s, p.x, z, all, axes_of(p), options);
  ASSERT_GT(g.linearized_faces, 0);
  // Dense derivative matrices from the rows / triplets.
  const Index n = static_cast<Index>(p.x.size());
  Eigen::MatrixXd dgap = Eigen::MatrixXd::Zero(ns, n), Kc = Eigen::MatrixXd::Zero(n, n);
  for (Index j = 0; j < ns; ++j)
    for (std::size_t k = 0; k < g.dgap[j].dof.size(); ++k)
      dgap(j, g.dgap[j].dof[k]) += g.dgap[j].value[k];
  for (const Triplet& t : g.K_c) Kc(t.row(), t.col()) += t.value();
  Eigen::MatrixXd dgap_fd(ns, n), Kc_fd(n, n);
  const double h = 1e-6;
  const std::vector<char> none(ns, 0);
  const std::vector<Vec3> no_z(ns, Vec3::Zero());  // values only (D and M do not depend on z)
  for (Index k = 0; k < n; ++k) {
    std::vector<double> xp = p.x, xm = p.x;
    xp[k] += h;
    xm[k] -= h;
    const ContactGeometry gp = evaluate_contact(s, xp, no_z, none, axes_of(p), options);
    const ContactGeometry gm = evaluate_contact(s, xm, no_z, none, axes_of(p), options);
    for (Index j = 0; j < ns; ++j) dgap_fd(j, k) = (gp.gap[j] - gm.gap[j]) / (2 * h);
    const std::vector<double> fp = contact_force(p, gp, z), fm = contact_force(p, gm, z);
    for (Index i = 0; i < n; ++i) Kc_fd(i, k) = (fp[i] - fm[i]) / (2 * h);
  }
  const double gap_error = (dgap - dgap_fd).cwiseAbs().maxCoeff() / dgap_fd.cwiseAbs().maxCoeff();
  const double kc_error = (Kc - Kc_fd).cwiseAbs().maxCoeff() / Kc_fd.cwiseAbs().maxCoeff();
  EXPECT_LT(gap_error, 1e-6);
  EXPECT_LT(kc_error, 1e-6);
  std::printf("%s on %s: |dgap - fd| %.2e, |K_c - fd| %.2e (relative to the largest entry)\n",
              std::string(fem::name(c.slave)).c_str(), std::string(fem::name(c.master)).c_str(),
              gap_error, kc_error);
}

// Friction's weighted slip increment (ContactGeometry::slip, dslip): against a reference
// configuration (the state's D^N and M), at a perturbed configuration of the distorted, bumpy,
// partly overlapping patch; the derivative rows against central differences of the slip values.
TEST_P(ContactGeometryCase, SlipLinearisationMatchesFiniteDifferences) {
  const Case c = GetParam();
  Patch p = make_patch(c.slave, c.master, 3, 4, 0.2137, 0.013, c.kind);
  const ContactSurfaces& s = p.surfaces;
  const Index ns = s.n_slave();
  const std::vector<char> none(ns, 0), all(ns, 1);
  const std::vector<Vec3> no_z(ns, Vec3::Zero());
  const ContactGeometry reference =
      evaluate_contact(s, p.x, no_z, none, axes_of(p), options_for(s));
  SlipReference ref{untransformed_D(s, reference), reference.M};
  ContactGeometryOptions options = options_for(s);
  options.slip_reference = &ref;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  std::vector<double> x = p.x;
  for (double& v : x) v += 0.01 * d(rng);
  const ContactGeometry g = evaluate_contact(s, x, no_z, all, axes_of(p), options);
  ASSERT_EQ(static_cast<Index>(g.slip.size()), ns);
  const Index n = static_cast<Index>(x.size());
  Eigen::MatrixXd dw = Eigen::MatrixXd::Zero(3 * ns, n), dw_fd(3 * ns, n);
  for (Index j = 0; j < ns; ++j)
    for (int a = 0; a < 3; ++a)
      for (std::size_t k = 0; k < g.dslip[j][a].dof.size(); ++k)
        dw(3 * j + a, g.dslip[j][a].dof[k]) += g.dslip[j][a].value[k];
  const double h = 1e-6;
  for (Index k = 0; k < n; ++k) {
    std::vector<double> xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    const ContactGeometry gp = evaluate_contact(s, xp, no_z, none, axes_of(p), options);
    const ContactGeometry gm = evaluate_contact(s, xm, no_z, none, axes_of(p), options);
    for (Index j = 0; j < ns; ++j)
      for (int a = 0; a < 3; ++a) dw_fd(3 * j + a, k) = (gp.slip[j][a] - gm.slip[j][a]) / (2 * h);
  }
  const double error = (dw - dw_fd).cwiseAbs().maxCoeff() / dw_fd.cwiseAbs().maxCoeff();
  EXPECT_LT(error, 1e-6);
  std::printf("%s on %s: |dslip - fd| %.2e (relative to the largest entry)\n",
              std::string(fem::name(c.slave)).c_str(), std::string(fem::name(c.master)).c_str(),
              error);
}

INSTANTIATE_TEST_SUITE_P(
    Faces, ContactGeometryCase,
    ::testing::Values(Case{CellType::tri3, CellType::tri3, mortar::MultiplierKind::dual},
                      Case{CellType::quad4, CellType::quad4, mortar::MultiplierKind::dual},
                      Case{CellType::tri6, CellType::tri6, mortar::MultiplierKind::dual},
                      Case{CellType::quad8, CellType::quad8, mortar::MultiplierKind::dual},
                      Case{CellType::quad9, CellType::quad9, mortar::MultiplierKind::dual},
                      Case{CellType::tri3, CellType::quad4, mortar::MultiplierKind::dual},
                      Case{CellType::quad4, CellType::quad4, mortar::MultiplierKind::standard},
                      Case{CellType::quad8, CellType::quad9, mortar::MultiplierKind::standard}),
    [](const ::testing::TestParamInfo<Case>& param_info) {
      return std::string(fem::name(param_info.param.slave)) + "_" +
             std::string(fem::name(param_info.param.master)) + "_" +
             std::string(mortar::name(param_info.param.kind));
    });

// The weighted slip measures what slid and nothing else: a slave patch translated by delta along
// a flat master that covers it slips by D_j delta at every node (D_j = int Phi_j, the row sum of
// D, of the reference configuration: its matrices weigh the slip; the current D differs from it
// by the quadrature error of the integration cells, 2.5e-7 relative for distorted quad4), and a
// rigid rotation of both bodies slips by nothing (D and M are invariant: objectivity).
TEST(ContactGeometrySlip, ATranslationSlipsByDTimesItAndARotationByNothing) {
  for (const CellType type : {CellType::quad4, CellType::quad8, CellType::tri3}) {
    mortar::testing::Surface slave = mortar::testing::grid_surface(type, 3, 3, 0.2, 21, 0.0);
    mortar::testing::Surface master = mortar::testing::grid_surface(type, 4, 4, 0.2, 22, 0.0, true);
    for (std::size_t i = 0; i < slave.coordinates.size(); i += 3)
      for (int c = 0; c < 2; ++c) slave.coordinates[i + c] = 0.25 + 0.5 * slave.coordinates[i + c];
    std::vector<double> x = slave.coordinates;
    const Index offset = static_cast<Index>(x.size() / 3);
    x.insert(x.end(), master.coordinates.begin(), master.coordinates.end());
    for (auto& f : master.faces)
      for (int i = 0; i < f.n_nodes(); ++i) f.nodes[i] += offset;
    const ContactSurfaces s =
        make_contact_surfaces(slave.faces, master.faces, mortar::MultiplierKind::dual, x);
    const Index ns = s.n_slave();
    const std::vector<char> none(ns, 0);
    const std::vector<Vec3> no_z(ns, Vec3::Zero());
    const std::vector<Vec3> axes(ns, Vec3::UnitX());
    const ContactGeometry reference = evaluate_contact(s, x, no_z, none, axes, options_for(s));
    SlipReference ref{untransformed_D(s, reference), reference.M};
    ContactGeometryOptions options = options_for(s);
    options.slip_reference = &ref;
    const Vec3 delta(0.013, -0.021, 0.0);
    std::vector<double> moved = x;
    for (Index k = 0; k < offset; ++k)
      for (int c = 0; c < 3; ++c) moved[3 * k + c] += delta[c];
    const ContactGeometry g = evaluate_contact(s, moved, no_z, none, axes, options);
    double largest = 0.0;
    for (Index j = 0; j < ns; ++j) {
      largest = std::max(largest, (g.slip[j] - reference.D[j] * delta).norm());
      EXPECT_GT(g.D[j], 0.0);
    }
    EXPECT_LT(largest, 1e-14) << fem::name(type);
    // Both bodies rotated rigidly about an axis through (0.3, 0.2, 0.1).
    const Mat3 Q = Eigen::AngleAxisd(0.4, Vec3(1.0, 2.0, 0.5).normalized()).toRotationMatrix();
    std::vector<double> rotated = x;
    const Vec3 centre(0.3, 0.2, 0.1);
    for (std::size_t k = 0; k < x.size(); k += 3) {
      const Vec3 r = Q * (Vec3(x[k], x[k + 1], x[k + 2]) - centre) + centre;
      for (int c = 0; c < 3; ++c) rotated[k + c] = r[c];
    }
    const ContactGeometry gr = evaluate_contact(s, rotated, no_z, none, axes, options);
    double spin = 0.0;
    for (Index j = 0; j < ns; ++j) spin = std::max(spin, gr.slip[j].norm());
    EXPECT_LT(spin, 1e-13) << fem::name(type);
  }
}

// The face loop runs in parallel (static chunks, per-thread outputs merged in face order): the
// result must be the serial one bit for bit, whatever the thread count. 12 x 12 quad4 and tri3
// faces (the loop is threaded from 64 faces), every node linearised, random multipliers. Also
// run under ThreadSanitizer (make tsan).
/// The same geometry bit for bit: values, D, M, gap rows and K_c triplets in the same order.
void expect_same_geometry(const ContactGeometry& a, const ContactGeometry& b) {
  EXPECT_EQ(a.linearized_faces, b.linearized_faces);
  EXPECT_EQ(a.D, b.D);
  EXPECT_EQ(a.gap, b.gap);
  EXPECT_TRUE(test::same_sparse(a.D_matrix, b.D_matrix));
  EXPECT_TRUE(test::same_sparse(a.M, b.M));
  ASSERT_EQ(a.dgap.size(), b.dgap.size());
  for (std::size_t j = 0; j < a.dgap.size(); ++j) {
    EXPECT_EQ(a.dgap[j].dof, b.dgap[j].dof) << "slave node " << j;
    EXPECT_EQ(a.dgap[j].value, b.dgap[j].value) << "slave node " << j;
  }
  ASSERT_EQ(a.K_c.size(), b.K_c.size());
  for (std::size_t k = 0; k < a.K_c.size(); ++k) {
    ASSERT_EQ(a.K_c[k].row(), b.K_c[k].row()) << "triplet " << k;
    ASSERT_EQ(a.K_c[k].col(), b.K_c[k].col()) << "triplet " << k;
    ASSERT_EQ(a.K_c[k].value(), b.K_c[k].value()) << "triplet " << k;
  }
  EXPECT_EQ(a.statistics.candidates, b.statistics.candidates);
  EXPECT_EQ(a.statistics.overlapping, b.statistics.overlapping);
  EXPECT_EQ(a.statistics.projection_failures, b.statistics.projection_failures);
}

std::vector<Vec3> random_multipliers(Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  std::vector<Vec3> z(static_cast<std::size_t>(n));
  for (Vec3& v : z) v = Vec3(0.1 * d(rng), 0.1 * d(rng), -1.0 + 0.2 * d(rng));
  return z;
}

TEST(ContactGeometryThreads, IdenticalForAnyThreadCount) {
  for (const auto& [slave, master] :
       {std::pair{CellType::quad4, CellType::quad4}, std::pair{CellType::tri3, CellType::quad4}}) {
    const Patch p = make_patch(slave, master, 12, 13, 0.02, 0.01, mortar::MultiplierKind::dual);
    const Index ns = p.surfaces.n_slave();
    const std::vector<Vec3> z = random_multipliers(ns, 5);
    const std::vector<char> all(ns, 1);
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    const ContactGeometry serial =
        evaluate_contact(p.surfaces, p.x, z, all, axes_of(p), options_for(p.surfaces));
    omp_set_num_threads(std::max(3, threads));
    const ContactGeometry parallel =
        evaluate_contact(p.surfaces, p.x, z, all, axes_of(p), options_for(p.surfaces));
    omp_set_num_threads(threads);
    ASSERT_GT(serial.linearized_faces, 64);
    ASSERT_GT(serial.K_c.size(), 0u);
    expect_same_geometry(serial, parallel);
  }
}

// Three processes, played one after the other, each integrating its range of the slave faces.
// The first round collects each process's face-loop output (its exchange then reports a failure,
// which is thrown); in the second every process's exchange returns the outputs concatenated in
// rank order, and every process's geometry is the one process's bit for bit (the ranges are
// consecutive), on linear and quadratic faces, in both passes (values only; linearised with K_c).
TEST(ContactGeometryShare, ProcessesSharingTheFaceLoopGiveTheOneProcessGeometryBitForBit) {
  using Output = ContactWorkspace::ThreadOutput;
  for (const auto& [slave, master] :
       {std::pair{CellType::quad4, CellType::quad4}, std::pair{CellType::quad8, CellType::quad4}}) {
    const Patch p = make_patch(slave, master, 9, 10, 0.02, 0.01, mortar::MultiplierKind::dual);
    const Index ns = p.surfaces.n_slave();
    const std::vector<Vec3> z = random_multipliers(ns, 7);
    for (const bool linearized : {false, true}) {
      const std::vector<char> flags(ns, linearized ? 1 : 0);
      const std::vector<Vec3> zs = linearized ? z : std::vector<Vec3>(ns, Vec3::Zero());
      const ContactGeometry one =
          evaluate_contact(p.surfaces, p.x, zs, flags, axes_of(p), options_for(p.surfaces));
      const int n_processes = 3;
      std::vector<Output> outputs(n_processes);
      std::vector<mortar::InterfaceStatistics> statistics(n_processes);
      for (const bool collect : {true, false})
        for (int rank = 0; rank < n_processes; ++rank) {
          ContactGeometryOptions o = options_for(p.surfaces);
          o.share.faces =
              mortar::FaceRange::share(p.surfaces.slave_faces.size(), rank, n_processes);
          int calls = 0;
          o.share.exchange = [&](const std::optional<std::string>& failure, Output& out,
                                 mortar::InterfaceStatistics& st) -> std::optional<std::string> {
            ++calls;
            EXPECT_FALSE(failure.has_value());
            if (collect) {
              outputs[rank] = out;
              statistics[rank] = st;
              return "collected";
            }
            Output all;
            mortar::InterfaceStatistics sum;
            for (int r = 0; r < n_processes; ++r) {
              all.append(outputs[r]);
              sum.candidates += statistics[r].candidates;
              sum.overlapping += statistics[r].overlapping;
              sum.projection_failures += statistics[r].projection_failures;
              sum.degenerate += statistics[r].degenerate;
            }
            out = std::move(all);
            st = sum;
            return std::nullopt;
          };
          if (collect) {
            EXPECT_THROW(evaluate_contact(p.surfaces, p.x, zs, flags, axes_of(p), o), Error);
            EXPECT_EQ(calls, 1);
            // Each process searched and integrated its own faces only.
            EXPECT_GT(statistics[rank].candidates, 0);
            EXPECT_LT(statistics[rank].candidates, one.statistics.candidates);
            if (linearized) {
              EXPECT_LT(outputs[rank].K_c.size(), one.K_c.size());
            }
            continue;
          }
          const ContactGeometry shared =
              evaluate_contact(p.surfaces, p.x, zs, flags, axes_of(p), o);
          EXPECT_EQ(calls, 1);
          if (linearized) {
            ASSERT_GT(one.K_c.size(), 0u);
          }
          SCOPED_TRACE(::testing::Message() << fem::name(slave) << ", linearised " << linearized
                                            << ", process " << rank);
          expect_same_geometry(one, shared);
        }
    }
  }
}

// A failure agreed on by the exchange (another process's face loop failed) makes every process
// throw it, and the exchange is told of a local failure instead of receiving outputs.
TEST(ContactGeometryShare, AFailureAgreedOnByTheExchangeIsThrown) {
  const Patch p =
      make_patch(CellType::quad4, CellType::quad4, 4, 5, 0.02, 0.01, mortar::MultiplierKind::dual);
  const Index ns = p.surfaces.n_slave();
  ContactGeometryOptions o = options_for(p.surfaces);
  o.share.faces = {0, 8};
  bool told_of_failure = true;
  o.share.exchange = [&](const std::optional<std::string>& failure, ContactWorkspace::ThreadOutput&,
                         mortar::InterfaceStatistics&) -> std::optional<std::string> {
    told_of_failure = failure.has_value();
    return std::string("process 1: contact evaluation failed at slave face 12");
  };
  try {
    evaluate_contact(p.surfaces, p.x, std::vector<Vec3>(ns, Vec3::Zero()), std::vector<char>(ns, 0),
                     axes_of(p), o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "process 1: contact evaluation failed at slave face 12");
  }
  EXPECT_FALSE(told_of_failure);
}

}  // namespace
}  // namespace mortise::contact
