// GCC 12 reports false "maybe-uninitialized" warnings inside Eigen for the AD scalar's
// fixed-capacity derivative vectors (it cannot bound their runtime size).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "mortise/contact/feature_coupling.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "mortise/base/error.h"
#include "mortise/fem/quadrature.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mortar/nodal_normals.h"
#include "mortise/mortar/projection.h"
#include "mortise/mortar/search.h"

namespace mortise::contact {
namespace {

using mortar::AD;
using mortar::value_of;
template <typename T>
using V3 = mortar::Vec3T<T>;

constexpr double inside_tolerance = 1e-8;

/// Reference centroid of a face (parameter space).
void centroid(fem::CellType t, double* xi) {
  if (fem::shape(t) == fem::Shape::triangle) {
    xi[0] = xi[1] = 1.0 / 3.0;
  } else {
    xi[0] = xi[1] = 0.0;
  }
}

/// How far outside the reference domain xi lies (0 inside).
double outside_measure(fem::CellType t, const double* xi) {
  if (fem::shape(t) == fem::Shape::triangle)
    return std::max({0.0, -xi[0], -xi[1], xi[0] + xi[1] - 1.0});
  return std::max({0.0, std::abs(xi[0]) - 1.0, std::abs(xi[1]) - 1.0});
}

/// 1D shape functions of a segment [end0, end1, mid] at eta in [-1, 1].
template <typename T>
void line_shape(int n, const T& eta, T* N, T* dN) {
  if (n == 2) {
    N[0] = (1.0 - eta) * 0.5;
    N[1] = (1.0 + eta) * 0.5;
    dN[0] = T(-0.5);
    dN[1] = T(0.5);
  } else {
    N[0] = eta * (eta - 1.0) * 0.5;
    N[1] = eta * (eta + 1.0) * 0.5;
    N[2] = 1.0 - eta * eta;
    dN[0] = eta - 0.5;
    dN[1] = eta + 0.5;
    dN[2] = -2.0 * eta;
  }
}

using LineMatrix = Eigen::Matrix<double, 3, 3>;

/// Dual coefficients of a straight segment (A = D_e M_e^-1 on the reference line; independent
/// of the length, so exactly constant for straight segments).
const LineMatrix& line_dual(int n) {
  static const std::array<LineMatrix, 2> table = [] {
    std::array<LineMatrix, 2> out;
    for (int k = 0; k < 2; ++k) {
      const int m = k == 0 ? 2 : 3;
      LineMatrix Me = LineMatrix::Zero(), De = LineMatrix::Zero();
      const fem::QuadratureRule& rule = fem::gauss_legendre(4);
      for (int q = 0; q < rule.n_points(); ++q) {
        double N[3], dN[3];
        line_shape(m, rule.points[q], N, dN);
        for (int i = 0; i < m; ++i) {
          De(i, i) += rule.weights[q] * N[i];
          for (int j = 0; j < m; ++j) Me(i, j) += rule.weights[q] * N[i] * N[j];
        }
      }
      out[k].setZero();
      out[k].topLeftCorner(m, m) = De.topLeftCorner(m, m) * Me.topLeftCorner(m, m).inverse();
    }
    return out;
  }();
  return table[n == 2 ? 0 : 1];
}

/// The closest point of `x` on `face` in T (Newton in double, one AD step at the solution);
/// returns false if it did not converge.
template <typename T>
bool project_closest(const mortar::Face<T>& face, const V3<T>& x, const double* guess, T* xi) {
  xi[0] = T(guess[0]);
  xi[1] = T(guess[1]);
  return mortar::closest_point(face, x, xi) == mortar::ProjectionStatus::converged;
}

template <typename T>
V3<T> seeded_point(const Vec3& x, int offset, int n_d) {
  V3<T> out;
  for (int c = 0; c < 3; ++c) {
    if constexpr (std::is_same_v<T, double>) {
      out[c] = x[c];
    } else {
      out[c] = mortar::ad_variable(x[c], n_d, offset + c);
    }
  }
  return out;
}

template <typename T>
mortar::Face<T> seeded_face(const mortar::Face<double>& f, int offset, int n_d) {
  if constexpr (std::is_same_v<T, double>) {
    return f;
  } else {
    return mortar::seed_face(f, offset, n_d);
  }
}

/// Pseudo-faces for the candidate search: the box of a node or a segment.
mortar::FaceNodes box_face(std::span<const Index> nodes) {
  mortar::FaceNodes f;
  f.type = fem::CellType::tri3;
  for (int i = 0; i < 3; ++i) f.nodes[i] = nodes[std::min<std::size_t>(i, nodes.size() - 1)];
  return f;
}

/// Candidates per query (CSR over queries).
struct Candidates {
  std::vector<Index> begin, faces;
  std::span<const Index> of(Index q) const {
    return {faces.data() + begin[q], static_cast<std::size_t>(begin[q + 1] - begin[q])};
  }
};

Candidates search(std::span<const mortar::FaceNodes> queries,
                  std::span<const mortar::FaceNodes> master_faces,
                  std::span<const double> coordinates, double radius) {
  mortar::SearchOptions so;
  so.gap = radius;
  const std::vector<mortar::CandidatePair> pairs =
      mortar::find_candidate_pairs(queries, master_faces, coordinates, so);
  Candidates c;
  c.begin.assign(queries.size() + 1, 0);
  for (const auto& p : pairs) ++c.begin[p.slave + 1];
  for (std::size_t q = 0; q < queries.size(); ++q) c.begin[q + 1] += c.begin[q];
  c.faces.resize(pairs.size());
  std::vector<Index> fill(c.begin.begin(), c.begin.end() - 1);
  for (const auto& p : pairs) c.faces[fill[p.slave]++] = p.master;
  return c;
}

/// The smooth master normal field: normalise(sum_l N_l n_l) of the averaged master nodal normals.
template <typename T>
V3<T> interpolated_normal(std::span<const V3<T>> normals, const T* N) {
  using std::sqrt;
  V3<T> n = normals[0] * N[0];
  for (std::size_t l = 1; l < normals.size(); ++l) n += normals[l] * N[l];
  const T length = sqrt(n.dot(n));
  return n / length;
}

/// Variables of a coupling: coordinates of `nodes` (3 each), then the master nodal normals of
/// `normal_nodes` (3 each), chained to the coordinates through their derivative blocks.
struct Variables {
  std::array<Index, 3 + 2 * fem::max_face_nodes> nodes{};
  int n_nodes = 0;
  std::array<Index, fem::max_face_nodes> normal_nodes{};
  int n_normals = 0;
  const mortar::NodalNormals* normals = nullptr;

