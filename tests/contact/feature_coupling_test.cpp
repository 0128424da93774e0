// Point-to-segment and line-to-segment couplings (contact/feature_coupling.h): exact values on
// flat touching and lifted patches, and the linearisation (weighted gaps, the line and point
// nodes' normals, and K_c) against central finite differences on distorted, partly covered,
// non-matching patches of every face type, with dual and standard multipliers.
#include "mortise/contact/feature_coupling.h"

#include "mortise/contact/contact_evaluation.h"
#include "mortise/contact/contact_interface.h"
#include "mortise/contact/formulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>

#include "../mortar/test_surfaces.h"
#include "mortise/fem/quadrature.h"
#include "mortise/mesh/topology.h"

namespace mortise::contact {
namespace {

using fem::CellType;

struct Patch {
  std::vector<double> x;
  ContactSurfaces surfaces;
  std::vector<mortar::FaceNodes> master_body;  ///< make_ridges: all six master faces
};

/// Marks the rim of the slave patch as feature edges: rim corner nodes that belong to a single
/// face are point nodes, the other rim nodes line nodes (node_to_segment: every node a point).
void set_classes(ContactSurfaces& s, std::span<const double> x, Formulation formulation) {
  s.formulation = formulation;
  const Index ns = s.n_slave();
  if (formulation == Formulation::node_to_segment) {
    s.node_class.assign(ns, 3);
    s.edges.clear();
    return;
  }
  std::vector<int> faces_of(ns, 0);
  for (const auto& f : s.slave_faces)
    for (int i = 0; i < fem::n_vertices(f.type); ++i) ++faces_of[s.slave_local(f.nodes[i])];
  s.node_class.assign(ns, 1);
  s.segments.clear();
  for (const mesh::SurfaceEdge& e : mesh::surface_edges(s.slave_faces)) {
    if (e.n_faces != 1) continue;
    LineSegment seg;
    seg.n_nodes = e.n_nodes;
    for (int k = 0; k < e.n_nodes; ++k) {
      seg.nodes[k] = s.slave_local(e.nodes[k]);
      s.node_class[seg.nodes[k]] = 2;
    }
    s.segments.push_back(seg);
  }
  for (const auto& seg : s.segments)
    for (int k = 0; k < 2; ++k)
      if (faces_of[seg.nodes[k]] == 1) s.node_class[seg.nodes[k]] = 3;
  assign_face_targets(s, x);
}

Patch make_patch(CellType slave_type, CellType master_type, int n, int m, double shift, double gap,
                 double bump, mortar::MultiplierKind kind, Formulation formulation) {
  mortar::testing::Surface s = mortar::testing::grid_surface(slave_type, n, n, 0.25, 11, 0.0);
  mortar::testing::Surface t =
      mortar::testing::grid_surface(master_type, m, m, 0.25, 12, gap, true);
  for (std::size_t i = 0; i < s.coordinates.size(); i += 3) {
    const double u = s.coordinates[i], v = s.coordinates[i + 1];
    s.coordinates[i + 2] += bump * std::sin(3.1 * u + 0.4) * std::cos(2.3 * v);
  }
  for (std::size_t i = 0; i < t.coordinates.size(); i += 3) {
    const double u = t.coordinates[i], v = t.coordinates[i + 1];
    t.coordinates[i] += shift;
    t.coordinates[i + 1] += 0.7 * shift;
    t.coordinates[i + 2] += 0.7 * bump * std::cos(2.7 * u) * std::sin(1.9 * v + 0.3);
  }
  Patch p;
  p.x = s.coordinates;
  const Index offset = static_cast<Index>(p.x.size() / 3);
  p.x.insert(p.x.end(), t.coordinates.begin(), t.coordinates.end());
  for (auto& f : t.faces)
    for (int i = 0; i < f.n_nodes(); ++i) f.nodes[i] += offset;
  p.surfaces = make_contact_surfaces(s.faces, t.faces, kind, p.x);
  set_classes(p.surfaces, p.x, formulation);
  return p;
}

ContactGeometryOptions options_for(const ContactSurfaces& s) {
  ContactGeometryOptions o;
  o.points.segment.degree = mortar::exact_cell_degree(s.slave_faces, s.master_faces);
  o.points.search.gap = 0.5;
  return o;
}

/// Contact force D^N^T z + D_feature^T z - M^T z per global dof.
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
    for (RowMatrix::InnerIterator it(g.D_feature, j); it; ++it)
      for (int c = 0; c < 3; ++c) f[3 * s.slave_nodes[it.col()] + c] += it.value() * z[j][c];
    for (RowMatrix::InnerIterator it(g.M, j); it; ++it)
      for (int c = 0; c < 3; ++c) f[3 * s.master_nodes[it.col()] + c] -= it.value() * z[j][c];
  }
  return f;
}

struct Case {
  CellType slave, master;
  mortar::MultiplierKind kind;
  Formulation formulation;
};

class FeatureCouplingCase : public ::testing::TestWithParam<Case> {};

