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
#include <map>
#include <memory>
#include <unordered_map>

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
/// Edge pairs whose tangents' sine is below this (about 17.5 degrees) count as parallel
/// (line integration along the master edge), above it as crossing (a point).
constexpr double parallel_sine = 0.3;

double sine_between(const Vec3& a, const Vec3& b) {
  return a.cross(b).norm() / (a.norm() * b.norm());
}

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

/// The line multiplier coefficients of a segment (1D dual or standard), with the point nodes
/// removed (their functions given to the segment's other nodes); false if all are point nodes.
bool segment_coefficients(const ContactSurfaces& surfaces, const LineSegment& seg, LineMatrix& A) {
  const int n_e = seg.n_nodes;
  A = surfaces.kind == mortar::MultiplierKind::dual ? line_dual(n_e) : LineMatrix::Identity();
  int n_removed = 0;
  for (int k = 0; k < n_e; ++k) n_removed += surfaces.node_class[seg.nodes[k]] == 3;
  if (n_removed == n_e) return false;
  if (n_removed > 0) {
    Eigen::RowVector3d removed = Eigen::RowVector3d::Zero();
    for (int k = 0; k < n_e; ++k)
      if (surfaces.node_class[seg.nodes[k]] == 3) removed += A.row(k);
    for (int k = 0; k < n_e; ++k)
      A.row(k) = surfaces.node_class[seg.nodes[k]] == 3
                     ? Eigen::RowVector3d::Zero()
                     : Eigen::RowVector3d(A.row(k) + removed / double(n_e - n_removed));
  }
  return true;
}

