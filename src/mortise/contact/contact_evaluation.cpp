// GCC 12 reports false "maybe-uninitialized" warnings inside Eigen for the AD scalar's
// fixed-capacity derivative vectors (it cannot bound their runtime size).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "mortise/contact/contact_evaluation.h"

#include "mortise/contact/feature_coupling.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <omp.h>

#include "mortise/base/error.h"
#include "mortise/base/first_error.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mortar/multiplier_basis.h"
#include "mortise/mortar/nodal_normals.h"
#include "mortise/mortar/pair_integrals.h"

namespace mortise::contact {
namespace {

/// Face-local T^-T (n x n): identity except for transformed edges (closed form, see
/// mortar::EdgeTransformation): row of edge node e: 1/(1-2a) at e; column of its vertices v:
/// -a/(1-2a) at (e, v).
mortar::FaceMatrix<double> inverse_transpose_transformation(fem::CellType t,
                                                            mortar::MultiplierKind kind) {
  const int n = fem::n_nodes(t);
  mortar::FaceMatrix<double> g = mortar::FaceMatrix<double>::Identity(n, n);
  if (!mortar::uses_transformation(kind, t)) return g;
  const double a = mortar::transformation_alpha(t);
  const int n_v = fem::n_vertices(t);
  for (int e = 0; e < fem::n_edges(t); ++e) {
    const std::span<const int> en = fem::edge_nodes(t, e);
    const int mid = n_v + e;
    g(mid, mid) = 1.0 / (1.0 - 2.0 * a);
    g(mid, en[0]) = -a / (1.0 - 2.0 * a);
    g(mid, en[1]) = -a / (1.0 - 2.0 * a);
  }
  return g;
}

double face_area(const mortar::Face<double>& f) {
  std::vector<double> x;
  for (int i = 0; i < f.n_nodes(); ++i) x.insert(x.end(), f.x[i].data(), f.x[i].data() + 3);
  const fem::QuadratureRule& rule = mortar::face_rule(f.type);
  double area = 0;
  for (int q = 0; q < rule.n_points(); ++q)
    area += rule.weights[q] * mortar::face_jacobian<double>(f.type, x, rule.points.data() + 2 * q);
  return area;
}

using FaceLoopOutput = ContactWorkspace::ThreadOutput;

/// One thread's buffers of the face loop, reused from face to face.
struct FaceLoopScratch {
  std::vector<mortar::PairIntegrals<double>> values;
  std::vector<mortar::PairIntegrals<mortar::AD>> linearized;
  std::vector<int> master_counts;
  std::vector<mortar::MortarPoint<mortar::AD>> ad_points;
  std::vector<mortar::MortarPoint<mortar::AD24>> fixed_points;
  mortar::FaceMatrices fm;
  std::array<Vec3, fem::max_face_nodes> face_normals;
  std::array<mortar::Vec3T<mortar::AD>, fem::max_face_nodes> ad_normals;
  std::vector<mortar::PairPoints> kept;
  std::vector<Index> variable_dof;
  /// The face's distinct master nodes (global ids, first appearance order), per pair master
  /// node its slot among them, and K_c's master rows summed per slot.
  std::vector<Index> master_nodes;
  std::vector<int> master_slots;
  std::vector<double> master_rows;
  /// Linear faces: the seeded master faces and each pair's point count, and the contraction
  /// rows z_a and y_a = A'^T z_a (component-major).
  std::vector<mortar::Face<mortar::AD24>> master_fx;
  std::vector<int> point_counts;
  std::vector<double> z_rows, y_rows;
  /// The gap rows' normal part, merged per face: the nodes the face's nodal normals depend on
  /// (first appearance order), per (face node k, derivative block b) its slot, and per slot
  /// the three summed values of one row.
  std::vector<Index> normal_nodes;
  std::vector<int> block_slot;
  std::vector<int> block_offset;
  std::vector<double> slot_value;
  std::vector<char> slot_used;
};

/// A slave node's normal derivative blocks (global node id).
std::span<const mortar::NormalDerivative> normal_blocks(const mortar::NodalNormals& normals,
                                                        Index node) {
  const Index k = normals.find(node);
  return std::span<const mortar::NormalDerivative>(
      normals.derivatives.data() + normals.offsets[k],
      static_cast<std::size_t>(normals.offsets[k + 1] - normals.offsets[k]));
}

/// Phase 1: g's per-node values cleared, the slave nodal normals (with derivatives), the tangent
/// frames, and for the flagged nodes the frames' derivative blocks.
mortar::NodalNormals slave_normals(const ContactSurfaces& surfaces,
                                   std::span<const double> coordinates,
                                   std::span<const char> linearize,
                                   std::span<const Vec3> reference_axes, ContactGeometry& g) {
  const Index ns = surfaces.n_slave();
  g.D.assign(ns, 0.0);
  g.gap.assign(ns, 0.0);
  g.dgap.resize(ns);
  for (SparseRow& r : g.dgap) r.clear();
  g.dframe.resize(ns);
  for (auto& d : g.dframe) d.clear();
  g.linearized_faces = 0;

  mortar::NodalNormalOptions normal_options;
  normal_options.derivatives = true;
  for (Index j = 0; j < ns; ++j)
    if (surfaces.normal_mask[j]) {
      normal_options.masked_nodes.push_back(surfaces.slave_nodes[j]);
      normal_options.masks.push_back(surfaces.normal_mask[j]);
    }
  mortar::NodalNormals normals =
      mortar::nodal_normals(surfaces.slave_faces, coordinates, normal_options);
  g.normal.resize(ns);
  g.frame.resize(ns);
  for (Index j = 0; j < ns; ++j) {
    const Index k = normals.find(surfaces.slave_nodes[j]);
    g.normal[j] = normals.normals[k];
    g.frame[j] = tangent_frame(g.normal[j], reference_axes[j]);
  }
  g.averaged_normal = g.normal;
  for (Index j = 0; j < ns; ++j) {
    if (!linearize[j]) continue;
    for (const mortar::NormalDerivative& d : normal_blocks(normals, surfaces.slave_nodes[j]))
      g.dframe[j].push_back(
          {d.of, d.block, g.frame[j].dt1_dn * d.block, g.frame[j].dt2_dn * d.block});
  }
  return normals;
}

/// Phase 2: the slave faces that are linearised: those touching a flagged node or a node with
/// z != 0 (through the multiplier rows their basis functions belong to). None for
/// node_to_segment (no surface rows).
void mark_linearized_faces(const ContactSurfaces& surfaces, std::span<const Vec3> z,
                           std::span<const char> linearize, std::vector<char>& linearized_face) {
  const bool surface_part = surfaces.formulation != Formulation::node_to_segment;
  linearized_face.assign(surface_part ? surfaces.slave_faces.size() : 0, 0);
  for (std::size_t f = 0; f < linearized_face.size(); ++f) {
    const mortar::FaceNodes& sf = surfaces.slave_faces[f];
    const Index target = surfaces.face_target.empty() ? -1 : surfaces.face_target[f];
    for (int i = 0; i < sf.n_nodes() && !linearized_face[f]; ++i) {
      const Index r = target >= 0 ? target : surfaces.slave_local(sf.nodes[i]);
      linearized_face[f] = linearize[r] || z[r].squaredNorm() > 0;
    }
  }
}

/// Phase 3: integration points of every pair (values), grouped by slave face; for the
/// linearised faces only which pairs overlap (the face loop integrates them with derivatives
/// itself). Several processes: only this process's slave faces, and a failure is returned (to
/// be agreed on in the exchange) instead of thrown.
std::optional<std::string> integrate_points(const ContactSurfaces& surfaces,
                                            std::span<const double> coordinates,
                                            const ContactGeometryOptions& options,
                                            std::span<const char> linearized_face,
                                            mortar::InterfacePoints& points) {
  mortar::InterfacePointsOptions point_options = options.points;
  // Surface pairs only where the face-centre normals are within about 72.5 degrees of opposed
  // (n_s . n_m < -0.3). With 84 degrees (-0.1), the quad8 faces beside crossed hex20 edges at 45
  // degrees were integrated against master faces they meet at 82 degrees: half-covered corner
  // nodes got weighted gap / D = -0.042 and the set-up reported an initial penetration although
  // the bodies were 0.083 apart (docs/contact.md).
  point_options.opposing_only = true;
  point_options.opposing_limit = 0.3;
  try {
    mortar::integrate_interface(surfaces.slave_faces, surfaces.master_faces, coordinates,
                                point_options, points, linearized_face, options.share.faces);
  } catch (const Error& e) {
    if (!options.share.exchange) throw;
    return std::string(e.what());
  }
  return std::nullopt;
}

/// What every face of the loop (phase 4) reads.
struct FaceLoop {
  const ContactSurfaces& surfaces;
  std::span<const double> coordinates;
  std::span<const Vec3> z;
  std::span<const char> linearize;
  const ContactGeometryOptions& options;
  const ContactGeometry& g;  ///< the nodal normals
  const mortar::NodalNormals& normals;
  const mortar::InterfacePoints& points;
  std::span<const char> linearized_face;
  /// Edge-to-edge contact over a ridge: (slave face, master face) pairs not integrated (the
  /// slave faces beside the edge against the master faces across the ridge; feature_coupling.h,
  /// across_ridge_pairs), sorted.
  std::span<const std::pair<Index, Index>> across;
  mortar::FaceMatricesOptions face_options;
  bool slip = false;  ///< friction: the slip rows' geometric part (full derivatives)
};

/// One slave face's numbering in the loop.
struct FaceRows {
  int n = 0;
  /// The face's nodes (local slave indices) and the multiplier row each of the face's basis
  /// functions belongs to (its own node, or the face's target node).
  Index local[fem::max_face_nodes], row[fem::max_face_nodes];
  /// The multiplier components that are not zero on the whole face (the others give no K_c
  /// entries).
  int components[3];
  int n_components = 0;
};

FaceRows face_rows(const FaceLoop& loop, Index f, FaceLoopScratch& ws) {
  const mortar::FaceNodes& sf = loop.surfaces.slave_faces[f];
  FaceRows r;
  r.n = sf.n_nodes();
  const Index target = loop.surfaces.face_target.empty() ? -1 : loop.surfaces.face_target[f];
  for (int i = 0; i < r.n; ++i) {
    r.local[i] = loop.surfaces.slave_local(sf.nodes[i]);
    r.row[i] = target >= 0 ? target : r.local[i];
    ws.face_normals[i] = loop.g.normal[r.local[i]];
  }
  for (int a = 0; a < 3; ++a) {
    bool any = false;
    for (int j = 0; j < r.n; ++j) any = any || loop.z[r.row[j]][a] != 0.0;
    if (any) r.components[r.n_components++] = a;
  }
  return r;
}

/// The face's pairs, without those across a ridge.
std::span<const mortar::PairPoints> kept_pairs(const FaceLoop& loop, Index f, FaceLoopScratch& ws) {
  std::span<const mortar::PairPoints> pairs = loop.points.face_pairs(f);
  const auto first =
      std::lower_bound(loop.across.begin(), loop.across.end(), std::pair<Index, Index>{f, -1});
  if (first != loop.across.end() && first->first == f) {
    ws.kept.clear();
    for (const mortar::PairPoints& pp : pairs)
      if (!std::binary_search(loop.across.begin(), loop.across.end(),
                              std::pair<Index, Index>{f, pp.master_face}))
        ws.kept.push_back(pp);
    pairs = ws.kept;
  }
  return pairs;
}

/// Linear faces: fixed-size derivatives over the coordinates only; the normals enter by hand in
/// pair_integrals_linear. The points of every pair first: their Q values give the face's
/// coefficients A', so that R's derivatives are only accumulated contracted with y_a = A'^T z_a
/// (all K_c needs of them). Returns whether the derivatives are contracted.
bool integrate_linear_pairs(const FaceLoop& loop, const mortar::FaceNodes& sf,
                            const mortar::Face<double>& slave,
                            std::span<const mortar::PairPoints> pairs, mortar::NodeMask removed,
                            double area, const FaceRows& r, FaceLoopScratch& ws,
                            FaceLoopOutput& out) {
  const int n = r.n;
  const mortar::Face<mortar::AD24> s_fx =
      mortar::seed_face_fixed<mortar::linear_pair_derivatives>(slave, 0);
  ws.master_fx.resize(pairs.size());
  ws.point_counts.resize(pairs.size());
  const std::size_t per_pair = static_cast<std::size_t>(
      mortar::max_points(loop.options.points.segment, fem::CellType::quad4, fem::CellType::quad4));
  if (ws.fixed_points.size() < per_pair * pairs.size())
    ws.fixed_points.resize(per_pair * pairs.size());
  mortar::FaceMatrix<double> Q = mortar::FaceMatrix<double>::Zero(n, n), Qp;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const mortar::Face<double> master =
        mortar::gather_face(loop.surfaces.master_faces[pairs[p].master_face], loop.coordinates);
    ws.master_fx[p] = mortar::seed_face_fixed<mortar::linear_pair_derivatives>(master, 3 * n);
    mortar::SegmentStatus status = mortar::SegmentStatus::ok;
    const int n_points = mortar::integrate_pair_linear(
        s_fx, ws.master_fx[p], loop.options.points.segment,
        std::span(ws.fixed_points).subspan(p * per_pair, per_pair), &status);
    if (status == mortar::SegmentStatus::projection_failed) ++out.projection_failures;
    ws.point_counts[p] = n_points;
    mortar::linear_pair_q(sf.type,
                          std::span<const mortar::MortarPoint<mortar::AD24>>(
                              ws.fixed_points.data() + p * per_pair, n_points),
                          Qp);
    Q += Qp;
  }
  mortar::FaceMatrix<double> A;
  const bool contracted =
      !loop.slip && mortar::face_coefficients(sf.type, Q, removed, area, loop.face_options, A);
  if (contracted) {
    ws.z_rows.resize(static_cast<std::size_t>(r.n_components) * n);
    ws.y_rows.resize(static_cast<std::size_t>(r.n_components) * n);
    for (int ia = 0; ia < r.n_components; ++ia)
      for (int j = 0; j < n; ++j) {
        ws.z_rows[ia * n + j] = loop.z[r.row[j]][r.components[ia]];
        double y = 0.0;
        for (int i = 0; i < n; ++i) y += A(i, j) * loop.z[r.row[i]][r.components[ia]];
        ws.y_rows[ia * n + j] = y;
      }
  }
  const mortar::LinearContraction y_contraction{r.n_components, ws.y_rows};
  const std::span<const Vec3> face_normals(ws.face_normals.data(), n);
  for (std::size_t p = 0; p < pairs.size(); ++p)
    mortar::pair_integrals_linear(s_fx, ws.master_fx[p], loop.surfaces.kind,
                                  std::span<const mortar::MortarPoint<mortar::AD24>>(
                                      ws.fixed_points.data() + p * per_pair, ws.point_counts[p]),
                                  face_normals, ws.linearized[p],
                                  contracted ? &y_contraction : nullptr);
  return contracted;
}

/// Faces with a quadratic face among them: pair by pair, fixed-size derivatives for a linear
/// pair, dynamic ones (coordinates and normals) otherwise.
void integrate_mixed_pairs(const FaceLoop& loop, const mortar::FaceNodes& sf,
                           const mortar::Face<double>& slave,
                           std::span<const mortar::PairPoints> pairs, int n, FaceLoopScratch& ws,
                           FaceLoopOutput& out) {
  const std::span<const Vec3> face_normals(ws.face_normals.data(), n);
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const mortar::FaceNodes& mf = loop.surfaces.master_faces[pairs[p].master_face];
    const mortar::Face<double> master = mortar::gather_face(mf, loop.coordinates);
    if (fem::order(sf.type) == 1 && fem::order(mf.type) == 1) {
      const mortar::Face<mortar::AD24> s_fx =
          mortar::seed_face_fixed<mortar::linear_pair_derivatives>(slave, 0);
      const mortar::Face<mortar::AD24> m_fx =
          mortar::seed_face_fixed<mortar::linear_pair_derivatives>(master, 3 * n);
      mortar::SegmentStatus status = mortar::SegmentStatus::ok;
      const int n_points = mortar::integrate_pair_linear(s_fx, m_fx, loop.options.points.segment,
                                                         std::span(ws.fixed_points), &status);
      if (status == mortar::SegmentStatus::projection_failed) ++out.projection_failures;
      mortar::pair_integrals_linear(
          s_fx, m_fx, loop.surfaces.kind,
          std::span<const mortar::MortarPoint<mortar::AD24>>(ws.fixed_points.data(), n_points),
          face_normals, ws.linearized[p]);
      continue;
    }
    if (ws.ad_points.empty())
      ws.ad_points.resize(
          static_cast<std::size_t>(mortar::max_points(loop.options.points.segment)));
    const int n_d = 3 * (2 * n + mf.n_nodes());
    const mortar::Face<mortar::AD> s_ad = mortar::seed_face(slave, 0, n_d);
    const mortar::Face<mortar::AD> m_ad = mortar::seed_face(master, 3 * n, n_d);
    mortar::seed_normals(face_normals, 3 * (n + mf.n_nodes()), n_d, std::span(ws.ad_normals));
    mortar::SegmentStatus status = mortar::SegmentStatus::ok;
    const int n_points = mortar::integrate_pair(s_ad, m_ad, loop.options.points.segment,
                                                std::span(ws.ad_points), &status);
    if (status == mortar::SegmentStatus::projection_failed) ++out.projection_failures;
    mortar::pair_integrals(
        s_ad, m_ad, loop.surfaces.kind,
        std::span<const mortar::MortarPoint<mortar::AD>>(ws.ad_points.data(), n_points),
        std::span<const mortar::Vec3T<mortar::AD>>(ws.ad_normals.data(), n), ws.linearized[p]);
  }
}

