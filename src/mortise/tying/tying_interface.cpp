#include "mortise/tying/tying_interface.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "mortise/base/error.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mortar/boundary_modification.h"
#include "mortise/mortar/interface_points.h"

namespace mortise::tying {

std::string_view name(CrosspointTreatment treatment) {
  switch (treatment) {
    case CrosspointTreatment::automatic:
      return "auto";
    case CrosspointTreatment::none:
      return "none";
  }
  return "?";
}

namespace {

using Triplet = Eigen::Triplet<double, Index>;

double mean_edge_length(std::span<const mortar::FaceNodes> faces, std::span<const double> x) {
  double sum = 0.0;
  Index count = 0;
  for (const mortar::FaceNodes& f : faces) {
    const int nv = fem::n_vertices(f.type);
    for (int i = 0; i < nv; ++i) {
      const Index a = f.nodes[i], b = f.nodes[(i + 1) % nv];
      sum += (Eigen::Map<const Vec3>(&x[3 * a]) - Eigen::Map<const Vec3>(&x[3 * b])).norm();
      ++count;
    }
  }
  return count ? sum / count : 0.0;
}

/// A sparse row being accumulated: values over `n` columns with a list of touched ones.
struct SparseAccumulator {
  std::vector<double> value;
  std::vector<Index> touched;
  std::vector<char> is_touched;
  explicit SparseAccumulator(Index n) : value(n, 0.0), is_touched(n, 0) {}
  void add(Index c, double v) {
    if (!is_touched[c]) {
      is_touched[c] = 1;
      touched.push_back(c);
    }
    value[c] += v;
  }
  void clear() {
    for (Index c : touched) {
      value[c] = 0.0;
      is_touched[c] = 0;
    }
    touched.clear();
  }
};

}  // namespace

int exact_degree(std::span<const mortar::FaceNodes> slave_faces,
                 std::span<const mortar::FaceNodes> master_faces) {
  return mortar::exact_cell_degree(slave_faces, master_faces);
}

std::vector<Index> surface_nodes(const mesh::Mesh& mesh,
                                 std::span<const mesh::SideSet* const> sets) {
  std::vector<Index> nodes;
  for (const mesh::SideSet* set : sets) {
    const auto n = mesh.side_set_nodes(*set);
    nodes.insert(nodes.end(), n.begin(), n.end());
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

std::vector<mortar::FaceNodes> faces_of(const mesh::Mesh& mesh,
                                        std::span<const mesh::SideSet* const> sets) {
  return mesh::extract_surface(mesh, sets).faces;
}

TyingInterface build_tying_interface(const mesh::Mesh& mesh, const TyingSpec& spec,
                                     std::span<const Index> constrained_elsewhere) {
  TyingInterface ti;
  ti.name = spec.name;
  ti.slave_faces = faces_of(mesh, spec.slave);
  ti.master_faces = faces_of(mesh, spec.master);
  const std::span<const double> x(mesh.coordinates);
  MORTISE_CHECK(!spec.condense || spec.multiplier == mortar::MultiplierKind::dual,
                "interface '{}': condensation needs dual multipliers (with standard multipliers "
                "D^-1 M is dense); use `solution: saddle_point`",
                spec.name);
  ti.mean_slave_size = mean_edge_length(ti.slave_faces, x);
  ti.mean_master_size = mean_edge_length(ti.master_faces, x);

  // Integration points of every overlapping pair.
  mortar::InterfacePointsOptions points_options;
  points_options.segment.degree = spec.integration_degree > 0
                                      ? spec.integration_degree
                                      : exact_degree(ti.slave_faces, ti.master_faces);
  points_options.search = spec.search;
  mortar::MortarMatricesOptions options;
  if (spec.exchange) {
    options.share.faces =
        mortar::FaceRange::share(ti.slave_faces.size(), spec.process, spec.processes);
    options.share.exchange = spec.exchange;
  }
  mortar::InterfacePoints points;
  try {
    mortar::integrate_interface(ti.slave_faces, ti.master_faces, x, points_options, points, {},
                                options.share.faces);
  } catch (const Error& e) {
    if (!spec.exchange) throw;
    mortar::MortarFaceLoopOutput none;  // the other processes wait in the exchange
    throw Error(spec.exchange(std::string(e.what()), none).value_or(e.what()));
  }

  // Nodes without multiplier.
  if (spec.crosspoints == CrosspointTreatment::automatic) {
    mortar::RemovedNodes removed = mortar::find_removed_nodes(ti.slave_faces, constrained_elsewhere,
                                                              spec.explicit_no_multiplier);
    ti.removed = std::move(removed.nodes);
  } else {
    ti.removed = spec.explicit_no_multiplier;
    std::sort(ti.removed.begin(), ti.removed.end());
    ti.removed.erase(std::unique(ti.removed.begin(), ti.removed.end()), ti.removed.end());
  }
  options.kind = spec.multiplier;
  ti.matrices = mortar::assemble_mortar_matrices(ti.slave_faces, ti.master_faces, x, points.pairs,
                                                 ti.removed, options);
  ti.faces_without_multiplier = ti.matrices.faces_without_multiplier();
  const mortar::MortarMatrices& mm = ti.matrices;
  const Index ns = mm.n_slave(), nm = mm.n_master();

  // Kept rows, and the coverage of every kept node.
  std::vector<Index> row_of(ns, -1);
  for (Index j = 0; j < ns; ++j)
    if (mm.has_multiplier[j]) {
      row_of[j] = static_cast<Index>(ti.kept.size());
      ti.kept.push_back(mm.slave_nodes[j]);
    }
  const Index nk = static_cast<Index>(ti.kept.size());
  for (Index j = 0; j < ns; ++j) {
    if (!mm.has_multiplier[j]) continue;
    const double djj = mm.d.coeff(j, j);
    const double full = mm.full_integrals[j];
    if (djj > 1e-10 * std::abs(full) && djj > 0.0) continue;
    const Index g = mm.slave_nodes[j];
    fail(
        "interface '{}': slave node {} at ({:.6g}, {:.6g}, {:.6g}) is not covered by the master "
        "side (the master faces overlap its multiplier's support over {:.3g} of {:.3g}); check "
        "that the slave and master side sets face each other (a gap up to the search margin, "
        "{} x the face size + {}, is accepted), or exclude the node with `no_multiplier`",
        spec.name, g, x[3 * g], x[3 * g + 1], x[3 * g + 2], std::max(djj, 0.0), full,
        spec.search.relative_enlargement, spec.search.gap);
  }

  // G = D T^-T (closed-form inverse of the quadratic transformation), -M on the master columns.
  const std::vector<mortar::EdgeTransformation> edges =
      mortar::edge_transformations(mm, ti.slave_faces);
  std::vector<double> scale(ns, 1.0);
  std::vector<int> edge_of(ns, -1);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    scale[edges[e].mid] = 1.0 / (1.0 - 2.0 * edges[e].alpha);
    edge_of[edges[e].mid] = static_cast<int>(e);
  }
  std::vector<Triplet> triplets;
  triplets.reserve(mm.d.nonZeros() * 2 + mm.m.nonZeros());
  for (Index j = 0; j < ns; ++j) {
    const Index r = row_of[j];
    if (r < 0) continue;
    for (mortar::SparseMatrix::InnerIterator it(mm.d, j); it; ++it) {
      const Index i = it.col();
      triplets.emplace_back(r, i, it.value() * scale[i]);
      if (edge_of[i] >= 0) {
        const mortar::EdgeTransformation& et = edges[edge_of[i]];
        const double c = -it.value() * et.alpha / (1.0 - 2.0 * et.alpha);
        triplets.emplace_back(r, et.vertex[0], c);
        triplets.emplace_back(r, et.vertex[1], c);
      }
    }
    for (mortar::SparseMatrix::InnerIterator it(mm.m, j); it; ++it)
      triplets.emplace_back(r, ns + it.col(), -it.value());
  }
  ti.G.resize(nk, ns + nm);
  ti.G.setFromTriplets(triplets.begin(), triplets.end());
  ti.G.prune(0.0);
  ti.columns = mm.slave_nodes;
  ti.columns.insert(ti.columns.end(), mm.master_nodes.begin(), mm.master_nodes.end());
  ti.kept_column.resize(nk);
  for (Index j = 0; j < ns; ++j)
    if (row_of[j] >= 0) ti.kept_column[row_of[j]] = j;
  for (Index j = 0; j < ns; ++j)
    if (mm.has_multiplier[j]) ti.slave_area += mm.d.row(j).sum();

  // Saddle point: the multipliers are unknowns of the system; nothing to solve here.
  if (!spec.condense) return ti;

  // Solving order of the kept-kept block: row r depends on the kept columns c != r it touches
  // (only near transformed quadratic edges). Kahn's algorithm; a cycle means no triangular
  // order exists.
  std::vector<std::vector<Index>> dependents(nk);
  std::vector<Index> n_dependencies(nk, 0);
  for (Index r = 0; r < nk; ++r)
    for (RowMatrix::InnerIterator it(ti.G, r); it; ++it) {
      const Index c = it.col() < ns ? row_of[it.col()] : -1;
      if (c < 0 || c == r) continue;
      dependents[c].push_back(r);
      ++n_dependencies[r];
    }
  for (Index r = 0; r < nk; ++r)
    if (n_dependencies[r] == 0) ti.solve_order.push_back(r);
  for (std::size_t k = 0; k < ti.solve_order.size(); ++k)
    for (Index d : dependents[ti.solve_order[k]])
      if (--n_dependencies[d] == 0) ti.solve_order.push_back(d);
  MORTISE_CHECK(static_cast<Index>(ti.solve_order.size()) == nk,
                "interface '{}': the constraint rows couple the multiplier nodes cyclically "
                "(unusual `no_multiplier` choices on quadratic faces); use `solution: "
                "saddle_point`",
                spec.name);

  // Condensation: d_r = -(G_r,other + sum_c G_rc P_c) / G_rr in solving order, sparse.
  std::vector<std::vector<std::pair<Index, double>>> P(nk);  // (column, coefficient)
  SparseAccumulator acc(ns + nm);
  for (Index r : ti.solve_order) {
    const Index self = ti.kept_column[r];
    double diagonal = 0.0;
    for (RowMatrix::InnerIterator it(ti.G, r); it; ++it) {
      const Index c = it.col();
      if (c == self) {
        diagonal = it.value();
      } else if (c < ns && row_of[c] >= 0) {
        for (const auto& [col, coefficient] : P[row_of[c]]) acc.add(col, -it.value() * coefficient);
      } else {
        acc.add(c, -it.value());
      }
    }
    double scale_max = 0.0;
    for (Index c : acc.touched) scale_max = std::max(scale_max, std::abs(acc.value[c]));
    std::sort(acc.touched.begin(), acc.touched.end());
    for (Index c : acc.touched) {
      const double p = acc.value[c] / diagonal;
      if (std::abs(acc.value[c]) > 1e-15 * scale_max) {
        P[r].emplace_back(c, p);
        ti.ties.push_back({ti.kept[r], ti.columns[c], p});
      }
    }
    acc.clear();
  }
  return ti;
}

std::vector<double> TyingInterface::jumps(std::span<const double> u) const {
  const Index nk = static_cast<Index>(kept.size());
  std::vector<double> out(3 * nk, 0.0);
  for (Index r = 0; r < nk; ++r) {
    double diagonal = 0.0;
    for (RowMatrix::InnerIterator it(G, r); it; ++it) {
      const Index node = columns[it.col()];
      if (it.col() == kept_column[r]) diagonal = it.value();
      for (int k = 0; k < 3; ++k) out[3 * r + k] += it.value() * u[3 * node + k];
    }
    for (int k = 0; k < 3; ++k) out[3 * r + k] /= diagonal;
  }
  return out;
}

std::vector<double> TyingInterface::multipliers(std::span<const double> R) const {
  MORTISE_CHECK(solve_order.size() == kept.size(),
                "interface '{}': multipliers from the residual need the condensed form", name);
  // G_KK^T z = -R_K in reverse solving order: equation c involves z_c and the z_r of the rows
  // r that depend on c, which come later in the solving order.
  const Index nk = static_cast<Index>(kept.size());
  std::vector<Index> row_of_column(columns.size(), -1);
  for (Index r = 0; r < nk; ++r) row_of_column[kept_column[r]] = r;
  std::vector<std::vector<std::pair<Index, double>>> by_column(nk);  // (row, G_rc)
  for (Index r = 0; r < nk; ++r)
    for (RowMatrix::InnerIterator it(G, r); it; ++it) {
      const Index c = row_of_column[it.col()];
      if (c >= 0) by_column[c].emplace_back(r, it.value());
    }
  std::vector<double> z(3 * nk, 0.0);
  for (auto it = solve_order.rbegin(); it != solve_order.rend(); ++it) {
    const Index c = *it;
    double diagonal = 0.0;
    double rhs[3] = {-R[3 * kept[c]], -R[3 * kept[c] + 1], -R[3 * kept[c] + 2]};
    for (const auto& [r, g] : by_column[c]) {
      if (r == c) {
        diagonal = g;
        continue;
      }
      for (int k = 0; k < 3; ++k) rhs[k] -= g * z[3 * r + k];
    }
    for (int k = 0; k < 3; ++k) z[3 * c + k] = rhs[k] / diagonal;
  }
  return z;
}

Vec3 TyingInterface::slave_force(std::span<const double> z) const {
  Vec3 f = Vec3::Zero();
  const Index n_slave_columns = matrices.n_slave();
  for (Index r = 0; r < G.rows(); ++r)
    for (RowMatrix::InnerIterator it(G, r); it; ++it)
      if (it.col() < n_slave_columns)
        for (int k = 0; k < 3; ++k) f[k] += it.value() * z[3 * r + k];
  // The constraint adds G^T z to the residual R = f_int - f_ext: the force it exerts is -G^T z.
  return -f;
}

void TyingInterface::add_residual_forces(std::span<const double> z, std::span<double> f) const {
  MORTISE_CHECK(z.size() == 3 * static_cast<std::size_t>(G.rows()),
                "internal error: interface '{}' has {} multiplier nodes, got {} values", name,
                G.rows(), z.size());
  for (Index r = 0; r < G.rows(); ++r)
    for (RowMatrix::InnerIterator it(G, r); it; ++it) {
      const std::size_t node = static_cast<std::size_t>(columns[it.col()]);
      for (int k = 0; k < 3; ++k) f[3 * node + k] += it.value() * z[3 * r + k];
    }
}

}  // namespace mortise::tying
