// Assembly of the mortar matrices D, M, the dual tying projection and the weighted gap
// (mortar_matrices.h).
#include "mortise/mortar/mortar_matrices.h"

#include <algorithm>
#include <map>
#include <utility>

#include "mortise/fem/reference_cell.h"
#include "mortise/fem/shape_functions.h"
#include "mortise/mortar/pair_integrals.h"

namespace mortise::mortar {

namespace {

using Triplet = Eigen::Triplet<double, Index>;

std::vector<Index> sorted_nodes(std::span<const FaceNodes> faces) {
  std::vector<Index> out;
  for (const FaceNodes& f : faces)
    out.insert(out.end(), f.nodes.begin(), f.nodes.begin() + f.n_nodes());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Index local_index(const std::vector<Index>& sorted, Index global) {
  const auto it = std::lower_bound(sorted.begin(), sorted.end(), global);
  return (it != sorted.end() && *it == global) ? static_cast<Index>(it - sorted.begin()) : -1;
}

/// Throws if xi lies outside the reference domain of t by more than tol.
void check_parameters(fem::CellType t, const double* xi, const char* side, Index face) {
  constexpr double tol = 0.05;
  const bool inside = fem::shape(t) == fem::Shape::triangle
                          ? (xi[0] >= -tol && xi[1] >= -tol && xi[0] + xi[1] <= 1 + tol)
                          : (std::abs(xi[0]) <= 1 + tol && std::abs(xi[1]) <= 1 + tol);
  MORTISE_CHECK(inside,
                "internal error in the mortar integration: {} parameters ({:.9g}, {:.9g}) lie far "
                "outside {} face {}",
                side, xi[0], xi[1], fem::name(t), face);
}

void check_pair(const PairPoints& pair, std::size_t n_slave_faces, std::size_t n_master_faces) {
  MORTISE_CHECK(pair.slave_face >= 0 && static_cast<std::size_t>(pair.slave_face) < n_slave_faces &&
                    pair.master_face >= 0 &&
                    static_cast<std::size_t>(pair.master_face) < n_master_faces,
                "assemble_mortar_matrices: pair (slave face {}, master face {}) out of range ({} "
                "slave, {} master faces)",
                pair.slave_face, pair.master_face, n_slave_faces, n_master_faces);
}

}  // namespace

Index MortarMatrices::slave_local(Index global) const {
  return local_index(slave_nodes, global);
}

Index MortarMatrices::master_local(Index global) const {
  return local_index(master_nodes, global);
}

std::vector<Index> MortarMatrices::faces_without_multiplier() const {
  std::vector<Index> out;
  for (std::size_t f = 0; f < face_status.size(); ++f)
    if (face_status[f] == FaceModification::all_removed) out.push_back(static_cast<Index>(f));
  return out;
}

MortarMatrices assemble_mortar_matrices(std::span<const FaceNodes> slave_faces,
                                        std::span<const FaceNodes> master_faces,
                                        std::span<const double> coordinates,
                                        std::span<const PairPoints> pairs,
                                        std::span<const Index> removed_nodes,
                                        const MortarMatricesOptions& options) {
  MortarMatrices mm;
  mm.kind = options.kind;
  mm.slave_nodes = sorted_nodes(slave_faces);
  mm.master_nodes = sorted_nodes(master_faces);
  for (const FaceNodes& f : slave_faces) check_slave_face_type(f.type, "assemble_mortar_matrices");
  for (const FaceNodes& f : master_faces) check_slave_face_type(f.type, "assemble_mortar_matrices");
  const Index n_coordinate_nodes = static_cast<Index>(coordinates.size() / 3);
  MORTISE_CHECK(mm.slave_nodes.empty() ||
                    (mm.slave_nodes.front() >= 0 && mm.slave_nodes.back() < n_coordinate_nodes),
                "assemble_mortar_matrices: slave node ids [{}, {}] outside the {} coordinate nodes",
                mm.slave_nodes.empty() ? 0 : mm.slave_nodes.front(),
                mm.slave_nodes.empty() ? 0 : mm.slave_nodes.back(), n_coordinate_nodes);
  std::vector<Index> removed(removed_nodes.begin(), removed_nodes.end());
  std::sort(removed.begin(), removed.end());
  removed.erase(std::unique(removed.begin(), removed.end()), removed.end());
  mm.has_multiplier.assign(mm.slave_nodes.size(), 1);
  for (Index g : removed) {
    const Index l = mm.slave_local(g);
    if (l >= 0) mm.has_multiplier[l] = 0;
  }
  for (const PairPoints& p : pairs) check_pair(p, slave_faces.size(), master_faces.size());

  // Pairs of each slave face (any input order).
  const std::size_t n_faces = slave_faces.size();
  std::vector<std::vector<std::size_t>> face_pairs(n_faces);
  for (std::size_t p = 0; p < pairs.size(); ++p) face_pairs[pairs[p].slave_face].push_back(p);

  mm.bases.resize(n_faces);
  mm.face_status.assign(n_faces, FaceModification::unchanged);
  mm.coverage.assign(n_faces, FaceStatus::uncovered);
  mm.full_integrals.assign(mm.slave_nodes.size(), 0.0);
  FaceMatricesOptions face_options;
  face_options.kind = options.kind;
  face_options.distribution = options.distribution;
  face_options.sliver_fraction = options.sliver_fraction;
  // Several processes: the face loop runs over this process's faces (the full integrals, cheap
  // and per node, over all of them), and the outputs are exchanged.
  const Index first_face = options.share.faces.first(n_faces),
              end_face = options.share.faces.last(n_faces);
  MortarFaceLoopOutput out;
  std::vector<Triplet>& td = out.td;
  std::vector<Triplet>& tm = out.tm;
  out.faces.resize(static_cast<std::size_t>(end_face - first_face));
  std::vector<PairIntegrals<double>> integrals;
  FaceMatrices fm;
  std::vector<double> x(3 * fem::max_face_nodes);
  std::optional<std::string> failure;
  for (std::size_t f = 0; f < n_faces; ++f) {
    const FaceNodes& face = slave_faces[f];
    const int n = face.n_nodes();
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) x[3 * i + c] = coordinates[3 * face.nodes[i] + c];
    const std::span<const double> xf(x.data(), 3 * n);
    FaceVector<double> node_integrals;
    FaceMatrix<double> unused;
    face_integrals<double>(face.type, options.kind, xf, node_integrals, unused);
    Index sl[fem::max_face_nodes];
    for (int i = 0; i < n; ++i) {
      sl[i] = mm.slave_local(face.nodes[i]);
      mm.full_integrals[sl[i]] += node_integrals(i);
    }
    const Index fi = static_cast<Index>(f);
    if (fi < first_face || fi >= end_face || failure) continue;
    try {
      const Face<double> sf = gather_face(face, coordinates);
      integrals.resize(face_pairs[f].size());
      for (std::size_t k = 0; k < face_pairs[f].size(); ++k) {
        const PairPoints& pair = pairs[face_pairs[f][k]];
        for (const MortarPoint<double>& q : pair.points) {
          check_parameters(face.type, q.xi_slave, "slave", pair.slave_face);
          check_parameters(master_faces[pair.master_face].type, q.xi_master, "master",
                           pair.master_face);
        }
        pair_integrals(sf, gather_face(master_faces[pair.master_face], coordinates), options.kind,
                       pair.points, std::span<const Vec3T<double>>(), integrals[k]);
      }
      const NodeMask mask = removed_mask(face, removed);
      face_matrices(face.type, integrals, mask, node_integrals.sum(), face_options, fm,
                    std::span<const double>(node_integrals.data(),
                                            static_cast<std::size_t>(node_integrals.size())));
      MortarFaceLoopOutput::Face& result = out.faces[static_cast<std::size_t>(fi - first_face)];
      result.modification = fm.modification;
      result.coverage = fm.status;
      result.n = static_cast<int>(fm.A.rows());
      Eigen::Map<Eigen::MatrixXd>(result.A, result.n, result.n) = fm.A;
      if (fm.status != FaceStatus::ok) continue;
      for (int j = 0; j < n; ++j) {
        if (!mm.has_multiplier[sl[j]]) continue;
        for (int k = 0; k < n; ++k)
          if (fm.D(j, k) != 0.0) td.emplace_back(sl[j], sl[k], fm.D(j, k));
        for (std::size_t p = 0; p < face_pairs[f].size(); ++p) {
          const FaceNodes& mf = master_faces[pairs[face_pairs[f][p]].master_face];
          for (int l = 0; l < mf.n_nodes(); ++l)
            if (fm.M[p](j, l) != 0.0)
              tm.emplace_back(sl[j], mm.master_local(mf.nodes[l]), fm.M[p](j, l));
        }
      }
    } catch (const Error& e) {
      if (!options.share.exchange) throw;
      failure = e.what();
    }
  }
  // The faces of `out` start at this process's first face, or, exchanged, at face 0.
  Index out_first = first_face;
  if (options.share.exchange) {
    failure = options.share.exchange(failure, out);
    if (failure) throw Error(*failure);
    MORTISE_CHECK(out.faces.size() == n_faces,
                  "internal error: the processes' face ranges give {} of {} slave faces",
                  out.faces.size(), n_faces);
    out_first = 0;
  }
  for (std::size_t k = 0; k < out.faces.size(); ++k) {
    const MortarFaceLoopOutput::Face& result = out.faces[k];
    const std::size_t f = static_cast<std::size_t>(out_first) + k;
    mm.bases[f] =
        MultiplierBasis<double>{slave_faces[f].type, options.kind,
                                Eigen::Map<const Eigen::MatrixXd>(result.A, result.n, result.n)};
    mm.face_status[f] = result.modification;
    mm.coverage[f] = result.coverage;
  }
  mm.d.resize(mm.n_slave(), mm.n_slave());
  mm.m.resize(mm.n_slave(), mm.n_master());
  mm.d.setFromTriplets(td.begin(), td.end());
  mm.m.setFromTriplets(tm.begin(), tm.end());
  return mm;
}

SparseMatrix dual_projection(const MortarMatrices& mm) {
  MORTISE_CHECK(
      mm.kind == MultiplierKind::dual,
      "dual_projection: the mortar matrices use standard multipliers (D is not diagonal)");
  const Index ns = mm.n_slave(), nm = mm.n_master();
  std::vector<Triplet> tp;
  for (Index j = 0; j < ns; ++j) {
    if (!mm.has_multiplier[j]) continue;
    const double djj = mm.d.coeff(j, j);
    MORTISE_CHECK(djj > 0.0,
                  "dual_projection: slave node {} (global {}) has D_jj = {:.3e} <= 0: it is not "
                  "covered by the master side (or the basis is wrong)",
                  j, mm.slave_nodes[j], djj);
    for (SparseMatrix::InnerIterator it(mm.m, j); it; ++it)
      tp.emplace_back(j, it.col(), it.value() / djj);
    for (SparseMatrix::InnerIterator it(mm.d, j); it; ++it)
      if (it.col() != j) tp.emplace_back(j, nm + it.col(), -it.value() / djj);
  }
  SparseMatrix p(ns, nm + ns);
  p.setFromTriplets(tp.begin(), tp.end());
  return p;
}

SparseMatrix slave_transformation(const MortarMatrices& mm,
                                  std::span<const FaceNodes> slave_faces) {
  std::map<std::pair<Index, Index>, double> entries;  // assigned, not summed: shared edges
  for (Index j = 0; j < mm.n_slave(); ++j) entries[{j, j}] = 1.0;
  for (const FaceNodes& f : slave_faces) {
    if (!uses_transformation(mm.kind, f.type)) continue;
    const double alpha = transformation_alpha(f.type);
    const int n_v = fem::n_vertices(f.type);
    for (int e = 0; e < fem::n_edges(f.type); ++e) {
      const std::span<const int> en = fem::edge_nodes(f.type, e);
      const Index mid = mm.slave_local(f.nodes[n_v + e]);
      entries[{mid, mid}] = 1.0 - 2.0 * alpha;
      entries[{mm.slave_local(f.nodes[en[0]]), mid}] = alpha;
      entries[{mm.slave_local(f.nodes[en[1]]), mid}] = alpha;
    }
  }
  std::vector<Triplet> t;
  for (const auto& [key, value] : entries) t.emplace_back(key.first, key.second, value);
  SparseMatrix out(mm.n_slave(), mm.n_slave());
  out.setFromTriplets(t.begin(), t.end());
  return out;
}

std::vector<EdgeTransformation> edge_transformations(const MortarMatrices& mm,
                                                     std::span<const FaceNodes> slave_faces) {
  std::map<Index, EdgeTransformation> edges;
  for (const FaceNodes& f : slave_faces) {
    const double alpha = uses_transformation(mm.kind, f.type) ? transformation_alpha(f.type) : 0.0;
    if (fem::order(f.type) != 2) continue;
    const int n_v = fem::n_vertices(f.type);
    for (int e = 0; e < fem::n_edges(f.type); ++e) {
      const std::span<const int> en = fem::edge_nodes(f.type, e);
      const Index mid = mm.slave_local(f.nodes[n_v + e]);
      const auto [it, inserted] = edges.try_emplace(mid);
      if (inserted) {
        it->second = {mid, {mm.slave_local(f.nodes[en[0]]), mm.slave_local(f.nodes[en[1]])}, alpha};
      } else {
        MORTISE_CHECK(it->second.alpha == alpha,
                      "slave edge node {} belongs to faces with different dual basis "
                      "transformations (alpha {} and {}): mixing {} with other quadratic face "
                      "types on one slave surface is not supported with dual multipliers",
                      mm.slave_nodes[mid], it->second.alpha, alpha, fem::name(f.type));
      }
    }
  }
  std::vector<EdgeTransformation> out;
  for (const auto& [mid, t] : edges)
    if (t.alpha != 0.0) out.push_back(t);
  return out;
}

std::vector<double> weighted_gap(const MortarMatrices& mm, std::span<const FaceNodes> slave_faces,
                                 std::span<const PairPoints> pairs,
                                 std::span<const double> gap_per_point) {
  std::size_t n_points = 0;
  for (const PairPoints& p : pairs) n_points += p.points.size();
  MORTISE_CHECK(gap_per_point.size() == n_points,
                "weighted_gap: {} gap values for {} mortar points", gap_per_point.size(), n_points);
  std::vector<double> g(mm.slave_nodes.size(), 0.0);
  std::size_t q_global = 0;
  for (const PairPoints& pair : pairs) {
    MORTISE_CHECK(
        pair.slave_face >= 0 && static_cast<std::size_t>(pair.slave_face) < slave_faces.size() &&
            static_cast<std::size_t>(pair.slave_face) < mm.bases.size(),
        "weighted_gap: slave face {} out of range ({} faces)", pair.slave_face, slave_faces.size());
    const FaceNodes& sf = slave_faces[pair.slave_face];
    const MultiplierBasis<double>& basis = mm.bases[pair.slave_face];
    for (const MortarPoint<double>& q : pair.points) {
      double phi[fem::max_face_nodes];
      multiplier_values(basis, q.xi_slave, phi);
      const double wg = q.weight * gap_per_point[q_global++];
      for (int j = 0; j < sf.n_nodes(); ++j) {
        const Index l = mm.slave_local(sf.nodes[j]);
        if (mm.has_multiplier[l]) g[l] += wg * phi[j];
      }
    }
  }
  return g;
}

}  // namespace mortise::mortar