/// The face's matrices with derivatives (ws.fm): the face's distinct master nodes and slots,
/// then one of the two derivative paths.
void integrate_linearized(const FaceLoop& loop, const mortar::FaceNodes& sf,
                          const mortar::Face<double>& slave,
                          std::span<const mortar::PairPoints> pairs, mortar::NodeMask removed,
                          double area, const FaceRows& r, FaceLoopScratch& ws,
                          FaceLoopOutput& out) {
  ++out.linearized_faces;
  ws.linearized.resize(pairs.size());
  ws.master_counts.resize(pairs.size());
  ws.master_nodes.clear();
  ws.master_slots.clear();
  bool all_linear = fem::order(sf.type) == 1;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const mortar::FaceNodes& mf = loop.surfaces.master_faces[pairs[p].master_face];
    ws.master_counts[p] = mf.n_nodes();
    all_linear = all_linear && fem::order(mf.type) == 1;
    for (int l = 0; l < mf.n_nodes(); ++l) {
      const auto it = std::find(ws.master_nodes.begin(), ws.master_nodes.end(), mf.nodes[l]);
      ws.master_slots.push_back(static_cast<int>(it - ws.master_nodes.begin()));
      if (it == ws.master_nodes.end()) ws.master_nodes.push_back(mf.nodes[l]);
    }
  }
  bool contracted = false;
  if (all_linear)
    contracted = integrate_linear_pairs(loop, sf, slave, pairs, removed, area, r, ws, out);
  else
    integrate_mixed_pairs(loop, sf, slave, pairs, r.n, ws, out);
  const mortar::LinearContraction z_contraction{r.n_components, ws.z_rows};
  mortar::face_matrices(sf.type, ws.linearized, ws.master_counts, removed, area, loop.face_options,
                        ws.fm, ws.master_slots, contracted ? &z_contraction : nullptr);
}

