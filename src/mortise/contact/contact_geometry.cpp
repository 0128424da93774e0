// GCC 12 reports false "maybe-uninitialized" warnings inside Eigen for the AD scalar's
// fixed-capacity derivative vectors (it cannot bound their runtime size).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "mortise/contact/contact_geometry.h"

#include "mortise/contact/feature_coupling.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <omp.h>

#include "mortise/base/error.h"
#include "mortise/base/first_error.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mortar/multiplier_basis.h"
#include "mortise/mortar/nodal_normals.h"
#include "mortise/mortar/pair_integrals.h"

namespace mortise::contact {

void SparseRow::compress() {
  // Sorted as (dof, value) pairs in a reused buffer, merged back in place.
  thread_local std::vector<std::pair<Index, double>> entries;
  entries.resize(dof.size());
  for (std::size_t k = 0; k < dof.size(); ++k) entries[k] = {dof[k], value[k]};
  std::stable_sort(entries.begin(), entries.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t n = 0;
  for (const auto& [d, v] : entries) {
    if (n > 0 && dof[n - 1] == d) {
      value[n - 1] += v;
    } else {
      dof[n] = d;
      value[n] = v;
      ++n;
    }
  }
  dof.resize(n);
  value.resize(n);
}

namespace {

std::vector<Index> sorted_nodes(std::span<const mortar::FaceNodes> faces) {
  std::vector<Index> out;
  for (const auto& f : faces) out.insert(out.end(), f.node_ids().begin(), f.node_ids().end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Index find_sorted(const std::vector<Index>& v, Index x) {
  const auto it = std::lower_bound(v.begin(), v.end(), x);
  return (it != v.end() && *it == x) ? static_cast<Index>(it - v.begin()) : -1;
}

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

}  // namespace

void ContactWorkspace::ThreadOutput::clear() {
  td.clear();
  tm.clear();
  K_c.clear();
  gap.clear();
  dgap.clear();
  linearized_faces = 0;
  projection_failures = 0;
}

void ContactWorkspace::ThreadOutput::append(const ThreadOutput& o) {
  td.insert(td.end(), o.td.begin(), o.td.end());
  tm.insert(tm.end(), o.tm.begin(), o.tm.end());
  K_c.insert(K_c.end(), o.K_c.begin(), o.K_c.end());
  gap.insert(gap.end(), o.gap.begin(), o.gap.end());
  dgap.insert(dgap.end(), o.dgap.begin(), o.dgap.end());
  linearized_faces += o.linearized_faces;
  projection_failures += o.projection_failures;
}

Index ContactSurfaces::slave_local(Index global) const {
  return find_sorted(slave_nodes, global);
}
Index ContactSurfaces::master_local(Index global) const {
  return find_sorted(master_nodes, global);
}

ContactSurfaces make_contact_surfaces(std::vector<mortar::FaceNodes> slave_faces,
                                      std::vector<mortar::FaceNodes> master_faces,
                                      mortar::MultiplierKind kind,
                                      std::span<const double> coordinates) {
  ContactSurfaces s;
  for (const auto& f : slave_faces) mortar::check_slave_face_type(f.type, "contact (slave)");
  for (const auto& f : master_faces) mortar::check_slave_face_type(f.type, "contact (master)");
  s.slave_faces = std::move(slave_faces);
  s.master_faces = std::move(master_faces);
  s.slave_nodes = sorted_nodes(s.slave_faces);
  s.master_nodes = sorted_nodes(s.master_faces);
  s.normal_mask.assign(s.slave_nodes.size(), 0);
  s.kind = kind;
  // Transformed edges: a MortarMatrices shell carries the numbering edge_transformations needs.
  mortar::MortarMatrices numbering;
  numbering.kind = kind;
  numbering.slave_nodes = s.slave_nodes;
  s.edges = mortar::edge_transformations(numbering, s.slave_faces);
  double sum = 0;
  Index count = 0;
  for (const auto& f : s.slave_faces) {
    const int nv = fem::n_vertices(f.type);
    for (int i = 0; i < nv; ++i) {
      const Index a = f.nodes[i], b = f.nodes[(i + 1) % nv];
      sum += (Eigen::Map<const Vec3>(&coordinates[3 * a]) -
              Eigen::Map<const Vec3>(&coordinates[3 * b]))
                 .norm();
      ++count;
    }
  }
  s.h = count ? sum / count : 1.0;
  s.node_class.assign(s.slave_nodes.size(), static_cast<unsigned char>(MultiplierClass::surface));
  return s;
}

std::vector<double> tributary_areas(const ContactSurfaces& surfaces,
                                    std::span<const double> coordinates) {
  std::vector<double> out(static_cast<std::size_t>(surfaces.n_slave()), 0.0);
  for (const mortar::FaceNodes& f : surfaces.slave_faces) {
    std::array<double, 3 * fem::max_face_nodes> xf{};
    for (int i = 0; i < f.n_nodes(); ++i)
      for (int c = 0; c < 3; ++c) xf[3 * i + c] = coordinates[3 * f.nodes[i] + c];
    const std::span<const double> x(xf.data(), static_cast<std::size_t>(3 * f.n_nodes()));
    const fem::QuadratureRule& rule = mortar::face_rule(f.type);
    std::array<double, fem::max_face_nodes> N{};
    for (int q = 0; q < rule.n_points(); ++q) {
      const double* xi = rule.points.data() + 2 * q;
      fem::shape_values(f.type, xi, N.data());
      const double w = rule.weights[q] * mortar::face_jacobian<double>(f.type, x, xi);
      for (int i = 0; i < f.n_nodes(); ++i) out[surfaces.slave_local(f.nodes[i])] += w * N[i];
    }
  }
  return out;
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
  const Index nm = static_cast<Index>(surfaces.master_nodes.size());
  MORTISE_CHECK(static_cast<Index>(z.size()) == ns && static_cast<Index>(linearize.size()) == ns &&
                    static_cast<Index>(reference_axes.size()) == ns,
                "internal error: contact evaluation needs one z, flag and axis per slave node");
  g.D.assign(ns, 0.0);
  g.gap.assign(ns, 0.0);
  g.dgap.resize(ns);
  for (SparseRow& r : g.dgap) r.clear();
  g.dframe.resize(ns);
  for (auto& d : g.dframe) d.clear();
  g.linearized_faces = 0;

  // Nodal normals (with derivatives) and tangent frames.
  mortar::NodalNormalOptions normal_options;
  normal_options.derivatives = true;
  for (Index j = 0; j < ns; ++j)
    if (surfaces.normal_mask[j]) {
      normal_options.masked_nodes.push_back(surfaces.slave_nodes[j]);
      normal_options.masks.push_back(surfaces.normal_mask[j]);
    }
  const mortar::NodalNormals normals =
      mortar::nodal_normals(surfaces.slave_faces, coordinates, normal_options);
  g.normal.resize(ns);
  g.frame.resize(ns);
  for (Index j = 0; j < ns; ++j) {
    const Index k = normals.find(surfaces.slave_nodes[j]);
    g.normal[j] = normals.normals[k];
    g.frame[j] = tangent_frame(g.normal[j], reference_axes[j]);
  }
  g.averaged_normal = g.normal;
  const auto normal_blocks = [&](Index j) {
    const Index k = normals.find(surfaces.slave_nodes[j]);
    return std::span<const mortar::NormalDerivative>(
        normals.derivatives.data() + normals.offsets[k],
        static_cast<std::size_t>(normals.offsets[k + 1] - normals.offsets[k]));
  };
  for (Index j = 0; j < ns; ++j) {
    if (!linearize[j]) continue;
    for (const mortar::NormalDerivative& d : normal_blocks(j))
      g.dframe[j].push_back(
          {d.of, d.block, g.frame[j].dt1_dn * d.block, g.frame[j].dt2_dn * d.block});
  }

  // The slave faces that are linearised: those touching a flagged node or a node with z != 0
  // (through the multiplier rows their basis functions belong to).
  const bool surface_part = surfaces.formulation != Formulation::node_to_segment;
  std::vector<char>& linearized_face = workspace.linearized_face;
  linearized_face.assign(surface_part ? surfaces.slave_faces.size() : 0, 0);
  for (std::size_t f = 0; f < linearized_face.size(); ++f) {
    const mortar::FaceNodes& sf = surfaces.slave_faces[f];
    const Index target = surfaces.face_target.empty() ? -1 : surfaces.face_target[f];
    for (int i = 0; i < sf.n_nodes() && !linearized_face[f]; ++i) {
      const Index r = target >= 0 ? target : surfaces.slave_local(sf.nodes[i]);
      linearized_face[f] = linearize[r] || z[r].squaredNorm() > 0;
    }
  }

  // Integration points of every pair (values), grouped by slave face; for the linearised faces
  // only which pairs overlap (the face loop integrates them with derivatives itself).
  mortar::InterfacePointsOptions point_options = options.points;
  // Surface pairs only where the face-centre normals are within about 72.5 degrees of opposed
  // (n_s . n_m < -0.3). With 84 degrees (-0.1), the quad8 faces beside crossed hex20 edges at 45
  // degrees were integrated against master faces they meet at 82 degrees: half-covered corner
  // nodes got weighted gap / D = -0.042 and the set-up reported an initial penetration although
  // the bodies were 0.083 apart (docs/contact.md).
  point_options.opposing_only = true;
  point_options.opposing_limit = 0.3;
  mortar::InterfacePoints& points = workspace.points;
  // Several processes: only this process's slave faces (options.share).
  const mortar::FaceRange share = options.share.faces;
  std::optional<std::string> failure;
  try {
    mortar::integrate_interface(surfaces.slave_faces, surfaces.master_faces, coordinates,
                                point_options, points, linearized_face, share);
  } catch (const Error& e) {
    if (!options.share.exchange) throw;
    failure = e.what();
  }
  g.statistics = points.statistics;

  mortar::FaceMatricesOptions face_options;
  face_options.kind = surfaces.kind;
  face_options.sliver_fraction = options.sliver_fraction;
  // Edge-to-edge contact over a ridge: the slave faces beside the edge are not integrated against
  // the master faces across the ridge (feature_coupling.h, across_ridge_pairs).
  const std::vector<std::pair<Index, Index>> across =
      surfaces.formulation == Formulation::point_line_surface
          ? across_ridge_pairs(surfaces, coordinates, options.points.search.gap)
          : std::vector<std::pair<Index, Index>>{};
  const std::size_t all_faces = surface_part ? surfaces.slave_faces.size() : 0;
  const Index first_face = share.first(all_faces), end_face = share.last(all_faces);
  const Index n_faces = failure ? 0 : end_face - first_face;
  const int n_points_max = mortar::max_points(options.points.segment);
  // Per slave face type, T^-T (identity unless the dual basis is transformed).
  const auto transformation = [&](fem::CellType t) {
    return inverse_transpose_transformation(t, surfaces.kind);
  };

  // The faces are evaluated in parallel (static contiguous chunks, one per thread); each thread
  // appends to its own outputs, merged afterwards in thread order = face order, so the result is
  // the serial one bit for bit, whatever the thread count.
  const int n_threads = n_faces >= 64 ? std::max(1, omp_get_max_threads()) : 1;
  std::vector<FaceLoopOutput>& outputs = workspace.threads;
  outputs.resize(static_cast<std::size_t>(n_threads));
  // The first thread's stiffness buffer is g's (its memory reused, no copy at the end).
  std::swap(outputs[0].K_c, g.K_c);
  for (FaceLoopOutput& o : outputs) o.clear();
  FirstError error;
#pragma omp parallel num_threads(n_threads)
  {
    FaceLoopScratch ws;
    // The dynamic-AD point buffer (large: 81 derivatives per scalar) only when a quadratic face
    // needs it; the fixed-size one for the largest linear pair (quad4 on quad4).
    ws.fixed_points.resize(static_cast<std::size_t>(
        mortar::max_points(options.points.segment, fem::CellType::quad4, fem::CellType::quad4)));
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
        reserved = true;
      }
      ++faces_seen;
      try {
        std::span<const mortar::PairPoints> pairs = points.face_pairs(f);
        const auto first =
            std::lower_bound(across.begin(), across.end(), std::pair<Index, Index>{f, -1});
        if (first != across.end() && first->first == f) {
          ws.kept.clear();
          for (const mortar::PairPoints& pp : pairs)
            if (!std::binary_search(across.begin(), across.end(),
                                    std::pair<Index, Index>{f, pp.master_face}))
              ws.kept.push_back(pp);
          pairs = ws.kept;
        }
        if (pairs.empty()) continue;
        const mortar::NodeMask removed =
            surfaces.face_removed.empty() ? 0u : surfaces.face_removed[f];
        const mortar::FaceNodes& sf = surfaces.slave_faces[f];
        const int n = sf.n_nodes();
        // local: the face's nodes (local slave indices); row: the multiplier row each of the
        // face's basis functions belongs to (its own node, or the face's target node).
        Index local[fem::max_face_nodes], row[fem::max_face_nodes];
        const Index target = surfaces.face_target.empty() ? -1 : surfaces.face_target[f];
        const bool needs_derivatives = linearized_face[f] != 0;
        for (int i = 0; i < n; ++i) {
          local[i] = surfaces.slave_local(sf.nodes[i]);
          row[i] = target >= 0 ? target : local[i];
          ws.face_normals[i] = g.normal[local[i]];
        }
        // The multiplier components that are not zero on the whole face (the others give no
        // K_c entries).
        int components[3];
        int n_components = 0;
        for (int a = 0; a < 3; ++a) {
          bool any = false;
          for (int j = 0; j < n; ++j) any = any || z[row[j]][a] != 0.0;
          if (any) components[n_components++] = a;
        }
        const mortar::Face<double> slave = mortar::gather_face(sf, coordinates);
        const double area = face_area(slave);
        mortar::FaceMatrices& fm = ws.fm;
        if (!needs_derivatives) {
          ws.values.resize(pairs.size());
          for (std::size_t p = 0; p < pairs.size(); ++p)
            mortar::pair_integrals(
                slave,
                mortar::gather_face(surfaces.master_faces[pairs[p].master_face], coordinates),
                surfaces.kind, pairs[p].points,
                std::span<const mortar::Vec3T<double>>(ws.face_normals.data(), n), ws.values[p]);
          mortar::face_matrices(sf.type, ws.values, removed, area, face_options, fm);
        } else {
          ++out.linearized_faces;
          ws.linearized.resize(pairs.size());
          ws.master_counts.resize(pairs.size());
          ws.master_nodes.clear();
          ws.master_slots.clear();
          bool all_linear = fem::order(sf.type) == 1;
          for (std::size_t p = 0; p < pairs.size(); ++p) {
            const mortar::FaceNodes& mf = surfaces.master_faces[pairs[p].master_face];
            ws.master_counts[p] = mf.n_nodes();
            all_linear = all_linear && fem::order(mf.type) == 1;
            for (int l = 0; l < mf.n_nodes(); ++l) {
              const auto it =
                  std::find(ws.master_nodes.begin(), ws.master_nodes.end(), mf.nodes[l]);
              ws.master_slots.push_back(static_cast<int>(it - ws.master_nodes.begin()));
              if (it == ws.master_nodes.end()) ws.master_nodes.push_back(mf.nodes[l]);
            }
          }
          const std::span<const Vec3> face_normals(ws.face_normals.data(), n);
          bool contracted = false;
          if (all_linear) {
            // Linear faces: fixed-size derivatives over the coordinates only; the normals enter
            // by hand in pair_integrals_linear. The points of every pair first: their Q values
            // give the face's coefficients A', so that R's derivatives are only accumulated
            // contracted with y_a = A'^T z_a (all K_c needs of them).
            const mortar::Face<mortar::AD24> s_fx =
                mortar::seed_face_fixed<mortar::linear_pair_derivatives>(slave, 0);
            ws.master_fx.resize(pairs.size());
            ws.point_counts.resize(pairs.size());
            const std::size_t per_pair = static_cast<std::size_t>(mortar::max_points(
                options.points.segment, fem::CellType::quad4, fem::CellType::quad4));
            if (ws.fixed_points.size() < per_pair * pairs.size())
              ws.fixed_points.resize(per_pair * pairs.size());
            mortar::FaceMatrix<double> Q = mortar::FaceMatrix<double>::Zero(n, n), Qp;
            for (std::size_t p = 0; p < pairs.size(); ++p) {
              const mortar::Face<double> master =
                  mortar::gather_face(surfaces.master_faces[pairs[p].master_face], coordinates);
              ws.master_fx[p] =
                  mortar::seed_face_fixed<mortar::linear_pair_derivatives>(master, 3 * n);
              mortar::SegmentStatus status = mortar::SegmentStatus::ok;
              const int n_points = mortar::integrate_pair_linear(
                  s_fx, ws.master_fx[p], options.points.segment,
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
            contracted = mortar::face_coefficients(sf.type, Q, removed, area, face_options, A);
            if (contracted) {
              ws.z_rows.resize(static_cast<std::size_t>(n_components) * n);
              ws.y_rows.resize(static_cast<std::size_t>(n_components) * n);
              for (int ia = 0; ia < n_components; ++ia)
                for (int j = 0; j < n; ++j) {
                  ws.z_rows[ia * n + j] = z[row[j]][components[ia]];
                  double y = 0.0;
                  for (int i = 0; i < n; ++i) y += A(i, j) * z[row[i]][components[ia]];
                  ws.y_rows[ia * n + j] = y;
                }
            }
            const mortar::LinearContraction y_contraction{n_components, ws.y_rows};
            for (std::size_t p = 0; p < pairs.size(); ++p)
              mortar::pair_integrals_linear(
                  s_fx, ws.master_fx[p], surfaces.kind,
                  std::span<const mortar::MortarPoint<mortar::AD24>>(
                      ws.fixed_points.data() + p * per_pair, ws.point_counts[p]),
                  face_normals, ws.linearized[p], contracted ? &y_contraction : nullptr);
          } else {
            for (std::size_t p = 0; p < pairs.size(); ++p) {
              const mortar::FaceNodes& mf = surfaces.master_faces[pairs[p].master_face];
              const mortar::Face<double> master = mortar::gather_face(mf, coordinates);
              if (fem::order(sf.type) == 1 && fem::order(mf.type) == 1) {
                const mortar::Face<mortar::AD24> s_fx =
                    mortar::seed_face_fixed<mortar::linear_pair_derivatives>(slave, 0);
                const mortar::Face<mortar::AD24> m_fx =
                    mortar::seed_face_fixed<mortar::linear_pair_derivatives>(master, 3 * n);
                mortar::SegmentStatus status = mortar::SegmentStatus::ok;
                const int n_points = mortar::integrate_pair_linear(
                    s_fx, m_fx, options.points.segment, std::span(ws.fixed_points), &status);
                if (status == mortar::SegmentStatus::projection_failed) ++out.projection_failures;
                mortar::pair_integrals_linear(s_fx, m_fx, surfaces.kind,
                                              std::span<const mortar::MortarPoint<mortar::AD24>>(
                                                  ws.fixed_points.data(), n_points),
                                              face_normals, ws.linearized[p]);
                continue;
              }
              if (ws.ad_points.empty()) ws.ad_points.resize(static_cast<std::size_t>(n_points_max));
              const int n_d = 3 * (2 * n + mf.n_nodes());
              const mortar::Face<mortar::AD> s_ad = mortar::seed_face(slave, 0, n_d);
              const mortar::Face<mortar::AD> m_ad = mortar::seed_face(master, 3 * n, n_d);
              mortar::seed_normals(face_normals, 3 * (n + mf.n_nodes()), n_d,
                                   std::span(ws.ad_normals));
              mortar::SegmentStatus status = mortar::SegmentStatus::ok;
              const int n_points = mortar::integrate_pair(s_ad, m_ad, options.points.segment,
                                                          std::span(ws.ad_points), &status);
              if (status == mortar::SegmentStatus::projection_failed) ++out.projection_failures;
              mortar::pair_integrals(
                  s_ad, m_ad, surfaces.kind,
                  std::span<const mortar::MortarPoint<mortar::AD>>(ws.ad_points.data(), n_points),
                  std::span<const mortar::Vec3T<mortar::AD>>(ws.ad_normals.data(), n),
                  ws.linearized[p]);
            }
          }
          const mortar::LinearContraction z_contraction{n_components, ws.z_rows};
          mortar::face_matrices(sf.type, ws.linearized, ws.master_counts, removed, area,
                                face_options, fm, ws.master_slots,
                                contracted ? &z_contraction : nullptr);
        }
        if (fm.status != mortar::FaceStatus::ok) continue;

        // Values.
        for (int j = 0; j < n; ++j) {
          out.gap.push_back({row[j], fm.gap(j)});
          for (int k = 0; k < n; ++k)
            if (fm.D(j, k) != 0.0) out.td.emplace_back(row[j], local[k], fm.D(j, k));
          for (std::size_t p = 0; p < pairs.size(); ++p) {
            const mortar::FaceNodes& mf = surfaces.master_faces[pairs[p].master_face];
            for (int l = 0; l < mf.n_nodes(); ++l)
              if (fm.M[p](j, l) != 0.0)
                out.tm.emplace_back(row[j], surfaces.master_local(mf.nodes[l]), fm.M[p](j, l));
          }
        }
        if (!needs_derivatives) continue;

        // Derivatives: the face's variables -> global dofs (normals chained through their
        // derivatives).
        const int nv = fm.n_variables;
        std::vector<Index>& variable_dof = ws.variable_dof;
        variable_dof.assign(static_cast<std::size_t>(nv), -1);
        for (int v = 0; v < 3 * n; ++v) variable_dof[v] = 3 * sf.nodes[v / 3] + v % 3;
        for (int v = 6 * n; v < nv; ++v)
          variable_dof[v] = 3 * ws.master_nodes[(v - 6 * n) / 3] + (v - 6 * n) % 3;
        // Gap rows of the face's nodes. The normal components' part is chained through the
        // normals' derivative blocks and summed per node before it is written (the normals of
        // neighbouring face nodes share most of their nodes).
        bool any_gap_row = false;
        for (int j = 0; j < n; ++j) any_gap_row = any_gap_row || linearize[row[j]];
        if (any_gap_row) {
          ws.normal_nodes.clear();
          ws.block_slot.clear();
          ws.block_offset.assign(static_cast<std::size_t>(n) + 1, 0);
          for (int k = 0; k < n; ++k) {
            for (const mortar::NormalDerivative& nd : normal_blocks(local[k])) {
              const auto it = std::find(ws.normal_nodes.begin(), ws.normal_nodes.end(), nd.of);
              ws.block_slot.push_back(static_cast<int>(it - ws.normal_nodes.begin()));
              if (it == ws.normal_nodes.end()) ws.normal_nodes.push_back(nd.of);
            }
            ws.block_offset[k + 1] = static_cast<int>(ws.block_slot.size());
          }
          ws.slot_value.resize(3 * ws.normal_nodes.size());
          ws.slot_used.resize(ws.normal_nodes.size());
        }
        for (int j = 0; j < n; ++j) {
          const Index jl = row[j];
          if (!linearize[jl]) continue;
          std::fill(ws.slot_value.begin(), ws.slot_value.end(), 0.0);
          std::fill(ws.slot_used.begin(), ws.slot_used.end(), char{0});
          for (int v = 0; v < nv; ++v) {
            const double d = fm.dgap[static_cast<std::size_t>(v) * n + j];
            if (d == 0.0) continue;
            if (v >= 3 * n && v < 6 * n) {  // a normal component of face node k
              const int k = (v - 3 * n) / 3, c = (v - 3 * n) % 3;
              const std::span<const mortar::NormalDerivative> blocks = normal_blocks(local[k]);
              for (std::size_t i = 0; i < blocks.size(); ++i) {
                const int slot = ws.block_slot[ws.block_offset[k] + i];
                for (int b = 0; b < 3; ++b)
                  if (blocks[i].block(c, b) != 0.0) {
                    ws.slot_value[3 * slot + b] += d * blocks[i].block(c, b);
                    ws.slot_used[slot] = 1;
                  }
              }
            } else {
              out.dgap.push_back({jl, variable_dof[v], d});
            }
          }
          for (std::size_t slot = 0; slot < ws.normal_nodes.size(); ++slot) {
            if (!ws.slot_used[slot]) continue;
            for (int b = 0; b < 3; ++b)
              if (ws.slot_value[3 * slot + b] != 0.0)
                out.dgap.push_back(
                    {jl, 3 * ws.normal_nodes[slot] + b, ws.slot_value[3 * slot + b]});
          }
        }
        // K_c: slave rows d(D^N^T z) = (dD T^-T)^T z, master rows -(dM)^T z.
        const bool transformed = mortar::uses_transformation(surfaces.kind, sf.type);
        const mortar::FaceMatrix<double> Tit =
            transformed ? transformation(sf.type) : mortar::FaceMatrix<double>();
        const int n2 = n * n;
        if (n_components == 0) continue;
        mortar::FaceMatrix<double> dDN;
        for (int v = 0; v < nv; ++v) {
          if (v >= 3 * n && v < 6 * n) continue;  // D and M do not depend on the normals
          const Index col = variable_dof[v];
          const Eigen::Map<const mortar::FaceMatrix<double>> dD(
              fm.dD.data() + static_cast<std::size_t>(v) * n2, n, n);
          if (transformed)
            dDN = dD * Tit;
          else
            dDN = dD;
          for (int k = 0; k < n; ++k)
            for (int ia = 0; ia < n_components; ++ia) {
              const int a = components[ia];
              double s = 0.0;
              for (int j = 0; j < n; ++j) s += z[row[j]][a] * dDN(j, k);
              if (s != 0.0) out.K_c.emplace_back(3 * sf.nodes[k] + a, col, s);
            }
          // Master rows, summed per distinct master node of the face.
          ws.master_rows.assign(ws.master_nodes.size() * n_components, 0.0);
          const int* slot = ws.master_slots.data();
          for (std::size_t p = 0; p < pairs.size(); ++p) {
            const int nmp = ws.master_counts[p];
            if (!fm.dMz.empty()) {  // contracted: z_a^T dM directly
              const double* dMz =
                  fm.dMz[p].data() + static_cast<std::size_t>(v) * nmp * n_components;
              for (int l = 0; l < nmp; ++l, ++slot)
                for (int ia = 0; ia < n_components; ++ia)
                  ws.master_rows[*slot * n_components + ia] -= dMz[l * n_components + ia];
              continue;
            }
            const Eigen::Map<const mortar::CouplingMatrix<double>> dM(
                fm.dM[p].data() + static_cast<std::size_t>(v) * n * nmp, n, nmp);
            for (int l = 0; l < nmp; ++l, ++slot)
              for (int ia = 0; ia < n_components; ++ia) {
                const int a = components[ia];
                double s = 0.0;
                for (int j = 0; j < n; ++j) s += z[row[j]][a] * dM(j, l);
                ws.master_rows[*slot * n_components + ia] -= s;
              }
          }
          for (std::size_t u = 0; u < ws.master_nodes.size(); ++u)
            for (int ia = 0; ia < n_components; ++ia) {
              const double s = ws.master_rows[u * n_components + ia];
              if (s != 0.0) out.K_c.emplace_back(3 * ws.master_nodes[u] + components[ia], col, s);
            }
        }
      } catch (const Error& e) {
        error.record(f, e.what());
      }
    }
  }
  // Merge in thread order (= face order) into the first thread's output; with several processes
  // their outputs are then exchanged (options.share), which every process must take part in, also
  // when its own face loop failed.
  FaceLoopOutput& merged = outputs[0];
  if (!failure && !error.message.empty()) {
    if (!options.share.exchange) error.rethrow();
    failure = error.message;
  }
  if (!failure) {
    std::size_t n_td = 0, n_tm = 0, n_kc = 0, n_gap = 0, n_dgap = 0;
    for (const FaceLoopOutput& o : outputs) {
      n_td += o.td.size();
      n_tm += o.tm.size();
      n_kc += o.K_c.size();
      n_gap += o.gap.size();
      n_dgap += o.dgap.size();
    }
    merged.td.reserve(n_td);
    merged.tm.reserve(n_tm);
    merged.K_c.reserve(n_kc);
    merged.gap.reserve(n_gap);
    merged.dgap.reserve(n_dgap);
    for (std::size_t t = 1; t < outputs.size(); ++t) {
      merged.append(outputs[t]);
      outputs[t].clear();
    }
  }
  if (options.share.exchange) failure = options.share.exchange(failure, merged, g.statistics);
  if (failure) throw Error(*failure);
  std::vector<Triplet>& td = merged.td;
  std::vector<Triplet>& tm = merged.tm;
  {
    // The merged stiffness buffer goes back to g (no copy).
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
  }
  // Line and point rows.
  std::vector<Triplet>& tf = workspace.tf;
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
}

}  // namespace mortise::contact
