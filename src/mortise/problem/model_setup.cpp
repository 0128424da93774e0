#include "mortise/problem/model_setup.h"

#include <algorithm>
#include <optional>
#include <string>

#include "mortise/base/suggest.h"
#include "mortise/input/input_reader.h"
#include "mortise/mesh/box_generator.h"
#include "mortise/mesh/merge.h"
#include "mortise/mesh/topology.h"
#include "mortise/mesh/transform.h"
#include "mortise/mesh/validate.h"
#include "mortise/meshio/exodus_reader.h"
#include "mortise/meshio/gmsh_reader.h"
#include "mortise/problem/checks.h"
#include "mortise/solver/graph_partition.h"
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

}  // namespace mortise::problem
