#include "mortise/problem/run.h"

#include <omp.h>
#include <sys/resource.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "mortise/base/log.h"
#include "mortise/base/suggest.h"
#include "mortise/base/timer.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/input/input_reader.h"
#include "mortise/mesh/box_generator.h"
#include "mortise/mesh/merge.h"
#include "mortise/mesh/topology.h"
#include "mortise/mesh/transform.h"
#include "mortise/mesh/validate.h"
#include "mortise/meshio/exodus_reader.h"
#include "mortise/meshio/gmsh_reader.h"
#include "mortise/output/exodus_writer.h"
#include "mortise/output/pvd_writer.h"
#include "mortise/problem/global_values.h"
#include "mortise/problem/interface_output.h"
#include "mortise/problem/interface_system.h"
#include "mortise/problem/output_fields.h"
#include "mortise/problem/restart.h"
#include "mortise/problem/rigid_modes.h"
#include "mortise/solver/blas_info.h"
#include "mortise/solver/graph_partition.h"
#include "mortise/solver/newton.h"
#include "mortise/solver/processes.h"

namespace mortise::problem {
namespace {

mesh::AffineMap to_affine(const input::Transform& transform) {
  return std::visit(
      [](const auto& t) -> mesh::AffineMap {
        using T = std::decay_t<decltype(t)>;
        if constexpr (std::is_same_v<T, input::Translate>) {
          return mesh::to_affine(mesh::Transform{mesh::Translation{t.offset}});
        } else if constexpr (std::is_same_v<T, input::Rotate>) {
          mesh::Rotation r;
          r.axis = t.axis;
          r.point = t.point;
          r.angle_degrees = t.angle_degrees;
          return mesh::to_affine(mesh::Transform{r});
        } else {
          mesh::AffineMap map;
          map.linear = t.factors.asDiagonal();
          map.offset = t.point - map.linear * t.point;
          return map;
        }
      },
      transform);
}

/// Faces of a side set grouped by face type, as global node lists in facet order.
std::vector<FaceGroup> face_groups(const mesh::Mesh& mesh, const mesh::SideSet& set) {
  std::vector<FaceGroup> groups;
  for (const mesh::SurfaceFace& face : mesh::extract_surface(mesh, set).faces) {
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const FaceGroup& g) { return g.face_type == face.type; });
    if (it == groups.end()) {
      groups.push_back({face.type, {}});
      it = groups.end() - 1;
    }
    it->connectivity.insert(it->connectivity.end(), face.node_ids().begin(), face.node_ids().end());
  }
  return groups;
}

const mesh::SideSet& side_set(const mesh::Mesh& mesh, const input::Reference& ref) {
  const mesh::SideSet* set = mesh.find_side_set(ref.name);
  if (!set)
    throw InputError(ref.where, ref.key_path,
                     fmt::format("no side set named '{}' in the mesh", ref.name));
  return *set;
}

/// Writes the results of one converged step (VTU series + optional Exodus), and the t = 0 frame.
class ResultWriter {
 public:
  /// `piece`: on several processes, the cells whose VTU piece this process writes.
  ResultWriter(const input::ProblemConfig& config, const mesh::Mesh& mesh, const SolidModel& model,
               const std::filesystem::path& directory, bool has_multipliers,
               std::optional<double> resume_up_to, const mesh::SubMesh* piece)
      : mesh_(mesh),
        fields_(make_field_producers(config, mesh, model, has_multipliers), config.output),
        writes_(config.output.vtu || config.output.exodus) {
    // Names for the integer cell fields `block` (the block id) and `body` (1-based body).
    std::vector<std::string> block_names, body_names;
    for (std::size_t k = 0; k < config.bodies.size(); ++k)
      body_names.push_back(fmt::format("{}: {}", k + 1, config.bodies[k].name));
    for (const mesh::Block& block : mesh.blocks)
      block_names.push_back(fmt::format("{}: {}", block.id, block.name));
    if (config.output.vtu) {
      output::VtuOptions options;
      options.write_block_ids = false;
      options.string_field_data = {{"block_names", block_names}, {"body_names", body_names}};
      std::optional<output::VtuPieces> pieces;
      if (piece) {
        // Every piece is on disk before process 0 lists them; a failed piece stops all.
        const auto synchronise = [](bool written) {
          if (solver::any_process(!written) && written)
            throw OutputError("another process failed to write its piece of the results");
        };
        pieces =
            output::VtuPieces{solver::process_rank(), solver::process_count(), piece, synchronise};
      }
      if (resume_up_to)
        vtu_.emplace(directory, results_base, options, *resume_up_to, pieces);
      else
        vtu_.emplace(directory, results_base, options, pieces);
    }
    // One Exodus file, written by process 0 (it has the whole replicated state).
    if (config.output.exodus && solver::process_rank() == 0) {
      if (resume_up_to)  // restart: results.exo keeps its steps up to the restart time
        exodus_.emplace(directory / exodus_file_name, mesh, *resume_up_to);
      else
        exodus_.emplace(directory / exodus_file_name, mesh);
    }
  }

  /// The undeformed reference configuration at t = 0 (zero displacement, so zero stresses and
  /// strains), so that every run's output has a first frame (even when step 1 fails).
  void write_initial() {
    if (!writes_) return;
    const fem::Vector zero = fem::Vector::Zero(3 * mesh_.n_nodes());
    write(0.0, zero, zero, {});
  }

  /// `multipliers`: 3 per node, or empty (zero) without tied interfaces.
  void write(double time, const fem::Vector& u, const fem::Vector& reactions,
             std::span<const double> multipliers) {
    // Every process produces the fields (the stresses are computed distributed), also those
    // that write no file (Exodus only: process 0 writes it).
    if (!writes_) return;
    const std::vector<output::Field>& all = fields_.produce({time, u, reactions, multipliers});
    if (vtu_) vtu_->write_step(time, mesh_, all);
    if (exodus_) exodus_->write_step(time, all);
  }

 private:
  const mesh::Mesh& mesh_;
  FieldSet fields_;
  std::optional<output::VtuSeriesWriter> vtu_;
  std::optional<output::ExodusWriter> exodus_;
  bool writes_ = false;  ///< some process writes results (VTU pieces, or Exodus on process 0)
};