  int n_variables() const { return 3 * (n_nodes + n_normals); }
  std::span<const mortar::NormalDerivative> blocks(Index global) const {
    const Index k = normals->find(global);
    return {normals->derivatives.data() + normals->offsets[k],
            static_cast<std::size_t>(normals->offsets[k + 1] - normals->offsets[k])};
  }
  /// d value / d (global dof), added to `row` (times scale).
  void add(const AD& value, double scale, SparseRow& row) const {
    const int n_x = 3 * n_nodes;
    for (int v = 0; v < n_variables(); ++v) {
      const double d = scale * mortar::derivative(value, v);
      if (d == 0.0) continue;
      if (v < n_x) {
        row.add(3 * nodes[v / 3] + v % 3, d);
        continue;
      }
      const int l = (v - n_x) / 3, c = (v - n_x) % 3;
      for (const mortar::NormalDerivative& nd : blocks(normal_nodes[l]))
        for (int b = 0; b < 3; ++b)
          if (nd.block(c, b) != 0.0) row.add(3 * nd.of + b, d * nd.block(c, b));
    }
  }
};

/// AD copies of the master nodal normals of face `mf` (variables from `offset`).
std::array<V3<AD>, fem::max_face_nodes> seed_master_normals(const mortar::FaceNodes& mf,
                                                            const mortar::NodalNormals& normals,
                                                            int offset, int n_d) {
  std::array<V3<AD>, fem::max_face_nodes> out;
  for (int l = 0; l < mf.n_nodes(); ++l) {
    const Vec3& n = normals.normals[normals.find(mf.nodes[l])];
    for (int c = 0; c < 3; ++c) out[l][c] = mortar::ad_variable(n[c], n_d, offset + 3 * l + c);
  }
  return out;
}

std::array<Vec3, fem::max_face_nodes> master_normals_of(const mortar::FaceNodes& mf,
                                                        const mortar::NodalNormals& normals) {
  std::array<Vec3, fem::max_face_nodes> out;
  for (int l = 0; l < mf.n_nodes(); ++l) out[l] = normals.normals[normals.find(mf.nodes[l])];
  return out;
}

/// Frame derivative blocks of the unit normal n (AD over `vars`) per global node.
void frame_derivatives(const V3<AD>& n, const Variables& vars, const TangentFrame& frame,
                       std::vector<ContactGeometry::FrameDerivative>& out) {
  out.clear();
  std::array<SparseRow, 3> rows;
  for (int r = 0; r < 3; ++r) vars.add(n[r], 1.0, rows[r]);
  std::vector<std::pair<Index, Mat3>> blocks;
  for (int r = 0; r < 3; ++r)
    for (std::size_t k = 0; k < rows[r].dof.size(); ++k) {
      const Index node = rows[r].dof[k] / 3;
      const int c = static_cast<int>(rows[r].dof[k] % 3);
      auto it = std::find_if(blocks.begin(), blocks.end(),
                             [&](const auto& b) { return b.first == node; });
      if (it == blocks.end()) {
        blocks.push_back({node, Mat3::Zero()});
        it = blocks.end() - 1;
      }
      it->second(r, c) += rows[r].value[k];
    }
  for (const auto& [node, block] : blocks)
    out.push_back({node, block, frame.dt1_dn * block, frame.dt2_dn * block});
}

// --- line-to-segment ------------------------------------------------------------------------

/// One segment/master-face pair's integrals: Q (n_e x n_e), R (n_e x n_m), S (n_e), in T.
template <typename T>
struct LinePair {
  Eigen::Matrix<T, 3, 3> Q;
  Eigen::Matrix<T, 3, fem::max_face_nodes> R;
  Eigen::Matrix<T, 3, 1> S;
  double covered = 0.0;  ///< covered parameter length (of 2)
};

/// Integrates one pair. `x_s`: the segment's node positions; returns false if nothing is
/// covered.
template <typename T>
bool integrate_line_pair(int n_e, const std::array<V3<T>, 3>& x_s, const mortar::Face<T>& master,
                         std::span<const V3<T>> master_normals, int n_points, LinePair<T>& out) {
  const int n_m = master.n_nodes();
  const int n_v = fem::n_vertices(master.type);
  out.Q.setZero();
  out.R.setZero();
  out.S.setZero();
  out.covered = 0.0;
  // Auxiliary plane of the master face.
  double c0[2];
  centroid(master.type, c0);
  const T ct[2] = {T(c0[0]), T(c0[1])};
  const V3<T> centre = mortar::face_point(master, ct);
  const V3<T> normal = mortar::face_unit_normal(master, ct);
  const mortar::AuxiliaryPlane<T> plane =
      mortar::make_plane(centre, normal, V3<T>(master.x[1] - master.x[0]));
  std::array<std::array<T, 2>, 4> poly;
  for (int i = 0; i < n_v; ++i) mortar::plane_coordinates(plane, master.x[i], poly[i].data());
  std::array<std::array<T, 2>, 3> P;
  for (int k = 0; k < n_e; ++k) mortar::plane_coordinates(plane, x_s[k], P[k].data());
  // Crossing functions f_e(eta) = sum_k N_k(eta) f_ek, f_ek = nu_e . (P_k - a_e).
  std::array<std::array<T, 3>, 4> f;
  double scale = 0.0;
  for (int e = 0; e < n_v; ++e) {
    const auto& a = poly[e];
    const auto& b = poly[(e + 1) % n_v];
    const T nu0 = -(b[1] - a[1]), nu1 = b[0] - a[0];
    scale = std::max(scale, std::abs(value_of(nu0)) + std::abs(value_of(nu1)));
    for (int k = 0; k < n_e; ++k) f[e][k] = nu0 * (P[k][0] - a[0]) + nu1 * (P[k][1] - a[1]);
  }
  const auto f_at = [&](int e, double eta) {
    double N[3], dN[3];
    line_shape(n_e, eta, N, dN);
    double s = 0.0;
    for (int k = 0; k < n_e; ++k) s += N[k] * value_of(f[e][k]);
    return s;
  };
  // Breakpoints: the roots of every f_e in (-1, 1).
  std::vector<std::pair<double, T>> points = {{-1.0, T(-1.0)}, {1.0, T(1.0)}};
  for (int e = 0; e < n_v; ++e) {
    if (n_e == 2) {
      const T d = f[e][1] - f[e][0];
      if (std::abs(value_of(d)) < 1e-14 * scale * scale) continue;
      const T r = -(f[e][0] + f[e][1]) / d;
      if (std::abs(value_of(r)) < 1.0) points.push_back({value_of(r), r});
    } else {
      const T qa = (f[e][0] + f[e][1]) * 0.5 - f[e][2];
      const T qb = (f[e][1] - f[e][0]) * 0.5;
      const T qc = f[e][2];
      if (std::abs(value_of(qa)) < 1e-12 * (std::abs(value_of(qb)) + std::abs(value_of(qc)))) {
        if (std::abs(value_of(qb)) < 1e-14 * scale * scale) continue;
        const T r = -qc / qb;
        if (std::abs(value_of(r)) < 1.0) points.push_back({value_of(r), r});
        continue;
      }
      const T disc = qb * qb - 4.0 * qa * qc;
      if (value_of(disc) <= 0.0) continue;
      using std::sqrt;
      const T sq = sqrt(disc);
      // Without cancellation: q = -(b + sign(b) sqrt(disc)) / 2, roots q / a and c / q.
      const T qq = value_of(qb) >= 0.0 ? T(-0.5 * (qb + sq)) : T(-0.5 * (qb - sq));
      const T r1 = qq / qa;
      const T r2 = qc / qq;
      for (const T& r : {r1, r2})
        if (std::abs(value_of(r)) < 1.0) points.push_back({value_of(r), r});
    }
  }
  std::sort(points.begin(), points.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  // Fixed direction deciding which of two faces sharing an edge owns a segment lying on it.
  const Vec3 tie(0.5773502691896258, 0.6172133998483676, 0.5345224838248488);
  const fem::QuadratureRule& rule = fem::gauss_legendre(n_points);
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    const double lo = points[i].first, hi = points[i + 1].first;
    if (hi - lo < 1e-12) continue;
    const double mid = 0.5 * (lo + hi);
    bool inside = true;
    for (int e = 0; e < n_v && inside; ++e) {
      const double fe = f_at(e, mid);
      const double tol = 1e-12 * scale * scale;
      if (fe > tol) continue;
      if (fe < -tol) {
        inside = false;
        continue;
      }
      // On the edge line: owned by the face whose inward edge normal points along `tie`.
      const auto& a = poly[e];
      const auto& b = poly[(e + 1) % n_v];
      const double nu0 = -(value_of(b[1]) - value_of(a[1])), nu1 = value_of(b[0]) - value_of(a[0]);
      const Vec3 nu3 = nu0 * mortar::vec_values(plane.t1) + nu1 * mortar::vec_values(plane.t2);
      inside = nu3.dot(tie) > 0.0;
    }
    if (!inside) continue;
    out.covered += hi - lo;
    const T a = points[i].second, b = points[i + 1].second;
    const T half = (b - a) * 0.5, centre_eta = (a + b) * 0.5;
    double guess[2];
    centroid(master.type, guess);
    for (int q = 0; q < rule.n_points(); ++q) {
      const T eta = centre_eta + half * rule.points[q];
      T N[3], dN[3];
      line_shape(n_e, eta, N, dN);
      V3<T> xs = x_s[0] * N[0], dx = x_s[0] * dN[0];
      for (int k = 1; k < n_e; ++k) {
        xs += x_s[k] * N[k];
        dx += x_s[k] * dN[k];
      }
      using std::sqrt;
      const T w = half * rule.weights[q] * sqrt(dx.dot(dx));
      T xi[2];
      if (!project_closest(master, xs, guess, xi)) continue;
      guess[0] = value_of(xi[0]);
      guess[1] = value_of(xi[1]);
      std::array<T, fem::max_face_nodes> Nm{};
      fem::shape_values(master.type, xi, Nm.data());
      const V3<T> xm = mortar::face_point(master, xi);
      const V3<T> nm = interpolated_normal(master_normals, Nm.data());
      const T gap = nm.dot(xs - xm);
      for (int j = 0; j < n_e; ++j) {
        const T wN = w * N[j];
        for (int k = 0; k < n_e; ++k) out.Q(j, k) += wN * N[k];
        for (int l = 0; l < n_m; ++l) out.R(j, l) += wN * Nm[l];
        out.S(j) += wN * gap;
      }
    }
  }
  return out.covered > 0.0;
}

}  // namespace

MasterPoint nearest_master_point(std::span<const mortar::FaceNodes> master_faces,
                                 std::span<const Index> candidates,
                                 std::span<const double> coordinates, const Vec3& x) {
  MasterPoint best;
  double best_outside = INFINITY;
  for (Index m : candidates) {
    const mortar::Face<double> face = mortar::gather_face(master_faces[m], coordinates);
    double guess[2];
    centroid(face.type, guess);
    double xi[2];
    if (!project_closest(face, Vec3(x), guess, xi)) continue;
    const double out = outside_measure(face.type, xi);
    const double distance = (mortar::face_point(face, xi) - x).norm();
    const bool inside = out <= inside_tolerance;
    // Inside beats outside; then the nearer; outside ones by how far outside.
    bool better;
    if (inside != best.inside || best.face < 0) {
      better = best.face < 0 || inside;
    } else if (inside) {
      better = distance < best.distance;
    } else {
      better = out < best_outside;
    }
    if (!better) continue;
    best.face = m;
    best.xi[0] = xi[0];
    best.xi[1] = xi[1];
    best.inside = inside;
    best.distance = distance;
    best_outside = out;
  }
  return best;
}

void add_feature_couplings(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                           std::span<const Vec3> z, std::span<const char> linearize,
                           std::span<const Vec3> reference_axes,
                           const FeatureCouplingOptions& options, ContactGeometry& g,
                           std::vector<Triplet>& td, std::vector<Triplet>& tm) {
  const Index ns = surfaces.n_slave();
  const auto& masters = surfaces.master_faces;
  const auto position = [&](Index local) {
    return Vec3(Eigen::Map<const Vec3>(&coordinates[3 * surfaces.slave_nodes[local]]));
  };
  // Feature nodes: their own closest master points (normals, and the point couplings).
  std::vector<Index> feature_nodes;
  for (Index j = 0; j < ns; ++j)
    if (surfaces.node_class[j] >= 2) feature_nodes.push_back(j);
  if (feature_nodes.empty()) return;
  std::vector<mortar::FaceNodes> node_queries;
  node_queries.reserve(feature_nodes.size());
  for (Index j : feature_nodes) {
    const Index gid = surfaces.slave_nodes[j];
    node_queries.push_back(box_face(std::span<const Index>(&gid, 1)));
  }
  const Candidates node_candidates =
      search(node_queries, masters, coordinates, options.search_radius);

  // The smooth master normal field (averaged nodal normals, with their derivatives).
  mortar::NodalNormalOptions master_normal_options;
  master_normal_options.derivatives = true;
  const mortar::NodalNormals master_normals =
      mortar::nodal_normals(masters, coordinates, master_normal_options);

  for (std::size_t q = 0; q < feature_nodes.size(); ++q) {
    const Index j = feature_nodes[q];
    const Vec3 x = position(j);
    const MasterPoint mp =
        nearest_master_point(masters, node_candidates.of(static_cast<Index>(q)), coordinates, x);
    if (mp.face < 0) continue;
    const mortar::FaceNodes& mf = masters[mp.face];
    const int n_m = mf.n_nodes();
    const bool is_point = surfaces.node_class[j] == 3;
    if (is_point && !mp.inside) continue;  // the vertex does not see the master side
    const bool lin = linearize[j] || z[j].squaredNorm() > 0;
    const mortar::Face<double> face_d = mortar::gather_face(mf, coordinates);
    if (!lin) {
      double xi[2] = {mp.xi[0], mp.xi[1]};
      std::array<double, fem::max_face_nodes> Nm{};
      fem::shape_values(mf.type, xi, Nm.data());
      const std::array<Vec3, fem::max_face_nodes> mn = master_normals_of(mf, master_normals);
      const Vec3 nm = interpolated_normal(std::span<const Vec3>(mn.data(), n_m), Nm.data());
      g.normal[j] = -nm;
      g.frame[j] = tangent_frame(g.normal[j], reference_axes[j]);
      g.dframe[j].clear();
      if (!is_point) continue;
      td.emplace_back(j, j, 1.0);
      for (int l = 0; l < n_m; ++l)
        if (Nm[l] != 0.0) tm.emplace_back(j, surfaces.master_local(mf.nodes[l]), Nm[l]);
      g.gap[j] += nm.dot(x - mortar::face_point(face_d, xi));
      continue;
    }
    Variables vars;
    vars.normals = &master_normals;
    vars.nodes[0] = surfaces.slave_nodes[j];
    for (int l = 0; l < n_m; ++l) vars.nodes[1 + l] = vars.normal_nodes[l] = mf.nodes[l];
    vars.n_nodes = 1 + n_m;
    vars.n_normals = n_m;
    const int n_d = vars.n_variables();
    const V3<AD> xs = seeded_point<AD>(x, 0, n_d);
    const mortar::Face<AD> face = mortar::seed_face(face_d, 3, n_d);
    const std::array<V3<AD>, fem::max_face_nodes> mn =
        seed_master_normals(mf, master_normals, 3 + 3 * n_m, n_d);
    AD xi[2];
    if (!project_closest(face, xs, mp.xi, xi)) continue;
    std::array<AD, fem::max_face_nodes> Nm{};
    fem::shape_values(mf.type, xi, Nm.data());
    const V3<AD> nm = interpolated_normal(std::span<const V3<AD>>(mn.data(), n_m), Nm.data());
    const V3<AD> n = -nm;
    g.normal[j] = mortar::vec_values(n);
    g.frame[j] = tangent_frame(g.normal[j], reference_axes[j]);
    frame_derivatives(n, vars, g.frame[j], g.dframe[j]);
    if (!is_point) continue;
    const AD gap = nm.dot(xs - mortar::face_point(face, xi));
    td.emplace_back(j, j, 1.0);
    g.gap[j] += gap.value();
    if (linearize[j]) vars.add(gap, 1.0, g.dgap[j]);
    for (int l = 0; l < n_m; ++l) {
      if (Nm[l].value() != 0.0)
        tm.emplace_back(j, surfaces.master_local(mf.nodes[l]), Nm[l].value());
      // Master force -N_l z_j: its derivative at fixed z.
      SparseRow dN;
      vars.add(Nm[l], 1.0, dN);
      for (std::size_t k = 0; k < dN.dof.size(); ++k)
        for (int a = 0; a < 3; ++a)
          if (z[j][a] != 0.0)
            g.K_c.emplace_back(3 * mf.nodes[l] + a, dN.dof[k], -z[j][a] * dN.value[k]);
    }
  }

  // Line-to-segment.
  if (surfaces.segments.empty()) return;
  std::vector<mortar::FaceNodes> segment_queries;
  segment_queries.reserve(surfaces.segments.size());
  for (const LineSegment& s : surfaces.segments) {
    std::array<Index, 3> gid{};
    for (int k = 0; k < s.n_nodes; ++k) gid[k] = surfaces.slave_nodes[s.nodes[k]];
    segment_queries.push_back(box_face(std::span<const Index>(gid.data(), s.n_nodes)));
  }
  const Candidates segment_candidates =
      search(segment_queries, masters, coordinates, options.search_radius);
  LinePair<double> pair_d;
  LinePair<AD> pair_ad;
  for (std::size_t s = 0; s < surfaces.segments.size(); ++s) {
    const LineSegment& seg = surfaces.segments[s];
    const int n_e = seg.n_nodes;
    // Multiplier coefficients with the vertex nodes removed.
    LineMatrix A =
        surfaces.kind == mortar::MultiplierKind::dual ? line_dual(n_e) : LineMatrix::Identity();
    int n_removed = 0;
    for (int k = 0; k < n_e; ++k) n_removed += surfaces.node_class[seg.nodes[k]] == 3;
    if (n_removed == n_e) continue;
    if (n_removed > 0) {
      Eigen::RowVector3d removed = Eigen::RowVector3d::Zero();
      for (int k = 0; k < n_e; ++k)
        if (surfaces.node_class[seg.nodes[k]] == 3) removed += A.row(k);
      for (int k = 0; k < n_e; ++k)
        A.row(k) = surfaces.node_class[seg.nodes[k]] == 3
                       ? Eigen::RowVector3d::Zero()
                       : Eigen::RowVector3d(A.row(k) + removed / double(n_e - n_removed));
    }
    bool lin = false;
    Vec3 bisector = Vec3::Zero();
    std::array<Vec3, 3> xd;
    for (int k = 0; k < n_e; ++k) {
      const Index j = seg.nodes[k];
      lin = lin || linearize[j] || z[j].squaredNorm() > 0;
      xd[k] = position(j);
      bisector += g.averaged_normal[j];
    }
    for (Index m : segment_candidates.of(static_cast<Index>(s))) {
      const mortar::FaceNodes& mf = masters[m];
      const mortar::Face<double> face_d = mortar::gather_face(mf, coordinates);
      // Opposing faces only, and not with the whole segment deep behind the face.
      double c0[2];
      centroid(mf.type, c0);
      const Vec3 nm0 = mortar::face_unit_normal(face_d, c0);
      if (!(nm0.dot(bisector) < 0.0)) continue;
      const Vec3 centre = mortar::face_point(face_d, c0);
      double ahead = -INFINITY;
      for (int k = 0; k < n_e; ++k) ahead = std::max(ahead, nm0.dot(xd[k] - centre));
      if (ahead < -options.search_radius) continue;
      const int n_m = mf.n_nodes();
      Variables vars;
      vars.normals = &master_normals;
      for (int k = 0; k < n_e; ++k) vars.nodes[k] = surfaces.slave_nodes[seg.nodes[k]];
      for (int l = 0; l < n_m; ++l) vars.nodes[n_e + l] = vars.normal_nodes[l] = mf.nodes[l];
      vars.n_nodes = n_e + n_m;
      vars.n_normals = n_m;
      const auto accumulate_values = [&](const auto& Q, const auto& R, const auto& S) {
        for (int j = 0; j < n_e; ++j) {
          const Index jl = seg.nodes[j];
          if (surfaces.node_class[jl] == 3) continue;
          double gap = 0.0;
          for (int i = 0; i < n_e; ++i) gap += A(j, i) * value_of(S(i));
          g.gap[jl] += gap;
          for (int k = 0; k < n_e; ++k) {
            double d = 0.0;
            for (int i = 0; i < n_e; ++i) d += A(j, i) * value_of(Q(i, k));
            if (d != 0.0) td.emplace_back(jl, seg.nodes[k], d);
          }
          for (int l = 0; l < n_m; ++l) {
            double mv = 0.0;
            for (int i = 0; i < n_e; ++i) mv += A(j, i) * value_of(R(i, l));
            if (mv != 0.0) tm.emplace_back(jl, surfaces.master_local(mf.nodes[l]), mv);
          }
        }
      };
      if (!lin) {
        std::array<V3<double>, 3> xs;
        for (int k = 0; k < n_e; ++k) xs[k] = xd[k];
        const std::array<Vec3, fem::max_face_nodes> mn = master_normals_of(mf, master_normals);
        if (!integrate_line_pair(n_e, xs, face_d, std::span<const Vec3>(mn.data(), n_m),
                                 options.line_points, pair_d))
          continue;
        if (pair_d.covered < 2.0 * options.sliver_fraction) continue;
        accumulate_values(pair_d.Q, pair_d.R, pair_d.S);
        continue;
      }
      const int n_d = vars.n_variables();
      std::array<V3<AD>, 3> xs;
      for (int k = 0; k < n_e; ++k) xs[k] = seeded_point<AD>(xd[k], 3 * k, n_d);
      const mortar::Face<AD> face = mortar::seed_face(face_d, 3 * n_e, n_d);
      const std::array<V3<AD>, fem::max_face_nodes> mn =
          seed_master_normals(mf, master_normals, 3 * (n_e + n_m), n_d);
      if (!integrate_line_pair(n_e, xs, face, std::span<const V3<AD>>(mn.data(), n_m),
                               options.line_points, pair_ad))
        continue;
      if (pair_ad.covered < 2.0 * options.sliver_fraction) continue;
      accumulate_values(pair_ad.Q, pair_ad.R, pair_ad.S);
      for (int j = 0; j < n_e; ++j) {
        const Index jl = seg.nodes[j];
        if (surfaces.node_class[jl] == 3) continue;
        // Gap row.
        if (linearize[jl]) {
          AD gap(0.0);
          for (int i = 0; i < n_e; ++i) gap += A(j, i) * pair_ad.S(i);
          vars.add(gap, 1.0, g.dgap[jl]);
        }
        if (z[jl].squaredNorm() == 0.0) continue;
        // K_c: slave rows d(D_jk) z_j, master rows -d(M_jl) z_j.
        for (int k = 0; k < n_e; ++k) {
          AD d(0.0);
          for (int i = 0; i < n_e; ++i) d += A(j, i) * pair_ad.Q(i, k);
          SparseRow dD;
          vars.add(d, 1.0, dD);
          for (std::size_t q = 0; q < dD.dof.size(); ++q)
            for (int a = 0; a < 3; ++a)
              if (z[jl][a] != 0.0)
                g.K_c.emplace_back(3 * vars.nodes[k] + a, dD.dof[q], z[jl][a] * dD.value[q]);
        }
        for (int l = 0; l < n_m; ++l) {
          AD mv(0.0);
          for (int i = 0; i < n_e; ++i) mv += A(j, i) * pair_ad.R(i, l);
          SparseRow dM;
          vars.add(mv, 1.0, dM);
          for (std::size_t q = 0; q < dM.dof.size(); ++q)
            for (int a = 0; a < 3; ++a)
              if (z[jl][a] != 0.0)
                g.K_c.emplace_back(3 * mf.nodes[l] + a, dM.dof[q], -z[jl][a] * dM.value[q]);
        }
      }
    }
  }
}

}  // namespace mortise::contact