/// The face's shares of D, M and the weighted gaps.
void write_values(const FaceLoop& loop, const FaceRows& r,
                  std::span<const mortar::PairPoints> pairs, const mortar::FaceMatrices& fm,
                  FaceLoopOutput& out) {
  for (int j = 0; j < r.n; ++j) {
    out.gap.push_back({r.row[j], fm.gap(j)});
    for (int k = 0; k < r.n; ++k)
      if (fm.D(j, k) != 0.0) out.td.emplace_back(r.row[j], r.local[k], fm.D(j, k));
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      const mortar::FaceNodes& mf = loop.surfaces.master_faces[pairs[p].master_face];
      for (int l = 0; l < mf.n_nodes(); ++l)
        if (fm.M[p](j, l) != 0.0)
          out.tm.emplace_back(r.row[j], loop.surfaces.master_local(mf.nodes[l]), fm.M[p](j, l));
    }
  }
}

/// The face's variables -> global dofs (slave coordinates, slave normals, master coordinates;
/// the normals' entries -1: they are chained through their derivatives).
void variable_dofs(const mortar::FaceNodes& sf, int n, int nv, FaceLoopScratch& ws) {
  ws.variable_dof.assign(static_cast<std::size_t>(nv), -1);
  for (int v = 0; v < 3 * n; ++v) ws.variable_dof[v] = 3 * sf.nodes[v / 3] + v % 3;
  for (int v = 6 * n; v < nv; ++v)
    ws.variable_dof[v] = 3 * ws.master_nodes[(v - 6 * n) / 3] + (v - 6 * n) % 3;
}