nlohmann::json step_json(const solver::StepRecord& record) {
  nlohmann::json iterations = nlohmann::json::array();
  for (const auto& it : record.newton.iterations)
    iterations.push_back({{"iteration", it.iteration},
                          {"residual_norm", it.residual_norm},
                          {"increment_norm", it.increment_norm},
                          {"assembly_seconds", it.assembly_seconds},
                          {"linear_seconds", it.linear_times.symbolic + it.linear_times.numeric +
                                                 it.linear_times.solve},
                          {"krylov_iterations", it.linear_times.krylov_iterations},
                          {"fgmres_iterations", it.fgmres_iterations}});
  return {{"step", record.step},
          {"time", record.time},
          {"cutbacks", record.cutbacks},
          {"converged", record.newton.converged},
          {"linear_solver", record.newton.linear_backend},
          {"iterations", iterations}};
}

nlohmann::json interface_json(const tying::TyingInterface& ti, const InterfaceState& s) {
  return {{"name", ti.name},
          {"multiplier_nodes", ti.kept.size()},
          {"nodes_without_multiplier", ti.removed.size()},
          {"slave_faces", ti.slave_faces.size()},
          {"master_faces", ti.master_faces.size()},
          {"max_jump", s.max_jump},
          {"tying_force_on_slave", {s.slave_force.x(), s.slave_force.y(), s.slave_force.z()}}};
}

nlohmann::json vec_json(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

/// A contact interface at a converged step.
nlohmann::json contact_json(const contact::ContactInterface& ci, const contact::ContactState& s) {
  // Normal traction range over the active nodes: surface traction, and line traction at the
  // active line nodes (null when there are none).
  double t_min = INFINITY, t_max = -INFINITY, l_min = INFINITY, l_max = -INFINITY;
  for (std::size_t j = 0; j < s.slave_nodes.size(); ++j) {
    if (!s.active[j]) continue;
    const double t = s.traction[j].dot(s.normal[j]);
    t_min = std::min(t_min, t);
    t_max = std::max(t_max, t);
    if (s.multiplier_class[j] == 2) {
      const double l = s.line_traction[j].dot(s.normal[j]);
      l_min = std::min(l_min, l);
      l_max = std::max(l_max, l);
    }
  }
  const auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  const std::array<Index, 4> n = ci.class_counts();
  return {{"name", ci.name()},
          {"formulation", std::string(contact::name(ci.formulation()))},
          {"slave_nodes", s.slave_nodes.size()},
          {"surface_nodes", n[1]},
          {"line_nodes", n[2]},
          {"point_nodes", n[3]},
          {"active_nodes", s.n_active},
          {"slave_contact_force", vec_json(s.total_slave_force)},
          {"master_contact_force", vec_json(s.total_master_force)},
          {"max_penetration", s.max_penetration},
          {"max_feature_penetration", s.max_feature_penetration},
          {"max_node_penetration", s.max_node_penetration},
          {"traction_min", finite(t_min)},
          {"traction_max", finite(t_max)},
          {"line_traction_min", finite(l_min)},
          {"line_traction_max", finite(l_max)},
          {"c_n", ci.c_n()}};
}

nlohmann::json check_json(const CheckResult& c) {
  return {{"name", c.name},       {"description", c.description}, {"measured", c.measured},
          {"expected", c.expect}, {"tolerance", c.tolerance},     {"n_values", c.n_values},
          {"passed", c.passed}};
}

/// Writes `j` to a temporary next to `path` and renames it over `path`: a reader sees the old
/// or the new file, complete, never a partial one (also when the disk fills up: then the old one
/// stays and an OutputError says why). Process 0 writes it; the others do nothing.
void write_json(const std::filesystem::path& path, const nlohmann::json& j) {
  if (solver::process_rank() > 0) return;
  const std::filesystem::path tmp = path.string() + ".tmp";
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw OutputError(fmt::format("cannot create '{}'", tmp.string()));
    out << j.dump(2) << '\n';
    out.flush();
    if (!out) {
      out.close();
      std::filesystem::remove(tmp, ec);
      throw OutputError(fmt::format("writing '{}' failed (disk full?)", tmp.string()));
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    throw OutputError(
        fmt::format("cannot rename '{}' to '{}': {}", tmp.string(), path.string(), ec.message()));
}

/// Runs `write`, reporting a failure of the result writers as an OutputError (exit code 4).
/// Collective on several processes: every process calls it at the same point of the run (the
/// model is replicated, so they do), and when writing failed on any of them all throw: process
/// 0 alone writes the shared files, so its failure must stop the others too.
template <typename F>
void writing(F&& write) {
  std::optional<OutputError> failure;
  try {
    write();
  } catch (const OutputError& e) {
    failure = e;
  } catch (const Error& e) {
    failure.emplace(e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    failure.emplace(e.what());
  }
  if (solver::any_process(failure.has_value())) {
    if (failure) throw *failure;
    throw OutputError("another process failed to write its results (process 0 reports why)");
  }
}

/// Creates the output directory and makes sure a file can be written into it, before anything
/// is read or solved.
void prepare_output_directory(const std::filesystem::path& directory) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec)
    throw OutputError(fmt::format("cannot create the output directory '{}': {}", directory.string(),
                                  ec.message()));
  if (!fs::is_directory(directory, ec))
    throw OutputError(
        fmt::format("the output directory '{}' is not a directory", directory.string()));
  const fs::path probe = directory / ".mortise_write_test";
  {
    std::ofstream out(probe, std::ios::trunc);
    out << "mortise\n";
    out.flush();
    if (!out) {
      out.close();
      fs::remove(probe, ec);
      throw OutputError(fmt::format("the output directory '{}' is not writable: {}",
                                    directory.string(), std::strerror(errno)));
    }
  }
  fs::remove(probe, ec);
}

}  // namespace

