#pragma once
// What the feature couplings (feature_coupling.cpp: point- and line-to-segment; edge_to_edge.cpp:
// edges against master ridges) share: 1D segment shape functions and dual coefficients, closest
// points in double or AD, seeded points and faces, the box search of nodes and segments, the
// interpolated master normal field, a coupling's AD variables chained to the global dofs, and the
// tangent-frame derivative blocks of a normal. Internal to contact/.
#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "mortise/contact/contact_geometry.h"
#include "mortise/fem/quadrature.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mortar/nodal_normals.h"
#include "mortise/mortar/projection.h"
#include "mortise/mortar/search.h"

namespace mortise::contact::feature {

using mortar::AD;
using mortar::value_of;
template <typename T>
using V3 = mortar::Vec3T<T>;

constexpr double inside_tolerance = 1e-8;
/// Edge pairs whose tangents' sine is below this (about 17.5 degrees) count as parallel
/// (line integration along the master edge), above it as crossing (a point).
constexpr double parallel_sine = 0.3;

inline double sine_between(const Vec3& a, const Vec3& b) {
  return a.cross(b).norm() / (a.norm() * b.norm());
}

/// Reference centroid of a face (parameter space).
inline void centroid(fem::CellType t, double* xi) {
  if (fem::shape(t) == fem::Shape::triangle) {
    xi[0] = xi[1] = 1.0 / 3.0;
  } else {
    xi[0] = xi[1] = 0.0;
  }
}

/// How far outside the reference domain xi lies (0 inside).
inline double outside_measure(fem::CellType t, const double* xi) {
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
inline const LineMatrix& line_dual(int n) {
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
inline bool segment_coefficients(const ContactSurfaces& surfaces, const LineSegment& seg,
                                 LineMatrix& A) {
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
inline mortar::FaceNodes box_face(std::span<const Index> nodes) {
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

inline Candidates search(std::span<const mortar::FaceNodes> queries,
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
inline std::array<V3<AD>, fem::max_face_nodes> seed_master_normals(
    const mortar::FaceNodes& mf, const mortar::NodalNormals& normals, int offset, int n_d) {
  std::array<V3<AD>, fem::max_face_nodes> out;
  for (int l = 0; l < mf.n_nodes(); ++l) {
    const Vec3& n = normals.normals[normals.find(mf.nodes[l])];
    for (int c = 0; c < 3; ++c) out[l][c] = mortar::ad_variable(n[c], n_d, offset + 3 * l + c);
  }
  return out;
}

inline std::array<Vec3, fem::max_face_nodes> master_normals_of(
    const mortar::FaceNodes& mf, const mortar::NodalNormals& normals) {
  std::array<Vec3, fem::max_face_nodes> out;
  for (int l = 0; l < mf.n_nodes(); ++l) out[l] = normals.normals[normals.find(mf.nodes[l])];
  return out;
}

/// Frame derivative blocks per global node from the derivative rows of a vector v (row r: dv_r
/// / d global dof), with dn = P dv (P: d n / d v; the identity where v is the unit normal).
inline void frame_blocks(const std::array<SparseRow, 3>& rows, const Mat3& P,
                         const TangentFrame& frame,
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
inline void frame_derivatives(const V3<AD>& n, const Variables& vars, const TangentFrame& frame,
                              std::vector<ContactGeometry::FrameDerivative>& out) {
  std::array<SparseRow, 3> rows;
  for (int r = 0; r < 3; ++r) vars.add(n[r], 1.0, rows[r]);
  frame_blocks(rows, Mat3::Identity(), frame, out);
}

}  // namespace mortise::contact::feature