/// Gap rows of the face's flagged nodes. The normal components' part is chained through the
/// normals' derivative blocks and summed per node before it is written (the normals of
/// neighbouring face nodes share most of their nodes).
void write_gap_rows(const FaceLoop& loop, const FaceRows& r, const mortar::FaceMatrices& fm,
                    FaceLoopScratch& ws, FaceLoopOutput& out) {
  const int n = r.n, nv = fm.n_variables;
  const auto blocks_of = [&](int k) {
    return normal_blocks(loop.normals, loop.surfaces.slave_nodes[r.local[k]]);
  };
  bool any_gap_row = false;
  for (int j = 0; j < n; ++j) any_gap_row = any_gap_row || loop.linearize[r.row[j]];
  if (!any_gap_row) return;
  ws.normal_nodes.clear();
  ws.block_slot.clear();
  ws.block_offset.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int k = 0; k < n; ++k) {
    for (const mortar::NormalDerivative& nd : blocks_of(k)) {
      const auto it = std::find(ws.normal_nodes.begin(), ws.normal_nodes.end(), nd.of);
      ws.block_slot.push_back(static_cast<int>(it - ws.normal_nodes.begin()));
      if (it == ws.normal_nodes.end()) ws.normal_nodes.push_back(nd.of);
    }
    ws.block_offset[k + 1] = static_cast<int>(ws.block_slot.size());
  }
  ws.slot_value.resize(3 * ws.normal_nodes.size());
  ws.slot_used.resize(ws.normal_nodes.size());
  for (int j = 0; j < n; ++j) {
    const Index jl = r.row[j];
    if (!loop.linearize[jl]) continue;
    std::fill(ws.slot_value.begin(), ws.slot_value.end(), 0.0);
    std::fill(ws.slot_used.begin(), ws.slot_used.end(), char{0});
    for (int v = 0; v < nv; ++v) {
      const double d = fm.dgap[static_cast<std::size_t>(v) * n + j];
      if (d == 0.0) continue;
      if (v >= 3 * n && v < 6 * n) {  // a normal component of face node k
        const int k = (v - 3 * n) / 3, c = (v - 3 * n) % 3;
        const std::span<const mortar::NormalDerivative> blocks = blocks_of(k);
        for (std::size_t i = 0; i < blocks.size(); ++i) {
          const int slot = ws.block_slot[ws.block_offset[k] + i];
          for (int b = 0; b < 3; ++b)
            if (blocks[i].block(c, b) != 0.0) {
              ws.slot_value[3 * slot + b] += d * blocks[i].block(c, b);
              ws.slot_used[slot] = 1;
            }
        }
      } else {
        out.dgap.push_back({jl, ws.variable_dof[v], d});
      }
    }
    for (std::size_t slot = 0; slot < ws.normal_nodes.size(); ++slot) {
      if (!ws.slot_used[slot]) continue;
      for (int b = 0; b < 3; ++b)
        if (ws.slot_value[3 * slot + b] != 0.0)
          out.dgap.push_back({jl, 3 * ws.normal_nodes[slot] + b, ws.slot_value[3 * slot + b]});
    }
  }
}