/// The condensation of point, line and surface multipliers (condense_multipliers, condensed_rows)
/// against finite differences of the condensed residual, written out densely here: a synthetic
/// structure residual y(x) = b + A (x - x0) + q (x - x0)^2 (per dof), the multipliers of the
/// active set from their own slave rows, z_A = -F_AA^-1 y_A (F from contact_force(), per
/// component, prescribed components excluded), then per row: master and inactive slave rows
/// y + F z (the momentum balance, z eliminated), active normal rows c g, active tangential rows
/// -D0 t . z (D0 frozen, as the operator scales them). The operator (I + dL)(A + K_c) + E at z(x0)
/// must be its derivative. Returns the relative error; `off_diagonal` counts the F_AA entries
/// between two line or point nodes (non-diagonal line rows, crossing rows).
double condensation_error(const Patch& p, const std::vector<char>& active,
                          const std::vector<unsigned char>& prescribed, Index& off_diagonal) {
  const ContactSurfaces& s = p.surfaces;
  const Index ns = s.n_slave(), n = static_cast<Index>(p.x.size());
  const ContactGeometryOptions options = options_for(s);
  const std::vector<Vec3> axes(ns, Vec3::UnitX());
  const std::vector<char> none(ns, 0);
  const std::vector<Vec3> no_z(ns, Vec3::Zero());
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index k = 0; k < n; ++k) A(i, k) = 0.3 * d(rng) + (i == k ? 4.0 : 0.0);
  Eigen::VectorXd b(n), q(n);
  for (Index i = 0; i < n; ++i) {
    b[i] = d(rng) + (i % 3 == 2 ? -2.0 : 0.0);
    q[i] = 5.0 * d(rng);
  }
  const auto y_of = [&](const std::vector<double>& x) {
    Eigen::VectorXd dx(n);
    for (Index i = 0; i < n; ++i) dx[i] = x[i] - p.x[i];
    return Eigen::VectorXd(b + A * dx + q.cwiseProduct(dx.cwiseProduct(dx)));
  };
  const auto free = [&](Index j, int c) { return !((prescribed[j] >> c) & 1u); };
  // B (n x ns): the contact force per unit multiplier j (the same for every component).
  const auto force_matrix = [&](const ContactGeometry& g) {
    Eigen::MatrixXd B(n, ns);
    std::vector<Vec3> z(ns, Vec3::Zero());
    for (Index j = 0; j < ns; ++j) {
      z[j] = Vec3(1.0, 0.0, 0.0);
      const std::vector<double> f = contact_force(p, g, z);
      for (Index m = 0; m < n / 3; ++m)
        for (int c = 0; c < 3; ++c) B(3 * m + c, j) = f[3 * m];
      z[j].setZero();
    }
    return B;
  };
  // z(x) = -F_UU^-1 y_U per component.
  const auto multipliers = [&](const Eigen::MatrixXd& B, const Eigen::VectorXd& y) {
    std::vector<Vec3> z(ns, Vec3::Zero());
    for (int c = 0; c < 3; ++c) {
      std::vector<Index> U;
      for (Index j = 0; j < ns; ++j)
        if (active[j] && free(j, c)) U.push_back(j);
      Eigen::MatrixXd F(U.size(), U.size());
      Eigen::VectorXd yu(U.size());
      for (std::size_t a = 0; a < U.size(); ++a) {
        yu[a] = y[3 * s.slave_nodes[U[a]] + c];
        for (std::size_t l = 0; l < U.size(); ++l) F(a, l) = B(3 * s.slave_nodes[U[a]] + c, U[l]);
      }
      const Eigen::VectorXd zu = -F.fullPivLu().solve(yu);
      for (std::size_t a = 0; a < U.size(); ++a) z[U[a]][c] = zu[a];
    }
    return z;
  };
  const ContactGeometry g0v = evaluate_contact(s, p.x, no_z, none, axes, options);
  const std::vector<Vec3> z0 = multipliers(force_matrix(g0v), y_of(p.x));
  const ContactGeometry g = evaluate_contact(s, p.x, z0, active, axes, options);
  std::vector<double> c_node(ns);
  for (Index j = 0; j < ns; ++j) c_node[j] = 7.0 * (s.node_class[j] == 3 ? 0.0625 : 1.0);
  const MultiplierCondensation mc = condense_multipliers(s, g, active, prescribed, "test");
  off_diagonal = 0;
  for (Index i = 0; i < ns; ++i)
    for (const auto& [j, f] : mc.force_rows[i])
      off_diagonal += j != i && active[i] && s.node_class[i] >= 2 && s.node_class[j] >= 2;
  // The production multipliers equal the dense ones.
  {
    const Eigen::VectorXd y0 = y_of(p.x);
    double worst = 0.0, scale = 0.0;
    for (Index j = 0; j < ns; ++j)
      for (int c = 0; c < 3; ++c) {
        if (!active[j] || !free(j, c)) continue;
        double v = 0.0;
        for (const auto& [k, w] : mc.weights[c][j]) v -= w * y0[3 * s.slave_nodes[k] + c];
        worst = std::max(worst, std::abs(v - z0[j][c]));
        scale = std::max(scale, std::abs(z0[j][c]));
      }
    EXPECT_LT(worst, 1e-12 * scale);
  }
  RowOperator op;
  condensed_rows(s, g, mc, active, prescribed, c_node, z0, op);
  Eigen::MatrixXd dL = Eigen::MatrixXd::Identity(n, n), E = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd Kc = Eigen::MatrixXd::Zero(n, n);
  for (const Triplet& t : op.dL) dL(t.row(), t.col()) += t.value();
  for (const Triplet& t : op.E) E(t.row(), t.col()) += t.value();
  for (const Triplet& t : g.K_c) Kc(t.row(), t.col()) += t.value();
  const Eigen::MatrixXd J = dL * (A + Kc) + E;
  // Row kinds at x0 (fixed).
  std::vector<int> kind(n, 0);  // 0 momentum, 1 normal, 2 t1, 3 t2, -1 prescribed
  std::vector<Index> owner(n, -1);
  for (Index j = 0; j < ns; ++j) {
    const std::array<int, 3> slot = row_slots(g.normal[j], g.frame[j].t1, prescribed[j]);
    for (int c = 0; c < 3; ++c) {
      const Index r = 3 * s.slave_nodes[j] + c;
      if (!free(j, c)) {
        kind[r] = -1;
        continue;
      }
      if (!active[j]) continue;
      kind[r] = c == slot[0] ? 1 : c == slot[1] ? 2 : 3;
      owner[r] = j;
    }
  }
  const auto residual = [&](const std::vector<double>& x) {
    const ContactGeometry gx = evaluate_contact(s, x, no_z, none, axes, options);
    const Eigen::MatrixXd B = force_matrix(gx);
    const Eigen::VectorXd y = y_of(x);
    const std::vector<Vec3> z = multipliers(B, y);
    Eigen::MatrixXd Z(ns, 3);
    for (Index j = 0; j < ns; ++j) Z.row(j) = z[j].transpose();
    Eigen::VectorXd r(n);
    for (Index i = 0; i < n; ++i) {
      const Index j = owner[i];
      if (kind[i] == 1) {
        r[i] = c_node[j] * gx.gap[j];
      } else if (kind[i] >= 2) {
        const Vec3& t = kind[i] == 2 ? gx.frame[j].t1 : gx.frame[j].t2;
        r[i] = -g.D[j] * t.dot(z[j]);
      } else {
        r[i] = y[i] + B.row(i).dot(Z.col(i % 3));
      }
    }
    return r;
  };
  Eigen::MatrixXd J_fd(n, n);
  const double h = 1e-6;
  for (Index k = 0; k < n; ++k) {
    std::vector<double> xp = p.x, xm = p.x;
    xp[k] += h;
    xm[k] -= h;
    J_fd.col(k) = (residual(xp) - residual(xm)) / (2 * h);
  }
  double error = 0.0, scale = 0.0;
  for (Index i = 0; i < n; ++i) {
    if (kind[i] < 0) continue;
    error = std::max(error, (J.row(i) - J_fd.row(i)).cwiseAbs().maxCoeff());
    scale = std::max(scale, J_fd.row(i).cwiseAbs().maxCoeff());
  }
  return error / scale;
}

/// Active: the covered rows (D above 30 % of the class's largest) but every fifth, to keep some
/// covered inactive rows that receive the active multipliers' forces.
std::vector<char> active_rows(const ContactSurfaces& s, const ContactGeometry& g) {
  const Index ns = s.n_slave();
  double largest[4] = {0, 0, 0, 0};
  for (Index j = 0; j < ns; ++j)
    largest[s.node_class[j]] = std::max(largest[s.node_class[j]], g.D[j]);
  std::vector<char> active(ns, 0);
  for (Index j = 0; j < ns; ++j) active[j] = g.D[j] > 0.3 * largest[s.node_class[j]] && j % 5 != 4;
  return active;
}

