// GCC 12 reports false "maybe-uninitialized" warnings inside Eigen for the AD scalar's
// fixed-capacity derivative vectors (it cannot bound their runtime size).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "mortise/contact/feature_coupling.h"

#include "mortise/contact/edge_to_edge.h"
#include "mortise/contact/feature_support.h"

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

using namespace feature;

namespace {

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

}  // namespace mortise::contact
