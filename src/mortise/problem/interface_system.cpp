#include "mortise/problem/interface_system.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <optional>
#include <string>

#include "mortise/base/error.h"
#include "mortise/base/log.h"
#include "mortise/base/timer.h"
#include "mortise/problem/checks.h"
#include "mortise/problem/interface_specs.h"
#include "mortise/solver/processes.h"

namespace mortise::problem {
namespace {

/// The exchange of a tie's set-up over the processes (mortar::MortarShare).
std::optional<std::string> exchange_tie_faces(const std::optional<std::string>& failure,
                                              mortar::MortarFaceLoopOutput& out) {
  if (std::optional<std::string> agreed = solver::first_error(failure)) return agreed;
  solver::gather_to_all(out.td);
  solver::gather_to_all(out.tm);
  solver::gather_to_all(out.faces);
  return std::nullopt;
}

/// The exchange of a contact evaluation's face loop over the processes (contact::FaceShare).
std::optional<std::string> exchange_contact_faces(const std::optional<std::string>& failure,
                                                  contact::ContactWorkspace::ThreadOutput& out,
                                                  mortar::InterfaceStatistics& statistics) {
  if (std::optional<std::string> agreed = solver::first_error(failure)) return agreed;
  solver::gather_to_all(out.td);
  solver::gather_to_all(out.tm);
  solver::gather_to_all(out.K_c);
  solver::gather_to_all(out.gap);
  solver::gather_to_all(out.dgap);
  solver::gather_to_all(out.dslip);
  // Counts below 2^53 are summed exactly as doubles.
  std::array<double, 6> counts{static_cast<double>(out.linearized_faces),
                               static_cast<double>(out.projection_failures),
                               static_cast<double>(statistics.candidates),
                               static_cast<double>(statistics.overlapping),
                               static_cast<double>(statistics.projection_failures),
                               static_cast<double>(statistics.degenerate)};
  solver::sum_over_processes(counts);
  out.linearized_faces = static_cast<Index>(counts[0]);
  out.projection_failures = static_cast<Index>(counts[1]);
  statistics.candidates = static_cast<Index>(counts[2]);
  statistics.overlapping = static_cast<Index>(counts[3]);
  statistics.projection_failures = static_cast<Index>(counts[4]);
  statistics.degenerate = static_cast<Index>(counts[5]);
  return std::nullopt;
}

}  // namespace

InterfaceSystem::InterfaceSystem(const input::ProblemConfig& config, const mesh::Mesh& mesh,
                                 SolidModel& model)
    : solid_(model), mesh_(mesh) {
  const InterfaceContext context = interface_context(config, mesh, model);
  for (std::size_t i = 0; i < config.interfaces.size(); ++i) {
    names_.push_back(config.interfaces[i].name);
    if (config.interfaces[i].kind == input::InterfaceKind::tying)
      add_tie(config.interfaces[i], i, context);
  }
  // Contact interfaces, once the ties are known: their nodes must not be tied slave dofs, and a
  // contact slave node must not belong to a tying interface at all (no crosspoint treatment
  // between the two).
  std::vector<int> tie_of_node(mesh.n_nodes(), -1);
  for (std::size_t t = 0; t < ties_.size(); ++t)
    for (Index node : ties_[t].columns) tie_of_node[node] = static_cast<int>(t);
  for (std::size_t i = 0; i < config.interfaces.size(); ++i)
    if (config.interfaces[i].kind == input::InterfaceKind::contact)
      add_contact(config.interfaces[i], i, context, tie_of_node);
  // Several processes evaluate the contact interfaces together (the ties were set up together).
  if (solver::process_count() > 1)
    share_contact_evaluation(solver::process_rank(), solver::process_count());
  number_unknowns(model.n_dofs());
}

void InterfaceSystem::add_tie(const input::InterfaceConfig& ic, std::size_t i,
                              const InterfaceContext& context) {
  tying::TyingSpec spec = tying_spec(ic, mesh_);
  if (solver::process_count() > 1) {
    spec.process = solver::process_rank();
    spec.processes = solver::process_count();
    spec.exchange = exchange_tie_faces;
  }
  ties_.push_back(tying::build_tying_interface(mesh_, spec, constrained_nodes(context, i)));
  tie_solution_.push_back(ic.solution);
  const tying::TyingInterface& ti = ties_.back();
  log::info(
      "interface {}: {} slave faces, {} master faces, {} multiplier nodes, {} without "
      "(crosspoints/crosslines), {}{}",
      ti.name, ti.slave_faces.size(), ti.master_faces.size(), ti.kept.size(), ti.removed.size(),
      solver::name(ic.solution),
      ti.faces_without_multiplier.empty() ? ""
                                          : fmt::format(", {} slave faces lost all multipliers",
                                                        ti.faces_without_multiplier.size()));
  if (ti.mean_slave_size > 1.5 * ti.mean_master_size)
    log::warning(
        "interface {}: the slave side is coarser than the master side (mean face size {:.3g} "
        "vs {:.3g}); each slave multiplier then couples to many master nodes and condensation "
        "fills the matrix: make the finer side the slave (swap `slave` and `master`)",
        ti.name, ti.mean_slave_size, ti.mean_master_size);
}

void InterfaceSystem::add_contact(const input::InterfaceConfig& ic, std::size_t i,
                                  const InterfaceContext& context,
                                  std::span<const int> tie_of_node) {
  const contact::ContactSpec spec = contact_spec(ic, mesh_, context);
  try {
    contacts_.push_back(
        std::make_unique<contact::ContactInterface>(mesh_, spec, context.prescribed_mask));
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    throw InputError(ic.where, fmt::format("interfaces[{}]", i), e.what());
  }
  const contact::ContactInterface& ci = *contacts_.back();
  const std::vector<double>& x = mesh_.coordinates;
  for (Index node : ci.surfaces().slave_nodes)
    if (tie_of_node[node] >= 0)
      throw InputError(
          ic.where, fmt::format("interfaces[{}].slave", i),
          fmt::format("node {} at ({:.6g}, {:.6g}, {:.6g}) is a slave node of contact interface "
                      "'{}' and a node of tying interface '{}': a node cannot be both tied and "
                      "in contact (make the contact surface stop short of the tied interface, "
                      "or swap the contact sides)",
                      node, x[3 * node], x[3 * node + 1], x[3 * node + 2], ic.name,
                      ties_[tie_of_node[node]].name));
  // A slave node shared with an earlier contact interface: as a saddle point each interface's
  // multipliers are unknowns and the node's force is their sum; condensed, each interface
  // eliminates the node's rows with its own multiplier alone, and Newton cannot converge once
  // both touch (measured: a punch pressed on a block and against a wall).
  for (std::size_t k = 0; k + 1 < contacts_.size(); ++k) {
    const contact::ContactInterface& other = *contacts_[k];
    std::vector<Index> shared;
    std::set_intersection(ci.surfaces().slave_nodes.begin(), ci.surfaces().slave_nodes.end(),
                          other.surfaces().slave_nodes.begin(), other.surfaces().slave_nodes.end(),
                          std::back_inserter(shared));
    if (shared.empty() || (ci.solution() == solver::ConstraintSolution::saddle_point &&
                           other.solution() == solver::ConstraintSolution::saddle_point))
      continue;
    const Index g = shared.front();
    throw InputError(
        ic.where, fmt::format("interfaces[{}].slave", i),
        fmt::format(
            "contact interfaces '{}' and '{}' share {} slave node(s) (e.g. node {} at ({:.6g}, "
            "{:.6g}, {:.6g})) and one of them is condensed: a condensed interface eliminates a "
            "slave node's equations with its own multiplier alone. Make them one interface "
            "with both sides (slave: [..., ...], master: [..., ...]), or solve both as saddle "
            "points (`solution: saddle_point`, with `multiplier: standard` or dual)",
            other.name(), ci.name(), shared.size(), g, x[3 * g], x[3 * g + 1], x[3 * g + 2]));
  }
  log::info(
      "interface {}: contact, {} slave faces, {} master faces, {} slave nodes, {}, c_n = {:.4g}",
      ci.name(), ci.surfaces().slave_faces.size(), ci.surfaces().master_faces.size(), ci.n_slave(),
      solver::name(ci.solution()), ci.c_n());
}

void InterfaceSystem::number_unknowns(Index n_full) {
  // Condensed ties -> u = T u_r; saddle-point interfaces -> constraint rows on u.
  std::vector<solver::TieTerm> terms;
  std::vector<Eigen::Triplet<double>> b_triplets;
  Index rows = 0;
  for (std::size_t i = 0; i < ties_.size(); ++i) {
    const tying::TyingInterface& ti = ties_[i];
    if (tie_solution_[i] == solver::ConstraintSolution::condensation) {
      saddle_offset_.push_back(-1);
      for (const tying::NodeTie& t : ti.ties)
        for (int k = 0; k < 3; ++k)
          terms.push_back({3 * t.slave + k, 3 * t.other + k, t.coefficient});
      continue;
    }
    saddle_offset_.push_back(rows);
    for (Index r = 0; r < ti.G.rows(); ++r)
      for (tying::RowMatrix::InnerIterator it(ti.G, r); it; ++it)
        for (int k = 0; k < 3; ++k)
          b_triplets.emplace_back(rows + 3 * r + k, 3 * ti.columns[it.col()] + k, it.value());
    rows += 3 * static_cast<Index>(ti.kept.size());
  }
  condensation_ = solver::TieCondensation(n_full, terms);
  n_reduced_ = condensation_.n_reduced();
  n_saddle_ = rows;
  for (const auto& c : contacts_) {
    contact_offset_.push_back(c->n_multipliers() > 0 ? n_contact_ : -1);
    n_contact_ += c->n_multipliers();
    for (Index node : c->surfaces().slave_nodes) contact_index(3 * node);
    for (Index node : c->surfaces().master_nodes) contact_index(3 * node);
  }
  if (ties_.empty() && contacts_.empty()) return;

  fem::SparseMatrix B(rows, n_full);
  B.setFromTriplets(b_triplets.begin(), b_triplets.end());
  B_reduced_ = B * condensation_.transformation();
  B_reduced_.makeCompressed();
  B_reduced_t_ = B_reduced_.transpose();
  // The system's pattern is built at the first assembly (prepare_tie_structure(); with contact
  // assemble_with_contact()), from the structure's pattern then: after distribute() only the
  // couplings of this process's cells.
}

void InterfaceSystem::prepare_tie_structure() {
  tie_structure_ready_ = true;
  const fem::SparseMatrix& reduced = condensation_.prepare(solid_.pattern());
  // Without saddle points the system is T^T K T itself, written straight into Newton's matrix
  // with the condensation's own pattern: no copies here.
  if (n_saddle_ == 0) return;
  K_reduced_ = reduced;
  // [K_r B_r^T; B_r 0] with a structural zero diagonal for the multipliers.
  std::vector<Eigen::Triplet<double>> triplets;
  for (int j = 0; j < reduced.outerSize(); ++j)
    for (fem::SparseMatrix::InnerIterator it(reduced, j); it; ++it)
      triplets.emplace_back(it.row(), j, 0.0);
  for (int j = 0; j < B_reduced_.outerSize(); ++j)
    for (fem::SparseMatrix::InnerIterator it(B_reduced_, j); it; ++it) {
      triplets.emplace_back(n_reduced_ + it.row(), j, it.value());
      triplets.emplace_back(j, n_reduced_ + it.row(), it.value());
    }
  for (Index i = 0; i < n_saddle_; ++i) triplets.emplace_back(n_reduced_ + i, n_reduced_ + i, 0.0);
  pattern_.resize(n_dofs(), n_dofs());
  pattern_.setFromTriplets(triplets.begin(), triplets.end());
  pattern_.makeCompressed();
  reduced_in_total_.resize(reduced.nonZeros());
  for (int j = 0; j < reduced.outerSize(); ++j) {
    [[maybe_unused]] const int* begin = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[j];
    for (int p = reduced.outerIndexPtr()[j]; p < reduced.outerIndexPtr()[j + 1]; ++p) {
      // Column j of the total starts with the reduced block's rows, in the same order.
      const int offset = p - reduced.outerIndexPtr()[j];
      MORTISE_ASSERT(begin[offset] == reduced.innerIndexPtr()[p], "saddle pattern layout");
      reduced_in_total_[p] = pattern_.outerIndexPtr()[j] + offset;
    }
  }
}

bool InterfaceSystem::tangent_is_symmetric() const {
  return n_saddle_ == 0 && contacts_.empty() && solid_.tangent_is_symmetric();
}

Index InterfaceSystem::contact_index(Index dof) const {
  const Index r = condensation_.reduced_index(dof);
  if (r < 0)
    fail(
        "node {} is on a contact surface and is a tied slave node (condensed away): contact "
        "surfaces must not contain the slave side of a condensed tying interface (use the tied "
        "interface's other side as slave, or `solution: saddle_point` for the tie)",
        dof / 3);
  return r;
}

std::vector<double> InterfaceSystem::to_full(const fem::Vector& y_reduced) const {
  std::vector<double> y(condensation_.n_full(), 0.0);
  for (Index d = 0; d < condensation_.n_full(); ++d) {
    const Index r = condensation_.reduced_index(d);
    if (r >= 0) y[d] = y_reduced[r];
  }
  return y;
}

void InterfaceSystem::assemble(double t, const fem::Vector& x, fem::Vector& R,
                               fem::SparseMatrix* K) {
  Timer timer;
  const AssemblyPhases before = phases_;
  assemble_parts(t, x, R, K);
  // The element loop and the contact evaluation are timed where they run; the rest is the
  // condensation and the assembly of the system matrix.
  phases_.condensation +=
      timer.seconds() - (phases_.solid - before.solid) - (phases_.interfaces - before.interfaces);
}

void InterfaceSystem::assemble_parts(double t, const fem::Vector& x, fem::Vector& R,
                                     fem::SparseMatrix* K) {
  if (!contacts_.empty()) {
    assemble_with_contact(t, x, R, K);
    return;
  }
  Timer solid_timer;
  if (ties_.empty()) {
    solid_.assemble(t, x, R, K);
    phases_.solid += solid_timer.seconds();
    return;
  }
  if (K && !tie_structure_ready_) prepare_tie_structure();
  const fem::Vector u_r = x.head(n_reduced_);
  condensation_.expand(u_r, u_);
  solid_timer.reset();
  solid_.assemble(t, u_, R_full_, K ? &K_full_ : nullptr);
  phases_.solid += solid_timer.seconds();
  condensation_.reduce(R_full_, R_reduced_);
  R.resize(n_dofs());
  R.head(n_reduced_) = R_reduced_;
  if (n_saddle_ > 0) {
    const fem::Vector z = x.tail(n_saddle_);
    R.head(n_reduced_) += B_reduced_t_ * z;
    R.tail(n_saddle_) = B_reduced_ * u_r;
  }
  if (!K) return;
  const fem::SparseMatrix& system_pattern =
      n_saddle_ == 0 ? condensation_.reduced_pattern() : pattern_;
  if (K->rows() != system_pattern.rows() || K->nonZeros() != system_pattern.nonZeros())
    *K = system_pattern;
  if (n_saddle_ == 0) {
    // Distributed: the linear solver reads of a symmetric matrix only this process's columns.
    condensation_.reduce(
        K_full_, *K, own_columns() ? std::span<const char>(owned_rows_) : std::span<const char>());
    return;
  }
  condensation_.reduce(K_full_, K_reduced_);
  // Displacement block from K_r; the constraint blocks keep the pattern's constant values.
  const double* source = K_reduced_.valuePtr();
  double* target = K->valuePtr();
  for (std::size_t p = 0; p < reduced_in_total_.size(); ++p)
    target[reduced_in_total_[p]] = source[p];
}

void InterfaceSystem::assemble_with_contact(double t, const fem::Vector& x, fem::Vector& R,
                                            fem::SparseMatrix* K) {
  const fem::Vector u_r = x.head(n_reduced_);
  condensation_.expand(u_r, u_);
  // The structure, reduced by the condensed ties (always with its tangent: the contact
  // condensation combines its rows). Without condensed ties K_r is the structure's tangent.
  Timer phase;
  solid_.assemble(t, u_, R_full_, &K_full_);
  phases_.solid += phase.seconds();
  condensation_.reduce(R_full_, R_reduced_);
  if (!condensation_.empty()) {
    // K_full_ has the structure's pattern now (the structure keeps no copy of it).
    if (K_reduced_.rows() != n_reduced_) K_reduced_ = condensation_.prepare(K_full_);
    condensation_.reduce(K_full_, K_reduced_);
  }
  const fem::SparseMatrix& K_r = structure_tangent();
  R_hat_ = R_reduced_;

  // Contact: evaluate, stiffness, condensation row operators, saddle blocks.
  kc_.clear();
  dl_.clear();
  e_rows_.clear();
  e_rhs_.clear();
  saddle_.clear();  // rows/columns of the whole system beyond the reduced block
  fem::Vector R_extra = fem::Vector::Zero(n_saddle_ + n_contact_);
  const std::span<const double> us(u_.data(), u_.size());
  for (std::size_t c = 0; c < contacts_.size(); ++c) {
    contact::ContactInterface& ci = *contacts_[c];
    const Index offset = contact_offset_[c];
    std::span<const double> z;
    if (offset >= 0)
      z = std::span<const double>(x.data() + n_reduced_ + n_saddle_ + offset, ci.n_multipliers());
    phase.reset();
    ci.evaluate(us, z);
    phases_.interfaces += phase.seconds();
    for (const contact::Triplet& k : ci.stiffness())
      kc_.emplace_back(contact_index(k.row()), contact_index(k.col()), k.value());
    if (offset < 0) {
      contact::RowOperator op;
      ci.condensation(op);
      for (const contact::Triplet& d : op.dL)
        dl_.emplace_back(contact_index(d.row()), contact_index(d.col()), d.value());
      for (const contact::Triplet& d : op.E)
        e_rows_.emplace_back(contact_index(d.row()), contact_index(d.col()), d.value());
      for (const auto& [row, value] : op.e) e_rhs_.emplace_back(contact_index(row), value);
    } else {
      contact::SaddleBlocks b;
      ci.saddle_blocks(b);
      const Index base = n_reduced_ + n_saddle_ + offset;
      for (const contact::Triplet& d : b.Bt)
        saddle_.emplace_back(contact_index(d.row()), base + d.col(), d.value());
      for (const contact::Triplet& d : b.Cu)
        saddle_.emplace_back(base + d.row(), contact_index(d.col()), d.value());
      for (const contact::Triplet& d : b.Cz)
        saddle_.emplace_back(base + d.row(), base + d.col(), d.value());
      for (const auto& [dof, value] : b.r_u) R_hat_[contact_index(dof)] += value;
      for (Index k = 0; k < ci.n_multipliers(); ++k) R_extra[n_saddle_ + offset + k] = b.r_z[k];
    }
  }
  // K^ = K_r + K_c; K_top = K^ + dL K^ + E = K_r + X with the small X = K_c + dL K_r + dL K_c
  // + E (dL has rows and columns only at the interfaces), so K_r is neither copied nor summed
  // into temporaries. R_top = R^ + dL R^ + e.
  Kc_.resize(n_reduced_, n_reduced_);
  Kc_.setFromTriplets(kc_.begin(), kc_.end());
  fem::SparseMatrix dL(n_reduced_, n_reduced_), E(n_reduced_, n_reduced_);
  dL.setFromTriplets(dl_.begin(), dl_.end());
  E.setFromTriplets(e_rows_.begin(), e_rows_.end());
  fem::Vector R_top = R_hat_ + dL * R_hat_;
  for (const auto& [row, value] : e_rhs_) R_top[row] += value;

  R.resize(n_dofs());
  R.head(n_reduced_) = R_top;
  R.tail(n_saddle_ + n_contact_) = R_extra;
  if (n_saddle_ > 0) {
    const fem::Vector zt = x.segment(n_reduced_, n_saddle_);
    R.head(n_reduced_) += B_reduced_t_ * zt;
    R.segment(n_reduced_, n_saddle_) = B_reduced_ * u_r;
  }
  if (!K) return;
  fem::SparseMatrix X = Kc_ + E;
  if (dL.nonZeros() > 0) X += fem::SparseMatrix(dL * K_r) + fem::SparseMatrix(dL * Kc_);
  X.makeCompressed();
  // The system's small part: X, the saddle-point tying and contact blocks, and a structural
  // diagonal (the multipliers' rows, and rows a constraint may empty).
  extra_.clear();
  extra_.reserve(static_cast<std::size_t>(X.nonZeros()) + saddle_.size() +
                 2 * static_cast<std::size_t>(B_reduced_.nonZeros()) +
                 static_cast<std::size_t>(n_dofs()));
  for (int j = 0; j < X.outerSize(); ++j)
    for (fem::SparseMatrix::InnerIterator it(X, j); it; ++it)
      extra_.emplace_back(it.row(), j, it.value());
  for (int j = 0; j < B_reduced_.outerSize(); ++j)
    for (fem::SparseMatrix::InnerIterator it(B_reduced_, j); it; ++it) {
      extra_.emplace_back(n_reduced_ + it.row(), j, it.value());
      extra_.emplace_back(j, n_reduced_ + it.row(), it.value());
    }
  extra_.insert(extra_.end(), saddle_.begin(), saddle_.end());
  for (Index i = 0; i < n_dofs(); ++i) extra_.emplace_back(i, i, 0.0);
  fem::SparseMatrix small(n_dofs(), n_dofs());
  small.setFromTriplets(extra_.begin(), extra_.end());
  small.makeCompressed();
  // The pattern follows the active set and the contact geometry. Keeping it as the union of
  // every pattern seen (explicit zeros elsewhere) lets the linear solver reuse its symbolic
  // analysis once the union has settled, instead of re-ordering at every active-set change;
  // it is rebuilt only when an entry falls outside it.
  fem::sum_in_growing_pattern(contact_pattern_, K_r, small, *K);
}

void InterfaceSystem::update(const fem::Vector& dx, fem::Vector& x) {
  x += dx;
  if (contacts_.empty()) return;
  bool any_condensed = false;
  for (std::size_t c = 0; c < contacts_.size(); ++c) any_condensed |= contact_offset_[c] < 0;
  if (!any_condensed) return;
  // y = R^ + K^ dd at the slave dofs gives the condensed multipliers (K^ = K_r + K_c of the
  // last assembly).
  const fem::SparseMatrix& K_r = structure_tangent();
  const fem::Vector dd = dx.head(n_reduced_);
  const fem::Vector y = R_hat_ + K_r * dd + Kc_ * dd;
  const std::vector<double> y_full = to_full(y);
  for (std::size_t c = 0; c < contacts_.size(); ++c)
    if (contact_offset_[c] < 0) contacts_[c]->recover(y_full);
}

const solver::Preconditioner* InterfaceSystem::preconditioner(std::span<const char> is_prescribed,
                                                              solver::LinearSolver& linear) {
  if (contacts_.empty()) return nullptr;
  // Why not, said once per run (the summary's linear_solver tells what each step used).
  const auto refuse = [&](std::string_view why) -> const solver::Preconditioner* {
    if (!preconditioner_refusal_reported_)
      log::detail("contact: condensed systems factorised directly ({})", why);
    preconditioner_refusal_reported_ = true;
    return nullptr;
  };
  if (n_saddle_ > 0 || n_contact_ > 0) return refuse("multipliers as unknowns");
  if (preconditioner_failures_ >= 2) return refuse("FGMRES failed twice in a row");
  if (!solid_.tangent_is_symmetric())
    return refuse("the structure's tangent is not symmetric, e.g. follower pressure");
  std::vector<ContactPreconditioner::Row> rows;
  std::vector<contact::ContactInterface::FixedGeometryRow> fixed;
  const auto dofs = [&](Index node) {
    return std::array<Index, 3>{contact_index(3 * node), contact_index(3 * node + 1),
                                contact_index(3 * node + 2)};
  };
  for (const auto& c : contacts_) {
    if (!c->fixed_geometry_rows(fixed))
      return refuse("point_line_surface, or quadratic faces' edge transformations");
    for (const auto& f : fixed) {
      ContactPreconditioner::Row row;
      row.dof = dofs(f.node);
      row.frame = f.frame;
      for (const auto& [node, w] : f.masters) row.masters.emplace_back(dofs(node), w);
      rows.push_back(std::move(row));
    }
  }
  const fem::SparseMatrix& K_r = structure_tangent();
  if (!contact_preconditioner_.setup(K_r, std::move(rows), is_prescribed, linear))
    return refuse(
        "an active node's normal along prescribed directions, or a node both slave and master");
  return &contact_preconditioner_;
}

void InterfaceSystem::preconditioner_result(bool converged) {
  preconditioner_failures_ = converged ? 0 : preconditioner_failures_ + 1;
  if (preconditioner_failures_ == 2)
    log::info(
        "contact: FGMRES with the symmetric null-space preconditioner failed twice in a row; "
        "the condensed systems are factorised directly from now on");
}

bool InterfaceSystem::state_converged() const {
  for (const auto& c : contacts_)
    if (c->active_set_changed()) return false;
  return true;
}

std::string InterfaceSystem::iteration_note() const {
  std::string note;
  for (const auto& c : contacts_) note += (note.empty() ? "" : "; ") + c->note();
  return note;
}

std::string InterfaceSystem::accept_step(double t, const fem::Vector& x) {
  if (contacts_.empty()) return {};
  const fem::Vector u = displacement(x);
  for (const auto& ci : contacts_) {
    std::string overlap = ci->overlap(std::span<const double>(u.data(), u.size()));
    if (!overlap.empty()) return fmt::format("at t = {:.6g}: {}", t, overlap);
  }
  return {};
}

void InterfaceSystem::commit_step() {
  if (contacts_.empty()) return;
  // The multipliers of the converged state itself (dd = 0): z = -D^-1 T R^.
  const bool have_residual = R_hat_.size() == n_reduced_;
  const std::vector<double> y_full = have_residual ? to_full(R_hat_) : std::vector<double>{};
  for (std::size_t c = 0; c < contacts_.size(); ++c) {
    if (contact_offset_[c] < 0 && have_residual) contacts_[c]->recover(y_full);
    contacts_[c]->commit();
  }
}

void InterfaceSystem::reset_step() {
  for (const auto& c : contacts_) c->reset();
}

void InterfaceSystem::prescribed(double t, solver::PrescribedDofs& out) const {
  solver::PrescribedDofs full;
  solid_.prescribed(t, full);
  if (condensation_.empty()) {
    out = std::move(full);
    return;
  }
  out.dofs.clear();
  out.values.clear();
  for (std::size_t k = 0; k < full.dofs.size(); ++k) {
    const Index r = condensation_.reduced_index(full.dofs[k]);
    if (r < 0)
      fail(
          "dof {} (node {}, component {}) is both prescribed and tied: a slave node on a "
          "Dirichlet boundary needs the crosspoint treatment (crosspoints: auto)",
          full.dofs[k], full.dofs[k] / 3, "xyz"[full.dofs[k] % 3]);
    out.dofs.push_back(r);
    out.values.push_back(full.values[k]);
  }
  // reduced indices increase with the full ones: the order stays sorted
}

solver::NearNullSpace InterfaceSystem::near_null_space() const {
  // The six rigid-body modes of the whole mesh on its reference configuration: translations,
  // and rotations about the axes through the centroid scaled by the RMS radius (every mode a
  // displacement of order 1).
  const Index n_nodes = mesh_.n_nodes();
  Vec3 centroid = Vec3::Zero();
  for (Index i = 0; i < n_nodes; ++i) centroid += mesh_.node(i);
  if (n_nodes > 0) centroid /= static_cast<double>(n_nodes);
  double radius2 = 0;
  for (Index i = 0; i < n_nodes; ++i) radius2 += (mesh_.node(i) - centroid).squaredNorm();
  const double radius = n_nodes > 0 ? std::sqrt(radius2 / static_cast<double>(n_nodes)) : 1.0;
  const double scale = radius > 0 ? 1.0 / radius : 1.0;
  const bool reduced = condensation_.n_full() == 3 * n_nodes;
  solver::NearNullSpace space;
  for (int mode = 0; mode < 6; ++mode) {
    fem::Vector full = fem::Vector::Zero(3 * n_nodes);
    for (Index i = 0; i < n_nodes; ++i) {
      Vec3 u = Vec3::Zero();
      if (mode < 3) {
        u[mode] = 1.0;
      } else {
        Vec3 axis = Vec3::Zero();
        axis[mode - 3] = 1.0;
        u = scale * axis.cross(mesh_.node(i) - centroid);
      }
      full.segment<3>(3 * i) = u;
    }
    fem::Vector v = fem::Vector::Zero(n_dofs());  // zero on the multiplier unknowns
    if (reduced) {
      fem::Vector r;
      condensation_.restrict(full, r);
      v.head(r.size()) = r;
    } else {
      v.head(full.size()) = full;
    }
    space.vectors.push_back(std::move(v));
  }
  // Nodal blocks of 3 if every unknown is a displacement and each node keeps all three of its
  // components or none (the tied slave nodes' are condensed out together).
  bool blocked = n_saddle_ + n_contact_ == 0;
  if (blocked && reduced)
    for (Index i = 0; i < n_nodes && blocked; ++i) {
      const Index r0 = condensation_.reduced_index(3 * i);
      for (int c = 1; c < 3; ++c) {
        const Index rc = condensation_.reduced_index(3 * i + c);
        if ((r0 < 0) != (rc < 0) || (r0 >= 0 && (rc != r0 + c || r0 % 3 != 0))) blocked = false;
      }
    }
  space.block_size = blocked ? 3 : 1;
  return space;
}

solver::RowOwnership InterfaceSystem::distribute(std::span<const int> node_owner, int rank) {
  const Index n_nodes = mesh_.n_nodes();
  MORTISE_CHECK(static_cast<Index>(node_owner.size()) == n_nodes,
                "InterfaceSystem::distribute: {} node owners for {} nodes", node_owner.size(),
                n_nodes);
  std::vector<char> owned(static_cast<std::size_t>(n_nodes), 0);
  for (Index n = 0; n < n_nodes; ++n) owned[static_cast<std::size_t>(n)] = node_owner[n] == rank;
  // Rows this process needs complete: its own, and every contact slave node's (the condensation
  // combines them into their masters' rows, the recovery reads them).
  std::vector<char> needed = owned;
  for (const auto& c : contacts_)
    for (Index node : c->surfaces().slave_nodes) needed[static_cast<std::size_t>(node)] = 1;
  std::vector<char> complete = needed;
  solver::RowOwnership ownership;
  ownership.block_size = 1;
  ownership.owner.resize(static_cast<std::size_t>(n_dofs()));
  if (condensation_.empty()) {
    for (Index d = 0; d < n_reduced_; ++d)
      ownership.owner[static_cast<std::size_t>(d)] = node_owner[d / 3];
  } else {
    // The full dof of every reduced unknown (its owner is its node's), and T's columns: a slave
    // dof in column r depends on that unknown, so its node's rows are needed where r is.
    std::vector<Index> full_of(static_cast<std::size_t>(n_reduced_), -1);
    for (Index d = 0; d < condensation_.n_full(); ++d)
      if (const Index r = condensation_.reduced_index(d); r >= 0)
        full_of[static_cast<std::size_t>(r)] = d;
    const fem::SparseMatrix& T = condensation_.transformation();
    for (Index r = 0; r < n_reduced_; ++r) {
      const Index node = full_of[static_cast<std::size_t>(r)] / 3;
      const int owner = node_owner[node];
      ownership.owner[static_cast<std::size_t>(r)] = owner;
      if (!needed[static_cast<std::size_t>(node)]) continue;
      for (fem::SparseMatrix::InnerIterator it(T, r); it; ++it)
        if (condensation_.reduced_index(static_cast<Index>(it.row())) < 0)
          complete[static_cast<std::size_t>(it.row() / 3)] = 1;
    }
  }
  // Multiplier rows: with their node (3 per kept tying node, 3 per contact slave node).
  for (std::size_t i = 0; i < ties_.size(); ++i) {
    if (saddle_offset_[i] < 0) continue;
    const Index base = n_reduced_ + saddle_offset_[i];
    for (std::size_t r = 0; r < ties_[i].kept.size(); ++r)
      for (int k = 0; k < 3; ++k)
        ownership.owner[static_cast<std::size_t>(base + 3 * static_cast<Index>(r) + k)] =
            node_owner[ties_[i].kept[r]];
  }
  for (std::size_t c = 0; c < contacts_.size(); ++c) {
    if (contact_offset_[c] < 0) continue;
    const Index base = n_reduced_ + n_saddle_ + contact_offset_[c];
    const std::vector<Index>& slaves = contacts_[c]->surfaces().slave_nodes;
    for (std::size_t j = 0; j < slaves.size(); ++j)
      for (int k = 0; k < 3; ++k)
        ownership.owner[static_cast<std::size_t>(base + 3 * static_cast<Index>(j) + k)] =
            node_owner[slaves[j]];
  }
  owned_rows_.resize(ownership.owner.size());
  for (std::size_t d = 0; d < owned_rows_.size(); ++d) owned_rows_[d] = ownership.owner[d] == rank;
  solid_.distribute(std::move(owned), complete);
  return ownership;
}

void InterfaceSystem::share_contact_evaluation(int rank, int count) {
  MORTISE_CHECK(count >= 1 && rank >= 0 && rank < count,
                "internal error: process {} of {} shares the contact evaluation", rank, count);
  for (const auto& c : contacts_) {
    contact::FaceShare share;
    share.faces = mortar::FaceRange::share(c->surfaces().slave_faces.size(), rank, count);
    share.exchange = exchange_contact_faces;
    c->share_evaluation(std::move(share));
  }
}

void InterfaceSystem::multiply(const fem::SparseMatrix& K, const fem::Vector& v,
                               fem::Vector& w) const {
  if (owned_rows_.empty()) {
    w = K * v;
    return;
  }
  MORTISE_CHECK(K.rows() == static_cast<Index>(owned_rows_.size()) && v.size() == K.cols(),
                "internal error: product of a {}x{} tangent with {} owned-row flags", K.rows(),
                K.cols(), owned_rows_.size());
  w.setZero(K.rows());
  const int* outer = K.outerIndexPtr();
  const int* inner = K.innerIndexPtr();
  const double* values = K.valuePtr();
  // A symmetric T^T K T is complete in this process's columns only (assemble_parts), any other
  // system in its rows: each entry of K v is then formed on one process.
  const bool by_columns = own_columns();
  for (Index j = 0; j < K.cols(); ++j) {
    const double vj = v[j];
    if (vj == 0.0) continue;
    if (by_columns) {
      if (owned_rows_[static_cast<std::size_t>(j)])
        for (int p = outer[j]; p < outer[j + 1]; ++p) w[inner[p]] += values[p] * vj;
      continue;
    }
    for (int p = outer[j]; p < outer[j + 1]; ++p)
      if (owned_rows_[static_cast<std::size_t>(inner[p])]) w[inner[p]] += values[p] * vj;
  }
  solver::sum_over_processes(std::span<double>(w.data(), static_cast<std::size_t>(w.size())));
}

fem::Vector InterfaceSystem::displacement(const fem::Vector& x) const {
  if (ties_.empty() && contacts_.empty()) return x;
  fem::Vector u;
  condensation_.expand(x.head(n_reduced_), u);
  return u;
}

std::vector<InterfaceState> InterfaceSystem::evaluate(const fem::Vector& x, const fem::Vector& R,
                                                      fem::Vector& forces) const {
  forces.setZero(R.size());
  const std::span<double> fs(forces.data(), static_cast<std::size_t>(forces.size()));
  // Contact first: a condensed tie's multipliers balance the whole residual of its slave rows,
  // contact forces on them included.
  for (const auto& ci : contacts_) ci->add_residual_forces(fs);
  std::vector<InterfaceState> states;
  if (ties_.empty()) return states;
  const fem::Vector u = displacement(x);
  const fem::Vector R_contact = R + forces;
  const std::span<const double> us(u.data(), u.size()), Rs(R_contact.data(), R_contact.size());
  for (std::size_t i = 0; i < ties_.size(); ++i) {
    const tying::TyingInterface& ti = ties_[i];
    InterfaceState s;
    s.jumps = ti.jumps(us);
    if (saddle_offset_[i] >= 0) {
      const auto z = x.segment(n_reduced_ + saddle_offset_[i], 3 * ti.kept.size());
      s.multipliers.assign(z.data(), z.data() + z.size());
    } else {
      s.multipliers = ti.multipliers(Rs);
    }
    s.slave_force = ti.slave_force(s.multipliers);
    for (double j : s.jumps) s.max_jump = std::max(s.max_jump, std::abs(j));
    states.push_back(std::move(s));
  }
  // All ties' forces from the residual without any tie's: each balances its own rows.
  for (std::size_t i = 0; i < ties_.size(); ++i)
    ties_[i].add_residual_forces(states[i].multipliers, fs);
  return states;
}

std::vector<double> InterfaceSystem::multiplier_field(
    const std::vector<InterfaceState>& states) const {
  std::vector<double> field(3 * static_cast<std::size_t>(mesh_.n_nodes()), 0.0);
  for (std::size_t i = 0; i < states.size(); ++i)
    for (std::size_t r = 0; r < ties_[i].kept.size(); ++r)
      for (int k = 0; k < 3; ++k)
        field[3 * ties_[i].kept[r] + k] += states[i].multipliers[3 * r + k];
  return field;
}

void InterfaceSystem::restore_contact_pattern(const PatternSnapshot& p) {
  if (p.rows == 0) return;
  const auto inconsistent = [] { fail("restart: the stored tangent pattern is inconsistent"); };
  if (p.rows != n_dofs() || p.cols != n_dofs() ||
      static_cast<Index>(p.outer.size()) != p.cols + 1 || p.outer.front() != 0 ||
      static_cast<std::size_t>(p.outer.back()) != p.inner.size())
    inconsistent();
  for (Index j = 0; j < p.cols; ++j) {
    if (p.outer[j + 1] < p.outer[j]) inconsistent();
    for (int k = p.outer[j]; k < p.outer[j + 1]; ++k)
      if (p.inner[k] < 0 || p.inner[k] >= p.rows ||
          (k > p.outer[j] && p.inner[k] <= p.inner[k - 1]))
        inconsistent();
  }
  contact_pattern_ = p;
}

}  // namespace mortise::problem