// Flat parallel patches, the master covering the slave: line rows sum to the covered edge
// length (sum_j D_jk over a segment = its length, M rows sum to D rows), point rows D = 1 and
// M_jl = N_l (sum 1); every gap is the lift times the row's D; normals of line and point nodes
// are the master's (-n_master = +z here). Sum of all D (surface + line + point) and M agree.
TEST_P(FeatureCouplingCase, ExactOnFlatPatches) {
  const Case c = GetParam();
  for (double lift : {0.0, 0.05}) {
    Patch p = make_patch(c.slave, c.master, 3, 4, 0.0, lift, 0.0, c.kind, c.formulation);
    const ContactSurfaces& s = p.surfaces;
    const Index ns = s.n_slave();
    // Enlarge the (flat) master about the patch centre so that it covers the slave.
    for (Index m : s.master_nodes)
      for (int k = 0; k < 2; ++k) p.x[3 * m + k] = 0.5 + 1.4 * (p.x[3 * m + k] - 0.5);
    const ContactGeometry g =
        evaluate_contact(s, p.x, std::vector<Vec3>(ns, Vec3::Zero()), std::vector<char>(ns, 0),
                         std::vector<Vec3>(ns, Vec3::UnitX()), options_for(s));
    double rim_length = 0.0;  // arc length of the segments (10-point Gauss)
    const fem::QuadratureRule& rule = fem::gauss_legendre(10);
    for (const LineSegment& seg : s.segments)
      for (int q = 0; q < rule.n_points(); ++q) {
        const double e = rule.points[q];
        const double dN2[2] = {-0.5, 0.5};
        const double dN3[3] = {e - 0.5, e + 0.5, -2.0 * e};
        Vec3 dx = Vec3::Zero();
        for (int k = 0; k < seg.n_nodes; ++k)
          dx += (seg.n_nodes == 2 ? dN2[k] : dN3[k]) *
                Eigen::Map<const Vec3>(&p.x[3 * s.slave_nodes[seg.nodes[k]]]);
        rim_length += rule.weights[q] * dx.norm();
      }
    double line_D = 0.0, line_M = 0.0;
    for (Index j = 0; j < ns; ++j) {
      const double d_row = g.D_matrix.row(j).sum() + g.D_feature.row(j).sum();
      EXPECT_NEAR(g.gap[j], lift * d_row, 1e-13) << "node " << j;
      if (s.node_class[j] == 3) {
        EXPECT_NEAR(g.D_feature.coeff(j, j), 1.0, 1e-15);
        EXPECT_NEAR(g.M.row(j).sum(), 1.0, 1e-13);
      }
      if (s.node_class[j] >= 2) {
        EXPECT_NEAR(g.normal[j].z(), 1.0, 1e-13) << "node " << j;
      }
      if (s.node_class[j] == 2) {
        line_D += g.D_feature.row(j).sum();
        line_M += g.M.row(j).sum();
      }
    }
    EXPECT_NEAR(line_M, line_D, 1e-12);
    if (c.formulation == Formulation::point_line_surface && c.slave == CellType::tri3) {
      // The surface multipliers' functions sum to 1 on the whole slave surface, also on faces
      // whose nodes are all line or point nodes (their traction goes to a neighbouring surface
      // node, assign_face_targets): column sums of D = int N_k at every slave node. Exact on
      // affine (tri3) faces; on distorted quad4 the cells' rule is not exact for the inverse map.
      const std::vector<double> integral = tributary_areas(s, p.x);
      std::vector<double> column(static_cast<std::size_t>(ns), 0.0);
      for (Index j = 0; j < ns; ++j)
        for (RowMatrix::InnerIterator it(g.D_matrix, j); it; ++it) column[it.col()] += it.value();
      for (Index k = 0; k < ns; ++k)
        EXPECT_NEAR(column[k], integral[k], 1e-13) << "slave node " << k;
      // The grid's two corner triangles have no surface node.
      EXPECT_EQ(
          std::count_if(s.face_target.begin(), s.face_target.end(), [](Index t) { return t >= 0; }),
          2);
    }
    if (c.formulation == Formulation::point_line_surface) {
      // The segments' functions (point nodes' parts given to the line nodes) sum to 1 along the
      // rim, whose length is the line rows' total.
      EXPECT_NEAR(line_D, rim_length, 1e-12);
    }
  }
}

// dgap, the line/point normals and K_c against central differences, on a partly covered,
// distorted, bumpy configuration (every node linearised, random multipliers).
TEST_P(FeatureCouplingCase, LinearisationMatchesFiniteDifferences) {
  const Case c = GetParam();
  Patch p = make_patch(c.slave, c.master, 3, 4, 0.2137, 0.013, 0.03, c.kind, c.formulation);
  const ContactSurfaces& s = p.surfaces;
  const Index ns = s.n_slave();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  std::vector<Vec3> z(ns);
  for (Vec3& v : z) v = Vec3(d(rng), d(rng), 1.0 + d(rng));
  const std::vector<char> all(ns, 1);
  const ContactGeometryOptions options = options_for(s);
  const std::vector<Vec3> axes(ns, Vec3::UnitX());
  const ContactGeometry g = evaluate_contact(s, p.x, z, all, axes, options);
  Index n_feature_rows = 0;
  for (Index j = 0; j < ns; ++j) n_feature_rows += g.D_feature.row(j).nonZeros() > 0;
  ASSERT_GT(n_feature_rows, 2);
  const Index n = static_cast<Index>(p.x.size());
  Eigen::MatrixXd dgap = Eigen::MatrixXd::Zero(ns, n), Kc = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd dn = Eigen::MatrixXd::Zero(3 * ns, n);
  for (Index j = 0; j < ns; ++j) {
    for (std::size_t k = 0; k < g.dgap[j].dof.size(); ++k)
      dgap(j, g.dgap[j].dof[k]) += g.dgap[j].value[k];
    if (s.node_class[j] < 2) continue;
    for (const auto& b : g.dframe[j])
      for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col) dn(3 * j + r, 3 * b.node + col) += b.dn(r, col);
  }
  for (const Triplet& t : g.K_c) Kc(t.row(), t.col()) += t.value();
  Eigen::MatrixXd dgap_fd(ns, n), Kc_fd(n, n), dn_fd = Eigen::MatrixXd::Zero(3 * ns, n);
  const double h = 1e-6;
  const std::vector<char> none(ns, 0);
  const std::vector<Vec3> no_z(ns, Vec3::Zero());
  for (Index k = 0; k < n; ++k) {
    std::vector<double> xp = p.x, xm = p.x;
    xp[k] += h;
    xm[k] -= h;
    const ContactGeometry gp = evaluate_contact(s, xp, no_z, none, axes, options);
    const ContactGeometry gm = evaluate_contact(s, xm, no_z, none, axes, options);
    for (Index j = 0; j < ns; ++j) {
      dgap_fd(j, k) = (gp.gap[j] - gm.gap[j]) / (2 * h);
      if (s.node_class[j] >= 2)
        for (int r = 0; r < 3; ++r)
          dn_fd(3 * j + r, k) = (gp.normal[j][r] - gm.normal[j][r]) / (2 * h);
    }
    const std::vector<double> fp = contact_force(p, gp, z), fm = contact_force(p, gm, z);
    for (Index i = 0; i < n; ++i) Kc_fd(i, k) = (fp[i] - fm[i]) / (2 * h);
  }
  const double gap_error = (dgap - dgap_fd).cwiseAbs().maxCoeff() / dgap_fd.cwiseAbs().maxCoeff();
  const double kc_error = (Kc - Kc_fd).cwiseAbs().maxCoeff() / Kc_fd.cwiseAbs().maxCoeff();
  const double dn_error = (dn - dn_fd).cwiseAbs().maxCoeff() / dn_fd.cwiseAbs().maxCoeff();
  EXPECT_LT(gap_error, 1e-6);
  EXPECT_LT(kc_error, 1e-6);
  EXPECT_LT(dn_error, 1e-6);
  std::printf("%s on %s (%s): |dgap - fd| %.2e, |K_c - fd| %.2e, |dn - fd| %.2e\n",
              std::string(fem::name(c.slave)).c_str(), std::string(fem::name(c.master)).c_str(),
              std::string(name(c.formulation)).c_str(), gap_error, kc_error, dn_error);
}

// The condensed operator of point, line and surface multipliers (dual): distorted, partly
// covered patches (line rows of partly covered segments are not diagonal), one node with a
// prescribed component, some covered nodes inactive.
TEST_P(FeatureCouplingCase, CondensedOperatorMatchesFiniteDifferences) {
  const Case c = GetParam();
  if (c.kind != mortar::MultiplierKind::dual || c.formulation != Formulation::point_line_surface)
    GTEST_SKIP() << "condensation of point_line_surface with dual multipliers only";
  Patch p = make_patch(c.slave, c.master, 3, 4, 0.2137, 0.013, 0.03, c.kind, c.formulation);
  const ContactSurfaces& s = p.surfaces;
  const Index ns = s.n_slave();
  const std::vector<char> none(ns, 0);
  const ContactGeometry g = evaluate_contact(s, p.x, std::vector<Vec3>(ns, Vec3::Zero()), none,
                                             std::vector<Vec3>(ns, Vec3::UnitX()), options_for(s));
  const std::vector<char> active = active_rows(s, g);
  std::vector<unsigned char> prescribed(ns, 0);
  for (Index j = 0; j < ns; ++j)
    if (active[j] && s.node_class[j] == 2) {
      prescribed[j] = 1;  // x prescribed at one active line node
      break;
    }
  Index n_active = 0, off_diagonal = 0;
  for (char a : active) n_active += a;
  const double error = condensation_error(p, active, prescribed, off_diagonal);
  EXPECT_LT(error, 1e-6);
  EXPECT_GT(off_diagonal, 0);  // the non-diagonal line rows are exercised
  std::printf(
      "%s on %s: %ld of %ld active, %ld off-diagonal line/point entries of F_AA, "
      "|J - fd| %.2e\n",
      std::string(fem::name(c.slave)).c_str(), std::string(fem::name(c.master)).c_str(),
      static_cast<long>(n_active), static_cast<long>(ns), static_cast<long>(off_diagonal), error);
}