/// dD^N / dv = (dD / dv) T^-T of a face's variable v: the derivative of the face's D in the
/// untransformed slave basis (T^-T the identity unless the dual basis is transformed).
class UntransformedDerivative {
 public:
  UntransformedDerivative(const FaceLoop& loop, const mortar::FaceNodes& sf,
                          const mortar::FaceMatrices& fm, int n)
      : fm_(fm), n_(n), transformed_(mortar::uses_transformation(loop.surfaces.kind, sf.type)) {
    if (transformed_) Tit_ = inverse_transpose_transformation(sf.type, loop.surfaces.kind);
  }
  const mortar::FaceMatrix<double>& of(int v) {
    const Eigen::Map<const mortar::FaceMatrix<double>> dD(
        fm_.dD.data() + static_cast<std::size_t>(v) * n_ * n_, n_, n_);
    if (transformed_)
      dDN_ = dD * Tit_;
    else
      dDN_ = dD;
    return dDN_;
  }

 private:
  const mortar::FaceMatrices& fm_;
  int n_;
  bool transformed_;
  mortar::FaceMatrix<double> Tit_, dDN_;
};

/// K_c of the face: slave rows d(D^N^T z) = (dD T^-T)^T z, master rows -(dM)^T z.
void write_stiffness(const FaceLoop& loop, const mortar::FaceNodes& sf, const FaceRows& r,
                     std::span<const mortar::PairPoints> pairs, const mortar::FaceMatrices& fm,
                     FaceLoopScratch& ws, FaceLoopOutput& out) {
  if (r.n_components == 0) return;
  const int n = r.n, nv = fm.n_variables, n_components = r.n_components;
  UntransformedDerivative dD_N(loop, sf, fm, n);
  for (int v = 0; v < nv; ++v) {
    if (v >= 3 * n && v < 6 * n) continue;  // D and M do not depend on the normals
    const Index col = ws.variable_dof[v];
    const mortar::FaceMatrix<double>& dDN = dD_N.of(v);
    for (int k = 0; k < n; ++k)
      for (int ia = 0; ia < n_components; ++ia) {
        const int a = r.components[ia];
        double s = 0.0;
        for (int j = 0; j < n; ++j) s += loop.z[r.row[j]][a] * dDN(j, k);
        if (s != 0.0) out.K_c.emplace_back(3 * sf.nodes[k] + a, col, s);
      }
    // Master rows, summed per distinct master node of the face.
    ws.master_rows.assign(ws.master_nodes.size() * n_components, 0.0);
    const int* slot = ws.master_slots.data();
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      const int nmp = ws.master_counts[p];
      if (!fm.dMz.empty()) {  // contracted: z_a^T dM directly
        const double* dMz = fm.dMz[p].data() + static_cast<std::size_t>(v) * nmp * n_components;
        for (int l = 0; l < nmp; ++l, ++slot)
          for (int ia = 0; ia < n_components; ++ia)
            ws.master_rows[*slot * n_components + ia] -= dMz[l * n_components + ia];
        continue;
      }
      const Eigen::Map<const mortar::CouplingMatrix<double>> dM(
          fm.dM[p].data() + static_cast<std::size_t>(v) * n * nmp, n, nmp);
      for (int l = 0; l < nmp; ++l, ++slot)
        for (int ia = 0; ia < n_components; ++ia) {
          const int a = r.components[ia];
          double s = 0.0;
          for (int j = 0; j < n; ++j) s += loop.z[r.row[j]][a] * dM(j, l);
          ws.master_rows[*slot * n_components + ia] -= s;
        }
    }
    for (std::size_t u = 0; u < ws.master_nodes.size(); ++u)
      for (int ia = 0; ia < n_components; ++ia) {
        const double s = ws.master_rows[u * n_components + ia];
        if (s != 0.0) out.K_c.emplace_back(3 * ws.master_nodes[u] + r.components[ia], col, s);
      }
  }
}

