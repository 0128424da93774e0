#include "mortise/contact/contact_geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "mortise/base/error.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mortar/multiplier_basis.h"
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

}  // namespace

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

TransformedForces::TransformedForces(const ContactSurfaces& s)
    : s_(s), scale_(s.n_slave(), 1.0), edge_of_(s.n_slave(), -1) {
  for (std::size_t e = 0; e < s.edges.size(); ++e) {
    scale_[s.edges[e].mid] = 1.0 / (1.0 - 2.0 * s.edges[e].alpha);
    edge_of_[s.edges[e].mid] = static_cast<int>(e);
  }
}

RowMatrix untransformed_D(const ContactSurfaces& s, const ContactGeometry& g) {
  const TransformedForces transformed(s);
  std::vector<Triplet> t;
  for (Index j = 0; j < g.D_matrix.outerSize(); ++j)
    for (RowMatrix::InnerIterator it(g.D_matrix, j); it; ++it)
      transformed.distribute(it.col(), it.value(),
                             [&](Index i, double v) { t.emplace_back(j, i, v); });
  RowMatrix DN(s.n_slave(), s.n_slave());
  DN.setFromTriplets(t.begin(), t.end());
  return DN;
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

}  // namespace mortise::contact