constexpr auto dual = mortar::MultiplierKind::dual;
constexpr auto standard = mortar::MultiplierKind::standard;
constexpr auto pls = Formulation::point_line_surface;
constexpr auto nts = Formulation::node_to_segment;

INSTANTIATE_TEST_SUITE_P(Faces, FeatureCouplingCase,
                         ::testing::Values(Case{CellType::tri3, CellType::tri3, dual, pls},
                                           Case{CellType::quad4, CellType::quad4, dual, pls},
                                           Case{CellType::tri6, CellType::tri6, dual, pls},
                                           Case{CellType::quad8, CellType::quad8, dual, pls},
                                           Case{CellType::quad9, CellType::quad9, dual, pls},
                                           Case{CellType::quad4, CellType::tri3, dual, pls},
                                           Case{CellType::quad4, CellType::quad4, standard, pls},
                                           Case{CellType::quad9, CellType::quad8, standard, pls},
                                           Case{CellType::quad4, CellType::quad4, dual, nts},
                                           Case{CellType::tri6, CellType::quad9, dual, nts}),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           return std::string(fem::name(param_info.param.slave)) + "_" +
                                  std::string(fem::name(param_info.param.master)) + "_" +
                                  std::string(mortar::name(param_info.param.kind)) + "_" +
                                  std::string(name(param_info.param.formulation));
                         });

/// Two wedges (ridges of two quad4 faces each, 3 segments long): the slave's ridge along x at
/// z = 0 pointing down, the master's ridge rotated by `angle` degrees about z, `gap` below, its
/// nodes randomly perturbed. Slave ridge: ends point nodes, inner nodes line nodes.
Patch make_ridges(double angle, double gap, double perturbation) {
  Patch p;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-perturbation, perturbation);
  const double c = std::cos(angle * M_PI / 180), sn = std::sin(angle * M_PI / 180);
  std::vector<mortar::FaceNodes> faces[2];
  for (int side = 0; side < 2; ++side) {  // 0 slave (above), 1 master (below)
    const Index base = static_cast<Index>(p.x.size() / 3);
    const double up = side == 0 ? 1.0 : -1.0;
    for (int row = 0; row < 3; ++row)  // row 0: y = -1, 1: ridge, 2: y = +1
      for (int i = 0; i < 4; ++i) {
        const double x = -1.5 + i + (side == 1 ? 0.37 : 0.0);
        const double y = row - 1.0;
        const double zz = (row == 1 ? 0.0 : up) + (side == 1 ? -gap : 0.0);
        double px = x, py = y;
        if (side == 1) {
          px = c * x - sn * y + 0.3;  // the ridges cross at x = 0.3, inside a slave segment
          py = sn * x + c * y;
        }
        p.x.insert(p.x.end(), {px + d(rng), py + d(rng), zz + (row == 1 ? 0.0 : d(rng))});
      }
    for (int row = 0; row < 2; ++row)
      for (int i = 0; i < 3; ++i) {
        mortar::FaceNodes f;
        f.type = CellType::quad4;
        const Index a = base + 4 * row + i;
        f.nodes = {a, a + 1, a + 5, a + 4};
        // Outward normal: away from the body (slave body above: normals pointing down).
        const Vec3 x0(&p.x[3 * f.nodes[0]]), x1(&p.x[3 * f.nodes[1]]), x3(&p.x[3 * f.nodes[3]]);
        const Vec3 n = (x1 - x0).cross(x3 - x0);
        if ((side == 0 && n.z() > 0) || (side == 1 && n.z() < 0)) std::swap(f.nodes[1], f.nodes[3]);
        faces[side].push_back(f);
      }
  }
  p.master_body = faces[1];
  p.surfaces = make_contact_surfaces(faces[0], faces[1], mortar::MultiplierKind::dual, p.x);
  ContactSurfaces& s = p.surfaces;
  s.formulation = Formulation::point_line_surface;
  s.node_class.assign(s.n_slave(), 1);
  for (int i = 0; i < 3; ++i) {
    LineSegment seg;
    seg.nodes = {s.slave_local(4 + i), s.slave_local(5 + i), -1};
    s.segments.push_back(seg);
    LineSegment me;
    me.nodes = {12 + 4 + i, 12 + 5 + i, -1};
    s.master_segments.push_back(me);
  }
  for (int i = 0; i < 4; ++i) s.node_class[s.slave_local(4 + i)] = (i == 0 || i == 3) ? 3 : 2;
  s.face_removed.assign(s.slave_faces.size(), 0u);
  for (std::size_t f = 0; f < s.slave_faces.size(); ++f)
    for (int i = 0; i < 4; ++i)
      if (s.node_class[s.slave_local(s.slave_faces[f].nodes[i])] >= 2)
        s.face_removed[f] |= mortar::NodeMask{1} << i;
  return p;
}

/// make_ridges with a master side of the three faces on one side of its ridge only (the row
/// y = -1 ... 0 before the rotation), the slave's on both. The ridge's normals come from the
/// master body's faces on both sides (master_ridge_faces as configure_formulation sets them:
/// each segment's two faces and those of its neighbours along the ridge), so the other side's
/// nodes, which are not master nodes, enter the linearisation through the normals.
Patch make_one_sided_ridges(double angle, double gap, double perturbation) {
  Patch p = make_ridges(angle, gap, perturbation);
  const ContactSurfaces both = p.surfaces;
  const std::vector<mortar::FaceNodes> one_side(p.master_body.begin(), p.master_body.begin() + 3);
  p.surfaces = make_contact_surfaces(both.slave_faces, one_side, mortar::MultiplierKind::dual, p.x);
  ContactSurfaces& s = p.surfaces;
  s.formulation = both.formulation;
  s.node_class = both.node_class;
  s.segments = both.segments;
  s.master_segments = both.master_segments;
  s.face_removed = both.face_removed;
  s.master_ridge_faces.assign(3, {});
  for (int i = 0; i < 3; ++i)
    for (int j = std::max(0, i - 1); j <= std::min(2, i + 1); ++j) {
      s.master_ridge_faces[i].push_back(p.master_body[j]);
      s.master_ridge_faces[i].push_back(p.master_body[3 + j]);
    }
  return p;
}