/// The slip rows' geometric part of the face, d(D^N x_s - M x_m)/du at fixed positions, with the
/// sign of the slip (w = (D^N_ref - D^N) x_s - (M_ref - M) x_m): -sum_k dD^N_jk x_k +
/// sum_l dM_jl x_l per flagged row j and component c (assemble() adds the matrices' terms).
void write_slip_rows(const FaceLoop& loop, const mortar::FaceNodes& sf, const FaceRows& r,
                     std::span<const mortar::PairPoints> pairs, const mortar::FaceMatrices& fm,
                     FaceLoopScratch& ws, FaceLoopOutput& out) {
  if (!loop.slip) return;
  MORTISE_CHECK(fm.dMz.empty(), "internal error: contracted master derivatives with friction");
  const int n = r.n, nv = fm.n_variables;
  UntransformedDerivative dD_N(loop, sf, fm, n);
  const auto x = [&](Index node, int c) { return loop.coordinates[3 * node + c]; };
  for (int v = 0; v < nv; ++v) {
    if (v >= 3 * n && v < 6 * n) continue;  // D and M do not depend on the normals
    const Index col = ws.variable_dof[v];
    const mortar::FaceMatrix<double>& dDN = dD_N.of(v);
    for (int j = 0; j < n; ++j) {
      if (!loop.linearize[r.row[j]]) continue;
      for (int c = 0; c < 3; ++c) {
        double s = 0.0;
        for (int k = 0; k < n; ++k) s -= dDN(j, k) * x(sf.nodes[k], c);
        for (std::size_t p = 0; p < pairs.size(); ++p) {
          const mortar::FaceNodes& mf = loop.surfaces.master_faces[pairs[p].master_face];
          const int nmp = mf.n_nodes();
          const Eigen::Map<const mortar::CouplingMatrix<double>> dM(
              fm.dM[p].data() + static_cast<std::size_t>(v) * n * nmp, n, nmp);
          for (int l = 0; l < nmp; ++l) s += dM(j, l) * x(mf.nodes[l], c);
        }
        if (s != 0.0) out.dslip.push_back({r.row[j], col, c, s});
      }
    }
  }
}

/// One slave face of the loop: its matrices (values, or with derivatives), their entries, and
/// for a linearised face its gap rows and K_c.
void evaluate_face(const FaceLoop& loop, Index f, FaceLoopScratch& ws, FaceLoopOutput& out) {
  const std::span<const mortar::PairPoints> pairs = kept_pairs(loop, f, ws);
  if (pairs.empty()) return;
  const mortar::NodeMask removed =
      loop.surfaces.face_removed.empty() ? 0u : loop.surfaces.face_removed[f];
  const mortar::FaceNodes& sf = loop.surfaces.slave_faces[f];
  const FaceRows r = face_rows(loop, f, ws);
  const bool needs_derivatives = loop.linearized_face[f] != 0;
  const mortar::Face<double> slave = mortar::gather_face(sf, loop.coordinates);
  const double area = face_area(slave);
  mortar::FaceMatrices& fm = ws.fm;
  if (!needs_derivatives) {
    ws.values.resize(pairs.size());
    for (std::size_t p = 0; p < pairs.size(); ++p)
      mortar::pair_integrals(
          slave,
          mortar::gather_face(loop.surfaces.master_faces[pairs[p].master_face], loop.coordinates),
          loop.surfaces.kind, pairs[p].points,
          std::span<const mortar::Vec3T<double>>(ws.face_normals.data(), r.n), ws.values[p]);
    mortar::face_matrices(sf.type, ws.values, removed, area, loop.face_options, fm);
  } else {
    integrate_linearized(loop, sf, slave, pairs, removed, area, r, ws, out);
  }
  if (fm.status != mortar::FaceStatus::ok) return;
  write_values(loop, r, pairs, fm, out);
  if (!needs_derivatives) return;
  variable_dofs(sf, r.n, fm.n_variables, ws);
  write_gap_rows(loop, r, fm, ws, out);
  write_stiffness(loop, sf, r, pairs, fm, ws, out);
  write_slip_rows(loop, sf, r, pairs, fm, ws, out);
}

