#include "mortise/problem/solid_model.h"

#include <omp.h>

#include <algorithm>
#include <limits>
#include <optional>

#include "mortise/base/error.h"
#include "mortise/base/first_error.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mechanics/body_force.h"
#include "mortise/mechanics/body_force_field.h"
#include "mortise/mechanics/solid_element.h"
#include "mortise/mechanics/surface_load.h"
#include "mortise/solver/processes.h"

namespace mortise::problem {
namespace {

constexpr int max_cell_dofs = 3 * fem::max_cell_nodes;

/// Reference centroid of a group of nodes (where x-dependent load values are evaluated).
Vec3 centroid(const mesh::Mesh& mesh, std::span<const Index> nodes) {
  Vec3 c = Vec3::Zero();
  for (Index n : nodes) c += mesh.node(n);
  return c / static_cast<double>(nodes.size());
}

}  // namespace

/// Per-thread buffers, allocated once.
struct SolidModel::Workspace {
  struct Thread {
    mechanics::SolidScratch scratch;
    std::vector<double> X = std::vector<double>(max_cell_dofs);
    std::vector<double> u = std::vector<double>(max_cell_dofs);
    std::vector<double> f = std::vector<double>(max_cell_dofs);
    std::vector<double> K = std::vector<double>(max_cell_dofs * max_cell_dofs);
  };
  std::vector<Thread> threads;
};

namespace {

/// Runs `work`; a failure on any process (also std::bad_alloc: the others must not wait) becomes
/// the same mortise::Error on all, with the lowest-ranked failing process's message. Collective.
template <typename Work>
void agreed_on_every_process(Work&& work) {
  std::optional<std::string> failure;
  try {
    work();
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (const std::optional<std::string> first = solver::first_error(failure)) throw Error(*first);
}

}  // namespace

SolidModel::SolidModel(const mesh::Mesh& mesh, SolidModelDescription description)
    : mesh_(mesh), description_(std::move(description)), workspace_(std::make_unique<Workspace>()) {
  const Index n_nodes = mesh_.n_nodes();
  for (Index n = 0; n < n_nodes; ++n)
    coordinate_scale_ =
        std::max(coordinate_scale_,
                 Eigen::Map<const Vec3>(&mesh_.coordinates[3 * n]).lpNorm<Eigen::Infinity>());
  std::vector<char> attached(n_nodes, 0);
  for (const SolidBlock& sb : description_.blocks) {
    const mesh::Block& block = mesh_.blocks[sb.block];
    for (const Index n : block.connectivity) attached[n] = 1;
    const int n = fem::n_nodes(block.type);
    block_colours_.push_back(fem::colour_groups(block.connectivity, n, n_nodes));
    block_rules_.push_back(&mechanics::default_rule(block.type));
  }
  for (Index n = 0; n < n_nodes; ++n)
    if (!attached[n]) orphan_nodes_.push_back(n);
  for (const SurfaceLoad& load : description_.surface_loads) {
    if (load.kind == SurfaceLoad::Kind::pressure && load.follower) symmetric_ = false;
    auto& colours = load_colours_.emplace_back();
    for (const FaceGroup& g : load.groups)
      colours.push_back(fem::colour_groups(g.connectivity, fem::n_nodes(g.face_type), n_nodes));
  }
  workspace_->threads.resize(std::max(1, omp_get_max_threads()));
}

const fem::SparseMatrix& SolidModel::pattern() {
  if (!structure_built_ || pattern_.rows() != pattern_rows_) build_structure();
  return pattern_;
}

void SolidModel::build_structure() {
  // The cells (and load faces) this process computes: all of them, or after distribute() those
  // touching its complete nodes. Follower pressure couples only nodes of one face, which are
  // nodes of one cell already; the faces' cliques are added anyway so that loads on any
  // surface stay inside the pattern.
  const Index n_nodes = mesh_.n_nodes();
  fem::SparsityBuilder builder(n_nodes);
  const auto computed = [&](const std::vector<std::vector<Index>>& colours, std::size_t n_groups) {
    std::vector<char> mask(n_groups, 0);
    for (const std::vector<Index>& colour : colours)
      for (const Index g : colour) mask[static_cast<std::size_t>(g)] = 1;
    return mask;
  };
  std::vector<std::vector<char>> block_cells;
  for (std::size_t b = 0; b < description_.blocks.size(); ++b) {
    const mesh::Block& block = mesh_.blocks[description_.blocks[b].block];
    block_cells.push_back(computed(block_colours_[b], static_cast<std::size_t>(block.n_cells())));
    for (Index c = 0; c < block.n_cells(); ++c)
      if (block_cells.back()[static_cast<std::size_t>(c)]) builder.add_clique(block.cell(c));
  }
  std::vector<std::vector<std::vector<char>>> load_faces;
  for (std::size_t l = 0; l < description_.surface_loads.size(); ++l) {
    auto& faces = load_faces.emplace_back();
    const SurfaceLoad& load = description_.surface_loads[l];
    for (std::size_t g = 0; g < load.groups.size(); ++g) {
      const FaceGroup& group = load.groups[g];
      const auto n = static_cast<std::size_t>(fem::n_nodes(group.face_type));
      faces.push_back(computed(load_colours_[l][g], group.connectivity.size() / n));
      for (std::size_t f = 0; f * n < group.connectivity.size(); ++f)
        if (faces.back()[f]) builder.add_clique({group.connectivity.data() + f * n, n});
    }
  }
  fem::SparseMatrix built = builder.build();
  pattern_.swap(built);  // not pattern_ = builder.build(): Eigen's move assignment copies
  pattern_rows_ = pattern_.rows();
  pattern_nonzeros_ = pattern_.nonZeros();
  block_scatter_.clear();
  for (std::size_t b = 0; b < description_.blocks.size(); ++b) {
    const mesh::Block& block = mesh_.blocks[description_.blocks[b].block];
    block_scatter_.push_back(fem::make_scatter_map(pattern_, block.connectivity,
                                                   fem::n_nodes(block.type), block_cells[b]));
  }
  load_scatter_.clear();
  for (std::size_t l = 0; l < description_.surface_loads.size(); ++l) {
    const SurfaceLoad& load = description_.surface_loads[l];
    auto& scatter = load_scatter_.emplace_back();
    for (std::size_t g = 0; g < load.groups.size(); ++g) {
      const FaceGroup& group = load.groups[g];
      const bool needs_tangent = load.kind == SurfaceLoad::Kind::pressure && load.follower;
      scatter.push_back(needs_tangent
                            ? fem::make_scatter_map(pattern_, group.connectivity,
                                                    fem::n_nodes(group.face_type), load_faces[l][g])
                            : fem::ScatterMap{});
    }
  }
  structure_built_ = true;
}

SolidModel::~SolidModel() = default;

void SolidModel::distribute(std::vector<char> owned, const std::vector<char>& complete) {
  MORTISE_CHECK(
      static_cast<Index>(owned.size()) == mesh_.n_nodes() && complete.size() == owned.size(),
      "SolidModel::distribute: {} owner and {} complete-row flags for {} nodes", owned.size(),
      complete.size(), mesh_.n_nodes());
  for (std::size_t n = 0; n < owned.size(); ++n)
    MORTISE_CHECK(!owned[n] || complete[n], "SolidModel::distribute: owned node {} is not complete",
                  n);
  MORTISE_CHECK(!distributed(), "SolidModel::distribute: called twice");
  owned_ = std::move(owned);
  // Only the cells and load faces touching a node of `complete` (the colouring stays valid for
  // any subset); the tangent's pattern and scatter maps are (re)built for those alone.
  const auto touches_complete = [&](std::span<const Index> nodes) {
    return std::any_of(nodes.begin(), nodes.end(),
                       [&](Index n) { return complete[static_cast<std::size_t>(n)] != 0; });
  };
  for (std::size_t b = 0; b < description_.blocks.size(); ++b) {
    const mesh::Block& block = mesh_.blocks[description_.blocks[b].block];
    for (std::vector<Index>& colour : block_colours_[b])
      std::erase_if(colour, [&](Index c) { return !touches_complete(block.cell(c)); });
  }
  for (std::size_t l = 0; l < description_.surface_loads.size(); ++l)
    for (std::size_t g = 0; g < description_.surface_loads[l].groups.size(); ++g) {
      const FaceGroup& group = description_.surface_loads[l].groups[g];
      const auto n = static_cast<std::size_t>(fem::n_nodes(group.face_type));
      for (std::vector<Index>& colour : load_colours_[l][g])
        std::erase_if(colour, [&](Index f) {
          return !touches_complete(
              {group.connectivity.data() + static_cast<std::size_t>(f) * n, n});
        });
    }
  structure_built_ = false;
  pattern_ = fem::SparseMatrix();
  pattern_rows_ = pattern_nonzeros_ = 0;
}

void SolidModel::assemble(double t, const fem::Vector& u, fem::Vector& R, fem::SparseMatrix* K) {
  assemble_parts(t, u, R, K, true);
}

fem::Vector SolidModel::external_forces(double t, const fem::Vector& u) {
  fem::Vector R;
  assemble_parts(t, u, R, nullptr, false);
  return -R;
}

void SolidModel::assemble_parts(double t, const fem::Vector& u, fem::Vector& R,
                                fem::SparseMatrix* K, bool internal) {
  if (!distributed()) {
    assemble_here(t, u, R, K, internal);
    return;
  }
  agreed_on_every_process([&] { assemble_here(t, u, R, K, internal); });
  // Each row from the process owning its node: complete there, partial elsewhere.
  for (Index n = 0; n < mesh_.n_nodes(); ++n)
    if (!owned_[static_cast<std::size_t>(n)]) R.segment<3>(3 * n).setZero();
  solver::sum_over_processes(std::span<double>(R.data(), static_cast<std::size_t>(R.size())));
}

void SolidModel::assemble_here(double t, const fem::Vector& u, fem::Vector& R, fem::SparseMatrix* K,
                               bool internal) {
  R.setZero(n_dofs());
  double* values = nullptr;
  const int* outer = nullptr;
  if (K && !structure_built_) build_structure();
  if (K) {
    // K takes the pattern itself (swapped, not copied: one matrix in memory; Eigen's move
    // assignment copies); pattern() builds it again if asked. The caller keeps K, e.g.
    // Newton's matrix over all steps.
    if (K->rows() != pattern_rows_ || K->nonZeros() != pattern_nonzeros_) {
      pattern();
      K->swap(pattern_);
    }
    pattern_ = fem::SparseMatrix();
    K->coeffs().setZero();
    values = K->valuePtr();
    outer = K->outerIndexPtr();
  }
  const double load_factor = t / description_.end_time;
  if (static_cast<int>(workspace_->threads.size()) < omp_get_max_threads())
    workspace_->threads.resize(omp_get_max_threads());
  FirstError error;

  // Internal forces.
  for (std::size_t b = 0; internal && b < description_.blocks.size(); ++b) {
    const SolidBlock& sb = description_.blocks[b];
    const mesh::Block& block = mesh_.blocks[sb.block];
    const int n = fem::n_nodes(block.type);
    const fem::QuadratureRule& rule = *block_rules_[b];
    for (const std::vector<Index>& colour : block_colours_[b]) {
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t k = 0; k < static_cast<std::ptrdiff_t>(colour.size()); ++k) {
        const Index c = colour[k];
        Workspace::Thread& w = workspace_->threads[omp_get_thread_num()];
        const auto nodes = block.cell(c);
        for (int i = 0; i < n; ++i)
          for (int d = 0; d < 3; ++d) {
            w.X[3 * i + d] = mesh_.coordinates[3 * nodes[i] + d];
            w.u[3 * i + d] = u[3 * nodes[i] + d];
          }
        try {
          const mechanics::ElementStatus status = mechanics::solid_element(
              block.type, rule, sb.material, {w.X.data(), 3u * n}, {w.u.data(), 3u * n}, w.f.data(),
              K ? w.K.data() : nullptr, w.scratch);
          if (status == mechanics::ElementStatus::inverted && sb.material.law->barrier()) {
            error.record(
                c, fmt::format("cell {} of block '{}' is inverted (det F <= 0)", c, block.name)
                       .c_str());
            continue;
          }
        } catch (const Error& e) {
          error.record(c, e.what());
          continue;
        }
        fem::scatter_vector(R.data(), nodes, w.f.data());
        if (K) fem::scatter_matrix(values, outer, nodes, block_scatter_[b].group(c), w.K.data());
      }
      error.rethrow();
    }
  }