/// make_ridges on quad9 faces: two wedges of 2 x 3 quad9 faces, 3-node ridge segments [end, end,
/// mid], the master ridge rotated by `angle` about z, `gap` below, off-ridge nodes perturbed.
/// Slave ridge: its two ends point nodes, its other nodes (corners and mid nodes) line nodes.
Patch make_quadratic_ridges(double angle, double gap, double perturbation) {
  Patch p;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-perturbation, perturbation);
  const double c = std::cos(angle * M_PI / 180), sn = std::sin(angle * M_PI / 180);
  std::vector<mortar::FaceNodes> faces[2];
  Index base[2];
  const auto id = [&](int side, int row, int i) { return base[side] + 7 * row + i; };
  for (int side = 0; side < 2; ++side) {  // 0 slave (above), 1 master (below)
    base[side] = static_cast<Index>(p.x.size() / 3);
    const double up = side == 0 ? 1.0 : -1.0;
    for (int row = 0; row < 5; ++row)  // y = -1, -0.5, 0 (ridge), 0.5, 1
      for (int i = 0; i < 7; ++i) {
        const double x = -1.5 + 0.5 * i + (side == 1 ? 0.37 : 0.0);
        const double y = 0.5 * row - 1.0;
        const double zz = up * std::abs(y) + (side == 1 ? -gap : 0.0);
        double px = x, py = y;
        if (side == 1) {
          px = c * x - sn * y + 0.3;
          py = sn * x + c * y;
        }
        const bool ridge = row == 2;
        p.x.insert(p.x.end(), {px + (ridge ? 0.0 : d(rng)), py + (ridge ? 0.0 : d(rng)),
                               zz + (ridge ? 0.0 : d(rng))});
      }
    for (int b = 0; b < 2; ++b)
      for (int k = 0; k < 3; ++k) {
        const int r = 2 * b, q = 2 * k;
        mortar::FaceNodes f;
        f.type = CellType::quad9;
        f.nodes = {id(side, r, q),         id(side, r, q + 2), id(side, r + 2, q + 2),
                   id(side, r + 2, q),     id(side, r, q + 1), id(side, r + 1, q + 2),
                   id(side, r + 2, q + 1), id(side, r + 1, q), id(side, r + 1, q + 1)};
        const Vec3 x0(&p.x[3 * f.nodes[0]]), x1(&p.x[3 * f.nodes[1]]), x3(&p.x[3 * f.nodes[3]]);
        const Vec3 n = (x1 - x0).cross(x3 - x0);
        if ((side == 0 && n.z() > 0) || (side == 1 && n.z() < 0)) {  // reverse the orientation
          const auto o = f.nodes;
          f.nodes = {o[0], o[3], o[2], o[1], o[7], o[6], o[5], o[4], o[8]};
        }
        faces[side].push_back(f);
      }
  }
  p.master_body = faces[1];
  p.surfaces = make_contact_surfaces(faces[0], faces[1], mortar::MultiplierKind::dual, p.x);
  ContactSurfaces& s = p.surfaces;
  s.formulation = Formulation::point_line_surface;
  s.node_class.assign(s.n_slave(), 1);
  for (int k = 0; k < 3; ++k) {
    LineSegment seg;
    seg.n_nodes = 3;
    seg.nodes = {s.slave_local(id(0, 2, 2 * k)), s.slave_local(id(0, 2, 2 * k + 2)),
                 s.slave_local(id(0, 2, 2 * k + 1))};
    s.segments.push_back(seg);
    LineSegment me;
    me.n_nodes = 3;
    me.nodes = {id(1, 2, 2 * k), id(1, 2, 2 * k + 2), id(1, 2, 2 * k + 1)};
    s.master_segments.push_back(me);
  }
  for (int i = 0; i < 7; ++i) s.node_class[s.slave_local(id(0, 2, i))] = (i == 0 || i == 6) ? 3 : 2;
  assign_face_targets(s, p.x);
  return p;
}

class EdgeToEdge : public ::testing::TestWithParam<double> {};

// Crossing (60 degrees) and nearly parallel (5 degrees) ridges: the edge rows exist, and their
// gaps, normals and K_c match central differences.
/// `down`: the least downward component of the line nodes' normals (the master's ridge below).
/// `surface_tol`: the tolerance of the surface nodes' gap rows (the line and point rows: 1e-6).
/// `feature_z_only`: multipliers on the line and point nodes only, so that K_c is that of the
/// edge couplings alone.
void check_edge_linearisation(const Patch& p, double angle, double down, double surface_tol = 1e-6,
                              bool feature_z_only = false);

TEST_P(EdgeToEdge, LinearisationMatchesFiniteDifferences) {
  check_edge_linearisation(make_ridges(GetParam(), 0.01, 0.02), GetParam(), 0.8);
}

// The same with the master side on one side of its ridge only: the ridge's normals (from the
// body's faces on both sides) chain the gaps and K_c to the other side's nodes. A line node away
// from a crossing takes its normal from its closest master point, here on the one master face
// (45 degrees): z = -0.71.
TEST_P(EdgeToEdge, OneSidedMasterLinearisationMatchesFiniteDifferences) {
  check_edge_linearisation(make_one_sided_ridges(GetParam(), 0.01, 0.02), GetParam(), 0.7);
}

// The same on quad9 faces, 3-node segments: nearly parallel ridges (line integration along a
// quadratic ridge, the point-to-edge rows of the vertex over it; errors about 2e-11).
TEST(EdgeToEdgeQuadratic, ParallelLinearisationMatchesFiniteDifferences) {
  check_edge_linearisation(make_quadratic_ridges(5.0, 0.01, 0.02), 5.0, 0.8);
}

// Ridges crossing at 60 degrees on quad9 faces. The line rows of the straight quadratic segment
// that crosses the master ridge were off by up to 5e-3 here: the breakpoint where a straight
// 3-node segment crosses a face edge (the linear root of the quadratic crossing function) lacked
// its derivative with respect to the segment's curvature. The surface nodes' rows (the faces
// beside both edges, partly covered, curved by the perturbation) agree to about 3e-6, not 1e-6:
// their tolerance is 2e-5, and the multipliers sit on the line and point nodes only, so that K_c
// is the edge couplings' (the surface linearisation is checked in contact_geometry_test).
TEST(EdgeToEdgeQuadratic, CrossingLinearisationMatchesFiniteDifferences) {
  // A line node away from the crossing takes its normal from its closest master point (z -0.69).
  check_edge_linearisation(make_quadratic_ridges(60.0, 0.01, 0.02), 60.0, 0.6, 2e-5, true);
}

