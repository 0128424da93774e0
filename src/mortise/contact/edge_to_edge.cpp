// GCC 12 reports false "maybe-uninitialized" warnings inside Eigen for the AD scalar's
// fixed-capacity derivative vectors (it cannot bound their runtime size).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "mortise/contact/edge_to_edge.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>

#include "mortise/base/error.h"

namespace mortise::contact {
namespace feature {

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

/// Candidate (slave segment, master edge) pairs by boxes (CSR over slave segments).
Candidates edge_candidates(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                           double radius) {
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
std::vector<Crossing> find_crossings(const ContactSurfaces& surfaces,
                                     std::span<const double> coordinates,
                                     const Candidates& candidates, std::span<const char> has_row,
                                     double radius) {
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
std::vector<std::pair<Index, Index>> parallel_pairs(const ContactSurfaces& surfaces,
                                                    std::span<const double> coordinates,
                                                    const Candidates& candidates, double radius) {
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

const mortar::NodalNormals& RidgeNormals::of(Index segment, Index slave_segment) {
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

Index RidgeNormals::opposed_face(Index segment, Index slave_segment) const {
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

/// Point-to-edge, for a vertex node at the end of a slave segment that is integrated along a
/// master ridge (parallel_pairs): if its closest point on one of those ridges (`edges`) lies on
/// it, the vertex is measured against the ridge as the segment's line rows are,
///   D_jj = 1,  M_jl = N_l(theta),  g_j = n(theta) . (x_j - x_m(theta)),
/// with n the master's averaged normal field on the edge (the ridge's bisector) and the node's
/// normal -n. Measured against the faces beside the ridge instead (point-to-segment), a vertex
/// that has passed the ridge by delta had a gap of about delta / 2 along a tilted normal, and
/// none at all while it was over a convex ridge outside both faces. Returns false (the vertex
/// keeps its point-to-segment row) when no ridge holds it.
bool add_point_to_edge(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                       Index j, std::span<const std::pair<Index, Index>> edges, const Vec3& z_j,
                       bool linearize_j, const Vec3& reference_axis, RidgeNormals& ridges,
                       ContactGeometry& g, std::vector<Triplet>& td, std::vector<Triplet>& tm) {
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

void add_edge_couplings(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                        std::span<const Vec3> z, std::span<const char> linearize,
                        std::span<const Vec3> reference_axes, const FeatureCouplingOptions& options,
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

}  // namespace feature

using namespace feature;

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