  // Surface loads: R -= f_ext, K -= d f_ext / du.
  for (std::size_t l = 0; l < description_.surface_loads.size(); ++l) {
    const SurfaceLoad& load = description_.surface_loads[l];
    for (std::size_t g = 0; g < load.groups.size(); ++g) {
      const FaceGroup& group = load.groups[g];
      const int n = fem::n_nodes(group.face_type);
      const fem::QuadratureRule& rule = mechanics::default_rule(group.face_type);
      const bool tangent = K && load.kind == SurfaceLoad::Kind::pressure && load.follower;
      for (const std::vector<Index>& colour : load_colours_[l][g]) {
#pragma omp parallel for schedule(static)
        for (std::ptrdiff_t k = 0; k < static_cast<std::ptrdiff_t>(colour.size()); ++k) {
          const Index f = colour[k];
          Workspace::Thread& w = workspace_->threads[omp_get_thread_num()];
          const std::span<const Index> nodes(
              group.connectivity.data() + static_cast<std::size_t>(f) * n,
              static_cast<std::size_t>(n));
          for (int i = 0; i < n; ++i)
            for (int d = 0; d < 3; ++d) {
              w.X[3 * i + d] = mesh_.coordinates[3 * nodes[i] + d];
              w.u[3 * i + d] = u[3 * nodes[i] + d];
            }
          const Vec3 x0 = centroid(mesh_, nodes);
          try {
            if (load.kind == SurfaceLoad::Kind::pressure) {
              const double p = load.value[0].evaluate(x0, t, load_factor);
              mechanics::pressure_load(group.face_type, rule, {w.X.data(), 3u * n},
                                       {w.u.data(), 3u * n}, p, load.follower, w.f.data(),
                                       tangent ? w.K.data() : nullptr);
            } else {
              const Vec3 traction(load.value[0].evaluate(x0, t, load_factor),
                                  load.value[1].evaluate(x0, t, load_factor),
                                  load.value[2].evaluate(x0, t, load_factor));
              mechanics::traction_load(group.face_type, rule, {w.X.data(), 3u * n}, traction,
                                       w.f.data());
            }
          } catch (const Error& e) {
            error.record(f, e.what());
            continue;
          }
          for (int i = 0; i < 3 * n; ++i) w.f[i] = -w.f[i];
          fem::scatter_vector(R.data(), nodes, w.f.data());
          if (tangent) {
            for (int i = 0; i < 9 * n * n; ++i) w.K[i] = -w.K[i];
            fem::scatter_matrix(values, outer, nodes, load_scatter_[l][g].group(f), w.K.data());
          }
        }
        error.rethrow();
      }
    }
  }