void check_edge_linearisation(const Patch& p, double angle, double down, double surface_tol,
                              bool feature_z_only) {
  const ContactSurfaces& s = p.surfaces;
  const Index ns = s.n_slave();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  std::vector<Vec3> z(ns);
  for (Vec3& v : z) v = Vec3(0.1 * d(rng), 0.1 * d(rng), -1.0 + 0.1 * d(rng));
  if (feature_z_only)
    for (Index j = 0; j < ns; ++j)
      if (s.node_class[j] < 2) z[j] = Vec3::Zero();
  const std::vector<char> all(ns, 1);
  ContactGeometryOptions options = options_for(s);
  const std::vector<Vec3> axes(ns, Vec3::UnitX());
  const ContactGeometry g = evaluate_contact(s, p.x, z, all, axes, options);
  Index rows = 0;
  for (Index j = 0; j < ns; ++j)
    if (s.node_class[j] == 2 && g.D_feature.row(j).nonZeros() > 0) {
      ++rows;
      EXPECT_GT(g.gap[j] / g.D[j], 0.0) << "node " << j;  // the ridges do not touch
      EXPECT_LT(g.normal[j].z(), -down) << "node " << j;  // downwards
    }
  ASSERT_GE(rows, 1);
  if (angle < 17.5) {
    // Nearly parallel: the slave vertex with the largest x lies over the master ridge and is
    // coupled point-to-edge, its M row on the ridge's nodes only.
    Index v = -1;
    for (Index j = 0; j < ns; ++j)
      if (s.node_class[j] == 3 && (v < 0 || p.x[3 * s.slave_nodes[j]] > p.x[3 * s.slave_nodes[v]]))
        v = j;
    ASSERT_GE(v, 0);
    std::set<Index> ridge;
    for (const LineSegment& me : s.master_segments)
      for (int l = 0; l < me.n_nodes; ++l) ridge.insert(me.nodes[l]);
    ASSERT_GT(g.M.row(v).nonZeros(), 0);
    for (RowMatrix::InnerIterator it(g.M, v); it; ++it)
      EXPECT_TRUE(ridge.count(s.master_nodes[it.col()]))
          << "vertex couples to master node " << s.master_nodes[it.col()];
  }
  const Index n = static_cast<Index>(p.x.size());
  Eigen::MatrixXd dgap = Eigen::MatrixXd::Zero(ns, n), Kc = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd dn = Eigen::MatrixXd::Zero(3 * ns, n);
  for (Index j = 0; j < ns; ++j) {
    for (std::size_t k = 0; k < g.dgap[j].dof.size(); ++k)
      dgap(j, g.dgap[j].dof[k]) += g.dgap[j].value[k];
    if (s.node_class[j] < 2 || g.D_feature.row(j).nonZeros() == 0) continue;
    for (const auto& b : g.dframe[j])
      for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col) dn(3 * j + r, 3 * b.node + col) += b.dn(r, col);
  }
  for (const Triplet& t : g.K_c) Kc(t.row(), t.col()) += t.value();
  Eigen::MatrixXd dgap_fd(ns, n), Kc_fd(n, n), dn_fd = Eigen::MatrixXd::Zero(3 * ns, n);
  const double h = 1e-6;
  const std::vector<char> none(ns, 0);
  const std::vector<Vec3> no_z(ns, Vec3::Zero());
  for (Index k = 0; k < n; ++k) {
    std::vector<double> xp = p.x, xm = p.x;
    xp[k] += h;
    xm[k] -= h;
    const ContactGeometry gp = evaluate_contact(s, xp, no_z, none, axes, options);
    const ContactGeometry gm = evaluate_contact(s, xm, no_z, none, axes, options);
    for (Index j = 0; j < ns; ++j) {
      dgap_fd(j, k) = (gp.gap[j] - gm.gap[j]) / (2 * h);
      if (s.node_class[j] >= 2 && g.D_feature.row(j).nonZeros() > 0)
        for (int r = 0; r < 3; ++r)
          dn_fd(3 * j + r, k) = (gp.normal[j][r] - gm.normal[j][r]) / (2 * h);
    }
    const std::vector<double> fp = contact_force(p, gp, z), fm = contact_force(p, gm, z);
    for (Index i = 0; i < n; ++i) Kc_fd(i, k) = (fp[i] - fm[i]) / (2 * h);
  }
  const double gap_error = (dgap - dgap_fd).cwiseAbs().maxCoeff() / dgap_fd.cwiseAbs().maxCoeff();
  double feature_error = 0.0;  // the line and point rows alone
  for (Index j = 0; j < ns; ++j)
    if (s.node_class[j] >= 2)
      feature_error = std::max(feature_error, (dgap.row(j) - dgap_fd.row(j)).cwiseAbs().maxCoeff() /
                                                  dgap_fd.cwiseAbs().maxCoeff());
  const double kc_error = (Kc - Kc_fd).cwiseAbs().maxCoeff() / Kc_fd.cwiseAbs().maxCoeff();
  {
    Index r, c;
    (dgap - dgap_fd).cwiseAbs().maxCoeff(&r, &c);
    std::printf("worst dgap entry: slave node %ld (class %d), dof %ld: %.6e vs fd %.6e\n",
                static_cast<long>(s.slave_nodes[r]), s.node_class[r], static_cast<long>(c),
                dgap(r, c), dgap_fd(r, c));
  }
  const double dn_error = dn_fd.cwiseAbs().maxCoeff() > 0
                              ? (dn - dn_fd).cwiseAbs().maxCoeff() / dn_fd.cwiseAbs().maxCoeff()
                              : (dn - dn_fd).cwiseAbs().maxCoeff();
  EXPECT_LT(feature_error, 1e-6);
  EXPECT_LT(gap_error, surface_tol);
  EXPECT_LT(kc_error, 1e-6);
  EXPECT_LT(dn_error, 1e-6);
  std::printf(
      "ridges at %.0f degrees: %ld edge rows, |dgap - fd| %.2e (line and point rows %.2e), "
      "|K_c - fd| %.2e, |dn - fd| %.2e\n",
      angle, static_cast<long>(rows), gap_error, feature_error, kc_error, dn_error);
}

/// A slave ridge (the make_ridges slave: two faces meeting at a downward edge along x, its
/// nodes line nodes, its ends vertices) over a master groove: two master faces rising at slope
/// 0.3 on either side of a valley along x (as an edge presses it into an elastic plate), the
/// ridge `gap` above the valley floor, shifted by `dy` across it; no master edges (the valley is
/// no feature of the master). `perturbation`: random offsets of the nodes off the ridge lines.
Patch make_groove(double gap, double dy, double perturbation) {
  Patch p;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-perturbation, perturbation);
  std::vector<mortar::FaceNodes> faces[2];
  for (int side = 0; side < 2; ++side) {  // 0 slave (above), 1 master (below)
    const Index base = static_cast<Index>(p.x.size() / 3);
    for (int row = 0; row < 3; ++row)  // row 0: y = -1, 1: the ridge / valley, 2: y = +1
      for (int i = 0; i < 4; ++i) {
        const double x = -1.5 + i + (side == 1 ? 0.37 : 0.0);
        const double y = row - 1.0 + (side == 0 ? dy : 0.0);
        const double zz = side == 0 ? gap + (row == 1 ? 0.0 : 1.0) : (row == 1 ? 0.0 : 0.3);
        const double off = perturbation > 0 && row != 1 ? d(rng) : 0.0;
        p.x.insert(p.x.end(), {x + off, y + off, zz + off});
      }
    for (int row = 0; row < 2; ++row)
      for (int i = 0; i < 3; ++i) {
        mortar::FaceNodes f;
        f.type = CellType::quad4;
        const Index a = base + 4 * row + i;
        f.nodes = {a, a + 1, a + 5, a + 4};
        const Vec3 x0(&p.x[3 * f.nodes[0]]), x1(&p.x[3 * f.nodes[1]]), x3(&p.x[3 * f.nodes[3]]);
        const Vec3 n = (x1 - x0).cross(x3 - x0);
        if ((side == 0 && n.z() > 0) || (side == 1 && n.z() < 0)) std::swap(f.nodes[1], f.nodes[3]);
        faces[side].push_back(f);
      }
  }
  p.master_body = faces[1];
  p.surfaces = make_contact_surfaces(faces[0], faces[1], mortar::MultiplierKind::dual, p.x);
  ContactSurfaces& s = p.surfaces;
  s.formulation = Formulation::point_line_surface;
  s.node_class.assign(s.n_slave(), 1);
  for (int i = 0; i < 3; ++i) {
    LineSegment seg;
    seg.nodes = {s.slave_local(4 + i), s.slave_local(5 + i), -1};
    s.segments.push_back(seg);
  }
  for (int i = 0; i < 4; ++i) s.node_class[s.slave_local(4 + i)] = (i == 0 || i == 3) ? 3 : 2;
  s.face_removed.assign(s.slave_faces.size(), 0u);
  for (std::size_t f = 0; f < s.slave_faces.size(); ++f)
    for (int i = 0; i < 4; ++i)
      if (s.node_class[s.slave_local(s.slave_faces[f].nodes[i])] >= 2)
        s.face_removed[f] |= mortar::NodeMask{1} << i;
  return p;
}

/// The normals of the line nodes that have line rows.
std::vector<Vec3> line_normals(const Patch& p) {
  const ContactSurfaces& s = p.surfaces;
  const Index ns = s.n_slave();
  const std::vector<Vec3> z(ns, Vec3::Zero());
  const std::vector<char> none(ns, 0);
  const std::vector<Vec3> axes(ns, Vec3::UnitX());
  const ContactGeometry g = evaluate_contact(s, p.x, z, none, axes, options_for(s));
  std::vector<Vec3> out;
  for (Index j = 0; j < ns; ++j)
    if (s.node_class[j] == 2 && g.D_feature.row(j).nonZeros() > 0) out.push_back(g.normal[j]);
  return out;
}

// An edge in the groove it presses into a deformable master (docs/verification.md, "Edge on an
// elastic plate"): over the valley floor, or just below it, the two flanks are equally near, so
// a line node's own closest master point is not unique, and its normal jumped from one flank to
// the other (n_y = +-0.29) as the node moved across the valley by round-off; Newton cycled
// between the two. The line nodes' normals integrate the master normal over their segments:
// straight down over the floor, and continuous across it. (Over the floor, where the ridge lies
// on the two master faces' common edge, the line integrals take the segment from both faces, and
// just below it from neither: a limit of the line integration in each face's auxiliary plane,
// open, docs/verification.md.)
TEST(LineNormals, AreContinuousAcrossTheFloorOfAGroove) {
  for (double gap : {0.01, 0.2}) {
    const std::vector<Vec3> centred = line_normals(make_groove(gap, 0.0, 0.0));
    ASSERT_EQ(centred.size(), 2u);
    for (const Vec3& n : centred) {
      EXPECT_NEAR(n.y(), 0.0, 1e-12) << gap;
      EXPECT_NEAR(n.z(), -1.0, 1e-12) << gap;
    }
    const double dy = 1e-7;
    const std::vector<Vec3> left = line_normals(make_groove(gap, -dy, 0.0));
    const std::vector<Vec3> right = line_normals(make_groove(gap, dy, 0.0));
    ASSERT_EQ(left.size(), 2u);
    ASSERT_EQ(right.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) EXPECT_LT((left[k] - right[k]).norm(), 1e-5) << gap;
  }
}