/// The closest point of `x` on `face` in T (Newton in double, one AD step at the solution);
/// returns false if it did not converge.
template <typename T>
bool project_closest(const mortar::Face<T>& face, const V3<T>& x, const double* guess, T* xi) {
  xi[0] = mortar::constant_like(guess[0], x[0], face.x[0][0]);
  xi[1] = mortar::constant_like(guess[1], x[0], face.x[0][0]);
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
  /// K_c entries of a force coefficient c (the force on `node` is sign * c * z): rows
  /// 3 node + a, columns the dofs of dc/du, values sign * z_a * dc/du.
  void add_stiffness(const AD& c, Index node, double sign, const Vec3& z,
                     std::vector<Triplet>& K_c) const {
    if (z.squaredNorm() == 0.0) return;
    SparseRow dc;
    add(c, 1.0, dc);
    for (std::size_t q = 0; q < dc.dof.size(); ++q)
      for (int a = 0; a < 3; ++a)
        if (z[a] != 0.0) K_c.emplace_back(3 * node + a, dc.dof[q], sign * z[a] * dc.value[q]);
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

/// Frame derivative blocks per global node from the derivative rows of a vector v (row r: dv_r
/// / d global dof), with dn = P dv (P: d n / d v; the identity where v is the unit normal).
void frame_blocks(const std::array<SparseRow, 3>& rows, const Mat3& P, const TangentFrame& frame,
                  std::vector<ContactGeometry::FrameDerivative>& out) {
  out.clear();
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
  for (const auto& [node, dv] : blocks) {
    const Mat3 dn = P * dv;
    out.push_back({node, dn, frame.dt1_dn * dn, frame.dt2_dn * dn});
  }
}

/// Frame derivative blocks of the unit normal n (AD over `vars`) per global node.
void frame_derivatives(const V3<AD>& n, const Variables& vars, const TangentFrame& frame,
                       std::vector<ContactGeometry::FrameDerivative>& out) {
  std::array<SparseRow, 3> rows;
  for (int r = 0; r < 3; ++r) vars.add(n[r], 1.0, rows[r]);
  frame_blocks(rows, Mat3::Identity(), frame, out);
}

// --- line-to-segment ------------------------------------------------------------------------

/// One segment/master-face pair's integrals: Q (n_e x n_e), R (n_e x n_m), S (n_e), in T.
template <typename T>
struct LinePair {
  Eigen::Matrix<T, 3, 3> Q;
  Eigen::Matrix<T, 3, fem::max_face_nodes> R;
  Eigen::Matrix<T, 3, 1> S;
  /// int N_j n_master ds per segment node j (row j): the line nodes' normals (line_normals).
  Eigen::Matrix<T, 3, 3> Nn;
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
  out.Nn.setZero();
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
  std::vector<std::pair<double, T>> points = {{-1.0, mortar::constant_like(-1.0, x_s[0][0])},
                                              {1.0, mortar::constant_like(1.0, x_s[0][0])}};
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
        // A straight segment (qa = 0 in value): the root of the linear part, plus the first-order
        // term in qa, r = r0 - qa r0^2 / qb. It changes the value by round-off only, but carries
        // the root's derivative with respect to qa (curving the segment moves the breakpoint);
        // without it the line rows of a straight quadratic segment crossing a face edge were
        // linearised wrongly (up to 5e-3 off in the quad9 crossing FD check).
        if (std::abs(value_of(qb)) < 1e-14 * scale * scale) continue;
        const T r0 = -qc / qb;
        const T r = r0 - qa * r0 * r0 / qb;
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
        for (int c = 0; c < 3; ++c) out.Nn(j, c) += wN * nm[c];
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

// --- edge-to-edge ----------------------------------------------------------------------------

namespace {

/// Segment geometry at eta: position, tangent dx/deta, second derivative.
template <typename T>
void segment_point(int n, const std::array<V3<T>, 3>& x, const T& eta, V3<T>& p, V3<T>& t,
                   V3<T>& tt) {
  T N[3], dN[3];
  line_shape(n, eta, N, dN);
  p = x[0] * N[0];
  t = x[0] * dN[0];
  for (int k = 1; k < n; ++k) {
    p += x[k] * N[k];
    t += x[k] * dN[k];
  }
  if (n == 3) {
    tt = x[0] + x[1] - 2.0 * x[2];
  } else {
    tt = V3<T>::Zero();
  }
}

template <typename T>
std::array<V3<double>, 3> values3(const std::array<V3<T>, 3>& x) {
  std::array<V3<double>, 3> out;
  for (int k = 0; k < 3; ++k) out[k] = mortar::vec_values(x[k]);
  return out;
}

/// AD copies of the nodal normals of `normals` at the nodes of master segment `me` (variables
/// from `offset`).
std::array<V3<AD>, 3> seed_segment_normals(const LineSegment& me,
                                           const mortar::NodalNormals& normals, int offset,
                                           int n_d) {
  std::array<V3<AD>, 3> out;
  for (int l = 0; l < me.n_nodes; ++l) {
    const Vec3& n = normals.normals[normals.find(me.nodes[l])];
    for (int c = 0; c < 3; ++c) out[l][c] = mortar::ad_variable(n[c], n_d, offset + 3 * l + c);
  }
  return out;
}

/// A master segment (n_m nodes x, nodal normals nn) at theta: its shape functions Nm, point x_m
/// and unit normal n (the interpolated nodal normals).
void segment_frame(int n_m, const std::array<V3<AD>, 3>& x, const std::array<V3<AD>, 3>& nn,
                   const AD& theta, AD* Nm, V3<AD>& x_m, V3<AD>& n) {
  AD dNm[3];
  line_shape(n_m, theta, Nm, dNm);
  x_m = x[0] * Nm[0];
  V3<AD> nsum = nn[0] * Nm[0];
  for (int l = 1; l < n_m; ++l) {
    x_m += x[l] * Nm[l];
    nsum += nn[l] * Nm[l];
  }
  using std::sqrt;
  n = nsum / sqrt(nsum.dot(nsum));
}

/// Closest point on a master edge (n_m nodes) of point x: theta (Newton in double, then one step
/// in T at the solution, so that theta carries the derivatives of the converged solution).
template <typename T>
bool edge_closest(int n_m, const std::array<V3<T>, 3>& xm, const V3<T>& x, double guess, T& theta) {
  const std::array<V3<double>, 3> xd = values3(xm);
  const Vec3 pd = mortar::vec_values(x);
  double th = guess, J = 1.0;
  bool converged = false;
  for (int it = 0; it < 30; ++it) {
    Vec3 p, t, tt;
    segment_point(n_m, xd, th, p, t, tt);
    const Vec3 r = p - pd;
    J = t.dot(t) + r.dot(tt);
    if (!(std::abs(J) > 1e-300)) return false;
    const double d = r.dot(t) / J;
    th -= d;
    if (std::abs(th) > 1e3) return false;
    if (std::abs(d) < 1e-13) {
      converged = true;
      break;
    }
  }
  if (!converged) return false;
  if constexpr (std::is_same_v<T, double>) {
    theta = th;
  } else {
    V3<T> p, t, tt;
    const T th_t = mortar::constant_like(th, xm[0][0], x[0]);
    segment_point(n_m, xm, th_t, p, t, tt);
    theta = th_t - (p - x).dot(t) / J;
  }
  return true;
}

/// Closest points (eta on the slave segment, theta on the master edge) of two non-parallel
/// edges: (x_s - x_m) . t_s = 0, (x_s - x_m) . t_m = 0.
template <typename T>
bool crossing_points(int n_s, const std::array<V3<T>, 3>& xs, int n_m,
                     const std::array<V3<T>, 3>& xm, T& eta, T& theta) {
  const std::array<V3<double>, 3> sd = values3(xs), md = values3(xm);
  double e = 0.0, th = 0.0;
  Eigen::Matrix2d J;
  bool converged = false;
  for (int it = 0; it < 30; ++it) {
    Vec3 ps, ts, tts, pm, tm, ttm;
    segment_point(n_s, sd, e, ps, ts, tts);
    segment_point(n_m, md, th, pm, tm, ttm);
    const Vec3 r = ps - pm;
    const Eigen::Vector2d F(r.dot(ts), r.dot(tm));
    J << ts.dot(ts) + r.dot(tts), -tm.dot(ts), ts.dot(tm), -tm.dot(tm) + r.dot(ttm);
    if (!(std::abs(J.determinant()) > 1e-14 * ts.squaredNorm() * tm.squaredNorm())) return false;
    const Eigen::Vector2d d = J.inverse() * F;
    e -= d[0];
    th -= d[1];
    if (std::abs(e) > 1e3 || std::abs(th) > 1e3) return false;
    if (std::abs(d[0]) + std::abs(d[1]) < 1e-13) {
      converged = true;
      break;
    }
  }
  if (!converged) return false;
  if constexpr (std::is_same_v<T, double>) {
    eta = e;
    theta = th;
  } else {
    V3<T> ps, ts, tts, pm, tm, ttm;
    const T e_t = mortar::constant_like(e, xs[0][0], xm[0][0]);
    const T th_t = mortar::constant_like(th, xs[0][0], xm[0][0]);
    segment_point(n_s, xs, e_t, ps, ts, tts);
    segment_point(n_m, xm, th_t, pm, tm, ttm);
    const V3<T> r = ps - pm;
    const T F0 = r.dot(ts), F1 = r.dot(tm);
    const Eigen::Matrix2d Ji = J.inverse();
    eta = e_t - (Ji(0, 0) * F0 + Ji(0, 1) * F1);
    theta = th_t - (Ji(1, 0) * F0 + Ji(1, 1) * F1);
  }
  return true;
}

}  // namespace

/// Edge-to-edge contact of slave feature segments with master feature edges (the master's ridge
/// lines), for segments that see no master face (a slave edge over a convex master ridge
/// projects outside both faces next to it):
///  * nearly parallel edges (angle below 17.5 degrees): line integration along the part of the
///    slave segment whose closest master-edge point lies on the edge, with the gap along the
///    master's averaged normal field on the edge (the ridge's bisector), into the line rows;
///  * crossing edges: the closest points of the two lines inside both; the constraint
///    g = n_c . (x_s - x_m) along the common normal n_c = t_s x t_m (pointing out of the master)
///    goes to the slave node nearest to the crossing (D_jk = N_k(eta), M_jl = N_l(theta)), one
///    crossing per node, only at nodes without other point or line rows.
struct Crossing {
  Index segment = -1, edge = -1;
  double distance = INFINITY;
};

/// Candidate (slave segment, master edge) pairs by boxes (CSR over slave segments).
static Candidates edge_candidates(const ContactSurfaces& surfaces,
                                  std::span<const double> coordinates, double radius) {
  std::vector<mortar::FaceNodes> slave_boxes, master_boxes;
  for (const LineSegment& seg : surfaces.segments) {
    std::array<Index, 3> gid{};
    for (int k = 0; k < seg.n_nodes; ++k) gid[k] = surfaces.slave_nodes[seg.nodes[k]];
    slave_boxes.push_back(box_face(std::span<const Index>(gid.data(), seg.n_nodes)));
  }
  for (const LineSegment& seg : surfaces.master_segments)
    master_boxes.push_back(
        box_face(std::span<const Index>(seg.nodes.data(), static_cast<std::size_t>(seg.n_nodes))));
  return search(slave_boxes, master_boxes, coordinates, radius);
}

/// Crossings of slave segments with master edges (angle above 17.5 degrees, closest points
/// inside both, within the search radius), per slave node: the nearest crossing whose nearest
/// segment node it is. Nodes with point rows (`has_row`) and surface nodes take none.
static std::vector<Crossing> find_crossings(const ContactSurfaces& surfaces,
                                            std::span<const double> coordinates,
                                            const Candidates& candidates,
                                            std::span<const char> has_row, double radius) {
  const Index ns = surfaces.n_slave();
  const auto at = [&](Index global) {
    return Vec3(Eigen::Map<const Vec3>(&coordinates[3 * global]));
  };
  std::vector<Crossing> crossing(ns);
  for (std::size_t s = 0; s < surfaces.segments.size(); ++s) {
    const LineSegment& seg = surfaces.segments[s];
    const int n_e = seg.n_nodes;
    std::array<Vec3, 3> xs;
    for (int k = 0; k < n_e; ++k) xs[k] = at(surfaces.slave_nodes[seg.nodes[k]]);
    const Vec3 ts = xs[1] - xs[0];
    for (Index e : candidates.of(static_cast<Index>(s))) {
      const LineSegment& me = surfaces.master_segments[e];
      const int n_m = me.n_nodes;
      std::array<Vec3, 3> xm;
      for (int l = 0; l < n_m; ++l) xm[l] = at(me.nodes[l]);
      const Vec3 tmv = xm[1] - xm[0];
      if (sine_between(ts, tmv) < parallel_sine) continue;
      double eta = 0, theta = 0;
      if (!crossing_points(n_e, xs, n_m, xm, eta, theta)) continue;
      if (std::abs(eta) > 1.0 || std::abs(theta) > 1.0) continue;
      Vec3 ps, t1, t2, pm, t3, t4;
      segment_point(n_e, xs, eta, ps, t1, t2);
      segment_point(n_m, xm, theta, pm, t3, t4);
      const double distance = (ps - pm).norm();
      if (distance > radius) continue;
      const int k = n_e == 2 ? (eta < 0 ? 0 : 1) : (eta < -0.5 ? 0 : eta > 0.5 ? 1 : 2);
      const Index j = seg.nodes[k];
      if (has_row[j] || surfaces.node_class[j] < 2) continue;
      if (distance < crossing[j].distance) crossing[j] = {static_cast<Index>(s), e, distance};
    }
  }
  return crossing;
}

/// The (slave segment, master edge) pairs that are nearly parallel (angle below 17.5 degrees)
/// with an overlap (the slave segment's closest-point parameters on the edge reach into [-1, 1])
/// and within the search radius. Such segments are integrated along that edge instead of
/// against the master faces (edge-to-edge contact over a ridge).
static std::vector<std::pair<Index, Index>> parallel_pairs(const ContactSurfaces& surfaces,
                                                           std::span<const double> coordinates,
                                                           const Candidates& candidates,
                                                           double radius) {
  const auto at = [&](Index global) {
    return Vec3(Eigen::Map<const Vec3>(&coordinates[3 * global]));
  };
  std::vector<std::pair<Index, Index>> out;
  for (std::size_t s = 0; s < surfaces.segments.size(); ++s) {
    const LineSegment& seg = surfaces.segments[s];
    std::array<Vec3, 3> xs;
    for (int k = 0; k < seg.n_nodes; ++k) xs[k] = at(surfaces.slave_nodes[seg.nodes[k]]);
    const Vec3 ts = xs[1] - xs[0];
    for (Index e : candidates.of(static_cast<Index>(s))) {
      const LineSegment& me = surfaces.master_segments[e];
      std::array<Vec3, 3> xm;
      for (int l = 0; l < me.n_nodes; ++l) xm[l] = at(me.nodes[l]);
      const Vec3 tmv = xm[1] - xm[0];
      if (sine_between(ts, tmv) >= parallel_sine) continue;
      double th0 = 0, th1 = 0;
      if (!edge_closest(me.n_nodes, xm, xs[0], 0.0, th0) ||
          !edge_closest(me.n_nodes, xm, xs[1], 0.0, th1))
        continue;
      // Overlap: the fraction of the slave segment whose projection lies on the master edge
      // (theta affine in eta); a mere touching of segment ends does not count.
      const double t_lo = std::max(std::min(th0, th1), -1.0),
                   t_hi = std::min(std::max(th0, th1), 1.0);
      if (!(t_hi - t_lo > 0.1 * std::abs(th1 - th0))) continue;
      Vec3 p, t, tt;
      segment_point(me.n_nodes, xm, std::clamp(0.5 * (th0 + th1), -1.0, 1.0), p, t, tt);
      const Vec3 mid = 0.5 * (xs[0] + xs[1]);
      const Vec3 off = (mid - p) - (mid - p).dot(t.normalized()) * t.normalized();
      if (off.norm() <= radius) out.push_back({static_cast<Index>(s), e});
    }
  }
  return out;
}

/// The faces of `faces` that have both end nodes a, b of an edge (indices).
static std::vector<Index> faces_with(std::span<const mortar::FaceNodes> faces, Index a, Index b) {
  std::vector<Index> found;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    bool has_a = false, has_b = false;
    for (int i = 0; i < fem::n_vertices(faces[f].type); ++i) {
      has_a = has_a || faces[f].nodes[i] == a;
      has_b = has_b || faces[f].nodes[i] == b;
    }
    if (has_a && has_b) found.push_back(static_cast<Index>(f));
  }
  return found;
}

/// The direction in which `face` extends from its edge (a, b): from the edge's midpoint to the
/// face's vertex centroid, perpendicular to the edge.
static Vec3 extent_from_edge(const mortar::FaceNodes& face, Index a, Index b,
                             std::span<const double> coordinates) {
  const auto at = [&](Index global) {
    return Vec3(Eigen::Map<const Vec3>(&coordinates[3 * global]));
  };
  const Vec3 xa = at(a), xb = at(b);
  const Vec3 t = (xb - xa).normalized();
  Vec3 c = Vec3::Zero();
  const int n_v = fem::n_vertices(face.type);
  for (int i = 0; i < n_v; ++i) c += at(face.nodes[i]);
  const Vec3 d = c / n_v - 0.5 * (xa + xb);
  return Vec3(d - d.dot(t) * t);
}

static Vec3 centre_normal(const mortar::FaceNodes& face, std::span<const double> coordinates) {
  return mortar::face_centre_normal(mortar::gather_face(face, coordinates));
}

/// The normal field on a master segment for the couplings along it (nearly parallel slave
/// segments, vertices over it), from the master *body* (ContactSurfaces::master_ridge_faces:
/// the body's two faces at the segment and those at the segments continuing its line), so that
/// it does not depend on which of those faces the master side holds:
///  * edge to edge (two ridges): the averaged normals of all those faces, the ridge's bisector;
///  * face to face along the rim (a slave face beside the slave segment and a body face F at the
///    master segment are opposed, within 17.5 degrees, and extend from their edges to the same
///    side: a block on a block with coincident edges): the averaged normals of F and of the
///    faces continuing it along the line (those of the list within 17.5 degrees of F).
/// The master faces' averaged normals for a segment without ridge faces. Each field is computed
/// once per evaluation, with derivatives.
class RidgeNormals {
 public:
  RidgeNormals(const ContactSurfaces& surfaces, std::span<const double> coordinates,
               const mortar::NodalNormals& master_normals)
      : surfaces_(surfaces), coordinates_(coordinates), master_normals_(master_normals) {}

  /// The field for slave segment `slave_segment` along master segment `segment`.
  const mortar::NodalNormals& of(Index segment, Index slave_segment) {
    const auto e = static_cast<std::size_t>(segment);
    if (e >= surfaces_.master_ridge_faces.size() || surfaces_.master_ridge_faces[e].empty())
      return master_normals_;
    const std::vector<mortar::FaceNodes>& ridge = surfaces_.master_ridge_faces[e];
    const Index face = opposed_face(segment, slave_segment);
    const std::pair<Index, Index> key{segment, face};
    auto it = cache_.find(key);
    if (it == cache_.end()) {
      std::vector<mortar::FaceNodes> faces;
      if (face < 0) {
        faces = ridge;
      } else {
        const Vec3 nf = centre_normal(ridge[face], coordinates_);
        for (const mortar::FaceNodes& g : ridge)
          if (centre_normal(g, coordinates_).dot(nf) >= parallel_cosine) faces.push_back(g);
      }
      mortar::NodalNormalOptions options;
      options.derivatives = true;
      it = cache_
               .emplace(key, std::make_unique<mortar::NodalNormals>(
                                 mortar::nodal_normals(faces, coordinates_, options)))
               .first;
    }
    return *it->second;
  }

 private:
  static constexpr double parallel_cosine = 0.9537169507482269;  // cos(17.5 degrees)

  /// The index (in the segment's ridge faces) of the body face at the master segment that a
  /// slave face beside the slave segment lies on face to face; -1 if none.
  Index opposed_face(Index segment, Index slave_segment) const {
    const std::vector<mortar::FaceNodes>& ridge =
        surfaces_.master_ridge_faces[static_cast<std::size_t>(segment)];
    const LineSegment& me = surfaces_.master_segments[static_cast<std::size_t>(segment)];
    const LineSegment& seg = surfaces_.segments[static_cast<std::size_t>(slave_segment)];
    const Index a = surfaces_.slave_nodes[seg.nodes[0]], b = surfaces_.slave_nodes[seg.nodes[1]];
    const Index c = me.nodes[0], d = me.nodes[1];
    for (Index fs : faces_with(surfaces_.slave_faces, a, b)) {
      const mortar::FaceNodes& sf = surfaces_.slave_faces[fs];
      const Vec3 ns = centre_normal(sf, coordinates_);
      const Vec3 ds = extent_from_edge(sf, a, b, coordinates_);
      for (Index fm : faces_with(ridge, c, d))
        if (ns.dot(centre_normal(ridge[fm], coordinates_)) <= -parallel_cosine &&
            ds.dot(extent_from_edge(ridge[fm], c, d, coordinates_)) > 0.0)
          return fm;
    }
    return -1;
  }

  const ContactSurfaces& surfaces_;
  std::span<const double> coordinates_;
  const mortar::NodalNormals& master_normals_;
  std::map<std::pair<Index, Index>, std::unique_ptr<mortar::NodalNormals>> cache_;
};

/// Point-to-edge, for a vertex node at the end of a slave segment that is integrated along a
/// master ridge (parallel_pairs): if its closest point on one of those ridges (`edges`) lies on
/// it, the vertex is measured against the ridge as the segment's line rows are,
///   D_jj = 1,  M_jl = N_l(theta),  g_j = n(theta) . (x_j - x_m(theta)),
/// with n the master's averaged normal field on the edge (the ridge's bisector) and the node's
/// normal -n. Measured against the faces beside the ridge instead (point-to-segment), a vertex
/// that has passed the ridge by delta had a gap of about delta / 2 along a tilted normal, and
/// none at all while it was over a convex ridge outside both faces. Returns false (the vertex
/// keeps its point-to-segment row) when no ridge holds it.
static bool add_point_to_edge(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                              Index j, std::span<const std::pair<Index, Index>> edges,
                              const Vec3& z_j, bool linearize_j, const Vec3& reference_axis,
                              RidgeNormals& ridges, ContactGeometry& g, std::vector<Triplet>& td,
                              std::vector<Triplet>& tm) {
  const auto at = [&](Index global) {
    return Vec3(Eigen::Map<const Vec3>(&coordinates[3 * global]));
  };
  const Index gj = surfaces.slave_nodes[j];
  const Vec3 x = at(gj);
  Index best = -1, best_segment = -1;
  double best_distance = INFINITY, best_theta = 0.0;
  for (const auto& [e, slave_segment] : edges) {
    const LineSegment& me = surfaces.master_segments[e];
    std::array<Vec3, 3> xm;
    for (int l = 0; l < me.n_nodes; ++l) xm[l] = at(me.nodes[l]);
    double theta = 0.0;
    if (!edge_closest(me.n_nodes, xm, x, 0.0, theta) || std::abs(theta) > 1.0 + 1e-8) continue;
    Vec3 p, t, tt;
    segment_point(me.n_nodes, xm, theta, p, t, tt);
    const double distance = (x - p).norm();
    if (distance < best_distance) {
      best = e;
      best_segment = slave_segment;
      best_distance = distance;
      best_theta = theta;
    }
  }
  if (best < 0) return false;
  const LineSegment& me = surfaces.master_segments[best];
  const int n_m = me.n_nodes;
  const mortar::NodalNormals& master_normals = ridges.of(best, best_segment);
  Variables vars;
  vars.normals = &master_normals;
  vars.nodes[0] = gj;
  for (int l = 0; l < n_m; ++l) vars.nodes[1 + l] = vars.normal_nodes[l] = me.nodes[l];
  vars.n_nodes = 1 + n_m;
  vars.n_normals = n_m;
  const int n_d = vars.n_variables();
  const V3<AD> xs = seeded_point<AD>(x, 0, n_d);
  std::array<V3<AD>, 3> xm;
  for (int l = 0; l < n_m; ++l) xm[l] = seeded_point<AD>(at(me.nodes[l]), 3 * (1 + l), n_d);
  const std::array<V3<AD>, 3> nm = seed_segment_normals(me, master_normals, 3 * (1 + n_m), n_d);
  AD theta;
  if (!edge_closest(n_m, xm, xs, best_theta, theta)) return false;
  AD Nm[3];
  V3<AD> x_m, n;
  segment_frame(n_m, xm, nm, theta, Nm, x_m, n);
  const AD gap = n.dot(xs - x_m);
  g.gap[j] += gap.value();
  if (linearize_j) vars.add(gap, 1.0, g.dgap[j]);
  g.normal[j] = -mortar::vec_values(n);
  g.frame[j] = tangent_frame(g.normal[j], reference_axis);
  if (linearize_j || z_j.squaredNorm() > 0) {
    frame_derivatives(-n, vars, g.frame[j], g.dframe[j]);
  } else {
    g.dframe[j].clear();
  }
  td.emplace_back(j, j, 1.0);
  for (int l = 0; l < n_m; ++l) {
    if (Nm[l].value() != 0.0) tm.emplace_back(j, surfaces.master_local(me.nodes[l]), Nm[l].value());
    vars.add_stiffness(Nm[l], me.nodes[l], -1.0, z_j, g.K_c);  // master force -N_l z_j
  }
  return true;
}

static void add_edge_couplings(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                               std::span<const Vec3> z, std::span<const char> linearize,
                               std::span<const Vec3> reference_axes,
                               const FeatureCouplingOptions& options,
                               const mortar::NodalNormals& master_normals, RidgeNormals& ridges,
                               std::span<const char> parallel, const Candidates& candidates,
                               std::span<const Crossing> crossing, ContactGeometry& g,
                               std::vector<Triplet>& td, std::vector<Triplet>& tm) {
  const Index ns = surfaces.n_slave();
  const auto at = [&](Index global) {
    return Vec3(Eigen::Map<const Vec3>(&coordinates[3 * global]));
  };
  LineMatrix A;
  const fem::QuadratureRule& rule = fem::gauss_legendre(options.line_points);
  for (std::size_t s = 0; s < surfaces.segments.size(); ++s) {
    if (!parallel[s]) continue;
    const LineSegment& seg = surfaces.segments[s];
    const int n_e = seg.n_nodes;
    std::array<Vec3, 3> xs;
    for (int k = 0; k < n_e; ++k) xs[k] = at(surfaces.slave_nodes[seg.nodes[k]]);
    const Vec3 ts = xs[1] - xs[0];
    for (Index e : candidates.of(static_cast<Index>(s))) {
      const LineSegment& me = surfaces.master_segments[e];
      const int n_m = me.n_nodes;
      std::array<Vec3, 3> xm;
      for (int l = 0; l < n_m; ++l) xm[l] = at(me.nodes[l]);
      const Vec3 tmv = xm[1] - xm[0];
      if (sine_between(ts, tmv) >= parallel_sine) continue;  // crossing: below
      // Nearly parallel: line integration along the master edge, with the ridge's normals.
      if (!segment_coefficients(surfaces, seg, A)) continue;
      const mortar::NodalNormals& ridge_normals = ridges.of(e, static_cast<Index>(s));
      Variables vars;
      vars.normals = &ridge_normals;
      for (int k = 0; k < n_e; ++k) vars.nodes[k] = surfaces.slave_nodes[seg.nodes[k]];
      for (int l = 0; l < n_m; ++l) vars.nodes[n_e + l] = vars.normal_nodes[l] = me.nodes[l];
      vars.n_nodes = n_e + n_m;
      vars.n_normals = n_m;
      const int n_d = vars.n_variables();
      std::array<V3<AD>, 3> xs_ad, xm_ad;
      for (int k = 0; k < n_e; ++k) xs_ad[k] = seeded_point<AD>(xs[k], 3 * k, n_d);
      for (int l = 0; l < n_m; ++l) xm_ad[l] = seeded_point<AD>(xm[l], 3 * (n_e + l), n_d);
      const std::array<V3<AD>, 3> nm_ad =
          seed_segment_normals(me, ridge_normals, 3 * (n_e + n_m), n_d);
      // The part of the segment whose master-edge parameter lies in [-1, 1]: theta is affine in
      // eta for straight edges (endpoints by projection; curved edges: the chord's map).
      AD th0, th1;
      if (!edge_closest(n_m, xm_ad, xs_ad[0], 0.0, th0) ||
          !edge_closest(n_m, xm_ad, xs_ad[1], 0.0, th1))
        continue;
      const AD slope = (th1 - th0) * 0.5;  // d theta / d eta
      if (std::abs(slope.value()) < 1e-14) continue;
      AD lo = (-1.0 - th0) / slope - 1.0, hi = (1.0 - th0) / slope - 1.0;
      if (lo.value() > hi.value()) std::swap(lo, hi);
      if (lo.value() < -1.0) lo = mortar::constant_like(-1.0, xs_ad[0][0]);
      if (hi.value() > 1.0) hi = mortar::constant_like(1.0, xs_ad[0][0]);
      if (!(hi.value() - lo.value() > 2.0 * options.sliver_fraction)) continue;
      Eigen::Matrix<AD, 3, 3> Q = Eigen::Matrix<AD, 3, 3>::Constant(AD(0.0));
      Eigen::Matrix<AD, 3, 3> R = Eigen::Matrix<AD, 3, 3>::Constant(AD(0.0));
      Eigen::Matrix<AD, 3, 1> S = Eigen::Matrix<AD, 3, 1>::Constant(AD(0.0));
      const AD half = (hi - lo) * 0.5, mid = (hi + lo) * 0.5;
      double guess = 0.0;
      bool ok = true;
      for (int q = 0; q < rule.n_points() && ok; ++q) {
        const AD eta = mid + half * rule.points[q];
        V3<AD> p, t, tt;
        segment_point(n_e, xs_ad, eta, p, t, tt);
        using std::sqrt;
        const AD w = half * rule.weights[q] * sqrt(t.dot(t));
        AD theta;
        if (!edge_closest(n_m, xm_ad, p, guess, theta)) {
          ok = false;
          break;
        }
        guess = theta.value();
        AD Nm[3], N[3], dN[3];
        V3<AD> x_m, n;
        segment_frame(n_m, xm_ad, nm_ad, theta, Nm, x_m, n);
        line_shape(n_e, eta, N, dN);
        const AD gap = n.dot(p - x_m);
        for (int j = 0; j < n_e; ++j) {
          for (int k = 0; k < n_e; ++k) Q(j, k) += w * N[j] * N[k];
          for (int l = 0; l < n_m; ++l) R(j, l) += w * N[j] * Nm[l];
          S(j) += w * N[j] * gap;
        }
      }
      if (!ok) continue;
      for (int j = 0; j < n_e; ++j) {
        const Index jl = seg.nodes[j];
        if (surfaces.node_class[jl] == 3) continue;
        AD gap(0.0);
        for (int i = 0; i < n_e; ++i) gap += A(j, i) * S(i);
        g.gap[jl] += gap.value();
        if (linearize[jl]) vars.add(gap, 1.0, g.dgap[jl]);
        for (int k = 0; k < n_e; ++k) {
          AD d(0.0);
          for (int i = 0; i < n_e; ++i) d += A(j, i) * Q(i, k);
          if (d.value() != 0.0) td.emplace_back(jl, seg.nodes[k], d.value());
          vars.add_stiffness(d, vars.nodes[k], 1.0, z[jl], g.K_c);
        }
        for (int l = 0; l < n_m; ++l) {
          AD mv(0.0);
          for (int i = 0; i < n_e; ++i) mv += A(j, i) * R(i, l);
          if (mv.value() != 0.0)
            tm.emplace_back(jl, surfaces.master_local(me.nodes[l]), mv.value());
          vars.add_stiffness(mv, me.nodes[l], -1.0, z[jl], g.K_c);
        }
      }
      // Nodal normals of the segment's line nodes: the master field at their edge projection.
      for (int k = 0; k < n_e; ++k) {
        const Index jl = seg.nodes[k];
        if (surfaces.node_class[jl] != 2) continue;
        AD theta;
        if (!edge_closest(n_m, xm_ad, xs_ad[k], 0.0, theta)) continue;
        if (std::abs(theta.value()) > 1.0 + 1e-8) continue;
        AD Nm[3];
        V3<AD> x_m, nm;
        segment_frame(n_m, xm_ad, nm_ad, theta, Nm, x_m, nm);
        const V3<AD> n = -nm;
        g.normal[jl] = mortar::vec_values(n);
        g.frame[jl] = tangent_frame(g.normal[jl], reference_axes[jl]);
        frame_derivatives(n, vars, g.frame[jl], g.dframe[jl]);
      }
    }
  }
  // Crossings. The common normal uses smoothed edge tangents (linear segments): at a node
  // inside a feature line the tangent is the chord of its two neighbours, interpolated along the
  // segment, so that the normal does not jump when the crossing moves across a node (it sat
  // exactly on one in the crossed-cubes example and the Newton iteration alternated between the
  // two segments' normals).
  std::unordered_map<Index, std::vector<Index>> slave_ends, master_ends;  // node -> other ends
  for (const LineSegment& seg : surfaces.segments)
    if (seg.n_nodes == 2) {
      const Index a = surfaces.slave_nodes[seg.nodes[0]], b = surfaces.slave_nodes[seg.nodes[1]];
      slave_ends[a].push_back(b);
      slave_ends[b].push_back(a);
    }
  for (const LineSegment& seg : surfaces.master_segments)
    if (seg.n_nodes == 2) {
      master_ends[seg.nodes[0]].push_back(seg.nodes[1]);
      master_ends[seg.nodes[1]].push_back(seg.nodes[0]);
    }
  // The neighbour beyond `node` on the line through (other, node), or `node` itself.
  const auto beyond = [](const std::unordered_map<Index, std::vector<Index>>& ends, Index node,
                         Index other) {
    const auto it = ends.find(node);
    if (it == ends.end() || it->second.size() != 2) return node;
    return it->second[0] == other ? it->second[1] : it->second[0];
  };
  // Quadratic segments: the segments (global nodes [end, end, mid]) ending at each node, for the
  // continuous tangent across their shared nodes (below).
  std::vector<std::array<Index, 3>> slave_quadratic, master_quadratic;
  std::unordered_map<Index, std::vector<int>> slave_at, master_at;  // end node -> segments
  for (const LineSegment& seg : surfaces.segments)
    if (seg.n_nodes == 3) {
      const std::array<Index, 3> g3{surfaces.slave_nodes[seg.nodes[0]],
                                    surfaces.slave_nodes[seg.nodes[1]],
                                    surfaces.slave_nodes[seg.nodes[2]]};
      for (int k = 0; k < 2; ++k)
        slave_at[g3[k]].push_back(static_cast<int>(slave_quadratic.size()));
      slave_quadratic.push_back(g3);
    }
  for (const LineSegment& seg : surfaces.master_segments)
    if (seg.n_nodes == 3) {
      for (int k = 0; k < 2; ++k)
        master_at[seg.nodes[k]].push_back(static_cast<int>(master_quadratic.size()));
      master_quadratic.push_back(seg.nodes);
    }
  // The segment continuing the line of `own` (global [end, end, mid]) through its end k: the
  // other segment ending there if exactly two do; nullptr if none.
  const auto continuation = [](const std::vector<std::array<Index, 3>>& segments,
                               const std::unordered_map<Index, std::vector<int>>& at_node,
                               const std::array<Index, 3>& own,
                               int k) -> const std::array<Index, 3>* {
    const auto it = at_node.find(own[k]);
    if (it == at_node.end() || it->second.size() != 2) return nullptr;
    for (int other_index : it->second) {
      const std::array<Index, 3>& other = segments[static_cast<std::size_t>(other_index)];
      if (other != own) return &other;
    }
    return nullptr;
  };
  for (Index j = 0; j < ns; ++j) {
    if (crossing[j].segment < 0) continue;
    const LineSegment& seg = surfaces.segments[crossing[j].segment];
    const LineSegment& me = surfaces.master_segments[crossing[j].edge];
    const int n_e = seg.n_nodes, n_m = me.n_nodes;
    const bool smooth = n_e == 2 && n_m == 2;
    const bool smooth_quadratic = n_e == 3 && n_m == 3;
    Variables vars;
    vars.normals = &master_normals;
    for (int k = 0; k < n_e; ++k) vars.nodes[k] = surfaces.slave_nodes[seg.nodes[k]];
    for (int l = 0; l < n_m; ++l) vars.nodes[n_e + l] = me.nodes[l];
    vars.n_nodes = n_e + n_m;
    if (smooth) {  // [a b | c d | before a, beyond b | before c, beyond d]
      vars.nodes[4] = beyond(slave_ends, vars.nodes[0], vars.nodes[1]);
      vars.nodes[5] = beyond(slave_ends, vars.nodes[1], vars.nodes[0]);
      vars.nodes[6] = beyond(master_ends, vars.nodes[2], vars.nodes[3]);
      vars.nodes[7] = beyond(master_ends, vars.nodes[3], vars.nodes[2]);
      vars.n_nodes = 8;
    }
    // Quadratic: [slave a b m | master c d m | per end (slave a, b, master c, d) the continuing
    // segment's other two nodes, or the end node itself twice].
    std::array<const std::array<Index, 3>*, 4> next{};
    if (smooth_quadratic) {
      const std::array<Index, 3> own_s{vars.nodes[0], vars.nodes[1], vars.nodes[2]};
      const std::array<Index, 3> own_m{vars.nodes[3], vars.nodes[4], vars.nodes[5]};
      for (int k = 0; k < 2; ++k) {
        next[k] = continuation(slave_quadratic, slave_at, own_s, k);
        next[2 + k] = continuation(master_quadratic, master_at, own_m, k);
      }
      for (int q = 0; q < 4; ++q) {
        const Index shared = q < 2 ? own_s[q] : own_m[q - 2];
        int slot = 0;
        for (int i = 0; i < 3; ++i) {
          if (next[q] && (*next[q])[i] == shared) continue;
          if (slot < 2) vars.nodes[6 + 2 * q + slot++] = next[q] ? (*next[q])[i] : shared;
        }
        while (slot < 2) vars.nodes[6 + 2 * q + slot++] = shared;
      }
      vars.n_nodes = 14;
    }
    const int n_d = vars.n_variables();
    std::array<V3<AD>, 3> xs_ad, xm_ad;
    for (int k = 0; k < n_e; ++k)
      xs_ad[k] = seeded_point<AD>(at(surfaces.slave_nodes[seg.nodes[k]]), 3 * k, n_d);
    for (int l = 0; l < n_m; ++l) xm_ad[l] = seeded_point<AD>(at(me.nodes[l]), 3 * (n_e + l), n_d);
    AD eta, theta;
    if (!crossing_points(n_e, xs_ad, n_m, xm_ad, eta, theta)) continue;
    V3<AD> ps, ts, tts, pm, tmv, ttm;
    segment_point(n_e, xs_ad, eta, ps, ts, tts);
    segment_point(n_m, xm_ad, theta, pm, tmv, ttm);
    using std::sqrt;
    if (smooth) {
      std::array<V3<AD>, 4> xo;
      for (int k = 0; k < 4; ++k) xo[k] = seeded_point<AD>(at(vars.nodes[4 + k]), 3 * (4 + k), n_d);
      const auto unit = [](const V3<AD>& v) { return V3<AD>(v / sqrt(v.dot(v))); };
      // Tangent at a: chord (before a -> b) if a is inside its line, else the segment itself.
      const V3<AD> ta = unit(vars.nodes[4] == vars.nodes[0] ? V3<AD>(xs_ad[1] - xs_ad[0])
                                                            : V3<AD>(xs_ad[1] - xo[0]));
      const V3<AD> tb = unit(vars.nodes[5] == vars.nodes[1] ? V3<AD>(xs_ad[1] - xs_ad[0])
                                                            : V3<AD>(xo[1] - xs_ad[0]));
      const V3<AD> tc = unit(vars.nodes[6] == vars.nodes[2] ? V3<AD>(xm_ad[1] - xm_ad[0])
                                                            : V3<AD>(xm_ad[1] - xo[2]));
      const V3<AD> tdm = unit(vars.nodes[7] == vars.nodes[3] ? V3<AD>(xm_ad[1] - xm_ad[0])
                                                             : V3<AD>(xo[3] - xm_ad[0]));
      ts = ta * ((1.0 - eta) * 0.5) + tb * ((1.0 + eta) * 0.5);
      tmv = tc * ((1.0 - theta) * 0.5) + tdm * ((1.0 + theta) * 0.5);
    }
    if (smooth_quadratic) {
      // A tangent continuous across the segments' shared nodes: the unit tangent plus, blended
      // linearly from each end, the difference between the end's averaged unit tangent (own and
      // the continuing segment's) and its own unit tangent there.
      const auto unit = [](const V3<AD>& v) { return V3<AD>(v / sqrt(v.dot(v))); };
      std::array<V3<AD>, 8> xo;
      for (int k = 0; k < 8; ++k) xo[k] = seeded_point<AD>(at(vars.nodes[6 + k]), 3 * (6 + k), n_d);
      const auto smoothed = [&](const std::array<V3<AD>, 3>& x, const std::array<Index, 3>& own,
                                int q0, const AD& param) {
        std::array<V3<AD>, 2> end_unit, end_mean;
        for (int k = 0; k < 2; ++k) {
          V3<AD> p, t, tt;
          segment_point(3, x, mortar::constant_like(k == 0 ? -1.0 : 1.0, x[0][0]), p, t, tt);
          end_unit[k] = unit(t);
          end_mean[k] = end_unit[k];
          const std::array<Index, 3>* nb = next[q0 + k];
          if (!nb) continue;
          // The continuing segment's nodes in its own order; its tangent at the shared end,
          // oriented along this segment (from end 0 to end 1).
          std::array<V3<AD>, 3> xg;
          int slot = 0;
          for (int i = 0; i < 3; ++i) xg[i] = (*nb)[i] == own[k] ? x[k] : xo[2 * (q0 + k) + slot++];
          const bool starts_here = (*nb)[0] == own[k];
          segment_point(3, xg, mortar::constant_like(starts_here ? -1.0 : 1.0, x[0][0]), p, t, tt);
          const double sign = (k == 1) == starts_here ? 1.0 : -1.0;
          end_mean[k] = unit(V3<AD>(end_unit[k] + unit(t) * sign));
        }
        V3<AD> p, t, tt;
        segment_point(3, x, param, p, t, tt);
        return V3<AD>(unit(t) + (end_mean[0] - end_unit[0]) * ((1.0 - param) * 0.5) +
                      (end_mean[1] - end_unit[1]) * ((1.0 + param) * 0.5));
      };
      ts = smoothed(xs_ad, {vars.nodes[0], vars.nodes[1], vars.nodes[2]}, 0, eta);
      tmv = smoothed(xm_ad, {vars.nodes[3], vars.nodes[4], vars.nodes[5]}, 2, theta);
    }
    V3<AD> nc = ts.cross(tmv);
    nc = nc / sqrt(nc.dot(nc));
    // Orientation: out of the master (its averaged normal field on the edge).
    double Nm_d[3], dNm_d[3];
    line_shape(n_m, theta.value(), Nm_d, dNm_d);
    Vec3 navg = Vec3::Zero();
    for (int l = 0; l < n_m; ++l)
      navg += Nm_d[l] * master_normals.normals[master_normals.find(me.nodes[l])];
    if (mortar::vec_values(nc).dot(navg) < 0.0) nc = -nc;
    const AD gap = nc.dot(ps - pm);
    AD N[3], dN[3], Nm[3], dNm[3];
    line_shape(n_e, eta, N, dN);
    line_shape(n_m, theta, Nm, dNm);
    g.gap[j] += gap.value();
    if (linearize[j]) vars.add(gap, 1.0, g.dgap[j]);
    const V3<AD> n = -nc;
    g.normal[j] = mortar::vec_values(n);
    g.frame[j] = tangent_frame(g.normal[j], reference_axes[j]);
    frame_derivatives(n, vars, g.frame[j], g.dframe[j]);
    for (int k = 0; k < n_e; ++k) {
      td.emplace_back(j, seg.nodes[k], N[k].value());
      vars.add_stiffness(N[k], vars.nodes[k], 1.0, z[j], g.K_c);
    }
    for (int l = 0; l < n_m; ++l) {
      tm.emplace_back(j, surfaces.master_local(me.nodes[l]), Nm[l].value());
      vars.add_stiffness(Nm[l], me.nodes[l], -1.0, z[j], g.K_c);
    }
  }
}

void add_feature_couplings(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                           std::span<const Vec3> z, std::span<const char> linearize,
                           std::span<const Vec3> reference_axes,
                           const FeatureCouplingOptions& options,
                           std::span<const std::pair<Index, Index>> across, ContactGeometry& g,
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
  RidgeNormals ridge_normals(surfaces, coordinates, master_normals);

  // Edge-to-edge pairs: slave segments against master ridges (candidates by boxes), and the
  // nearly parallel ones among them, which are integrated along the ridge. A vertex at the end
  // of such a segment is measured against that ridge (add_point_to_edge).
  const bool edges_present = !surfaces.segments.empty() && !surfaces.master_segments.empty();
  const Candidates edge_pairs =
      edges_present ? edge_candidates(surfaces, coordinates, options.search_radius)
                    : Candidates{std::vector<Index>(surfaces.segments.size() + 1, 0), {}};
  const std::vector<std::pair<Index, Index>> parallel_list =
      edges_present ? parallel_pairs(surfaces, coordinates, edge_pairs, options.search_radius)
                    : std::vector<std::pair<Index, Index>>{};
  std::vector<char> parallel(surfaces.segments.size(), 0);
  // Slave local vertex -> (master edge, slave segment) of the parallel pairs it ends.
  std::unordered_map<Index, std::vector<std::pair<Index, Index>>> ridges_of_vertex;
  for (const auto& [seg, edge] : parallel_list) {
    parallel[seg] = 1;
    const LineSegment& ls = surfaces.segments[seg];
    for (int k = 0; k < 2; ++k)
      if (surfaces.node_class[ls.nodes[k]] == 3)
        ridges_of_vertex[ls.nodes[k]].push_back({edge, seg});
  }

  for (std::size_t q = 0; q < feature_nodes.size(); ++q) {
    const Index j = feature_nodes[q];
    if (surfaces.node_class[j] == 3) {
      const auto ridges = ridges_of_vertex.find(j);
      if (ridges != ridges_of_vertex.end() &&
          add_point_to_edge(surfaces, coordinates, j, ridges->second, z[j], linearize[j] != 0,
                            reference_axes[j], ridge_normals, g, td, tm))
        continue;
    }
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
      vars.add_stiffness(Nm[l], mf.nodes[l], -1.0, z[j], g.K_c);
    }
  }

  // Line-to-segment.
  if (surfaces.segments.empty()) return;
  // Crossing edges first: a slave node at a crossing takes the crossing's constraint instead
  // of its line-to-segment rows (which measure the distance to the faces beside the ridge).
  std::vector<char> has_row(ns, 0);
  for (const Triplet& t : td) has_row[t.row()] = 1;
  const std::vector<Crossing> crossing =
      surfaces.master_segments.empty()
          ? std::vector<Crossing>(ns)
          : find_crossings(surfaces, coordinates, edge_pairs, has_row, options.search_radius);
  std::vector<mortar::FaceNodes> segment_queries;
  segment_queries.reserve(surfaces.segments.size());
  for (const LineSegment& s : surfaces.segments) {
    std::array<Index, 3> gid{};
    for (int k = 0; k < s.n_nodes; ++k) gid[k] = surfaces.slave_nodes[s.nodes[k]];
    segment_queries.push_back(box_face(std::span<const Index>(gid.data(), s.n_nodes)));
  }
  const Candidates segment_candidates =
      search(segment_queries, masters, coordinates, options.search_radius);
  // Across a ridge (across_ridge_pairs): a slave face beside a segment integrated along a master
  // ridge is not integrated against the master faces leaving the ridge on the other side, and
  // neither are its other feature segments (a rim leaving the edge at a vertex): such a segment
  // overlaps those faces only where the edge has passed the ridge, a sliver whose row repeats
  // the edge's constraint degenerately. Per segment, the master faces to leave out.
  std::vector<std::vector<Index>> left_out(surfaces.segments.size());
  if (!across.empty()) {
    for (std::size_t s = 0; s < surfaces.segments.size(); ++s) {
      if (parallel[s]) continue;
      const Index a = surfaces.slave_nodes[surfaces.segments[s].nodes[0]];
      const Index b = surfaces.slave_nodes[surfaces.segments[s].nodes[1]];
      for (const auto& [fs, fm] : across) {
        const mortar::FaceNodes& face = surfaces.slave_faces[fs];
        bool has_a = false, has_b = false;
        for (int i = 0; i < fem::n_vertices(face.type); ++i) {
          has_a = has_a || face.nodes[i] == a;
          has_b = has_b || face.nodes[i] == b;
        }
        if (has_a && has_b) left_out[s].push_back(fm);
      }
    }
  }
  LinePair<double> pair_d;
  LinePair<AD> pair_ad;
  // The line nodes' normals: -normalise(v_j), v_j = sum over the node's segments and the master
  // faces they cross of int N_j n_master ds (n_master the smooth master normal field at the
  // points' projections). A node's own closest master point is not unique where it lies in a
  // groove it presses into a deformable master (its two flanks are equally near): its normal
  // jumped between them from one Newton iterate to the next (docs/verification.md, "Edge on an
  // elastic plate"); the integral over the node's support is smooth there, and on a flat master
  // it is the master's normal, as before.
  std::vector<Vec3> line_normal(ns, Vec3::Zero());
  std::vector<std::array<SparseRow, 3>> line_normal_rows(ns);
  std::vector<char> line_normal_linearised(ns, 0);
  const auto takes_line_normal = [&](Index jl) {
    return surfaces.node_class[jl] == 2 && crossing[jl].segment < 0;
  };
  for (std::size_t s = 0; s < surfaces.segments.size(); ++s) {
    if (parallel[s]) continue;  // integrated along the master edge (add_edge_couplings)
    const LineSegment& seg = surfaces.segments[s];
    const int n_e = seg.n_nodes;
    LineMatrix A;
    if (!segment_coefficients(surfaces, seg, A)) continue;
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
      if (std::find(left_out[s].begin(), left_out[s].end(), m) != left_out[s].end()) continue;
      const mortar::FaceNodes& mf = masters[m];
      const mortar::Face<double> face_d = mortar::gather_face(mf, coordinates);
      // Opposing faces only, and not with the whole segment deep behind the face.
      double c0[2];
      centroid(mf.type, c0);
      const Vec3 nm0 = mortar::face_unit_normal(face_d, c0);
      if (!(nm0.dot(bisector.normalized()) < -0.1)) continue;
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
      const auto accumulate_values = [&](const auto& Q, const auto& R, const auto& S,
                                         const auto& Nn) {
        for (int j = 0; j < n_e; ++j) {
          const Index jl = seg.nodes[j];
          if (surfaces.node_class[jl] == 3 || crossing[jl].segment >= 0) continue;
          if (takes_line_normal(jl))
            for (int c = 0; c < 3; ++c) line_normal[jl][c] += value_of(Nn(j, c));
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
        accumulate_values(pair_d.Q, pair_d.R, pair_d.S, pair_d.Nn);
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
      accumulate_values(pair_ad.Q, pair_ad.R, pair_ad.S, pair_ad.Nn);
      for (int j = 0; j < n_e; ++j) {
        const Index jl = seg.nodes[j];
        if (surfaces.node_class[jl] == 3 || crossing[jl].segment >= 0) continue;
        if (takes_line_normal(jl)) {
          line_normal_linearised[jl] = 1;
          for (int c = 0; c < 3; ++c) vars.add(pair_ad.Nn(j, c), 1.0, line_normal_rows[jl][c]);
        }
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
          vars.add_stiffness(d, vars.nodes[k], 1.0, z[jl], g.K_c);
        }
        for (int l = 0; l < n_m; ++l) {
          AD mv(0.0);
          for (int i = 0; i < n_e; ++i) mv += A(j, i) * pair_ad.R(i, l);
          vars.add_stiffness(mv, mf.nodes[l], -1.0, z[jl], g.K_c);
        }
      }
    }
  }
  for (Index j = 0; j < ns; ++j) {
    const double length = line_normal[j].norm();
    if (!takes_line_normal(j) || !(length > 0.0)) continue;  // else: its closest point's
    const Vec3 n = -line_normal[j] / length;
    g.normal[j] = n;
    g.frame[j] = tangent_frame(n, reference_axes[j]);
    g.dframe[j].clear();
    if (!line_normal_linearised[j]) continue;
    // dn = -(I - n n^T) / |v| dv.
    const Mat3 P = -(Mat3::Identity() - n * n.transpose()) / length;
    frame_blocks(line_normal_rows[j], P, g.frame[j], g.dframe[j]);
  }
  if (!surfaces.master_segments.empty())
    add_edge_couplings(surfaces, coordinates, z, linearize, reference_axes, options, master_normals,
                       ridge_normals, parallel, edge_pairs, crossing, g, td, tm);
}

std::vector<std::pair<Index, Index>> across_ridge_pairs(const ContactSurfaces& surfaces,
                                                        std::span<const double> coordinates,
                                                        double radius) {
  std::vector<std::pair<Index, Index>> out;
  if (surfaces.segments.empty() || surfaces.master_segments.empty()) return out;
  const Candidates candidates = edge_candidates(surfaces, coordinates, radius);
  const std::vector<std::pair<Index, Index>> pairs =
      parallel_pairs(surfaces, coordinates, candidates, radius);
  if (pairs.empty()) return out;
  for (const auto& [s, e] : pairs) {
    const LineSegment& seg = surfaces.segments[s];
    const LineSegment& me = surfaces.master_segments[e];
    const Index a = surfaces.slave_nodes[seg.nodes[0]], b = surfaces.slave_nodes[seg.nodes[1]];
    const Index c = me.nodes[0], d = me.nodes[1];
    for (Index fs : faces_with(surfaces.slave_faces, a, b)) {
      const Vec3 bs = extent_from_edge(surfaces.slave_faces[fs], a, b, coordinates);
      for (Index fm : faces_with(surfaces.master_faces, c, d))
        if (bs.dot(extent_from_edge(surfaces.master_faces[fm], c, d, coordinates)) < 0.0)
          out.push_back({fs, fm});
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace mortise::contact