namespace mortise::contact {

std::vector<double> signed_distances(const ContactSurfaces& surfaces,
                                     std::span<const double> coordinates, double radius) {
  const Index ns = surfaces.n_slave();
  std::vector<double> out(ns, std::numeric_limits<double>::quiet_NaN());
  std::vector<mortar::FaceNodes> queries;
  queries.reserve(ns);
  for (Index j = 0; j < ns; ++j)
    queries.push_back(box_face(std::span<const Index>(&surfaces.slave_nodes[j], 1)));
  const Candidates candidates = search(queries, surfaces.master_faces, coordinates, radius);
  const mortar::NodalNormals normals = mortar::nodal_normals(surfaces.master_faces, coordinates);
  for (Index j = 0; j < ns; ++j) {
    const Vec3 x(Eigen::Map<const Vec3>(&coordinates[3 * surfaces.slave_nodes[j]]));
    const MasterPoint mp =
        nearest_master_point(surfaces.master_faces, candidates.of(j), coordinates, x);
    if (mp.face < 0 || !mp.inside) continue;
    const mortar::FaceNodes& mf = surfaces.master_faces[mp.face];
    const mortar::Face<double> face = mortar::gather_face(mf, coordinates);
    std::array<double, fem::max_face_nodes> N{};
    fem::shape_values(mf.type, mp.xi, N.data());
    const std::array<Vec3, fem::max_face_nodes> mn = master_normals_of(mf, normals);
    const Vec3 n = interpolated_normal(std::span<const Vec3>(mn.data(), mf.n_nodes()), N.data());
    out[j] = n.dot(x - mortar::face_point(face, mp.xi));
  }
  return out;
}

}  // namespace mortise::contact