// Their linearisation (gaps, normals, K_c) against central differences, on a perturbed groove.
TEST(LineNormals, LinearisationInAGrooveMatchesFiniteDifferences) {
  check_edge_linearisation(make_groove(0.01, 0.02, 0.02), 90.0, 0.9);
}

// The condensed operator with the crossing edge-to-edge rows (D_jk = N_k at the crossing: a row
// that reaches the other node of its slave segment) and the line rows beside them.
TEST_P(EdgeToEdge, CondensedOperatorMatchesFiniteDifferences) {
  Patch p = make_ridges(GetParam(), 0.01, 0.02);
  const ContactSurfaces& s = p.surfaces;
  const Index ns = s.n_slave();
  const std::vector<char> none(ns, 0);
  const ContactGeometry g = evaluate_contact(s, p.x, std::vector<Vec3>(ns, Vec3::Zero()), none,
                                             std::vector<Vec3>(ns, Vec3::UnitX()), options_for(s));
  std::vector<char> active(ns, 0);
  Index n_active = 0;
  for (Index j = 0; j < ns; ++j) {
    active[j] = s.node_class[j] >= 2 && g.D_feature.row(j).nonZeros() > 0 && g.D[j] > 1e-3;
    n_active += active[j];
  }
  ASSERT_GE(n_active, 1);
  Index off_diagonal = 0;
  const double error =
      condensation_error(p, active, std::vector<unsigned char>(ns, 0), off_diagonal);
  EXPECT_LT(error, 1e-6);
  std::printf(
      "ridges at %.0f degrees: %ld active, %ld off-diagonal line/point entries of F_AA, "
      "|J - fd| %.2e\n",
      GetParam(), static_cast<long>(n_active), static_cast<long>(off_diagonal), error);
}

INSTANTIATE_TEST_SUITE_P(Angles, EdgeToEdge, ::testing::Values(60.0, 5.0),
                         [](const ::testing::TestParamInfo<double>& param_info) {
                           return "deg" + std::to_string(static_cast<int>(param_info.param));
                         });

// Parallel ridges, the slave's pushed 0.01 into the master's (seed 4.9.1.4 after a predictor
// step). Each slave face beside the ridge then overlaps the master face across the ridge in a
// strip 0.005 wide. Integrated as a surface row, that strip gave the surface nodes a small D and
// a negative weighted gap: they became active, with a constraint quadratic in the penetration
// (a second, degenerate copy of the line rows'), and the saddle-point system was singular.
// Those face pairs are left out (across_ridge_pairs); the line rows along the master edge stay.
TEST(ParallelEdges, SurfaceNodesGetNoRowsAcrossTheRidge) {
  Patch p = make_ridges(0.0, -0.01, 0.0);
  const ContactSurfaces& s = p.surfaces;
  const Index ns = s.n_slave();
  const std::vector<std::pair<Index, Index>> across = across_ridge_pairs(s, p.x, 0.5);
  // Every slave face is beside the ridge; each is left out against the master faces on the
  // other side only (three slave faces per side, overlapping one or two master faces there).
  ASSERT_FALSE(across.empty());
  for (const auto& [fs, fm] : across) {
    const auto centre = [&](const mortar::FaceNodes& f) {
      Vec3 c = Vec3::Zero();
      for (int i = 0; i < 4; ++i) c += Vec3(&p.x[3 * f.nodes[i]]);
      return Vec3(c / 4.0);
    };
    EXPECT_LT(centre(s.slave_faces[fs]).y() * centre(s.master_faces[fm]).y(), 0.0)
        << "slave face " << fs << " master face " << fm;
  }
  const std::vector<char> none(ns, 0);
  const std::vector<Vec3> no_z(ns, Vec3::Zero());
  const std::vector<Vec3> axes(ns, Vec3::UnitX());
  const ContactGeometry g = evaluate_contact(s, p.x, no_z, none, axes, options_for(s));
  Index line_rows = 0;
  for (Index j = 0; j < ns; ++j) {
    if (s.node_class[j] == 1) {
      EXPECT_EQ(g.D[j], 0.0) << "surface node " << s.slave_nodes[j];
      EXPECT_EQ(g.gap[j], 0.0) << "surface node " << s.slave_nodes[j];
    }
    if (s.node_class[j] == 2) {
      ++line_rows;
      ASSERT_GT(g.D[j], 0.0);
      EXPECT_NEAR(g.gap[j] / g.D[j], -0.01, 1e-12) << "line node " << s.slave_nodes[j];
    }
  }
  EXPECT_EQ(line_rows, 2);
}

// The same ridges with the slave rims that leave the edge at its vertex x = 1.5 (over the master)
// as feature segments: their line-to-segment rows come from the master faces on their own side
// only. The master face across the ridge overlaps them only where the edge has passed the ridge
// (a sliver as wide as the penetration), a degenerate copy of the edge's constraint that made
// the one-face-per-side variant of the parallel example cycle (the across-ridge rule, now also
// for the faces' other feature segments).
TEST(ParallelEdges, RimsLeavingAVertexGetNoRowsAcrossTheRidge) {
  Patch p = make_ridges(0.0, -0.01, 0.0);
  ContactSurfaces& s = p.surfaces;
  const Index ns = s.n_slave();
  // Slave node 4 * row + i (global = local here); the vertex at row 1, i = 3 is node 7.
  for (Index rim : {Index{3}, Index{11}}) {
    LineSegment seg;
    seg.nodes = {s.slave_local(7), s.slave_local(rim), -1};
    s.segments.push_back(seg);
    s.node_class[s.slave_local(rim)] = 2;
  }
  assign_face_targets(s, p.x);
  const std::vector<char> none(ns, 0);
  const std::vector<Vec3> no_z(ns, Vec3::Zero());
  const std::vector<Vec3> axes(ns, Vec3::UnitX());
  const ContactGeometry g = evaluate_contact(s, p.x, no_z, none, axes, options_for(s));
  // Master node 12 + 4 * row + i: row 0 (y = -1) and row 2 (y = +1) are on the two sides.
  for (const auto& [rim, other_side_row] : {std::pair<Index, int>{3, 2}, {11, 0}}) {
    const Index j = s.slave_local(rim);
    for (RowMatrix::InnerIterator it(g.M, j); it; ++it) {
      const Index master = s.master_nodes[it.col()];
      EXPECT_FALSE(master >= 12 + 4 * other_side_row && master < 12 + 4 * other_side_row + 4)
          << "rim node " << rim << " couples to master node " << master << " across the ridge";
    }
  }
}