mesh::Mesh build_mesh(const input::ProblemConfig& config) {
  mesh::Mesh mesh;
  for (const input::MeshPart& part : config.mesh) {
    mesh::Mesh piece;
    std::string source;
    if (const auto* box = std::get_if<input::BoxMesh>(&part.source)) {
      mesh::BoxSpec spec;
      spec.min = box->min;
      spec.max = box->max;
      spec.divisions = box->divisions;
      spec.type = box->element;
      piece = mesh::generate_box(spec);
      source = part.where.to_string() + " (box)";
    } else {
      const auto& file = std::get<input::MeshFile>(part.source);
      source = file.path.string();
      if (file.format == input::MeshFileFormat::exodus) {
        piece = meshio::read_exodus(file.path);
      } else {
        meshio::GmshOptions options;
        if (file.format == input::MeshFileFormat::gmsh_geo) {
          options.element_order = file.order;
          options.mesh_size_max = file.size;
          options.mesh_size_factor = file.size_factor;
          options.volume_elements = file.elements;
          options.serendipity = file.serendipity;
        }
        piece = meshio::read_gmsh(file.path, options);
      }
    }
    if (!part.blocks.empty()) {
      std::vector<std::string> names;
      for (const input::Reference& r : part.blocks) {
        if (!piece.find_block(r.name)) {
          std::vector<std::string> all;
          for (const mesh::Block& b : piece.blocks) all.push_back(b.name);
          throw InputError(r.where, r.key_path,
                           fmt::format("'{}' has no block named '{}'{}", source, r.name,
                                       suggestion(r.name, all)));
        }
        names.push_back(r.name);
      }
      piece = mesh::select_blocks(piece, names);
    }
    for (const input::Transform& t : part.transforms) mesh::apply(to_affine(t), piece);
    mesh::validate(piece, source);
    mesh::append_mesh(mesh, piece, part.name.empty() ? std::string() : part.name + ".");
  }
  for (const input::DerivedSet& d : config.sets) {
    const bool exists = mesh.find_side_set(d.from.name) || mesh.find_node_set(d.from.name);
    if (!exists)
      throw InputError(d.from.where, d.from.key_path,
                       fmt::format("the mesh has no side set or node set named '{}'", d.from.name));
    if (mesh.find_side_set(d.name) || mesh.find_node_set(d.name))
      throw InputError(d.where, "sets",
                       fmt::format("the mesh already has a set named '{}'", d.name));
    const Index n = mesh::derive_set(mesh, d.name, d.from.name, d.min, d.max, d.inside);
    if (n == 0)
      throw InputError(d.where, "sets",
                       fmt::format("set '{}' is empty: no {} of '{}' lies {} the box", d.name,
                                   mesh.find_side_set(d.from.name) ? "face centroid" : "node",
                                   d.from.name, d.inside ? "inside" : "outside"));
  }
  input::validate_against_mesh(config, mesh);
  return mesh;
}

SolidModelDescription describe_model(const input::ProblemConfig& config, const mesh::Mesh& mesh) {
  SolidModelDescription d;
  d.end_time = config.steps.end_time();
  std::vector<int> owner(mesh.blocks.size(), -1);
  for (std::size_t b = 0; b < config.bodies.size(); ++b) {
    const input::Body& body = config.bodies[b];
    for (const input::Reference& ref : body.blocks) {
      const mesh::Block* block = mesh.find_block(ref.name);
      if (!block)
        throw InputError(ref.where, ref.key_path,
                         fmt::format("no block named '{}' in the mesh", ref.name));
      const Index index = static_cast<Index>(block - mesh.blocks.data());
      if (owner[index] >= 0)
        throw InputError(ref.where, ref.key_path,
                         fmt::format("block '{}' already belongs to body '{}'", ref.name,
                                     config.bodies[owner[index]].name));
      owner[index] = static_cast<int>(b);
      d.blocks.push_back({index, config.material_of(body), static_cast<int>(b)});
    }
  }
  for (std::size_t b = 0; b < mesh.blocks.size(); ++b)
    if (owner[b] < 0)
      fail("block '{}' of the mesh belongs to no body: add it to a body's `blocks` in {}",
           mesh.blocks[b].name, config.source.string());

  // Contact is between different bodies: checked here, before the interfaces are set up and the
  // supports check (which would report a body in contact with itself as not held in place).
  for (std::size_t i = 0; i < config.interfaces.size(); ++i) {
    const input::InterfaceConfig& ic = config.interfaces[i];
    if (ic.kind != input::InterfaceKind::contact) continue;
    const auto body_sets = [&](const std::vector<input::Reference>& refs) {
      std::vector<std::pair<int, std::string>> out;  // (body, set) per body touched
      for (const input::Reference& r : refs)
        if (const mesh::SideSet* set = mesh.find_side_set(r.name))
          for (const mesh::Side& side : set->sides)
            if (std::none_of(out.begin(), out.end(),
                             [&](const auto& o) { return o.first == owner[side.block]; }))
              out.emplace_back(owner[side.block], r.name);
      return out;
    };
    for (const auto& [body, slave_set] : body_sets(ic.slave))
      for (const auto& [other, master_set] : body_sets(ic.master))
        if (body == other && body >= 0)
          throw InputError(
              ic.where, fmt::format("interfaces[{}]", i),
              fmt::format("contact interface '{}': the slave side '{}' and the master side '{}' "
                          "are both on body '{}': contact of a body with itself (self-contact) "
                          "is not supported; slave and master must be surfaces of different "
                          "bodies",
                          ic.name, slave_set, master_set, config.bodies[body].name));
  }

  for (const input::DirichletCondition& bc : config.boundary_conditions)
    d.conditions.push_back({nodes_of_set(mesh, bc.set), bc.components, bc.value});

  for (const input::Load& load : config.loads) {
    if (const auto* p = std::get_if<input::PressureLoad>(&load.kind)) {
      SurfaceLoad s;
      s.kind = SurfaceLoad::Kind::pressure;
      s.groups = face_groups(mesh, side_set(mesh, p->side_set));
      s.follower = p->follower;
      s.value[0] = p->value;
      s.label = p->side_set.name;
      d.surface_loads.push_back(std::move(s));
    } else if (const auto* t = std::get_if<input::TractionLoad>(&load.kind)) {
      SurfaceLoad s;
      s.kind = SurfaceLoad::Kind::traction;
      s.groups = face_groups(mesh, side_set(mesh, t->side_set));
      s.value = t->vector;
      s.label = t->side_set.name;
      d.surface_loads.push_back(std::move(s));
    } else {
      const auto& b = std::get<input::BodyForceLoad>(load.kind);
      d.body_loads.push_back({static_cast<int>(b.body_index), b.vector});
    }
  }
  return d;
}