/// Phase 4: the faces [first, first + count) in parallel (static contiguous chunks, one per
/// thread); each thread appends to its own outputs, merged afterwards in thread order = face
/// order, so the result is the serial one bit for bit, whatever the thread count. The first
/// thread's stiffness buffer is g's (its memory reused, no copy at the end). Errors: the first
/// face's (in face order) is returned.
std::string run_face_loop(const FaceLoop& loop, Index first_face, Index n_faces,
                          std::vector<FaceLoopOutput>& outputs, std::vector<Triplet>& K_c) {
  const int n_threads = n_faces >= 64 ? std::max(1, omp_get_max_threads()) : 1;
  outputs.resize(static_cast<std::size_t>(n_threads));
  std::swap(outputs[0].K_c, K_c);
  for (FaceLoopOutput& o : outputs) o.clear();
  FirstError error;
#pragma omp parallel num_threads(n_threads)
  {
    FaceLoopScratch ws;
    // The dynamic-AD point buffer (large: 81 derivatives per scalar) only when a quadratic face
    // needs it; the fixed-size one for the largest linear pair (quad4 on quad4).
    ws.fixed_points.resize(static_cast<std::size_t>(mortar::max_points(
        loop.options.points.segment, fem::CellType::quad4, fem::CellType::quad4)));
    FaceLoopOutput& out = outputs[static_cast<std::size_t>(omp_get_thread_num())];
    // The outputs are reserved once, from the first linearised face's sizes times the chunk's
    // face count (growing them by doubling copies them and touches twice the memory).
    const Index chunk = (n_faces + n_threads - 1) / n_threads;
    Index faces_seen = 0;
    bool reserved = false;
#pragma omp for schedule(static)
    for (Index f = first_face; f < first_face + n_faces; ++f) {
      if (!reserved && !out.K_c.empty()) {
        const auto estimate = [&](std::size_t size) {
          const double per_face = static_cast<double>(size) / static_cast<double>(faces_seen);
          return static_cast<std::size_t>(1.25 * per_face * static_cast<double>(chunk)) + size;
        };
        out.K_c.reserve(estimate(out.K_c.size()));
        out.dgap.reserve(estimate(out.dgap.size()));
        out.td.reserve(estimate(out.td.size()));
        out.tm.reserve(estimate(out.tm.size()));
        out.gap.reserve(estimate(out.gap.size()));
        out.dslip.reserve(estimate(out.dslip.size()));
        reserved = true;
      }
      ++faces_seen;
      try {
        evaluate_face(loop, f, ws, out);
      } catch (const Error& e) {
        error.record(f, e.what());
      }
    }
  }
  return error.message;
}

/// Phase 5: the threads' outputs merged in thread order (= face order) into the first; with
/// several processes they are then exchanged (options.share), which every process must take
/// part in, also when its own face loop failed. Throws the (agreed) failure.
void merge_face_outputs(std::vector<FaceLoopOutput>& outputs, std::optional<std::string> failure,
                        const ContactGeometryOptions& options,
                        mortar::InterfaceStatistics& statistics) {
  FaceLoopOutput& merged = outputs[0];
  if (!failure) {
    std::size_t n_td = 0, n_tm = 0, n_kc = 0, n_gap = 0, n_dgap = 0, n_dslip = 0;
    for (const FaceLoopOutput& o : outputs) {
      n_td += o.td.size();
      n_tm += o.tm.size();
      n_kc += o.K_c.size();
      n_gap += o.gap.size();
      n_dgap += o.dgap.size();
      n_dslip += o.dslip.size();
    }
    merged.td.reserve(n_td);
    merged.tm.reserve(n_tm);
    merged.K_c.reserve(n_kc);
    merged.gap.reserve(n_gap);
    merged.dgap.reserve(n_dgap);
    merged.dslip.reserve(n_dslip);
    for (std::size_t t = 1; t < outputs.size(); ++t) {
      merged.append(outputs[t]);
      outputs[t].clear();
    }
  }
  if (options.share.exchange) failure = options.share.exchange(failure, merged, statistics);
  if (failure) throw Error(*failure);
}

/// Phase 7 (friction): the weighted slip w_j = sum_k (D^N_ref - D^N)_jk x_k - sum_l (M_ref -
/// M)_jl x_l and its rows: the matrices' terms here, the face loop's geometric part merged.
void weighted_slip(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                   std::span<const char> linearize, const SlipReference& reference,
                   const FaceLoopOutput& merged, ContactGeometry& g) {
  const Index ns = surfaces.n_slave();
  const RowMatrix dDN = RowMatrix(reference.DN - untransformed_D(surfaces, g));
  const RowMatrix dM = RowMatrix(reference.M - g.M);
  g.slip.assign(ns, Vec3::Zero());
  g.dslip.resize(ns);
  for (auto& rows : g.dslip)
    for (SparseRow& row : rows) row.clear();
  const auto x = [&](Index node) { return Vec3(Eigen::Map<const Vec3>(&coordinates[3 * node])); };
  for (Index j = 0; j < ns; ++j) {
    for (RowMatrix::InnerIterator it(dDN, j); it; ++it) {
      const Index node = surfaces.slave_nodes[it.col()];
      g.slip[j] += it.value() * x(node);
      if (linearize[j])
        for (int c = 0; c < 3; ++c) g.dslip[j][c].add(3 * node + c, it.value());
    }
    for (RowMatrix::InnerIterator it(dM, j); it; ++it) {
      const Index node = surfaces.master_nodes[it.col()];
      g.slip[j] -= it.value() * x(node);
      if (linearize[j])
        for (int c = 0; c < 3; ++c) g.dslip[j][c].add(3 * node + c, -it.value());
    }
  }
  for (const FaceLoopOutput::SlipEntry& e : merged.dslip)
    g.dslip[e.row][e.component].add(e.dof, e.value);
  for (Index j = 0; j < ns; ++j)
    if (linearize[j])
      for (SparseRow& row : g.dslip[j]) row.compress();
}

