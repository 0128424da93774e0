// GCC 12 reports false "maybe-uninitialized" warnings inside Eigen for the AD scalar's
// fixed-capacity derivative vectors (it cannot bound their runtime size).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "mortise/mortar/segment_integration.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mortise/base/error.h"
#include "mortise/fem/quadrature.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mortar/clipping.h"
#include "mortise/mortar/integration_cells.h"

namespace mortise::mortar {

namespace {

// Sub-face vertex lists (local parent nodes; 9 = the parent centre for quad8).
constexpr int tri6_subs[4][3] = {{0, 3, 5}, {3, 1, 4}, {5, 4, 2}, {3, 4, 5}};
constexpr int quad_subs[4][4] = {{0, 4, 8, 7}, {4, 1, 5, 8}, {8, 5, 2, 6}, {7, 8, 6, 3}};

int n_sub_faces(fem::CellType t) {
  return fem::order(t) == 1 ? 1 : 4;
}

/// The slave side of one sub-face pair: plane, polygon, area, parameter guess.
template <typename T>
struct SlaveCell {
  AuxiliaryPlane<T> plane;
  Polygon2<T> polygon;
  double area = 0.0;
  double min_edge = 0.0;
  bool valid = false;
};

template <typename T>
SlaveCell<T> make_slave_cell(const SubFace<T>& s) {
  using std::sqrt;
  SlaveCell<T> c;
  Vec3T<T> centre = s.x[0];
  for (int i = 1; i < s.n_vertices; ++i) centre += s.x[i];
  centre *= T(1.0 / s.n_vertices);
  const Vec3T<T> normal = s.n_vertices == 3 ? Vec3T<T>((s.x[1] - s.x[0]).cross(s.x[2] - s.x[0]))
                                            : Vec3T<T>((s.x[2] - s.x[0]).cross(s.x[3] - s.x[1]));
  const Vec3 nv(value_of(normal[0]), value_of(normal[1]), value_of(normal[2]));
  if (!(nv.norm() > 0.0)) return c;
  c.plane = make_plane(centre, normal, Vec3T<T>(s.x[1] - s.x[0]));
  for (int i = 0; i < s.n_vertices; ++i) {
    T uv[2];
    plane_coordinates(c.plane, s.x[i], uv);
    c.polygon.push(uv[0], uv[1]);
  }
  c.area = signed_area_value(c.polygon);
  c.min_edge = min_edge_length(c.polygon);
  c.valid = c.area > 0.0;
  return c;
}

/// Calls cell(plane, clipped polygon, slave sub, master sub) for every sub-face pair with an
/// overlap; returns a status for the skipped / degenerate cases.
template <typename T, typename Callback>
SegmentStatus for_each_cell(const Face<T>& slave, const Face<T>& master,
                            const SegmentOptions& options, Callback&& cell) {
  std::array<SubFace<T>, 4> slave_subs;
  std::array<SubFace<T>, 4> master_subs;
  const int n_s = split_face(slave, slave_subs);
  const int n_m = split_face(master, master_subs);
  SegmentStatus status = SegmentStatus::no_overlap;
  for (int i = 0; i < n_s; ++i) {
    const SlaveCell<T> sc = make_slave_cell(slave_subs[i]);
    if (!sc.valid) {
      status = SegmentStatus::degenerate;
      continue;
    }
    double s_lo[2] = {INFINITY, INFINITY};
    double s_hi[2] = {-INFINITY, -INFINITY};
    for (int k = 0; k < sc.polygon.n; ++k) {
      s_lo[0] = std::min(s_lo[0], value_of(sc.polygon.u[k]));
      s_hi[0] = std::max(s_hi[0], value_of(sc.polygon.u[k]));
      s_lo[1] = std::min(s_lo[1], value_of(sc.polygon.v[k]));
      s_hi[1] = std::max(s_hi[1], value_of(sc.polygon.v[k]));
    }
    for (int j = 0; j < n_m; ++j) {
      const SubFace<T>& ms = master_subs[j];
      Polygon2<T> mp;
      double m_lo[2] = {INFINITY, INFINITY};
      double m_hi[2] = {-INFINITY, -INFINITY};
      for (int k = 0; k < ms.n_vertices; ++k) {
        T uv[2];
        plane_coordinates(sc.plane, ms.x[k], uv);
        mp.push(uv[0], uv[1]);
        for (int c = 0; c < 2; ++c) {
          m_lo[c] = std::min(m_lo[c], value_of(uv[c]));
          m_hi[c] = std::max(m_hi[c], value_of(uv[c]));
        }
      }
      const double tolerance = options.merge_tolerance * sc.min_edge;
      if (m_lo[0] > s_hi[0] + tolerance || m_hi[0] < s_lo[0] - tolerance ||
          m_lo[1] > s_hi[1] + tolerance || m_hi[1] < s_lo[1] - tolerance)
        continue;
      make_counter_clockwise(mp);
      if (!(std::abs(signed_area_value(mp)) > options.area_tolerance * sc.area)) {
        status = SegmentStatus::degenerate;
        continue;
      }
      const double tol = options.merge_tolerance * std::min(sc.min_edge, min_edge_length(mp));
      Polygon2<T> clipped;
      const ClipStatus cs = clip_polygons(sc.polygon, mp, tol, clipped);
      if (cs == ClipStatus::overflow) {
        status = SegmentStatus::degenerate;
        continue;
      }
      if (cs != ClipStatus::ok) continue;
      if (!(signed_area_value(clipped) > options.area_tolerance * sc.area)) continue;
      const SegmentStatus cell_status = cell(sc.plane, clipped, slave_subs[i], ms);
      if (cell_status != SegmentStatus::ok) return cell_status;
      if (status == SegmentStatus::no_overlap) status = SegmentStatus::ok;
    }
  }
  return status;
}

template <typename T>
void sub_face_centre_parameters(const SubFace<T>& s, double* xi) {
  xi[0] = xi[1] = 0.0;
  for (int k = 0; k < s.n_vertices; ++k) {
    xi[0] += s.xi_parent[k][0];
    xi[1] += s.xi_parent[k][1];
  }
  xi[0] /= s.n_vertices;
  xi[1] /= s.n_vertices;
}

}  // namespace

template <typename T>
int split_face(const Face<T>& face, std::array<SubFace<T>, 4>& out) {
  const fem::CellType t = face.type;
  const std::span<const double> ref = fem::reference_nodes(t);
  if (fem::order(t) == 1) {
    SubFace<T>& s = out[0];
    s.n_vertices = face.n_nodes();
    for (int k = 0; k < s.n_vertices; ++k) {
      s.x[k] = face.x[k];
      s.xi_parent[k] = {ref[2 * k], ref[2 * k + 1]};
    }
    return 1;
  }
  if (t == fem::CellType::tri6) {
    for (int i = 0; i < 4; ++i) {
      out[i].n_vertices = 3;
      for (int k = 0; k < 3; ++k) {
        const int node = tri6_subs[i][k];
        out[i].x[k] = face.x[node];
        out[i].xi_parent[k] = {ref[2 * node], ref[2 * node + 1]};
      }
    }
    return 4;
  }
  // quad8 / quad9: the centre is node 8 or the parent map at xi = 0.
  Vec3T<T> centre;
  if (t == fem::CellType::quad9) {
    centre = face.x[8];
  } else {
    const T zero[2] = {T(0.0), T(0.0)};
    centre = face_point(face, zero);
  }
  for (int i = 0; i < 4; ++i) {
    out[i].n_vertices = 4;
    for (int k = 0; k < 4; ++k) {
      const int node = quad_subs[i][k];
      out[i].x[k] = node == 8 ? centre : face.x[node];
      out[i].xi_parent[k] = node == 8 ? std::array<double, 2>{0.0, 0.0}
                                      : std::array<double, 2>{ref[2 * node], ref[2 * node + 1]};
    }
  }
  return 4;
}

int max_points(const SegmentOptions& options, fem::CellType slave, fem::CellType master) {
  const int n_q = fem::quadrature(fem::Shape::triangle, options.degree).n_points();
  // A clip polygon has at most n_s + n_m <= 8 vertices, hence at most 8 fan triangles.
  const int n_v = fem::n_vertices(slave) + fem::n_vertices(master);
  return n_sub_faces(slave) * n_sub_faces(master) * n_v * n_q;
}

int max_points(const SegmentOptions& options) {
  return max_points(options, fem::CellType::quad9, fem::CellType::quad9);
}

template <typename T>
int integrate_pair(const Face<T>& slave, const Face<T>& master, const SegmentOptions& options,
                   std::span<MortarPoint<T>> out, SegmentStatus* status) {
  MORTISE_ASSERT(is_mortar_face_type(slave.type) && is_mortar_face_type(master.type),
                 "integrate_pair: unsupported face types");
  const fem::QuadratureRule& rule = fem::quadrature(fem::Shape::triangle, options.degree);
  const int n_q = rule.n_points();
  int n_points = 0;
  bool projection_failed = false;
  std::array<CellTriangle<T>, max_polygon_vertices> triangles;
  auto cell = [&](const AuxiliaryPlane<T>& plane, const Polygon2<T>& polygon,
                  const SubFace<T>& slave_sub, const SubFace<T>& master_sub) {
    const int n_t = triangulate(polygon, std::span<CellTriangle<T>>(triangles));
    double guess_s[2];
    double guess_m[2];
    sub_face_centre_parameters(slave_sub, guess_s);
    sub_face_centre_parameters(master_sub, guess_m);
    for (int t = 0; t < n_t; ++t) {
      if (n_points + n_q > static_cast<int>(out.size())) return SegmentStatus::buffer_too_small;
      for (int q = 0; q < n_q; ++q) {
        MortarPoint<T>& mp = out[n_points];
        T uv[2];
        triangle_gauss_point(triangles[t], rule, q, uv, mp.weight);
        const Vec3T<T> p = plane_point(plane, uv);
        T alpha(0.0);
        mp.xi_slave[0] = T(guess_s[0]);
        mp.xi_slave[1] = T(guess_s[1]);
        if (project_along(slave, p, plane.normal, mp.xi_slave, alpha, options.projection) !=
            ProjectionStatus::converged) {
          projection_failed = true;
          continue;
        }
        mp.xi_master[0] = T(guess_m[0]);
        mp.xi_master[1] = T(guess_m[1]);
        if (project_along(master, p, plane.normal, mp.xi_master, alpha, options.projection) !=
            ProjectionStatus::converged) {
          projection_failed = true;
          continue;
        }
        for (int c = 0; c < 2; ++c) {
          guess_s[c] = value_of(mp.xi_slave[c]);
          guess_m[c] = value_of(mp.xi_master[c]);
        }
        // Plane area -> slave surface area: dA = d(uv) / |n_slave . n0| (1 on flat faces).
        if (fem::order(slave.type) == 2 || slave.type == fem::CellType::quad4) {
          using std::abs;
          const T cosine = face_unit_normal(slave, mp.xi_slave).dot(plane.normal);
          if (!(abs(value_of(cosine)) > 1e-3)) {
            projection_failed = true;
            continue;
          }
          mp.weight = mp.weight / abs(cosine);
        }
        ++n_points;
      }
    }
    return SegmentStatus::ok;
  };
  SegmentStatus s = for_each_cell(slave, master, options, cell);
  if (s == SegmentStatus::ok && projection_failed) s = SegmentStatus::projection_failed;
  if (s == SegmentStatus::ok && n_points == 0) s = SegmentStatus::no_overlap;
  if (status != nullptr) *status = s;
  return n_points;
}

namespace {

using Der24 = Eigen::Matrix<double, linear_pair_derivatives, 1>;

bool equal(const AD24& a, const AD24& b) {
  return a.value() == b.value() && a.derivatives() == b.derivatives();
}

/// plane_point written out: x = centre + u t1 + v t2 with its derivatives.
void plane_point_linear(const AuxiliaryPlane<AD24>& plane, const AD24& u, const AD24& v,
                        Vec3T<AD24>& x) {
  for (int c = 0; c < 3; ++c) {
    const AD24& o = plane.centre[c];
    const AD24& a = plane.t1[c];
    const AD24& b = plane.t2[c];
    x[c].value() = o.value() + a.value() * u.value() + b.value() * v.value();
    x[c].derivatives() = o.derivatives() + u.value() * a.derivatives() +
                         a.value() * u.derivatives() + v.value() * b.derivatives() +
                         b.value() * v.derivatives();
  }
}

/// Projection of the point p (derivatives dp) along d (derivatives dd) onto the linear face f
/// whose coordinates are variables offset + 3 i + c: the values by project_along's Newton
/// iteration plus one correction step, the derivatives by the implicit function theorem: with
/// r = x(xi) - p - alpha d = 0 and J = [a1 a2 -d],
///   [dxi; dalpha] = J^-1 (dp + alpha dd) - J^-1 sum_i N_i(xi) dX_i.
/// `xi` holds the guess (double values) on entry. `known` (or null): the parameters of a
/// converged projection of this point (the value pass's); when one Newton step from them moves
/// them by less than 1e-12 they are used (that step gives alpha exactly, r being linear in it)
/// and the iteration is skipped; otherwise the Newton iteration starts from `xi`.
/// A face whose map is affine (tri3; quad4 whose warp (x0 - x1 + x2 - x3) / 4 is at the
/// round-off level of its tangents: a parallelogram) projected along a fixed direction d:
/// x(xi) - alpha d = origin + [a1 a2 -d] [xi; alpha], so [xi; alpha] = J^-1 (p - origin).
struct AffineProjection {
  bool valid = false;
  Vec3 origin;
  Mat3 Jinv;
};

AffineProjection affine_projection(const Face<double>& f, const Vec3& d) {
  AffineProjection out;
  Vec3 a1, a2;
  if (f.type == fem::CellType::tri3) {
    out.origin = f.x[0];
    a1 = f.x[1] - f.x[0];
    a2 = f.x[2] - f.x[0];
  } else if (f.type == fem::CellType::quad4) {
    const Vec3 warp = 0.25 * (f.x[0] - f.x[1] + f.x[2] - f.x[3]);
    a1 = 0.25 * ((f.x[1] - f.x[0]) + (f.x[2] - f.x[3]));
    a2 = 0.25 * ((f.x[3] - f.x[0]) + (f.x[2] - f.x[1]));
    if (!(warp.norm() <= 8.0 * std::numeric_limits<double>::epsilon() * (a1.norm() + a2.norm())))
      return out;
    out.origin = 0.25 * (f.x[0] + f.x[1] + f.x[2] + f.x[3]);
  } else {
    return out;
  }
  Mat3 J;
  J.col(0) = a1;
  J.col(1) = a2;
  J.col(2) = -d;
  if (!(std::abs(J.determinant()) > 1e-300)) return out;
  out.Jinv = J.inverse();
  out.valid = true;
  return out;
}

bool project_linear(const Face<double>& f, int offset, const Vec3& p, const Der24* dp,
                    const Vec3& d, const Der24* dd, const ProjectionOptions& options,
                    const double* known, AD24* xi, const AffineProjection& affine) {
  double s[2];
  double a = 0.0;
  Vec3 x, a1, a2;
  Mat3 J;
  Mat3 Jinv;
  const auto jacobian_inverse = [&]() {
    face_point_tangents(f, s, x, a1, a2);
    J.col(0) = a1;
    J.col(1) = a2;
    J.col(2) = -d;
    Jinv = J.inverse();
  };
  bool from_known = false;
  if (affine.valid) {
    // Closed form (the Newton iteration's limit to round-off).
    const Vec3 sa = affine.Jinv * Vec3(p - affine.origin);
    if (!(std::abs(sa[0]) < options.max_parameter && std::abs(sa[1]) < options.max_parameter))
      return false;
    s[0] = sa[0];
    s[1] = sa[1];
    a = sa[2];
    Jinv = affine.Jinv;
    from_known = true;
  } else if (known != nullptr) {
    s[0] = known[0];
    s[1] = known[1];
    jacobian_inverse();
    const Vec3 delta = Jinv * Vec3(x - p);
    if (std::abs(delta[0]) + std::abs(delta[1]) < 1e-12) {
      s[0] -= delta[0];
      s[1] -= delta[1];
      a = -delta[2];
      from_known = true;
    }
  }
  if (!from_known) {
    s[0] = xi[0].value();
    s[1] = xi[1].value();
    a = 0.0;
    if (project_along(f, p, d, s, a, options) != ProjectionStatus::converged) return false;
    jacobian_inverse();
    // One more Newton step in double (value change ~ round-off).
    const Vec3 delta = Jinv * Vec3(x - a * d - p);
    s[0] -= delta[0];
    s[1] -= delta[1];
  }
  double N[4];
  fem::shape_values(f.type, s, N);
  const Der24 h0 = dp[0] + a * dd[0];
  const Der24 h1 = dp[1] + a * dd[1];
  const Der24 h2 = dp[2] + a * dd[2];
  for (int m = 0; m < 2; ++m) {
    xi[m].value() = s[m];
    Der24& dx = xi[m].derivatives();
    dx = Jinv(m, 0) * h0 + Jinv(m, 1) * h1 + Jinv(m, 2) * h2;
    for (int i = 0; i < f.n_nodes(); ++i)
      for (int c = 0; c < 3; ++c) dx[offset + 3 * i + c] -= Jinv(m, c) * N[i];
  }
  return true;
}

}  // namespace

int integrate_pair_linear(const Face<AD24>& slave, const Face<AD24>& master,
                          const SegmentOptions& options, std::span<MortarPoint<AD24>> out,
                          SegmentStatus* status, std::span<const MortarPoint<double>> known) {
  MORTISE_ASSERT(fem::order(slave.type) == 1 && fem::order(master.type) == 1 &&
                     is_mortar_face_type(slave.type) && is_mortar_face_type(master.type),
                 "integrate_pair_linear: linear faces only");
  const fem::QuadratureRule& rule = fem::quadrature(fem::Shape::triangle, options.degree);
  const int n_q = rule.n_points();
  const Face<double> slave_v = face_values(slave);
  const Face<double> master_v = face_values(master);
  const int ns = slave.n_nodes();
  const bool quad_slave = slave.type == fem::CellType::quad4;
  int n_points = 0;
  bool projection_failed = false;
  std::array<CellTriangle<AD24>, max_polygon_vertices> triangles;
  auto cell = [&](const AuxiliaryPlane<AD24>& plane, const Polygon2<AD24>& polygon,
                  const SubFace<AD24>& slave_sub, const SubFace<AD24>& master_sub) {
    const int n_t = triangulate(polygon, std::span<CellTriangle<AD24>>(triangles));
    double guess_s[2];
    double guess_m[2];
    sub_face_centre_parameters(slave_sub, guess_s);
    sub_face_centre_parameters(master_sub, guess_m);
    const Vec3 n0 = vec_values(plane.normal);
    const AffineProjection slave_affine = affine_projection(slave_v, n0);
    const AffineProjection master_affine = affine_projection(master_v, n0);
    const Der24 dn0[3] = {plane.normal[0].derivatives(), plane.normal[1].derivatives(),
                          plane.normal[2].derivatives()};
    // The triangles' vertices in 3D (a Gauss point is their barycentric combination): the fan
    // shares the centre and each edge vertex with the previous triangle, so a vertex equal to
    // the previous triangle's is not mapped again.
    Vec3T<AD24> P[3], P_previous[3];
    for (int t = 0; t < n_t; ++t) {
      if (n_points + n_q > static_cast<int>(out.size())) return SegmentStatus::buffer_too_small;
      for (int k = 0; k < 3; ++k) P_previous[k] = P[k];
      for (int k = 0; k < 3; ++k) {
        const AD24& u = triangles[t].u[k];
        const AD24& v = triangles[t].v[k];
        const int same = t == 0 ? -1 : k == 0 ? 0 : k == 1 ? 2 : -1;
        if (same >= 0 && equal(u, triangles[t - 1].u[same]) && equal(v, triangles[t - 1].v[same])) {
          P[k] = P_previous[same];
          continue;
        }
        plane_point_linear(plane, u, v, P[k]);
      }
      const double area = triangles[t].area.value();
      const Der24& darea = triangles[t].area.derivatives();
      for (int q = 0; q < n_q; ++q) {
        MortarPoint<AD24>& mp = out[n_points];
        const double r = rule.points[2 * q];
        const double s = rule.points[2 * q + 1];
        const double l[3] = {1.0 - r - s, r, s};
        Vec3 p;
        Der24 dp[3];
        for (int c = 0; c < 3; ++c) {
          p[c] = l[0] * P[0][c].value() + l[1] * P[1][c].value() + l[2] * P[2][c].value();
          dp[c] = l[0] * P[0][c].derivatives() + l[1] * P[1][c].derivatives() +
                  l[2] * P[2][c].derivatives();
        }
        const double w_rule = 2.0 * rule.weights[q];
        mp.xi_slave[0].value() = guess_s[0];
        mp.xi_slave[1].value() = guess_s[1];
        const MortarPoint<double>* known_point =
            n_points < static_cast<int>(known.size()) ? &known[n_points] : nullptr;
        if (!project_linear(slave_v, 0, p, dp, n0, dn0, options.projection,
                            known_point != nullptr ? known_point->xi_slave : nullptr, mp.xi_slave,
                            slave_affine)) {
          projection_failed = true;
          continue;
        }
        mp.xi_master[0].value() = guess_m[0];
        mp.xi_master[1].value() = guess_m[1];
        if (!project_linear(master_v, 3 * ns, p, dp, n0, dn0, options.projection,
                            known_point != nullptr ? known_point->xi_master : nullptr, mp.xi_master,
                            master_affine)) {
          projection_failed = true;
          continue;
        }
        for (int c = 0; c < 2; ++c) {
          guess_s[c] = mp.xi_slave[c].value();
          guess_m[c] = mp.xi_master[c].value();
        }
        if (!quad_slave) {
          mp.weight.value() = w_rule * area;
          mp.weight.derivatives() = w_rule * darea;
          ++n_points;
          continue;
        }
        // Plane area -> slave surface area: w / |cos|, cos = m . n0 with m = a1 x a2 / |a1 x a2|
        // the slave unit normal at xi_s. d cos = q . dn + m . dn0, q = (n0 - m (m . n0)) / |n|,
        // dn = da1 x a2 + a1 x da2; on quad4 a1 depends on xi_2 and a2 on xi_1, both through
        // w = (x0 - x1 + x2 - x3) / 4 (zero on parallelograms).
        const double xs[2] = {mp.xi_slave[0].value(), mp.xi_slave[1].value()};
        Vec3 x, a1, a2;
        face_point_tangents(slave_v, xs, x, a1, a2);
        const Vec3 nn = a1.cross(a2);
        const double length = nn.norm();
        const Vec3 m = nn / length;
        const double cosine = m.dot(n0);
        if (!(std::abs(cosine) > 1e-3)) {
          projection_failed = true;
          continue;
        }
        const Vec3 qv = (n0 - m * cosine) / length;
        const Vec3 c1 = a2.cross(qv);  // d cos / d a1
        const Vec3 c2 = qv.cross(a1);  // d cos / d a2
        const Vec3 warp = 0.25 * (slave_v.x[0] - slave_v.x[1] + slave_v.x[2] - slave_v.x[3]);
        Der24 dcos = m[0] * dn0[0] + m[1] * dn0[1] + m[2] * dn0[2] +
                     c1.dot(warp) * mp.xi_slave[1].derivatives() +
                     c2.dot(warp) * mp.xi_slave[0].derivatives();
        double dN[8];
        fem::shape_gradients(slave.type, xs, dN);
        for (int i = 0; i < 4; ++i)
          for (int c = 0; c < 3; ++c) dcos[3 * i + c] += c1[c] * dN[2 * i] + c2[c] * dN[2 * i + 1];
        const double w0 = w_rule * area;
        const double abs_cos = std::abs(cosine);
        const double sign = cosine > 0.0 ? 1.0 : -1.0;
        mp.weight.value() = w0 / abs_cos;
        mp.weight.derivatives() =
            (w_rule / abs_cos) * darea - (w0 * sign / (cosine * cosine)) * dcos;
        ++n_points;
      }
    }
    return SegmentStatus::ok;
  };
  SegmentStatus s = for_each_cell(slave, master, options, cell);
  if (s == SegmentStatus::ok && projection_failed) s = SegmentStatus::projection_failed;
  if (s == SegmentStatus::ok && n_points == 0) s = SegmentStatus::no_overlap;
  if (status != nullptr) *status = s;
  return n_points;
}

int count_cells(const Face<double>& slave, const Face<double>& master,
                const SegmentOptions& options, SegmentStatus* status) {
  int cells = 0;
  SegmentStatus s = for_each_cell(slave, master, options,
                                  [&](const AuxiliaryPlane<double>&, const Polygon2<double>&,
                                      const SubFace<double>&, const SubFace<double>&) {
                                    ++cells;
                                    return SegmentStatus::ok;
                                  });
  if (s == SegmentStatus::ok && cells == 0) s = SegmentStatus::no_overlap;
  if (status != nullptr) *status = s;
  return cells;
}

double overlap_area(const Face<double>& slave, const Face<double>& master,
                    const SegmentOptions& options) {
  double area = 0.0;
  for_each_cell(slave, master, options,
                [&](const AuxiliaryPlane<double>&, const Polygon2<double>& polygon,
                    const SubFace<double>&, const SubFace<double>&) {
                  area += signed_area(polygon);
                  return SegmentStatus::ok;
                });
  return area;
}

#define MORTISE_INSTANTIATE_SEGMENT(T)                                               \
  template int split_face(const Face<T>&, std::array<SubFace<T>, 4>&);               \
  template int integrate_pair(const Face<T>&, const Face<T>&, const SegmentOptions&, \
                              std::span<MortarPoint<T>>, SegmentStatus*);

MORTISE_INSTANTIATE_SEGMENT(double)
MORTISE_INSTANTIATE_SEGMENT(AD)
MORTISE_INSTANTIATE_SEGMENT(AD24)

}  // namespace mortise::mortar