// Parallel ridges, the slave's pushed 0.01 into the master's: the slave vertex at x = 1.5 (node 7,
// over the master ridge, which spans x = -0.83 ... 2.17) is measured against the ridge like the
// line rows beside it (point-to-edge): gap -0.01 along the ridge's bisector, normal straight
// down, M = the ridge nodes' shape functions at its projection. Measured against the faces
// beside the ridge (point-to-segment) its gap was about half the penetration along a tilted
// normal. The other vertex (x = -1.5) is beyond the master ridge's end and keeps its
// point-to-segment row.
TEST(ParallelEdges, VertexOverTheRidgeIsMeasuredAgainstTheRidge) {
  Patch p = make_ridges(0.0, -0.01, 0.0);
  const ContactSurfaces& s = p.surfaces;
  const Index ns = s.n_slave();
  const std::vector<char> none(ns, 0);
  const std::vector<Vec3> no_z(ns, Vec3::Zero());
  const std::vector<Vec3> axes(ns, Vec3::UnitX());
  const ContactGeometry g = evaluate_contact(s, p.x, no_z, none, axes, options_for(s));
  const Index v = s.slave_local(7);
  ASSERT_EQ(s.node_class[v], 3);
  EXPECT_NEAR(g.D[v], 1.0, 1e-14);
  EXPECT_NEAR(g.gap[v], -0.01, 1e-13);
  EXPECT_NEAR(g.normal[v].z(), -1.0, 1e-13);
  // The vertex lies at x = 1.5 over the ridge segment (1.17, 2.17): N = 0.67, 0.33.
  double sum = 0.0;
  for (RowMatrix::InnerIterator it(g.M, v); it; ++it) {
    const Index master = s.master_nodes[it.col()];
    sum += it.value();
    if (master == 18)
      EXPECT_NEAR(it.value(), 0.67, 1e-13);
    else if (master == 19)
      EXPECT_NEAR(it.value(), 0.33, 1e-13);
    else
      ADD_FAILURE() << "vertex couples to master node " << master;
  }
  EXPECT_NEAR(sum, 1.0, 1e-14);
  // Its line neighbours measure the same penetration.
  for (Index line : {Index{5}, Index{6}}) {
    const Index j = s.slave_local(line);
    EXPECT_NEAR(g.gap[j] / g.D[j], -0.01, 1e-12) << "line node " << line;
  }
}

// One master face beside the ridge (the other side's faces belong to the master body but not to
// the master side): the ridge's normal is still its bisector, from the body's faces on both sides
// (master_ridge_faces). So the slave edge pushed 0.01 into the ridge measures -0.01 at its line
// nodes and at the vertex over the ridge, along a normal straight down. With the master side's
// own averaged normals the ridge's normal was that one face's, tilted by 45 degrees: the line
// force got a tangential part and the edge penetrated (docs/contact.md).
TEST(ParallelEdges, RidgeNormalIsTheBisectorWithOneMasterFaceBesideIt) {
  Patch p = make_one_sided_ridges(0.0, -0.01, 0.0);
  const ContactSurfaces& s = p.surfaces;
  const Index ns = s.n_slave();
  ASSERT_EQ(s.master_faces.size(), 3u);
  const std::vector<char> none(ns, 0);
  const std::vector<Vec3> no_z(ns, Vec3::Zero());
  const std::vector<Vec3> axes(ns, Vec3::UnitX());
  const ContactGeometry g = evaluate_contact(s, p.x, no_z, none, axes, options_for(s));
  for (Index node : {Index{5}, Index{6}, Index{7}}) {
    const Index j = s.slave_local(node);
    ASSERT_GT(g.D[j], 0.0) << "node " << node;
    EXPECT_NEAR(g.gap[j] / g.D[j], -0.01, 1e-12) << "node " << node;
    EXPECT_NEAR(g.normal[j].z(), -1.0, 1e-12) << "node " << node;
  }
}

// A slave block resting on a master block with coincident edges (flat on flat, the rims one
// above the other, 0.01 apart): the slave rim segments are nearly parallel to the master's rim
// edge and are integrated along it, but the contact there is face to face, so the rim's normal
// is the top face's, not the bisector of the master body's top and side faces. That holds
// whether the master side holds the top faces only or the side faces too (both are the body's
// faces at the rim; master_ridge_faces as configure_formulation sets them).
TEST(ParallelEdges, FaceToFaceAlongARimUsesTheFacesNormal) {
  for (bool with_side : {false, true}) {
    SCOPED_TRACE(with_side ? "master side: top and side faces" : "master side: top faces");
    Patch p;
    // Master top (z = 0, y in [-1, 0]) and side (y = 0, z in [-1, 0]) faces, 3 along x, sharing
    // the rim's nodes; slave faces at z = 0.01 over the top, normals down. Node (row, i) of each
    // grid at 4 * row + i (the side grid's upper row is unused).
    const auto grid = [&](auto point) {
      const Index base = static_cast<Index>(p.x.size() / 3);
      for (int row = 0; row < 2; ++row)
        for (int i = 0; i < 4; ++i) {
          const Vec3 x = point(row, i);
          p.x.insert(p.x.end(), {x[0], x[1], x[2]});
        }
      return base;
    };
    const Index top = grid([](int row, int i) { return Vec3(i, row - 1.0, 0.0); });
    const Index side = grid([](int row, int i) { return Vec3(i, 0.0, -1.0 + row); });
    const Index slave = grid([](int row, int i) { return Vec3(i, row - 1.0, 0.01); });
    const auto quads = [&](Index base, bool up) {
      std::vector<mortar::FaceNodes> out;
      for (int i = 0; i < 3; ++i) {
        mortar::FaceNodes f;
        f.type = CellType::quad4;
        const Index a = base + i;
        f.nodes = {a, a + 1, a + 5, a + 4};
        const Vec3 x0(&p.x[3 * f.nodes[0]]), x1(&p.x[3 * f.nodes[1]]), x3(&p.x[3 * f.nodes[3]]);
        const Vec3 n = (x1 - x0).cross(x3 - x0);
        const bool points_up = up ? n.z() > 0 || n.y() > 0 : n.z() > 0;
        if (points_up != up) std::swap(f.nodes[1], f.nodes[3]);
        out.push_back(f);
      }
      return out;
    };
    const std::vector<mortar::FaceNodes> top_faces = quads(top, true);
    std::vector<mortar::FaceNodes> side_faces = quads(side, true);  // outward: +y
    for (mortar::FaceNodes& f : side_faces)  // the side's upper row is the top's rim
      for (int k = 0; k < 4; ++k)
        if (f.nodes[k] >= side + 4) f.nodes[k] = top + (f.nodes[k] - side);
    std::vector<mortar::FaceNodes> master = top_faces;
    if (with_side) master.insert(master.end(), side_faces.begin(), side_faces.end());
    p.surfaces =
        make_contact_surfaces(quads(slave, false), master, mortar::MultiplierKind::dual, p.x);
    ContactSurfaces& s = p.surfaces;
    s.formulation = Formulation::point_line_surface;
    s.node_class.assign(s.n_slave(), 1);
    for (int i = 0; i < 3; ++i) {  // the rims at y = 0: slave row 1, master top row 1
      LineSegment seg;
      seg.nodes = {s.slave_local(slave + 4 + i), s.slave_local(slave + 5 + i), -1};
      s.segments.push_back(seg);
      LineSegment me;
      me.nodes = {top + 4 + i, top + 5 + i, -1};
      s.master_segments.push_back(me);
    }
    for (int i = 0; i < 4; ++i)
      s.node_class[s.slave_local(slave + 4 + i)] = (i == 0 || i == 3) ? 3 : 2;
    assign_face_targets(s, p.x);
    s.master_ridge_faces.assign(3, {});
    for (int i = 0; i < 3; ++i)
      for (int j = std::max(0, i - 1); j <= std::min(2, i + 1); ++j) {
        s.master_ridge_faces[i].push_back(top_faces[j]);
        s.master_ridge_faces[i].push_back(side_faces[j]);
      }
    const Index ns = s.n_slave();
    const ContactGeometry g =
        evaluate_contact(s, p.x, std::vector<Vec3>(ns, Vec3::Zero()), std::vector<char>(ns, 0),
                         std::vector<Vec3>(ns, Vec3::UnitX()), options_for(s));
    for (int i = 1; i < 3; ++i) {
      const Index j = s.slave_local(slave + 4 + i);
      ASSERT_GT(g.D[j], 0.0) << "rim node " << i;
      EXPECT_NEAR(g.gap[j] / g.D[j], 0.01, 1e-13) << "rim node " << i;
      EXPECT_NEAR(g.normal[j].z(), -1.0, 1e-13) << "rim node " << i;
    }
  }
}

}  // namespace
}  // namespace mortise::contact
