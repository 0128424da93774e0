#include "mortise/contact/contact_interface.h"

#include "mortise/contact/contact_law.h"
#include "mortise/contact/feature_coupling.h"
#include "mortise/contact/formulation.h"
#include "mortise/contact/geometric_gap.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "mortise/base/error.h"
#include "mortise/base/log.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mesh/topology.h"
#include "mortise/mortar/nodal_normals.h"

namespace mortise::contact {
namespace {

/// A slave node counts as covered by the master side (a candidate for the active set, its
/// weighted gap / D a gap) when D_jj exceeds `covered_fraction` of its D at full coverage (a
/// surface node: int Ntilde_j dA) or `covered_fraction` h^2 (line and point nodes, whose D is a
/// length or 1). Below it the node's support overlaps the master side in a sliver far from the
/// node, and weighted gap / D extrapolates the gap from that sliver to the node: -1500 for a
/// quad8 node 0.5 above the master (D = 1.5e-8), and about -1.5 for nodes 0.35-0.47 up the
/// faces beside crossed hex20 edges (D 1e-4 ... 7e-4 of h^2), which then became active.
constexpr double covered_fraction = 1e-2;

std::vector<mortar::FaceNodes> faces_of(const mesh::Mesh& mesh,
                                        std::span<const mesh::SideSet* const> sets) {
  return mesh::extract_surface(mesh, sets).faces;
}

std::string set_names(std::span<const mesh::SideSet* const> sets) {
  std::string out;
  for (const mesh::SideSet* s : sets) out += (out.empty() ? "'" : ", '") + s->name + "'";
  return out;
}

}  // namespace

ContactInterface::ContactInterface(const mesh::Mesh& mesh, const ContactSpec& spec,
                                   std::span<const unsigned char> prescribed)
    : name_(spec.name), solution_(spec.solution), mesh_(mesh) {
  MORTISE_CHECK(spec.solution == solver::ConstraintSolution::saddle_point ||
                    spec.multiplier == mortar::MultiplierKind::dual,
                "contact interface '{}': condensation needs dual multipliers; use `solution: "
                "saddle_point` with standard multipliers",
                name_);
  std::vector<mortar::FaceNodes> slave = faces_of(mesh, spec.slave);
  std::vector<mortar::FaceNodes> master = faces_of(mesh, spec.master);
  MORTISE_CHECK(!slave.empty() && !master.empty(),
                "contact interface '{}': a side set has no faces", name_);
  surfaces_ =
      make_contact_surfaces(std::move(slave), std::move(master), spec.multiplier, mesh.coordinates);
  // Slave and master must be different surfaces (self-contact is not supported yet).
  std::vector<Index> shared;
  std::set_intersection(surfaces_.slave_nodes.begin(), surfaces_.slave_nodes.end(),
                        surfaces_.master_nodes.begin(), surfaces_.master_nodes.end(),
                        std::back_inserter(shared));
  if (!shared.empty()) {
    const Index g = shared.front();
    fail(
        "contact interface '{}': the slave side {} and the master side {} share {} node(s) (e.g. "
        "node {} at ({:.6g}, {:.6g}, {:.6g})): contact of a surface with itself (self-contact) is "
        "not supported yet; slave and master must be surfaces of different bodies",
        name_, set_names(spec.slave), set_names(spec.master), shared.size(), g,
        mesh.coordinates[3 * g], mesh.coordinates[3 * g + 1], mesh.coordinates[3 * g + 2]);
  }
  const Index ns = surfaces_.n_slave();
  const double h = surfaces_.h;
  // Prescribed components (before the formulation: `auto` ignores features on symmetry
  // planes): zero the matching normal component (symmetry planes); a slave node
  // prescribed in every direction cannot take a contact force.
  prescribed_.assign(ns, 0);
  excluded_.assign(ns, 0);
  Index n_excluded = 0;
  for (Index j = 0; j < ns; ++j) {
    const Index g = surfaces_.slave_nodes[j];
    prescribed_[j] = g < static_cast<Index>(prescribed.size()) ? prescribed[g] : 0;
    surfaces_.normal_mask[j] = prescribed_[j];
    if (prescribed_[j] == 7) {
      excluded_[j] = 1;
      surfaces_.normal_mask[j] = 0;
      ++n_excluded;
    }
  }
  // Usually the rim of a slave side next to a moved face, far from the contact: a warning only
  // if one of them ends a step behind the master side (problem/run.cpp).
  if (n_excluded > 0)
    log::info(
        "  contact {}: {} slave node(s) have every displacement component prescribed; they take "
        "no contact force",
        name_, n_excluded);
  setup_formulation(mesh, spec);
  c_n_ = spec.settings.c_n.value_or(spec.reference_modulus / h);
  // Per class, c_n in the units of D_jj z_n / g_j: surface (D an area, z a pressure) c_n,
  // line (D a length, z a line load) c_n h, point (D = 1, z a force) c_n h^2.
  c_node_.resize(ns);
  for (Index j = 0; j < ns; ++j) {
    const int c = surfaces_.node_class[j];
    c_node_[j] = c_n_ * (c == 3 ? h * h : c == 2 ? h : 1.0);
  }
  tributary_ = tributary_areas(surfaces_, mesh.coordinates);  // reference configuration
  {
    // The edge transformation of quadratic faces for the nodal traction (ContactState), also
    // where the multipliers are standard.
    mortar::MortarMatrices numbering;
    numbering.kind = mortar::MultiplierKind::dual;
    numbering.slave_nodes = surfaces_.slave_nodes;
    area_edges_ = mortar::edge_transformations(numbering, surfaces_.slave_faces);
  }
  // D at full coverage: int Ntilde_j dA, Ntilde_v = N_v + alpha N_m at the vertices of a
  // transformed edge, Ntilde_m = (1 - 2 alpha) N_m at its mid node.
  full_D_ = tributary_;
  for (const mortar::EdgeTransformation& e : surfaces_.edges) {
    for (Index v : e.vertex) full_D_[v] += e.alpha * tributary_[e.mid];
    full_D_[e.mid] -= 2.0 * e.alpha * tributary_[e.mid];
  }
  initial_gap_ = spec.settings.initial_active_gap.value_or(1e-6 * h);
  const double radius = spec.settings.search_radius.value_or(h);
  const double max_penetration = spec.settings.max_initial_penetration.value_or(0.1 * h);
  max_penetration_ = spec.settings.max_penetration.value_or(0.1 * h);
  penetration_warning_ = spec.settings.penetration_warning.value_or(0.01 * h);
  master_names_ = set_names(spec.master);
  options_.points.segment.degree =
      spec.integration_degree > 0
          ? spec.integration_degree
          : mortar::exact_cell_degree(surfaces_.slave_faces, surfaces_.master_faces);
  options_.points.search.gap = radius;

  // Reference normals (masked) and the tangent frames' fixed axes.
  mortar::NodalNormalOptions normal_options;
  for (Index j = 0; j < ns; ++j)
    if (surfaces_.normal_mask[j]) {
      normal_options.masked_nodes.push_back(surfaces_.slave_nodes[j]);
      normal_options.masks.push_back(surfaces_.normal_mask[j]);
    }
  const mortar::NodalNormals reference =
      mortar::nodal_normals(surfaces_.slave_faces, mesh.coordinates, normal_options);
  axes_.resize(ns);
  for (Index j = 0; j < ns; ++j) {
    const Vec3 n = reference.normals[reference.find(surfaces_.slave_nodes[j])];
    int fixed = -1;
    for (int c = 0; c < 3 && fixed < 0; ++c)
      if ((prescribed_[j] >> c) & 1u) fixed = c;
    axes_[j] = (fixed >= 0 && !excluded_[j]) ? Vec3(Vec3::Unit(fixed)) : reference_axis(n);
  }
  z_.assign(ns, Vec3::Zero());
  z_committed_ = z_;
  active_.assign(ns, 0);
  previous_active_ = active_;
  committed_active_ = active_;

  // Initial penetration check (reference configuration).
  const std::vector<double> zero(mesh.coordinates.size(), 0.0);
  const std::vector<char> none(ns, 0);
  const ContactGeometry g0 =
      evaluate_contact(surfaces_, mesh.coordinates, z_, none, axes_, options_);
  Index worst = -1;
  for (Index j = 0; j < ns; ++j) {
    if (!covered(j, g0.D[j])) continue;
    const double gap = g0.gap[j] / g0.D[j];
    if (gap < -max_penetration && (worst < 0 || gap < g0.gap[worst] / g0.D[worst])) worst = j;
  }
  if (worst >= 0) {
    const Index g = surfaces_.slave_nodes[worst];
    fail(
        "contact interface '{}': slave node {} at ({:.6g}, {:.6g}, {:.6g}) starts {:.4g} inside "
        "the master side (tolerance `max_initial_penetration` = {:.4g}, 0.1 x the slave face "
        "size by default): move the bodies apart, or check that slave and master face each "
        "other",
        name_, g, mesh.coordinates[3 * g], mesh.coordinates[3 * g + 1], mesh.coordinates[3 * g + 2],
        -g0.gap[worst] / g0.D[worst], max_penetration);
  }
  // The same with the geometric gap (any reach): a slave node behind the master side. Also where
  // no slave node faces the master side at all (the master's outward normals point away from
  // the slave: the wrong side of the master body was named), which alone is a warning.
  if (!sides_face_each_other(surfaces_, mesh.coordinates, max_penetration))
    log::warning(
        "contact interface '{}': no slave face faces a face of the master side {} (none lies in "
        "front of a master face whose outward normal points back at it): check that slave and "
        "master are the sides of the two bodies that touch",
        name_, master_names_);
  const std::vector<GeometricGap> gaps = geometric_gaps(surfaces_, mesh.coordinates);
  Index deepest = -1;
  for (Index j = 0; j < ns; ++j) {
    const double d = gaps[j].distance;
    if (excluded_[j] || !(d < -max_penetration)) continue;
    if (deepest < 0 || d < gaps[deepest].distance) deepest = j;
  }
  if (deepest >= 0)
    fail(
        "contact interface '{}': {}; at the start (tolerance `max_initial_penetration` = {:.4g}, "
        "0.1 x the slave face size by default): move the bodies apart, or check that slave and "
        "master are the sides that touch",
        name_, behind_message(deepest, gaps[deepest], mesh.coordinates), max_penetration);
}

std::string ContactInterface::behind_message(Index j, const GeometricGap& gap,
                                             std::span<const double> x) const {
  const Index g = surfaces_.slave_nodes[j];
  return fmt::format(
      "slave node {} at ({:.6g}, {:.6g}, {:.6g}) lies {:.4g} behind the master side {} (inside "
      "the master body: its closest master point ({:.6g}, {:.6g}, {:.6g}) has the outward normal "
      "({:.3f}, {:.3f}, {:.3f}))",
      g, x[3 * g], x[3 * g + 1], x[3 * g + 2], -gap.distance, master_names_, gap.point.x(),
      gap.point.y(), gap.point.z(), gap.normal.x(), gap.normal.y(), gap.normal.z());
}

std::string ContactInterface::overlap(std::span<const double> u) const {
  std::vector<double> x(mesh_.coordinates.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = mesh_.coordinates[i] + u[i];
  const std::vector<GeometricGap> gaps = geometric_gaps(surfaces_, x);
  Index deepest = -1, n_behind = 0;
  for (Index j = 0; j < n_slave(); ++j) {
    const double d = gaps[j].distance;
    if (!(d < -max_penetration_) || excluded_[j]) continue;
    ++n_behind;
    if (deepest < 0 || d < gaps[deepest].distance) deepest = j;
  }
  if (deepest < 0) return {};
  return fmt::format(
      "contact interface '{}': the bodies overlap: {} slave node(s) deeper than "
      "`max_penetration` = {:.4g} (0.1 x the slave face size by default); the deepest, {}. They "
      "passed through the master side within one step (the contact search reaches "
      "`search_radius` = {:.4g} beyond the master faces per iteration): smaller steps "
      "(steps.n_steps) or a larger search_radius let the search find the contact",
      name_, n_behind, max_penetration_, behind_message(deepest, gaps[deepest], x),
      options_.points.search.gap);
}

void ContactInterface::setup_formulation(const mesh::Mesh& mesh, const ContactSpec& spec) {
  mesh::FeatureOptions fo;
  fo.angle_degrees = spec.settings.feature_angle;
  fo.vertex_nodes = spec.vertex_nodes;
  fo.edge_nodes = spec.edge_nodes;
  fo.surface_nodes = spec.surface_nodes;
  configure_formulation(surfaces_, mesh, spec.settings.formulation, fo);
  const bool automatic = spec.settings.formulation == Formulation::automatic;
  if (surfaces_.formulation != Formulation::point_line_surface) {
    if (automatic)
      log::info(
          "  contact {}: formulation auto: mortar (no slave feature edges but on symmetry "
          "planes or at faces lying on the master)",
          name_);
    return;
  }
  const std::array<Index, 4> n = class_counts();
  log::info(
      "  contact {}: {}point_line_surface: {} surface, {} line, {} point nodes, {} edge segments, "
      "{} master edge segments",
      name_, automatic ? "formulation auto: " : "", n[1], n[2], n[3], surfaces_.segments.size(),
      surfaces_.master_segments.size());
}

std::vector<double> ContactInterface::transformed_areas(std::vector<double> area) const {
  const std::vector<double> plain = area;
  for (const mortar::EdgeTransformation& e : area_edges_) {
    for (Index v : e.vertex) area[v] += e.alpha * plain[e.mid];
    area[e.mid] = (1.0 - 2.0 * e.alpha) * plain[e.mid];
  }
  return area;
}

bool ContactInterface::covered(Index j, double D) const {
  const double h = surfaces_.h;
  if (!(D > 1e-10 * h * h)) return false;
  if (surfaces_.node_class[j] >= 2) return D > covered_fraction * h * h;
  return D > covered_fraction * std::abs(full_D_[j]);
}

std::array<Index, 4> ContactInterface::class_counts() const {
  std::array<Index, 4> n{0, 0, 0, 0};
  for (unsigned char c : surfaces_.node_class) ++n[c];
  return n;
}

std::array<int, 3> row_slots(const Vec3& n, const Vec3& t1, unsigned char prescribed) {
  // Prescribed components keep their own rows (the solver imposes them); the normal row goes to
  // the free component most aligned with the normal, the tangents to the rest (t1 first).
  std::array<int, 3> slot = {-1, -1, -1};
  int best = -1;
  for (int c = 0; c < 3; ++c)
    if (!((prescribed >> c) & 1u) && (best < 0 || std::abs(n[c]) > std::abs(n[best]))) best = c;
  slot[0] = best;
  // t1: a prescribed component if any (t1 is that axis then), else the free one most aligned.
  int t1_slot = -1;
  for (int c = 0; c < 3; ++c)
    if (c != best && ((prescribed >> c) & 1u)) {
      t1_slot = c;
      break;
    }
  if (t1_slot < 0)
    for (int c = 0; c < 3; ++c)
      if (c != best && (t1_slot < 0 || std::abs(t1[c]) > std::abs(t1[t1_slot]))) t1_slot = c;
  slot[1] = t1_slot;
  slot[2] = 3 - best - t1_slot;
  return slot;
}

std::array<int, 3> ContactInterface::slots(Index j) const {
  return row_slots(geometry_.normal[j], geometry_.frame[j].t1, prescribed_[j]);
}

void ContactInterface::evaluate(std::span<const double> u, std::span<const double> z_unknowns) {
  const Index ns = n_slave();
  if (!z_unknowns.empty()) {
    MORTISE_CHECK(static_cast<Index>(z_unknowns.size()) == 3 * ns,
                  "internal error: {} multiplier unknowns for {} slave nodes", z_unknowns.size(),
                  ns);
    for (Index j = 0; j < ns; ++j)
      z_[j] = Vec3(z_unknowns[3 * j], z_unknowns[3 * j + 1], z_unknowns[3 * j + 2]);
  }
  std::vector<double> x(mesh_.coordinates.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = mesh_.coordinates[i] + u[i];
  // Pass 1: values, for the active set.
  const std::vector<Vec3> zero(ns, Vec3::Zero());
  const std::vector<char> none(ns, 0);
  const ContactGeometry values = evaluate_contact(surfaces_, x, zero, none, axes_, options_);
  const double h = surfaces_.h;
  previous_active_ = active_;
  const bool evaluated_before = evaluated_;
  for (Index j = 0; j < ns; ++j) {
    const double D = values.D[j];
    bool a = false;
    if (!excluded_[j] && covered(j, D)) {
      const NodeState state{D, values.gap[j], values.normal[j], z_[j], c_node_[j]};
      a = evaluated_ ? FrictionlessLaw::active(state, h, previous_active_[j] != 0)
                     : FrictionlessLaw::initially_active(state, initial_gap_);
    }
    active_[j] = a ? 1 : 0;
  }
  n_added_ = n_removed_ = n_ignored_ = 0;
  // The limit case (seed 4.9.1.2): line and point nodes often touch with gap and multiplier
  // both zero, and their status may flip while the residuals converge; such flips (gap and
  // nodal force both below 1e-8 of their scales) do not count as an active-set change.
  double force_scale = 0.0;
  for (Index j = 0; j < ns; ++j) force_scale = std::max(force_scale, z_[j].norm() * values.D[j]);
  for (Index j = 0; j < ns; ++j) {
    if (active_[j] == previous_active_[j]) continue;
    const bool limit = evaluated_before && surfaces_.node_class[j] >= 2 &&
                       std::abs(values.gap[j]) <= 1e-8 * h * values.D[j] &&
                       z_[j].norm() * values.D[j] <= 1e-8 * force_scale;
    if (limit) {
      ++n_ignored_;
    } else if (active_[j]) {
      ++n_added_;
    } else {
      ++n_removed_;
    }
  }
  // Tangent frames of line and point nodes (master normals) need an axis not along the normal.
  for (Index j = 0; j < ns; ++j)
    if (surfaces_.node_class[j] >= 2 && std::abs(axes_[j].dot(values.normal[j])) > 0.9)
      axes_[j] = reference_axis(values.normal[j]);
  changed_ = n_added_ + n_removed_ > 0;
  evaluated_ = true;
  if (log::level() >= log::Level::debug) {
    double min_D = INFINITY, min_gap = INFINITY, max_gap = -INFINITY;
    Index n_active = 0;
    for (Index j = 0; j < ns; ++j) {
      min_D = std::min(min_D, values.D[j]);
      if (values.D[j] > 0) {
        min_gap = std::min(min_gap, values.gap[j] / values.D[j]);
        max_gap = std::max(max_gap, values.gap[j] / values.D[j]);
      }
      n_active += active_[j];
    }
    log::debug(
        "    contact {}: {} of {} slave nodes active, min D {:.3e}, gap/D in [{:.3e}, {:.3e}]",
        name_, n_active, ns, min_D, min_gap, max_gap);
    for (Index j = 0; j < ns; ++j)
      if (active_[j] || previous_active_[j] || z_[j].squaredNorm() > 0 ||
          (surfaces_.node_class[j] == 3 && values.D[j] > 0))
        log::debug(
            "      node {} class {} active {} D {:.6e} gap {:.6e} z ({:.6e} {:.6e} {:.6e}) n "
            "({:.4f} "
            "{:.4f} {:.4f}) x ({:.6f} {:.6f} {:.6f})",
            surfaces_.slave_nodes[j], int(surfaces_.node_class[j]), int(active_[j]), values.D[j],
            values.gap[j], z_[j][0], z_[j][1], z_[j][2], values.normal[j][0], values.normal[j][1],
            values.normal[j][2], x[3 * surfaces_.slave_nodes[j]],
            x[3 * surfaces_.slave_nodes[j] + 1], x[3 * surfaces_.slave_nodes[j] + 2]);
  }
  // Pass 2: linearisation of the active nodes (and K_c at the current multipliers).
  evaluate_contact(surfaces_, x, z_, active_, axes_, options_, workspace_, geometry_);
  last_x_ = std::move(x);
  if (solution_ == solver::ConstraintSolution::condensation &&
      surfaces_.formulation == Formulation::point_line_surface)
    condensed_ = condense_multipliers(surfaces_, geometry_, active_, prescribed_, name_);
}

namespace {

/// Sorts by index and sums duplicates.
void merge(std::vector<std::pair<Index, double>>& v) {
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t n = 0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (n > 0 && v[n - 1].first == v[k].first)
      v[n - 1].second += v[k].second;
    else
      v[n++] = v[k];
  }
  v.resize(n);
}

/// T's rows of the quadratic basis transformation (Ntilde_j = sum_i T_ji N_i): self, and alpha
/// at the edges of a vertex; the identity on linear faces.
std::vector<std::vector<std::pair<Index, double>>> transformation_rows(const ContactSurfaces& s) {
  std::vector<std::vector<std::pair<Index, double>>> T(s.n_slave());
  for (Index j = 0; j < s.n_slave(); ++j) T[j].push_back({j, 1.0});
  for (const mortar::EdgeTransformation& e : s.edges) {
    T[e.mid][0].second = 1.0 - 2.0 * e.alpha;
    T[e.vertex[0]].push_back({e.mid, e.alpha});
    T[e.vertex[1]].push_back({e.mid, e.alpha});
  }
  return T;
}

/// A law row of an active node written as condensed row r, replacing the node's momentum row:
/// s (R - a . z + a . z_new + b du) = 0 with s = 1 for gap rows and -D_jj for multiplier rows
/// (a traction times -D_jj: the force of the row it replaces). `z_terms(s, a)` writes s a . z_new
/// through the condensation's multiplier weights.
template <class ZTerms>
void add_condensed_row(RowOperator& out, Index r, const LawRow& row, double D, const Vec3& z,
                       ZTerms&& z_terms) {
  const double s = row.kind == LawRow::Kind::gap ? 1.0 : -D;
  out.dL.emplace_back(r, r, -1.0);
  z_terms(s, row.a);
  for (std::size_t k = 0; k < row.b.dof.size(); ++k)
    out.E.emplace_back(r, row.b.dof[k], s * row.b.value[k]);
  const double e = row.R - row.a.dot(z);
  if (e != 0.0) out.e.emplace_back(r, s * e);
}

}  // namespace

MultiplierCondensation condense_multipliers(const ContactSurfaces& s, const ContactGeometry& g,
                                            std::span<const char> active,
                                            std::span<const unsigned char> prescribed,
                                            std::string_view name) {
  using SparseVector = MultiplierCondensation::SparseVector;
  MultiplierCondensation mc;
  const Index ns = s.n_slave();
  // F = D^N^T as in saddle_blocks(): column j of F is the force of multiplier j on the slave
  // nodes. Off-diagonal D entries at round-off (1e-12 of the row's largest: the consistent dual
  // basis makes the surface rows biorthogonal, the 1D dual basis the line rows of a fully
  // covered straight segment) are dropped: they would chain whole surfaces into one block.
  const TransformedForces transformed(s);
  mc.force_rows.assign(ns, {});
  for (Index j = 0; j < ns; ++j) {
    if (!active[j]) continue;  // z_j = 0
    double largest = 0.0;
    for (RowMatrix::InnerIterator it(g.D_matrix, j); it; ++it)
      largest = std::max(largest, std::abs(it.value()));
    for (RowMatrix::InnerIterator it(g.D_feature, j); it; ++it)
      largest = std::max(largest, std::abs(it.value()));
    const double tiny = 1e-12 * largest;
    for (RowMatrix::InnerIterator it(g.D_matrix, j); it; ++it) {
      const Index i = it.col();
      if (i != j && std::abs(it.value()) <= tiny) continue;
      transformed.distribute(i, it.value(), [&](Index k, double f) {
        mc.force_rows[k].push_back({j, f});
      });
    }
    for (RowMatrix::InnerIterator it(g.D_feature, j); it; ++it) {
      const Index k = it.col();
      if (k != j && std::abs(it.value()) <= tiny) continue;
      mc.force_rows[k].push_back({j, it.value()});
    }
  }
  for (SparseVector& row : mc.force_rows) merge(row);

  // Per component c: the unknowns z_j[c] of the active nodes with c free, from their own rows
  // y_j[c] + sum_k F_jk z_k[c] = 0. Row j depends on z_k (k != j, F_jk != 0): the strongly
  // connected components of that graph (Tarjan) come out dependencies first, and each is one
  // dense solve (mostly 1 x 1: D is triangular across the classes surface -> line -> point).
  std::vector<char> in(ns);
  for (int c = 0; c < 3; ++c) {
    for (Index j = 0; j < ns; ++j) in[j] = active[j] && !((prescribed[j] >> c) & 1u);
    if (c > 0) {
      bool same = true;
      for (Index j = 0; j < ns && same; ++j)
        same = (in[j] != 0) == (active[j] && !((prescribed[j] >> (c - 1)) & 1u));
      if (same) {
        mc.weights[c] = mc.weights[c - 1];
        continue;
      }
    }
    std::vector<SparseVector>& W = mc.weights[c];
    W.assign(ns, {});
    std::vector<Index> index(ns, -1), low(ns, 0), stack;
    std::vector<char> on_stack(ns, 0);
    Index counter = 0;
    // Iterative Tarjan: (node, position in its force row).
    std::vector<std::pair<Index, std::size_t>> call;
    std::vector<Index> block;
    const auto solve_block = [&](const std::vector<Index>& nodes) {
      const int m = static_cast<int>(nodes.size());
      const auto local = [&](Index k) {
        for (int a = 0; a < m; ++a)
          if (nodes[a] == k) return a;
        return -1;
      };
      Eigen::MatrixXd F = Eigen::MatrixXd::Zero(m, m);
      std::vector<SparseVector> b(m);
      for (int a = 0; a < m; ++a) {
        const Index j = nodes[a];
        b[a].push_back({j, 1.0});
        for (const auto& [k, f] : mc.force_rows[j]) {
          if (!in[k]) continue;
          const int l = local(k);
          if (l >= 0) {
            F(a, l) += f;
          } else {
            for (const auto& [i, w] : W[k]) b[a].push_back({i, -f * w});
          }
        }
        merge(b[a]);
      }
      const auto node_list = [&] {
        std::string out;
        for (Index j : nodes)
          out += fmt::format("{}{} ({})", out.empty() ? "" : ", ", s.slave_nodes[j],
                             s.node_class[j] == 3   ? "point"
                             : s.node_class[j] == 2 ? "line"
                                                    : "surface");
        return out;
      };
      if (m == 1) {
        const double f = F(0, 0);
        if (!(std::abs(f) > 1e-12 * std::max(g.D[nodes[0]], 1e-300)))
          fail(
              "contact interface '{}': cannot condense the multiplier of slave node {}: its own "
              "contact force coefficient is {:.3e} (D_jj {:.3e}); use `solution: saddle_point`",
              name, node_list(), f, g.D[nodes[0]]);
        for (auto& [i, w] : b[0]) w /= f;
        W[nodes[0]] = std::move(b[0]);
        return;
      }
      const Eigen::FullPivLU<Eigen::MatrixXd> lu(F);
      if (!lu.isInvertible() || lu.rcond() < 1e-12)
        fail(
            "contact interface '{}': cannot condense the multipliers of slave nodes {}: their "
            "rows of D form a singular block (reciprocal condition {:.3e}); use `solution: "
            "saddle_point`",
            name, node_list(), lu.isInvertible() ? lu.rcond() : 0.0);
      const Eigen::MatrixXd Finv = lu.inverse();
      for (int a = 0; a < m; ++a) {
        SparseVector w;
        for (int l = 0; l < m; ++l)
          if (Finv(a, l) != 0.0)
            for (const auto& [i, v] : b[l]) w.push_back({i, Finv(a, l) * v});
        merge(w);
        W[nodes[a]] = std::move(w);
      }
    };
    for (Index root = 0; root < ns; ++root) {
      if (!in[root] || index[root] >= 0) continue;
      call.push_back({root, 0});
      index[root] = low[root] = counter++;
      stack.push_back(root);
      on_stack[root] = 1;
      while (!call.empty()) {
        auto& [v, p] = call.back();
        const SparseVector& row = mc.force_rows[v];
        if (p < row.size()) {
          const Index k = row[p++].first;
          if (k == v || !in[k]) continue;
          if (index[k] < 0) {
            index[k] = low[k] = counter++;
            stack.push_back(k);
            on_stack[k] = 1;
            call.push_back({k, 0});
          } else if (on_stack[k]) {
            low[v] = std::min(low[v], index[k]);
          }
          continue;
        }
        const Index done = v;
        call.pop_back();
        if (!call.empty()) low[call.back().first] = std::min(low[call.back().first], low[done]);
        if (low[done] != index[done]) continue;
        block.clear();
        Index k;
        do {
          k = stack.back();
          stack.pop_back();
          on_stack[k] = 0;
          block.push_back(k);
        } while (k != done);
        solve_block(block);
      }
    }
  }
  return mc;
}

void condensed_rows(const ContactSurfaces& s, const ContactGeometry& g,
                    const MultiplierCondensation& mc, std::span<const char> active,
                    std::span<const unsigned char> prescribed, std::span<const double> c_node,
                    std::span<const Vec3> z, RowOperator& out) {
  const Index ns = s.n_slave();
  const auto free = [&](Index i, int c) { return !((prescribed[i] >> c) & 1u); };
  const auto dof = [&](Index j, int c) { return 3 * s.slave_nodes[j] + c; };
  const auto unknown = [&](Index j, int c) { return active[j] && free(j, c); };
  for (Index i = 0; i < ns; ++i) {
    // Inactive slave rows (momentum, z_i = 0) keep the forces of the active multipliers:
    // y_i + sum_j F_ij z_j = y_i - sum_j F_ij W_j y.
    for (int c = 0; c < 3; ++c) {
      if (!free(i, c) || active[i]) continue;
      for (const auto& [j, f] : mc.force_rows[i])
        if (unknown(j, c))
          for (const auto& [k, w] : mc.weights[c][j])
            out.dL.emplace_back(dof(i, c), dof(k, c), -f * w);
    }
  }
  NodeRows rows;
  for (Index j = 0; j < ns; ++j) {
    if (!active[j]) continue;
    const double D = g.D[j];
    const std::array<int, 3> slot = row_slots(g.normal[j], g.frame[j].t1, prescribed[j]);
    FrictionlessLaw::rows(g, j, z[j], c_node[j], true, rows);
    // The normal row goes to slot[0]; a tangential row whose slot the solver prescribes is left
    // to it. z_new[c] = -W_j y per free component c.
    for (int k = 0; k < 3; ++k) {
      if (k > 0 && !free(j, slot[k])) continue;
      const Index r = dof(j, slot[k]);
      add_condensed_row(out, r, rows.row[k], D, z[j], [&](double scale, const Vec3& a) {
        for (int c = 0; c < 3; ++c)
          if (free(j, c) && a[c] != 0.0)
            for (const auto& [i, w] : mc.weights[c][j])
              out.dL.emplace_back(r, dof(i, c), -scale * a[c] * w);
      });
    }
    // Master rows: y_m - sum_j M_jm z_j = y_m + sum_j M_jm W_j y.
    for (RowMatrix::InnerIterator it(g.M, j); it; ++it) {
      const Index master = s.master_nodes[it.col()];
      for (int c = 0; c < 3; ++c)
        if (free(j, c))
          for (const auto& [k, w] : mc.weights[c][j])
            out.dL.emplace_back(3 * master + c, dof(k, c), it.value() * w);
    }
  }
}

void ContactInterface::recover_general(std::span<const double> y) {
  const Index ns = n_slave();
  for (Index j = 0; j < ns; ++j) {
    z_[j].setZero();
    if (!active_[j]) continue;
    for (int c = 0; c < 3; ++c) {
      if ((prescribed_[j] >> c) & 1u) continue;
      double v = 0.0;
      for (const auto& [k, w] : condensed_.weights[c][j])
        v += w * y[3 * surfaces_.slave_nodes[k] + c];
      z_[j][c] = -v;
    }
  }
}

void ContactInterface::condensation(RowOperator& out) const {
  if (surfaces_.formulation == Formulation::point_line_surface) {
    condensed_rows(surfaces_, geometry_, condensed_, active_, prescribed_, c_node_, z_, out);
    return;
  }
  const Index ns = n_slave();
  const ContactGeometry& g = geometry_;
  const auto T = transformation_rows(surfaces_);
  NodeRows rows;
  const auto free = [&](Index i, int c) { return !((prescribed_[i] >> c) & 1u); };
  const auto dof = [&](Index j, int c) { return 3 * surfaces_.slave_nodes[j] + c; };
  for (Index j = 0; j < ns; ++j) {
    if (!active_[j]) {
      // Inactive vertex rows receive alpha times the rows of their active edges.
      for (const auto& [i, t] : T[j])
        if (i != j && active_[i])
          for (int c = 0; c < 3; ++c)
            if (free(j, c) && free(i, c)) out.dL.emplace_back(dof(j, c), dof(i, c), t);
      continue;
    }
    const double D = g.D[j];
    const std::array<int, 3> slot = slots(j);
    FrictionlessLaw::rows(g, j, z_[j], c_node_[j], true, rows);
    // z_new[c] = -(1 / D_jj) sum_i T_ji y_i[c]: a multiplier row's s = -D_jj cancels 1 / D_jj.
    for (int k = 0; k < 3; ++k) {
      if (k > 0 && !free(j, slot[k])) continue;  // the solver prescribes this row
      const Index r = dof(j, slot[k]);
      const bool multiplier_row = rows.row[k].kind == LawRow::Kind::multiplier;
      add_condensed_row(out, r, rows.row[k], D, z_[j], [&](double scale, const Vec3& a) {
        for (const auto& [i, tji] : T[j])
          if (active_[i])
            for (int c = 0; c < 3; ++c)
              if (free(j, c) && free(i, c) && a[c] != 0.0)
                out.dL.emplace_back(r, dof(i, c),
                                    multiplier_row ? a[c] * tji : -scale * a[c] * tji / D);
      });
    }
    // Master rows: + (M_jl / D_jj) W_j.
    for (RowMatrix::InnerIterator it(g.M, j); it; ++it) {
      const Index master = surfaces_.master_nodes[it.col()];
      for (const auto& [i, tji] : T[j])
        if (active_[i])
          for (int c = 0; c < 3; ++c)
            if (free(j, c) && free(i, c))
              out.dL.emplace_back(3 * master + c, dof(i, c), it.value() * tji / D);
    }
  }
}

bool ContactInterface::fixed_geometry_rows(std::vector<FixedGeometryRow>& out) const {
  out.clear();
  if (surfaces_.formulation == Formulation::point_line_surface || !surfaces_.edges.empty() ||
      solution_ != solver::ConstraintSolution::condensation)
    return false;
  const ContactGeometry& g = geometry_;
  NodeRows rows;
  for (Index j = 0; j < n_slave(); ++j) {
    if (!active_[j]) continue;
    if (!(g.D[j] > 0)) return false;
    // With the geometry held fixed the preconditioner knows the law's rows in the frictionless
    // form only: a gap row along the normal and two rows t_k . z = 0 (a tangential force-free
    // node). Other rows (friction's stick rows are gap rows) leave the system to be factorised.
    FrictionlessLaw::rows(g, j, z_[j], c_node_[j], true, rows);
    if (rows.row[0].kind != LawRow::Kind::gap || rows.row[1].kind != LawRow::Kind::multiplier ||
        rows.row[2].kind != LawRow::Kind::multiplier)
      return false;
    FixedGeometryRow row;
    row.node = surfaces_.slave_nodes[j];
    for (int c = 0; c < 3; ++c) row.frame.free[c] = !((prescribed_[j] >> c) & 1u);
    row.frame.n = g.normal[j];
    row.frame.t1 = rows.row[1].a;
    row.frame.t2 = rows.row[2].a;
    row.frame.slot = slots(j);
    // The gap row's sign convention, from its own derivative at the node (c D_jj n up to the
    // geometric terms).
    double own = 0.0;
    const SparseRow& dg = rows.row[0].b;
    for (std::size_t k = 0; k < dg.dof.size(); ++k)
      if (dg.dof[k] / 3 == row.node) own += dg.value[k] * row.frame.n[dg.dof[k] % 3];
    if (own == 0.0) return false;
    row.frame.gap_scale = c_node_[j] * g.D[j] * (own > 0 ? 1.0 : -1.0);
    for (RowMatrix::InnerIterator it(g.M, j); it; ++it)
      row.masters.emplace_back(surfaces_.master_nodes[it.col()], it.value() / g.D[j]);
    out.push_back(std::move(row));
  }
  return true;
}

void ContactInterface::recover(std::span<const double> y) {
  if (surfaces_.formulation == Formulation::point_line_surface) {
    recover_general(y);
    return;
  }
  const Index ns = n_slave();
  const auto T = transformation_rows(surfaces_);
  for (Index j = 0; j < ns; ++j) {
    z_[j].setZero();
    if (!active_[j]) continue;
    for (int c = 0; c < 3; ++c) {
      if ((prescribed_[j] >> c) & 1u) continue;
      double w = 0.0;
      for (const auto& [i, tji] : T[j])
        if (active_[i] && !((prescribed_[i] >> c) & 1u))
          w += tji * y[3 * surfaces_.slave_nodes[i] + c];
      z_[j][c] = -w / geometry_.D[j];
    }
  }
}

void ContactInterface::saddle_blocks(SaddleBlocks& out) const {
  const Index ns = n_slave();
  const ContactGeometry& g = geometry_;
  // D^N = D T^-T (closed form per transformed edge), -M.
  const TransformedForces transformed(surfaces_);
  NodeRows rows;
  out.r_z.assign(3 * ns, 0.0);
  const auto add_force = [&](Index row_node, Index j, double value) {
    for (int c = 0; c < 3; ++c) {
      out.Bt.emplace_back(3 * row_node + c, 3 * j + c, value);
      out.r_u.emplace_back(3 * row_node + c, value * z_[j][c]);
    }
  };
  for (Index j = 0; j < ns; ++j) {
    for (RowMatrix::InnerIterator it(g.D_matrix, j); it; ++it)
      transformed.distribute(it.col(), it.value(),
                             [&](Index k, double f) { add_force(surfaces_.slave_nodes[k], j, f); });
    for (RowMatrix::InnerIterator it(g.D_feature, j); it; ++it)
      add_force(surfaces_.slave_nodes[it.col()], j, it.value());
    for (RowMatrix::InnerIterator it(g.M, j); it; ++it)
      add_force(surfaces_.master_nodes[it.col()], j, -it.value());
    // The law's rows as multiplier rows 3j + k: gap rows as they are, multiplier rows scaled
    // by D_jj (h^2 where D_jj vanishes: an uncovered node's z = 0 stays regular).
    const double h = surfaces_.h;
    const double s = g.D[j] > 1e-10 * h * h ? g.D[j] : h * h;
    FrictionlessLaw::rows(g, j, z_[j], c_node_[j], active_[j] != 0, rows);
    for (int k = 0; k < 3; ++k) {
      const LawRow& row = rows.row[k];
      const Index r = 3 * j + k;
      const double sk = row.kind == LawRow::Kind::gap ? 1.0 : s;
      for (int c = 0; c < 3; ++c)
        if (row.a[c] != 0.0) out.Cz.emplace_back(r, 3 * j + c, sk * row.a[c]);
      for (std::size_t m = 0; m < row.b.dof.size(); ++m)
        out.Cu.emplace_back(r, row.b.dof[m], sk * row.b.value[m]);
      out.r_z[r] = sk * row.R;
    }
  }
}

ContactInterface::ActiveSetChange ContactInterface::last_change() const {
  ActiveSetChange c;
  for (char a : active_) c.n_active += a;
  c.added = n_added_;
  c.removed = n_removed_;
  c.ignored = n_ignored_;
  return c;
}

std::string ContactInterface::note() const {
  const ActiveSetChange c = last_change();
  if (c.ignored > 0)
    return fmt::format("{}: active {} (+{}/-{}, {} limit-case flips ignored)", name_, c.n_active,
                       c.added, c.removed, c.ignored);
  return fmt::format("{}: active {} (+{}/-{})", name_, c.n_active, c.added, c.removed);
}

void ContactInterface::commit() {
  z_committed_ = z_;
  committed_active_ = active_;
  committed_evaluated_ = evaluated_;
}

void ContactInterface::reset() {
  z_ = z_committed_;
  active_ = committed_active_;
  evaluated_ = committed_evaluated_;
}

ContactState ContactInterface::state() const {
  return state_of(geometry_,
                  last_x_.empty() ? std::span<const double>(mesh_.coordinates)
                                  : std::span<const double>(last_x_),
                  z_, active_, true);
}

ContactState ContactInterface::reference_state() const {
  const Index ns = n_slave();
  const std::vector<Vec3> zero(ns, Vec3::Zero());
  const std::vector<char> none(ns, 0);
  const ContactGeometry g =
      evaluate_contact(surfaces_, mesh_.coordinates, zero, none, axes_, options_);
  std::vector<char> active(ns, 0);  // the first evaluation's rule
  for (Index j = 0; j < ns; ++j)
    active[j] = !excluded_[j] && covered(j, g.D[j]) && g.gap[j] / g.D[j] <= initial_gap_;
  return state_of(g, mesh_.coordinates, zero, active, false);
}

ContactState ContactInterface::state_of(const ContactGeometry& g, std::span<const double> x,
                                        std::span<const Vec3> z, std::span<const char> active_set,
                                        bool with_forces) const {
  const Index ns = n_slave();
  ContactState s;
  s.slave_nodes = surfaces_.slave_nodes;
  s.multiplier.assign(z.begin(), z.end());
  s.surface_traction.assign(ns, Vec3::Zero());
  s.slave_force.assign(ns, Vec3::Zero());
  s.weighted_gap = g.gap;
  s.mortar_gap.assign(ns, 0.0);
  s.normal = g.normal;
  s.active.assign(active_set.begin(), active_set.end());
  s.covered.assign(ns, 0);
  const double h = surfaces_.h;
  // Traction: (D^T z)_k / sum_j D_jk with the multiplier-space D (constant z -> constant
  // traction). Forces: the physical D^N^T z (slave) and M^T z (master).
  std::vector<double> column(ns, 0.0);
  for (Index j = 0; j < ns; ++j)
    for (RowMatrix::InnerIterator it(g.D_matrix, j); it; ++it) {
      s.surface_traction[it.col()] += it.value() * z[j];
      column[it.col()] += it.value();
    }
  for (Index k = 0; k < ns; ++k)
    s.surface_traction[k] =
        column[k] > 1e-10 * h * h ? Vec3(s.surface_traction[k] / column[k]) : Vec3::Zero();
  // Line multipliers: nodal force over the tributary length of the active line rows; point
  // multipliers: the force.
  s.multiplier_class = surfaces_.node_class;
  s.line_traction.assign(ns, Vec3::Zero());
  s.point_force.assign(ns, Vec3::Zero());
  std::vector<double> length(ns, 0.0);
  for (Index j = 0; j < ns; ++j) {
    const int c = surfaces_.node_class[j];
    if (c == 3) {
      s.point_force[j] = z[j];
      continue;
    }
    // Active line rows only: an inactive row (z = 0) would dilute the load at the nodes it
    // shares with active ones (the vertices at the ends of a contact edge).
    if (c != 2 || !active_set[j]) continue;
    for (RowMatrix::InnerIterator it(g.D_feature, j); it; ++it) {
      s.line_traction[it.col()] += it.value() * z[j];
      length[it.col()] += it.value();
    }
  }
  for (Index k = 0; k < ns; ++k)
    s.line_traction[k] =
        length[k] > 1e-10 * h ? Vec3(s.line_traction[k] / length[k]) : Vec3::Zero();
  std::vector<Vec3> nodal(mesh_.n_nodes(), Vec3::Zero());
  if (with_forces) {
    SaddleBlocks forces;
    saddle_blocks(forces);  // the force entries (B^T z) at the last evaluation are what is needed
    for (const auto& [dof, value] : forces.r_u) nodal[dof / 3][dof % 3] += value;
  }
  for (Index k = 0; k < ns; ++k) {
    // The residual carries +B^T z: the force the contact exerts is its negative.
    s.slave_force[k] = -nodal[surfaces_.slave_nodes[k]];
    s.total_slave_force += s.slave_force[k];
  }
  for (Index m : surfaces_.master_nodes) s.total_master_force -= nodal[m];
  // One traction for every node, whatever carries its force (surface, line or point
  // multipliers, or the modified surface functions of its neighbours): the nodal contact force
  // over the node's tributary area that sees the master side, both with the edge
  // transformation of quadratic faces (whose corner integrals of N are zero or negative; with
  // Ntilde = T N a constant pressure p gives T f = p int Ntilde: p at every node). That area is
  // the column sum of the surface rows' D, int Ntilde_k over the overlap (so a node on the rim of
  // the master's footprint gets p, not p times its covered fraction); where no surface row
  // reaches the node (a corner pressed alone), its whole tributary area in the current
  // configuration. It is the traction the slave exerts on the master (the force on the slave
  // is its negative).
  std::vector<double> area = transformed_areas(tributary_areas(surfaces_, x));
  for (Index k = 0; k < ns; ++k)
    if (column[k] > 1e-10 * h * h) area[k] = column[k];
  std::vector<Vec3> f = s.slave_force;
  for (const mortar::EdgeTransformation& e : area_edges_) {
    for (Index v : e.vertex) f[v] += e.alpha * s.slave_force[e.mid];
    f[e.mid] = (1.0 - 2.0 * e.alpha) * s.slave_force[e.mid];
  }
  s.traction.assign(ns, Vec3::Zero());
  s.pressure.assign(ns, 0.0);
  s.carries_force.assign(ns, 0);
  double largest = 0.0;
  for (const Vec3& v : s.slave_force) largest = std::max(largest, v.norm());
  for (Index k = 0; k < ns; ++k) {
    if (area[k] > 1e-12 * h * h) s.traction[k] = -f[k] / area[k];
    s.pressure[k] = s.traction[k].dot(g.normal[k]);
    s.carries_force[k] = (active_set[k] || s.slave_force[k].norm() > 1e-12 * largest) ? 1 : 0;
  }
  for (Index j = 0; j < ns; ++j) {
    if (covered(j, g.D[j])) {
      s.mortar_gap[j] = g.gap[j] / g.D[j];
      s.covered[j] = 1;
    }
    if (active_set[j]) {
      ++s.n_active;
      s.max_mortar_penetration = std::max(s.max_mortar_penetration, -s.mortar_gap[j]);
    }
    if (s.covered[j] && surfaces_.node_class[j] >= 2)
      s.max_feature_penetration = std::max(s.max_feature_penetration, -s.mortar_gap[j]);
  }
  s.normal_gap.assign(ns, std::numeric_limits<double>::quiet_NaN());
  {
    const std::vector<GeometricGap> gaps = geometric_gaps(surfaces_, x);
    for (Index j = 0; j < ns; ++j) {
      const double d = gaps[j].distance;
      s.normal_gap[j] = d;
      // A node prescribed in every direction takes no contact force: where it goes is the
      // boundary condition's doing (reported at set-up), not a penetration the contact leaves.
      if (!std::isfinite(d)) continue;
      if (excluded_[j]) {
        if (-d > s.max_prescribed_penetration) {
          s.max_prescribed_penetration = -d;
          s.deepest_prescribed = j;
        }
      } else if (-d > s.max_penetration) {
        s.max_penetration = -d;
        s.deepest = j;
      }
    }
  }
  return s;
}

void ContactInterface::add_residual_forces(std::span<double> f) const {
  MORTISE_CHECK(f.size() == 3 * static_cast<std::size_t>(mesh_.n_nodes()),
                "internal error: contact forces into {} entries for {} nodes", f.size(),
                mesh_.n_nodes());
  SaddleBlocks forces;
  saddle_blocks(forces);
  for (const auto& [dof, value] : forces.r_u) f[static_cast<std::size_t>(dof)] += value;
}

// ---- Restart (issue 13): snapshot() / restore(), kept apart from the rest (merges) ------------

ContactInterface::Snapshot ContactInterface::snapshot() const {
  return {z_committed_, committed_active_, committed_evaluated_, axes_};
}

void ContactInterface::restore(const Snapshot& s) {
  const std::size_t ns = static_cast<std::size_t>(n_slave());
  MORTISE_CHECK(s.z.size() == ns && s.active.size() == ns && s.axes.size() == ns,
                "contact interface '{}': the restart state has {} slave nodes, the interface {}",
                name_, s.z.size(), ns);
  z_ = z_committed_ = s.z;
  active_ = committed_active_ = previous_active_ = s.active;
  evaluated_ = committed_evaluated_ = s.evaluated;
  axes_ = s.axes;
  changed_ = false;
  n_added_ = n_removed_ = n_ignored_ = 0;
}

}  // namespace mortise::contact