mesh::MeshPartition partition_mesh(const mesh::Mesh& mesh, int n_parts) {
  const Index n_cells = mesh.n_cells();
  std::vector<int> parts;
  if (n_parts > 1 && n_cells < n_parts)  // PT-Scotch is not asked to split what cannot be split
    parts.assign(static_cast<std::size_t>(n_cells), 0);
  else {
    std::optional<std::string> failure;  // process 0's, given to all before they wait for it
    if (solver::process_rank() == 0) try {
        mesh::CellGraph cells = mesh::cell_dual_graph(mesh);
        solver::Graph graph{std::move(cells.offsets), std::move(cells.adjacency)};
        parts = solver::partition_graph(graph, n_parts);
      } catch (const Error& e) {
        failure = e.what();
      }
    if (const std::optional<std::string> first = solver::first_error(failure)) fail("{}", *first);
  }
  solver::broadcast(parts);
  return mesh::make_partition(mesh, std::move(parts), n_parts);
}

std::size_t remove_previous_results(const std::filesystem::path& directory) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(directory, ec)) return 0;
  const std::string own[] = {exodus_file_name,
                             summary_file_name,
                             std::string(summary_file_name) + ".tmp",
                             log_file_name,
                             globals_file_name,
                             std::string(globals_file_name) + ".tmp",
                             restart_file_name,
                             std::string(restart_file_name) + ".tmp"};
  std::vector<fs::path> stale;
  for (const fs::directory_entry& entry : fs::directory_iterator(directory)) {
    if (!entry.is_regular_file(ec)) continue;
    const std::string name = entry.path().filename().string();
    // Interface series: interface_<name>.pvd and interface_<name>_<step>.vtu (interface_output.h).
    const auto ends_with = [&](std::string_view suffix) {
      return name.size() >= suffix.size() &&
             name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    const bool interface_series =
        name.rfind("interface_", 0) == 0 &&
        (ends_with(".pvd") || ends_with(".vtu") || ends_with(".pvd.tmp") || ends_with(".vtu.tmp"));
    if (output::is_series_file(name, results_base) || interface_series ||
        std::find(std::begin(own), std::end(own), name) != std::end(own))
      stale.push_back(entry.path());
  }
  for (const fs::path& p : stale) {
    fs::remove(p, ec);
    MORTISE_CHECK(!ec, "cannot remove '{}' of an earlier run: {}", p.string(), ec.message());
  }
  return stale.size();
}

namespace {

nlohmann::json timings_json(const RunTimings& t) {
  return {{"setup", t.setup},
          {"assembly",
           {{"total", t.assembly},
            {"solid", t.solid_assembly},
            {"interfaces", t.interface_evaluation},
            {"condensation", t.condensation}}},
          {"linear_solver",
           {{"factorisation", t.factorisation},
            {"symbolic", t.symbolic},
            {"numeric", t.numeric},
            {"solve", t.linear_solve}}},
          {"output", t.output},
          {"other", t.other()},
          {"total", t.total},
          {"peak_memory_mb", t.peak_memory_mb}};
}

/// The peak resident set size of this process so far, in MB (getrusage).
double peak_memory_mb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // kilobytes on Linux
}

nlohmann::json cutback_json(const solver::CutbackRecord& c) {
  return {{"step", c.step},
          {"from_time", c.from_time},
          {"failed_time", c.failed_time},
          {"old_increment", c.old_increment},
          {"new_increment", c.new_increment},
          {"reason", c.reason}};
}

/// "0.0123 s" with three significant digits.
std::string seconds(double s) {
  return fmt::format("{:.3g} s", s);
}

std::string linear_line(const solver::IterationRecord& r) {
  const solver::LinearSolverTimes& t = r.linear_times;
  return fmt::format(
      "      linear solver: {} on {} unknowns, {} nonzeros: factorisation {}{}, solve {}",
      r.linear_backend, r.unknowns, r.matrix_nonzeros, seconds(t.symbolic + t.numeric),
      t.n_symbolic > 0 ? fmt::format(" (symbolic analysis {}: new pattern)", seconds(t.symbolic))
                       : std::string(),
      seconds(t.solve));
}