/// Phase 6: the merged output into g (the stiffness buffer moved back, the gaps and their rows
/// summed per node), the line and point rows, and the matrices D, D_feature and M.
void assemble(const ContactSurfaces& surfaces, std::span<const double> coordinates,
              std::span<const Vec3> z, std::span<const char> linearize,
              std::span<const Vec3> reference_axes, const ContactGeometryOptions& options,
              std::span<const std::pair<Index, Index>> across, FaceLoopOutput& merged,
              std::vector<Triplet>& tf, ContactGeometry& g) {
  const Index ns = surfaces.n_slave();
  const Index nm = static_cast<Index>(surfaces.master_nodes.size());
  std::swap(g.K_c, merged.K_c);
  g.linearized_faces += merged.linearized_faces;
  g.statistics.projection_failures += merged.projection_failures;
  for (const FaceLoopOutput::GapShare& e : merged.gap) g.gap[e.row] += e.value;
  std::vector<std::size_t> row_entries(static_cast<std::size_t>(ns), 0);
  for (const FaceLoopOutput::GapEntry& e : merged.dgap) ++row_entries[e.row];
  for (Index j = 0; j < ns; ++j)
    if (row_entries[j] > 0) {
      g.dgap[j].dof.reserve(row_entries[j]);
      g.dgap[j].value.reserve(row_entries[j]);
    }
  for (const FaceLoopOutput::GapEntry& e : merged.dgap) g.dgap[e.row].add(e.dof, e.value);
  std::vector<Triplet>& td = merged.td;
  std::vector<Triplet>& tm = merged.tm;
  tf.clear();
  if (surfaces.formulation != Formulation::mortar) {
    FeatureCouplingOptions feature_options;
    feature_options.search_radius = options.points.search.gap;
    feature_options.sliver_fraction = options.sliver_fraction;
    add_feature_couplings(surfaces, coordinates, z, linearize, reference_axes, feature_options,
                          across, g, tf, tm);
  }
  g.D_matrix.resize(ns, ns);
  g.D_matrix.setFromTriplets(td.begin(), td.end());
  g.D_feature.resize(ns, ns);
  g.D_feature.setFromTriplets(tf.begin(), tf.end());
  g.M.resize(ns, nm);
  g.M.setFromTriplets(tm.begin(), tm.end());
  for (Index j = 0; j < ns; ++j) g.D[j] = g.D_matrix.row(j).sum() + g.D_feature.row(j).sum();
  for (Index j = 0; j < ns; ++j)
    if (linearize[j]) g.dgap[j].compress();
  if (options.slip_reference)
    weighted_slip(surfaces, coordinates, linearize, *options.slip_reference, merged, g);
}

}  // namespace

void ContactWorkspace::ThreadOutput::clear() {
  td.clear();
  tm.clear();
  K_c.clear();
  gap.clear();
  dgap.clear();
  dslip.clear();
  linearized_faces = 0;
  projection_failures = 0;
}

void ContactWorkspace::ThreadOutput::append(const ThreadOutput& o) {
  td.insert(td.end(), o.td.begin(), o.td.end());
  tm.insert(tm.end(), o.tm.begin(), o.tm.end());
  K_c.insert(K_c.end(), o.K_c.begin(), o.K_c.end());
  gap.insert(gap.end(), o.gap.begin(), o.gap.end());
  dgap.insert(dgap.end(), o.dgap.begin(), o.dgap.end());
  dslip.insert(dslip.end(), o.dslip.begin(), o.dslip.end());
  linearized_faces += o.linearized_faces;
  projection_failures += o.projection_failures;
}

ContactGeometry evaluate_contact(const ContactSurfaces& surfaces,
                                 std::span<const double> coordinates, std::span<const Vec3> z,
                                 std::span<const char> linearize,
                                 std::span<const Vec3> reference_axes,
                                 const ContactGeometryOptions& options) {
  ContactWorkspace workspace;
  ContactGeometry g;
  evaluate_contact(surfaces, coordinates, z, linearize, reference_axes, options, workspace, g);
  return g;
}

void evaluate_contact(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                      std::span<const Vec3> z, std::span<const char> linearize,
                      std::span<const Vec3> reference_axes, const ContactGeometryOptions& options,
                      ContactWorkspace& workspace, ContactGeometry& g) {
  const Index ns = surfaces.n_slave();
  MORTISE_CHECK(static_cast<Index>(z.size()) == ns && static_cast<Index>(linearize.size()) == ns &&
                    static_cast<Index>(reference_axes.size()) == ns,
                "internal error: contact evaluation needs one z, flag and axis per slave node");
  const mortar::NodalNormals normals =
      slave_normals(surfaces, coordinates, linearize, reference_axes, g);
  mark_linearized_faces(surfaces, z, linearize, workspace.linearized_face);
  std::optional<std::string> failure =
      integrate_points(surfaces, coordinates, options, workspace.linearized_face, workspace.points);
  g.statistics = workspace.points.statistics;

  const std::vector<std::pair<Index, Index>> across =
      surfaces.formulation == Formulation::point_line_surface
          ? across_ridge_pairs(surfaces, coordinates, options.points.search.gap)
          : std::vector<std::pair<Index, Index>>{};
  FaceLoop loop{surfaces,
                coordinates,
                z,
                linearize,
                options,
                g,
                normals,
                workspace.points,
                workspace.linearized_face,
                across,
                {}};
  loop.face_options.kind = surfaces.kind;
  if (options.slip_reference) {
    MORTISE_CHECK(surfaces.formulation == Formulation::mortar,
                  "the weighted slip (friction) is evaluated for formulation mortar only");
    loop.slip = true;
  }
  loop.face_options.sliver_fraction = options.sliver_fraction;
  const std::size_t all_faces = workspace.linearized_face.size();
  const mortar::FaceRange share = options.share.faces;
  const Index first_face = share.first(all_faces), end_face = share.last(all_faces);
  const Index n_faces = failure ? 0 : end_face - first_face;
  const std::string error = run_face_loop(loop, first_face, n_faces, workspace.threads, g.K_c);
  if (!failure && !error.empty()) {
    if (!options.share.exchange) throw Error(error);
    failure = error;
  }
  merge_face_outputs(workspace.threads, failure, options, g.statistics);
  assemble(surfaces, coordinates, z, linearize, reference_axes, options, across,
           workspace.threads[0], workspace.tf, g);
}

}  // namespace mortise::contact