  // Body forces (dead, per reference volume; x-dependent ones evaluated at the quadrature
  // points). Serial over cells: cheap next to the stiffness.
  for (const BodyLoad& load : description_.body_loads) {
    Workspace::Thread& w = workspace_->threads[0];
    const bool uniform = load.value[0].function.is_uniform() &&
                         load.value[1].function.is_uniform() && load.value[2].function.is_uniform();
    for (std::size_t b = 0; b < description_.blocks.size(); ++b) {
      const SolidBlock& sb = description_.blocks[b];
      if (sb.body != load.body) continue;
      const mesh::Block& block = mesh_.blocks[sb.block];
      const int n = fem::n_nodes(block.type);
      for (Index c = 0; c < block.n_cells(); ++c) {
        const auto nodes = block.cell(c);
        for (int i = 0; i < n; ++i)
          for (int d = 0; d < 3; ++d) w.X[3 * i + d] = mesh_.coordinates[3 * nodes[i] + d];
        const auto force_at = [&](const Vec3& x) {
          return Vec3(load.value[0].evaluate(x, t, load_factor),
                      load.value[1].evaluate(x, t, load_factor),
                      load.value[2].evaluate(x, t, load_factor));
        };
        if (uniform) {
          mechanics::body_force_load(block.type, *block_rules_[b], {w.X.data(), 3u * n},
                                     force_at(Vec3::Zero()), w.f.data());
        } else {
          mechanics::body_force_field_load(block.type, *block_rules_[b], {w.X.data(), 3u * n},
                                           force_at, w.f.data());
        }
        for (int i = 0; i < 3 * n; ++i) w.f[i] = -w.f[i];
        fem::scatter_vector(R.data(), nodes, w.f.data());
      }
    }
  }
}

void SolidModel::prescribed(double t, solver::PrescribedDofs& out) const {
  const double load_factor = t / description_.end_time;
  // Dense marker over dofs; later conditions override earlier ones.
  std::vector<double> value(n_dofs(), 0.0);
  std::vector<char> set(n_dofs(), 0);
  for (Index n : orphan_nodes_)
    for (int c = 0; c < 3; ++c) set[3 * n + c] = 1;
  for (const DisplacementCondition& condition : description_.conditions) {
    for (Index n : condition.nodes) {
      const double v = condition.value.evaluate(mesh_.node(n), t, load_factor);
      for (int c = 0; c < 3; ++c)
        if (condition.components[c]) {
          set[3 * n + c] = 1;
          value[3 * n + c] = v;
        }
    }
  }
  out.dofs.clear();
  out.values.clear();
  for (Index d = 0; d < n_dofs(); ++d)
    if (set[d]) {
      out.dofs.push_back(d);
      out.values.push_back(value[d]);
    }
}

void SolidModel::point_values(std::size_t b, const fem::Vector& u, const fem::QuadratureRule& rule,
                              std::vector<double>* sigma, std::vector<double>* strain,
                              std::vector<double>* points) const {
  const SolidBlock& sb = description_.blocks[b];
  const mesh::Block& block = mesh_.blocks[sb.block];
  const int n = fem::n_nodes(block.type);
  const int nq = rule.n_points();
  const auto n_points = static_cast<std::size_t>(block.n_cells()) * nq;
  if (sigma) sigma->assign(n_points * 6, 0.0);
  if (strain) strain->assign(n_points * 6, 0.0);
  if (points) points->assign(n_points * 3, 0.0);
  FirstError error;
  // Distributed: each cell on the process owning its first node, the others' values are zero
  // here and the sum over the processes completes them (exactly: one term each).
  const bool share = distributed();
#pragma omp parallel
  {
    mechanics::SolidScratch scratch;
    double X[max_cell_dofs], ue[max_cell_dofs];
#pragma omp for schedule(static)
    for (Index c = 0; c < block.n_cells(); ++c) {
      const auto nodes = block.cell(c);
      if (share && !owned_[static_cast<std::size_t>(nodes[0])]) continue;
      for (int i = 0; i < n; ++i)
        for (int d = 0; d < 3; ++d) {
          X[3 * i + d] = mesh_.coordinates[3 * nodes[i] + d];
          ue[3 * i + d] = u[3 * nodes[i] + d];
        }
      const auto first = static_cast<std::size_t>(c) * nq;
      mechanics::PointOutputs out;
      if (sigma) out.sigma = sigma->data() + first * 6;
      if (strain) out.strain = strain->data() + first * 6;
      if (points) out.points = points->data() + first * 3;
      try {
        mechanics::solid_point_values(block.type, rule, sb.material, {X, 3u * n}, {ue, 3u * n}, out,
                                      scratch);
      } catch (const Error& e) {
        error.record(c, e.what());
      }
    }
  }
  if (!share) {
    error.rethrow();
    return;
  }
  agreed_on_every_process([&] { error.rethrow(); });
  for (std::vector<double>* values : {sigma, strain, points})
    if (values) solver::sum_over_processes(*values);
}

void SolidModel::quadrature_stresses(std::size_t b, const fem::Vector& u,
                                     std::vector<double>& sigma,
                                     std::vector<double>& points) const {
  point_values(b, u, *block_rules_[b], &sigma, nullptr, &points);
}

fem::Vector SolidModel::reactions(double t, const fem::Vector& u) {
  fem::Vector R;
  assemble(t, u, R, nullptr);
  return reactions_from_residual(t, R);
}

fem::Vector SolidModel::reactions_from_residual(double t, const fem::Vector& R) const {
  solver::PrescribedDofs prescribed_dofs;
  prescribed(t, prescribed_dofs);
  fem::Vector reaction = fem::Vector::Zero(n_dofs());
  for (Index d : prescribed_dofs.dofs) reaction[d] = R[d];
  return reaction;
}

}  // namespace mortise::problem