/// The input file's text (for the restart file and its comparison).
std::string input_text(const input::ProblemConfig& config) {
  if (config.source.empty()) return {};
  std::ifstream in(config.source, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A restart's checks that need the built problem: the input and mesh compared with the stored
/// run (problem/restart.h), the state's sizes, and something left to do. Throws mortise::Error
/// (exit code 3) saying what cannot be honoured.
void check_restart(const RestartPoint& point, const std::filesystem::path& file,
                   const std::string& text, const input::ProblemConfig& config,
                   const mesh::Mesh& mesh, const InterfaceSystem& tied) {
  const RestartComparison comparison = compare_with_restart(point, text, config, fingerprint(mesh));
  std::vector<std::string> refused = comparison.refused;
  if (refused.empty()) {
    if (static_cast<Index>(point.state.size()) != tied.n_dofs())
      refused.push_back(fmt::format("the stored state has {} unknowns, this problem {}",
                                    point.state.size(), tied.n_dofs()));
    const auto& contacts = tied.contact_interfaces();
    if (point.contacts.size() != contacts.size())
      refused.push_back(fmt::format("the stored run has {} contact interface(s), this one {}",
                                    point.contacts.size(), contacts.size()));
    for (std::size_t c = 0; c < contacts.size() && c < point.contacts.size(); ++c)
      if (point.contacts[c].name != contacts[c]->name() ||
          static_cast<Index>(point.contacts[c].snapshot.active.size()) != contacts[c]->n_slave())
        refused.push_back(fmt::format(
            "contact interface '{}' ({} slave nodes) is '{}' ({} slave nodes) in the stored run",
            contacts[c]->name(), contacts[c]->n_slave(), point.contacts[c].name,
            point.contacts[c].snapshot.active.size()));
  }
  if (refused.empty() && point.processes != solver::process_count() && config.output.vtu)
    refused.push_back(fmt::format(
        "the stored run's VTU results are in {0} piece(s), one per process: restart it on {0} "
        "process(es){1}, or without --restart to start over",
        point.processes,
        point.processes > 1 ? fmt::format(" (mpirun -np {})", point.processes)
                            : std::string(" (without mpirun)")));
  if (refused.empty() && point.next_target >= config.steps.times.size())
    refused.push_back(fmt::format(
        "nothing to continue: the stored run completed all its steps (step {}, t = {}); run "
        "without --restart to start over, or add later step times",
        point.step, point.time));
  for (const std::string& note : comparison.notes) log::info("restart: {}", note);
  if (!refused.empty()) {
    std::string message = fmt::format("cannot restart from '{}':", file.string());
    for (const std::string& r : refused) message += "\n  - " + r;
    fail("{}", message);
  }
}

/// summary.json of a restarted run: the stored run's steps and cutbacks up to the restart step
/// (later ones, of a step whose restart file was not written, are dropped) and the list of
/// restarts.
void resume_summary(nlohmann::json& summary, const std::filesystem::path& path,
                    const RestartPoint& point) {
  nlohmann::json old;
  try {
    std::ifstream in(path);
    if (in) old = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    log::warning("restart: '{}' cannot be read ({}); its earlier steps are not carried over",
                 path.string(), e.what());
  }
  const auto kept = [&](const char* key) {
    nlohmann::json out = nlohmann::json::array();
    if (old.is_object() && old.contains(key) && old[key].is_array())
      for (const nlohmann::json& s : old[key])
        if (s.is_object() && s.value("step", 0) <= point.step) out.push_back(s);
    return out;
  };
  summary["steps"] = kept("steps");
  summary["cutbacks"] = kept("cutbacks");
  nlohmann::json restarts = nlohmann::json::array();
  if (old.is_object() && old.contains("restarts") && old["restarts"].is_array())
    for (const nlohmann::json& r : old["restarts"])
      if (r.is_object() && r.value("step", 0) <= point.step) restarts.push_back(r);
  restarts.push_back({{"step", point.step}, {"time", point.time}});
  summary["restarts"] = restarts;
  summary["restarted_from_step"] = point.step;
}

RunResult run_logged(const input::ProblemConfig& config, const RunOptions& options, Timer& timer,
                     RunResult result, std::size_t removed,
                     const std::optional<RestartPoint>& restart) {
  RunTimings& timings = result.timings;
  const mesh::Mesh mesh = build_mesh(config);
  SolidModel model(mesh, describe_model(config, mesh));
  // The interfaces first (their set-up errors name the node and where it is), then, before
  // anything is assembled or solved: a body free to move makes the system singular.
  InterfaceSystem tied(config, mesh, model);
  require_held_in_place(config, mesh, model.description());
  const std::string text = input_text(config);
  const std::filesystem::path restart_path = result.output_directory / restart_file_name;
  if (restart) check_restart(*restart, restart_path, text, config, mesh, tied);
  const MeshFingerprint mesh_fingerprint = fingerprint(mesh);
  // On several processes: the mesh partition, the cells of this process's piece of the results,
  // and, with a PETSc solver, the distributed assembly (each process computes the cells of its
  // nodes, of the slave nodes tied to them and of the contact slave nodes; the PETSc matrix gets
  // its rows from their owners).
  std::optional<mesh::MeshPartition> partition;
  std::optional<mesh::SubMesh> piece;
  std::optional<solver::RowOwnership> row_ownership;
  bool distributed_assembly = false;
  const int rank = solver::process_rank(), n_processes = solver::process_count();
  if (n_processes > 1) {
    Timer partition_timer;
    partition = partition_mesh(mesh, n_processes);
    piece = mesh::extract_cells(mesh, partition->cells_of(rank));
    const std::vector<Index> sizes = partition->cell_counts();
    log::info("mesh partition (Scotch): {} parts of {} to {} cells, in {}", n_processes,
              *std::min_element(sizes.begin(), sizes.end()),
              *std::max_element(sizes.begin(), sizes.end()), seconds(partition_timer.seconds()));
    if (solver::uses_petsc(config.solver.linear.kind)) {
      row_ownership = tied.distribute(partition->node_owner, rank);
      distributed_assembly = true;
    }
  }
  log::info("mortise: {} | {} nodes, {} cells, {} dofs, {} blocks, {} thread(s){}",
            config.title.empty() ? config.source.filename().string() : config.title, mesh.n_nodes(),
            mesh.n_cells(), model.n_dofs(), mesh.blocks.size(), omp_get_max_threads(),
            n_processes > 1
                ? fmt::format(
                      ", {} MPI processes ({} assembly, {} linear solve, results in {} pieces)",
                      n_processes, distributed_assembly ? "distributed" : "replicated",
                      solver::uses_petsc(config.solver.linear.kind) ? "distributed" : "replicated",
                      n_processes)
                : std::string());
  if (n_processes > 1 && !solver::uses_petsc(config.solver.linear.kind))
    log::warning(
        "linear solver {} is serial: each of the {} processes solves the whole system; choose "
        "solver.linear: mumps, gamg or hypre to distribute it",
        solver::name(config.solver.linear.kind), n_processes);
  // How the run is shared among processes (summary.json "parallel").
  nlohmann::json parallel_json = {
      {"processes", n_processes},
      {"assembly", distributed_assembly ? "distributed" : "replicated"},
      {"linear_solve", n_processes > 1 && solver::uses_petsc(config.solver.linear.kind)
                           ? "distributed"
                           : "replicated"}};
  if (partition) parallel_json["cells_per_process"] = partition->cell_counts();
  // The interfaces' search and mortar integration are shared (each process its range of the
  // slave faces, the outputs exchanged: InterfaceSystem's constructor): the ties' set-up, and the
  // contact evaluation's face loop with its linearisation. What follows the exchange (the ties'
  // condensation, the contact active set and condensation) runs whole on every process, alike.
  if (n_processes > 1 && !tied.interface_names().empty()) {
    nlohmann::json interfaces = nlohmann::json::object();
    if (!tied.tying_interfaces().empty()) interfaces["tying_integration"] = "distributed";
    if (!tied.contact_interfaces().empty()) {
      interfaces["contact_integration"] = "distributed";
      interfaces["contact_active_set"] = "replicated";
      log::detail(
          "contact interfaces: each process searches and integrates 1/{} of the slave faces; the "
          "results are exchanged and the active set decided by every process alike",
          n_processes);
    }
    parallel_json["interfaces"] = interfaces;
  }
  const solver::BlasInfo blas = solver::blas_info();
  log::info("linear algebra: {} ({})", blas.name, blas.path);
  if (!blas.optimised)
    log::warning(
        "{} makes CHOLMOD several times slower: run scripts/setup.sh (or install "
        "libopenblas0-pthread)",
        blas.name);
  if (removed > 0)
    log::info("removed {} result file(s) of an earlier run from {}", removed,
              result.output_directory.string());

  nlohmann::json summary = {
      {"mortise_version", MORTISE_VERSION},
      {"input", config.source.string()},
      {"title", config.title},
      {"mesh", {{"nodes", mesh.n_nodes()}, {"cells", mesh.n_cells()}, {"dofs", model.n_dofs()}}},
      {"threads", omp_get_max_threads()},
      {"processes", solver::process_count()},
      {"parallel", parallel_json},
      {"blas", {{"name", blas.name}, {"path", blas.path}, {"optimised", blas.optimised}}},
      {"steps", nlohmann::json::array()},
      {"cutbacks", nlohmann::json::array()},
      {"checks", nlohmann::json::array()},
      {"status", "running"}};
  const std::filesystem::path summary_path = result.output_directory / summary_file_name;
  if (restart) {
    resume_summary(summary, summary_path, *restart);
    result.restarted_from_step = restart->step;
    log::info("restart: continuing from step {} (t = {:.6g}) stored in {}", restart->step,
              restart->time, restart_path.string());
  }
  const std::optional<double> resume_up_to =
      restart ? std::optional<double>(restart->time) : std::nullopt;
  std::optional<ResultWriter> writer;
  std::optional<InterfaceOutput> interface_output;
  std::optional<GlobalValuesCsv> globals;
  // A result file could not be written (a full disk): summary.json says so if it still can be
  // written (it is small; otherwise its previous complete version stays), and the caller reports
  // the error (exit code 4).
  const auto record_output_failure = [&](const OutputError& e) {
    summary["status"] = "output_failed";
    summary["failure"] = e.what();
    summary["wall_seconds"] = timer.seconds();
    try {
      write_json(summary_path, summary);
    } catch (const Error&) {
    }
  };
  timings.setup = timer.seconds();
  if (options.write_files) {
    Timer output_timer;
    try {
      writing([&] {
        writer.emplace(config, mesh, model, result.output_directory,
                       !tied.tying_interfaces().empty(), resume_up_to, piece ? &*piece : nullptr);
        if (solver::process_rank() == 0) {  // the files of the whole model: process 0's
          interface_output.emplace(result.output_directory, tied, mesh, resume_up_to);
          globals.emplace(result.output_directory / globals_file_name, config, mesh, tied,
                          restart ? restart->step : -1);
        }
        write_json(summary_path, summary);
      });
      // After every process set up its writer (a restart's later steps are removed by then).
      if (!restart) writing([&] { writer->write_initial(); });
    } catch (const OutputError& e) {
      record_output_failure(e);
      throw;
    }
    timings.output += output_timer.seconds();
  }

  const solver::NewtonSettings& newton = config.solver.newton;
  solver::SteppingSettings steps{config.steps.times, config.steps.max_cutbacks,
                                 config.steps.extrapolate};
  solver::LinearSolver linear(config.solver.linear);
  if (linear.wants_near_null_space()) linear.set_near_null_space(tied.near_null_space());
  // Each process's rows are complete only on that process: the nodes' owners own the rows.
  if (row_ownership) linear.set_row_ownership(*row_ownership);

  fem::Vector state = tied.initial_state();
  solver::SteppingStart start;
  int max_cutbacks_used = 0;
  if (restart) {
    state = Eigen::Map<const fem::Vector>(restart->state.data(),
                                          static_cast<Eigen::Index>(restart->state.size()));
    for (std::size_t c = 0; c < restart->contacts.size(); ++c)
      tied.contact_interfaces()[c]->restore(restart->contacts[c].snapshot);
    tied.restore_contact_pattern(restart->pattern);
    start = {restart->step, restart->time, restart->next_target, restart->increment,
             restart->target_cutbacks};
    max_cutbacks_used = restart->max_cutbacks_used;
  }
  bool stop_requested = false;  // RunOptions::stop_after_step
  fem::Vector u = fem::Vector::Zero(model.n_dofs());
  std::vector<InterfaceState> interface_states;
  std::vector<contact::ContactState> contact_states;
  fem::Vector residual, reactions;  // of the last converged step
  const int every = std::max(1, config.output.every);
  // Per contact interface, the active-set history of the current step's iterations.
  std::vector<nlohmann::json> active_history(tied.contact_interfaces().size(),
                                             nlohmann::json::array());
  int history_step = -1;
  // Work since the last completed step (for its verbose timing line), from the iterations.
  Timer step_timer;
  double step_assembly = 0, step_linear = 0, extra_assembly = 0;
  InterfaceSystem::AssemblyPhases phases_before = tied.phases();  // at the last completed step
  const auto on_iteration = [&](int step, double t, const solver::IterationRecord& r) {
    log::info(
        "  step {:3d}  t = {:<10.6g} iter {:2d}  |R| = {:.3e}  |du| = {:.3e}{}{}{}", step, t,
        r.iteration, r.residual_norm, r.increment_norm,
        r.fgmres_iterations > 0 ? fmt::format("  fgmres {}", r.fgmres_iterations) : std::string(),
        r.linear_times.krylov_iterations > 0
            ? fmt::format("  krylov {}", r.linear_times.krylov_iterations)
            : std::string(),
        r.note.empty() ? std::string() : "  " + r.note);
    if (step != history_step || r.iteration == 0) {
      for (auto& h : active_history) h = nlohmann::json::array();
      history_step = step;
    }
    for (std::size_t c = 0; c < tied.contact_interfaces().size(); ++c) {
      const auto change = tied.contact_interfaces()[c]->last_change();
      active_history[c].push_back(
          {{"active", change.n_active}, {"added", change.added}, {"removed", change.removed}});
    }
    step_assembly += r.assembly_seconds;
    step_linear += r.linear_times.symbolic + r.linear_times.numeric + r.linear_times.solve;
    log::detail("      assembly {}", seconds(r.assembly_seconds));
    if (!r.linear_backend.empty()) log::detail("{}", linear_line(r));
  };
  const auto on_cutback = [&](const solver::CutbackRecord& c) {
    log::info(
        "cutback: step {} from t = {:.6g} to t = {:.6g} failed: {}; increment {:.4g} -> {:.4g} "
        "(cutback {} of at most {})",
        c.step, c.from_time, c.failed_time, c.reason, c.old_increment, c.new_increment, c.cutback,
        c.max_cutbacks);
    summary["cutbacks"].push_back(cutback_json(c));
  };
  const auto on_step = [&](const solver::StepRecord& record, const fem::Vector& solver_state) {
    u = tied.displacement(solver_state);
    Timer assembly_timer;
    model.assemble(record.time, u, residual, nullptr);  // once per step: reactions and multipliers
    const double reaction_assembly = assembly_timer.seconds();
    extra_assembly += reaction_assembly;
    step_assembly += reaction_assembly;
    reactions = model.reactions_from_residual(record.time, residual);
    interface_states = tied.evaluate(solver_state, residual);
    contact_states.clear();
    for (const auto& ci : tied.contact_interfaces()) contact_states.push_back(ci->state());
    for (std::size_t i = 0; i < interface_states.size(); ++i)
      log::detail("  interface {}: max jump {:.3e}", tied.tying_interfaces()[i].name,
                  interface_states[i].max_jump);
    for (std::size_t c = 0; c < contact_states.size(); ++c) {
      const contact::ContactState& cs = contact_states[c];
      log::detail(
          "  contact {}: {} active of {}, slave force ({:.6g}, {:.6g}, {:.6g}), max "
          "penetration {:.3e}",
          tied.contact_interfaces()[c]->name(), cs.n_active, cs.slave_nodes.size(),
          cs.total_slave_force.x(), cs.total_slave_force.y(), cs.total_slave_force.z(),
          cs.max_penetration);
    }
    log::info("step {:3d}  t = {:<10.6g} converged in {} iteration(s){}", record.step, record.time,
              record.newton.iterations.size() - 1,
              record.cutbacks ? fmt::format(" after {} cutback(s)", record.cutbacks) : "");
    nlohmann::json step = step_json(record);
    double step_output = 0;
    if (options.write_files) {
      Timer output_timer;
      const bool last =
          std::abs(record.time - config.steps.end_time()) <= 1e-12 * config.steps.end_time();
      writing([&] {
        if (record.step % every == 0 || last) {
          const std::vector<double> z = tied.multiplier_field(interface_states);
          writer->write(
              record.time, u, reactions,
              interface_states.empty() ? std::span<const double>() : std::span<const double>(z));
          if (interface_output)
            interface_output->write(record.time, std::span<const double>(u.data(), u.size()),
                                    interface_states, contact_states);
        }
        if (globals)
          globals->write(record, std::span<const double>(reactions.data(), reactions.size()),
                         interface_states, contact_states);
      });
      for (std::size_t i = 0; i < interface_states.size(); ++i)
        step["interfaces"].push_back({{"name", tied.tying_interfaces()[i].name},
                                      {"max_jump", interface_states[i].max_jump}});
      for (std::size_t c = 0; c < contact_states.size(); ++c) {
        nlohmann::json j = contact_json(*tied.contact_interfaces()[c], contact_states[c]);
        j["active_set_per_iteration"] = active_history[c];
        step["interfaces"].push_back(std::move(j));
      }
      step["wall_seconds"] = step_timer.seconds();
      // This step's phases: assembly over all its attempts (cutbacks included), the linear
      // solver of the converged Newton solve, and the output so far.
      const InterfaceSystem::AssemblyPhases& p = tied.phases();
      const solver::LinearSolverTimes& lt = record.newton.linear_times;
      step["timings"] = {{"solid", p.solid - phases_before.solid + reaction_assembly},
                         {"interfaces", p.interfaces - phases_before.interfaces},
                         {"condensation", p.condensation - phases_before.condensation},
                         {"symbolic", lt.symbolic},
                         {"numeric", lt.numeric},
                         {"solve", lt.solve},
                         {"output", output_timer.seconds()}};
      summary["steps"].push_back(step);
      write_json(summary_path, summary);
      // Last, so that the restart point never lies ahead of the files written.
      max_cutbacks_used = std::max(max_cutbacks_used, record.cutbacks);
      RestartPoint point;
      point.step = record.step;
      point.time = record.time;
      point.next_target = record.next_target;
      point.increment = record.increment;
      point.target_cutbacks = record.target_cutbacks;
      point.max_cutbacks_used = max_cutbacks_used;
      point.input_text = text;
      point.times = config.steps.times;
      point.max_cutbacks = config.steps.max_cutbacks;
      point.mesh = mesh_fingerprint;
      point.processes = solver::process_count();
      point.state.assign(solver_state.data(), solver_state.data() + solver_state.size());
      for (const auto& ci : tied.contact_interfaces())
        point.contacts.push_back({ci->name(), ci->snapshot()});
      writing([&] {
        if (solver::process_rank() == 0) write_restart(restart_path, point, tied.contact_pattern());
      });
      step_output = output_timer.seconds();
      timings.output += step_output;
    }
    log::detail(
        "  step {:3d} took {} (assembly {}: elements {}, contact evaluation {}, condensation {}; "
        "linear solver {}; output {})",
        record.step, seconds(step_timer.seconds()), seconds(step_assembly),
        seconds(tied.phases().solid - phases_before.solid + reaction_assembly),
        seconds(tied.phases().interfaces - phases_before.interfaces),
        seconds(tied.phases().condensation - phases_before.condensation), seconds(step_linear),
        seconds(step_output));
    step_timer.reset();
    step_assembly = step_linear = 0;
    phases_before = tied.phases();
    if (options.stop_after_step > 0 && record.step == options.stop_after_step)
      stop_requested = true;
  };
  solver::SteppingObserver observer;
  observer.on_iteration = on_iteration;
  observer.on_step = on_step;
  observer.on_cutback = on_cutback;
  observer.stop = [&] { return stop_requested || (options.stop && options.stop()); };
  solver::SteppingResult stepping;
  try {
    stepping = solver::run_steps(tied, state, steps, newton, linear, observer, start);
  } catch (const OutputError& e) {
    record_output_failure(e);
    throw;
  }
  result.n_steps = static_cast<int>(stepping.steps.size());
  result.completed = stepping.completed;
  result.interrupted = stepping.interrupted;
  timings.assembly = stepping.assembly_seconds + extra_assembly;
  timings.solid_assembly = tied.phases().solid + extra_assembly;
  timings.interface_evaluation = tied.phases().interfaces;
  timings.condensation = tied.phases().condensation;
  timings.symbolic = stepping.linear_times.symbolic;
  timings.numeric = stepping.linear_times.numeric;
  timings.factorisation = stepping.linear_times.symbolic + stepping.linear_times.numeric;
  timings.linear_solve = stepping.linear_times.solve;

  if (stepping.interrupted) {
    result.failure = stepping.failure;
    result.exit_code = exit_interrupted;
  } else if (!stepping.completed) {
    result.failure = stepping.failure;
    result.exit_code = exit_not_converged;
    log::error("run stopped: {}", stepping.failure);
  } else {
    const double t_end = config.steps.end_time();
    // The checks' view of each interface, in input order.
    std::vector<InterfaceCheckData> interface_data(config.interfaces.size());
    std::size_t n_ties = 0, n_contacts = 0;
    for (std::size_t i = 0; i < config.interfaces.size(); ++i) {
      if (config.interfaces[i].kind == input::InterfaceKind::contact) {
        if (n_contacts < contact_states.size())
          interface_data[i].contact = contact_states[n_contacts];
        ++n_contacts;
      } else {
        if (n_ties < interface_states.size())
          interface_data[i].jumps = interface_states[n_ties].jumps;
        ++n_ties;
      }
    }
    CheckContext context{config, mesh, model, u, reactions, t_end, interface_data};
    for (std::size_t i = 0; i < interface_states.size(); ++i) {
      const tying::TyingInterface& ti = tied.tying_interfaces()[i];
      summary["interfaces"].push_back(interface_json(ti, interface_states[i]));
      result.interfaces.push_back({ti.name, ti.kept.size(), ti.removed.size(),
                                   interface_states[i].max_jump, interface_states[i].slave_force});
    }
    for (std::size_t c = 0; c < contact_states.size(); ++c)
      summary["interfaces"].push_back(
          contact_json(*tied.contact_interfaces()[c], contact_states[c]));
    bool all_passed = true;
    for (const input::Check& check : config.checks) {
      CheckResult c = evaluate_check(check, context);
      log::info("check {:<24} {}  measured {:.17g}  expected {:.17g}  tol {:.3g}  {}", c.name,
                c.passed ? "PASS" : "FAIL", c.measured, c.expect, c.tolerance, c.description);
      all_passed = all_passed && c.passed;
      summary["checks"].push_back(check_json(c));
      result.checks.push_back(std::move(c));
    }
    result.exit_code = all_passed ? exit_ok : exit_checks_failed;
  }
  summary["status"] = result.exit_code == exit_ok              ? "ok"
                      : result.exit_code == exit_checks_failed ? "checks_failed"
                      : result.exit_code == exit_interrupted   ? "interrupted"
                                                               : "not_converged";
  if (!result.failure.empty()) summary["failure"] = result.failure;
  // The figures up to here (writing this last summary is not counted).
  result.wall_seconds = timings.total = timer.seconds();
  timings.peak_memory_mb = peak_memory_mb();
  if (solver::process_count() > 1) {  // every process's peak, for summary.json "parallel"
    std::vector<double> peaks(static_cast<std::size_t>(solver::process_count()), 0.0);
    peaks[static_cast<std::size_t>(solver::process_rank())] = timings.peak_memory_mb;
    solver::sum_over_processes(peaks);
    summary["parallel"]["peak_memory_mb"] = peaks;
  }
  if (options.write_files) {
    summary["timings"] = timings_json(timings);
    summary["wall_seconds"] = result.wall_seconds;
    write_json(summary_path, summary);
  }
  log::info(
      "timings: set-up {}, assembly {} (elements {}, contact evaluation {}, condensation {}), "
      "linear solver {} (symbolic {}, numeric {}, solve {}), output {}, other {}, total {}; peak "
      "memory {:.0f} MB",
      seconds(timings.setup), seconds(timings.assembly), seconds(timings.solid_assembly),
      seconds(timings.interface_evaluation), seconds(timings.condensation),
      seconds(timings.linear()), seconds(timings.symbolic), seconds(timings.numeric),
      seconds(timings.linear_solve), seconds(timings.output), seconds(timings.other()),
      seconds(timings.total), timings.peak_memory_mb);
  if (result.interrupted)
    log::notice(
        "{}; the {} completed step(s) are kept{}", result.failure, result.n_steps,
        options.write_files
            ? fmt::format(" in {}", std::filesystem::absolute(result.output_directory).string())
            : std::string());
  if (options.write_files)
    log::info("results: {}", std::filesystem::absolute(result.output_directory).string());
  return result;
}

}  // namespace

RunResult run(const input::ProblemConfig& config, const RunOptions& options) {
  Timer timer;
  RunResult result;
  if (config.solver.threads > 0) omp_set_num_threads(config.solver.threads);
  result.output_directory = options.output_directory.value_or(config.output.directory);
  std::size_t removed = 0;
  std::optional<log::FileLog> log_file;
  std::optional<RestartPoint> restart;
  if (options.restart && !options.write_files)
    fail("internal error: a restart needs the output directory (write_files)");
  validate_output_fields(config.output);  // an input error (exit 3), before the folder changes
  if (options.write_files) {
    // Before anything is read or solved: a folder that cannot be written is reported now. On
    // several processes, process 0 prepares it and writes the log; the others wait for it.
    const bool first = solver::process_rank() == 0;
    writing([&] {
      if (first) prepare_output_directory(result.output_directory);
    });
    // A restart file that is missing or damaged is reported before anything in the folder changes.
    if (options.restart) restart = read_restart(result.output_directory / restart_file_name);
    writing([&] {
      if (!first) return;
      if (!options.restart) removed = remove_previous_results(result.output_directory);
      log_file.emplace(result.output_directory / log_file_name, options.restart);
    });
  }
  try {
    return run_logged(config, options, timer, std::move(result), removed, restart);
  } catch (const std::exception& e) {
    // The caller reports it on the terminal; the log file gets the same line.
    log::file_only(fmt::format("error: {}", e.what()));
    throw;
  }
}

}  // namespace mortise::problem
