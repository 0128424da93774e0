#include "mortise/meshio/gmsh_reader.h"

#include <gmsh.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <unordered_map>
#include <unordered_set>

#include "mortise/base/error.h"
#include "mortise/base/log.h"
#include "mortise/fem/node_ordering.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mesh/topology.h"
#include "mortise/meshio/descriptor_guard.h"
#include "mortise/meshio/gmsh_text_check.h"
#include "mortise/meshio/thread_count_guard.h"

namespace mortise::meshio {

namespace {

using GmshTag = std::size_t;

// Faces are matched to cell faces by the mesh's face key (sorted vertex ids; mesh/topology.h).
using mesh::FaceKey;
using mesh::FaceKeyHash;

/// Up to two cells share a face.
struct FaceCells {
  std::array<mesh::Side, 2> sides{};
  int n = 0;
};

/// True when `b` is a cyclic rotation of `a` (same orientation), both holding the same ids.
bool same_orientation(std::span<const Index> a, std::span<const Index> b) {
  const std::size_t n = a.size();
  for (std::size_t p = 0; p < n; ++p)
    if (a[p] == b[0]) return a[(p + 1) % n] == b[1];
  return false;
}

struct ElementInfo {
  std::string name;
  int dim = 0;
  int n_nodes = 0;
  int n_vertices = 0;
};

ElementInfo element_info(int gmsh_type) {
  ElementInfo info;
  int order = 0;
  std::vector<double> local;
  gmsh::model::mesh::getElementProperties(gmsh_type, info.name, info.dim, order, info.n_nodes,
                                          local, info.n_vertices);
  return info;
}

std::string physical_name(int dim, int tag) {
  std::string name;
  gmsh::model::getPhysicalName(dim, tag, name);
  return name.empty() ? fmt::format("group_{}", tag) : name;
}

const char* dim_word(int dim) {
  switch (dim) {
    case 0:
      return "point";
    case 1:
      return "curve";
    case 2:
      return "surface";
    default:
      return "volume";
  }
}

/// A volume group's elements of one type, in Gmsh's ordering.
struct TypedElements {
  fem::CellType type;
  std::vector<GmshTag> element_tags;
  std::vector<GmshTag> node_tags;
};

struct VolumeGroup {
  std::string name;
  int tag = 0;
  std::vector<TypedElements> parts;
};

std::vector<VolumeGroup> collect_volume_groups(const std::string& source) {
  std::vector<VolumeGroup> groups;
  gmsh::vectorpair physicals;
  gmsh::model::getPhysicalGroups(physicals, 3);
  std::vector<std::pair<VolumeGroup, std::vector<int>>> wanted;  // group and its entities
  if (physicals.empty()) {
    gmsh::vectorpair entities;
    gmsh::model::getEntities(entities, 3);
    for (const auto& [dim, tag] : entities)
      wanted.push_back({VolumeGroup{fmt::format("volume_{}", tag), tag, {}}, {tag}});
  } else {
    for (const auto& [dim, tag] : physicals) {
      std::vector<int> entities;
      gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
      wanted.push_back({VolumeGroup{physical_name(dim, tag), tag, {}}, entities});
    }
  }
  std::unordered_map<GmshTag, std::string> group_of_element;
  for (auto& [group, entities] : wanted) {
    for (int entity : entities) {
      std::vector<int> types;
      std::vector<std::vector<GmshTag>> element_tags, node_tags;
      gmsh::model::mesh::getElements(types, element_tags, node_tags, 3, entity);
      for (std::size_t k = 0; k < types.size(); ++k) {
        const auto type = fem::cell_type_from_gmsh(types[k]);
        if (!type || fem::dimension(*type) != 3) {
          const ElementInfo info = element_info(types[k]);
          fail(
              "Gmsh: {}: volume group '{}' contains {} elements of type '{}' (Gmsh type {}), "
              "which Mortise does not support (volume types: tet4, tet10, hex8, hex20, hex27)",
              source, group.name, element_tags[k].size(), info.name, types[k]);
        }
        for (GmshTag e : element_tags[k]) {
          const auto [it, inserted] = group_of_element.emplace(e, group.name);
          MORTISE_CHECK(inserted, "Gmsh: {}: element {} belongs to physical volumes '{}' and '{}'",
                        source, e, it->second, group.name);
        }
        auto part = std::find_if(group.parts.begin(), group.parts.end(),
                                 [&](const TypedElements& p) { return p.type == *type; });
        if (part == group.parts.end()) {
          group.parts.push_back({*type, {}, {}});
          part = group.parts.end() - 1;
        }
        part->element_tags.insert(part->element_tags.end(), element_tags[k].begin(),
                                  element_tags[k].end());
        part->node_tags.insert(part->node_tags.end(), node_tags[k].begin(), node_tags[k].end());
      }
    }
    if (!group.parts.empty()) groups.push_back(std::move(group));
  }
  MORTISE_CHECK(!groups.empty(),
                "Gmsh: {}: no volume elements (a 3D mesh of tetrahedra or hexahedra is needed; "
                "was the model meshed in 3D?)",
                source);
  return groups;
}

/// Node tag -> compact index of the nodes used by volume cells.
class NodeNumbering {
 public:
  void add(GmshTag tag) { used_.push_back(tag); }
  void finish() {
    std::sort(used_.begin(), used_.end());
    used_.erase(std::unique(used_.begin(), used_.end()), used_.end());
    for (std::size_t i = 0; i < used_.size(); ++i) index_.emplace(used_[i], static_cast<Index>(i));
  }
  /// -1 when the node is not used by any volume cell.
  Index index(GmshTag tag) const {
    const auto it = index_.find(tag);
    return it == index_.end() ? -1 : it->second;
  }
  const std::vector<GmshTag>& tags() const { return used_; }

 private:
  std::vector<GmshTag> used_;
  std::unordered_map<GmshTag, Index> index_;
};

void add_side_sets(const std::string& source, const NodeNumbering& numbering, mesh::Mesh& mesh) {
  gmsh::vectorpair physicals;
  gmsh::model::getPhysicalGroups(physicals, 2);
  if (physicals.empty()) return;

  std::unordered_map<FaceKey, FaceCells, FaceKeyHash> faces;
  for (std::size_t b = 0; b < mesh.blocks.size(); ++b) {
    const mesh::Block& block = mesh.blocks[b];
    const int n_faces = fem::n_faces(block.type);
    for (Index c = 0; c < block.n_cells(); ++c) {
      const auto cell = block.cell(c);
      for (int f = 0; f < n_faces; ++f) {
        const auto local = fem::face_nodes(block.type, f);
        const int n_vertices = fem::n_vertices(fem::face_type(block.type, f));
        std::array<Index, 4> vertices{};
        for (int v = 0; v < n_vertices; ++v) vertices[v] = cell[local[v]];
        FaceCells& entry =
            faces[mesh::face_key({vertices.data(), static_cast<std::size_t>(n_vertices)})];
        if (entry.n < 2) entry.sides[entry.n++] = {static_cast<Index>(b), c, f};
      }
    }
  }

  std::map<int, ElementInfo> infos;
  for (const auto& [dim, tag] : physicals) {
    mesh::SideSet set;
    set.name = physical_name(dim, tag);
    set.id = tag;
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
    for (int entity : entities) {
      std::vector<int> types;
      std::vector<std::vector<GmshTag>> element_tags, node_tags;
      gmsh::model::mesh::getElements(types, element_tags, node_tags, 2, entity);
      for (std::size_t k = 0; k < types.size(); ++k) {
        auto it = infos.find(types[k]);
        if (it == infos.end()) it = infos.emplace(types[k], element_info(types[k])).first;
        const ElementInfo& info = it->second;
        MORTISE_CHECK(info.n_vertices == 3 || info.n_vertices == 4,
                      "Gmsh: {}: physical surface '{}' holds elements of type '{}'", source,
                      set.name, info.name);
        for (std::size_t e = 0; e < element_tags[k].size(); ++e) {
          std::array<Index, 4> vertices{};
          const GmshTag* nodes = node_tags[k].data() + e * info.n_nodes;
          bool on_volume = true;
          for (int v = 0; v < info.n_vertices; ++v) {
            vertices[v] = numbering.index(nodes[v]);
            on_volume = on_volume && vertices[v] >= 0;
          }
          const std::span<const Index> element_vertices(vertices.data(),
                                                        static_cast<std::size_t>(info.n_vertices));
          const auto face = on_volume ? faces.find(mesh::face_key(element_vertices)) : faces.end();
          if (face == faces.end()) {
            std::string node_list;
            for (int v = 0; v < info.n_vertices; ++v)
              node_list += fmt::format("{}{}", v ? " " : "", nodes[v]);
            fail(
                "Gmsh: {}: physical surface '{}' (tag {}): surface element {} (Gmsh nodes {}) is "
                "not a face of any volume cell",
                source, set.name, tag, element_tags[k][e], node_list);
          }
          const FaceCells& candidates = face->second;
          mesh::Side chosen = candidates.sides[0];
          if (candidates.n == 2) {
            for (int i = 0; i < 2; ++i) {
              const mesh::Side& s = candidates.sides[i];
              const mesh::Block& block = mesh.blocks[s.block];
              const auto local = fem::face_nodes(block.type, s.face);
              std::array<Index, 4> face_vertices{};
              for (int v = 0; v < info.n_vertices; ++v)
                face_vertices[v] = block.cell(s.cell)[local[v]];
              if (same_orientation({face_vertices.data(), element_vertices.size()},
                                   element_vertices)) {
                chosen = s;
                break;
              }
            }
          }
          set.sides.push_back(chosen);
        }
      }
    }
    mesh.side_sets.push_back(std::move(set));
  }
}

void add_node_sets(const std::string& source, const NodeNumbering& numbering, mesh::Mesh& mesh) {
  for (int dim = 2; dim >= 0; --dim) {
    gmsh::vectorpair physicals;
    gmsh::model::getPhysicalGroups(physicals, dim);
    for (const auto& [d, tag] : physicals) {
      mesh::NodeSet set;
      set.name = physical_name(d, tag);
      set.id = tag;
      std::vector<GmshTag> node_tags;
      std::vector<double> coordinates;
      gmsh::model::mesh::getNodesForPhysicalGroup(d, tag, node_tags, coordinates);
      for (GmshTag t : node_tags) {
        const Index i = numbering.index(t);
        MORTISE_CHECK(i >= 0,
                      "Gmsh: {}: physical {} '{}' (tag {}) holds Gmsh node {}, which is not a node "
                      "of any volume cell",
                      source, dim_word(d), set.name, tag, t);
        set.nodes.push_back(i);
      }
      std::sort(set.nodes.begin(), set.nodes.end());
      set.nodes.erase(std::unique(set.nodes.begin(), set.nodes.end()), set.nodes.end());
      mesh.node_sets.push_back(std::move(set));
    }
  }
}

std::mutex& gmsh_mutex() {
  static std::mutex mutex;
  return mutex;
}

/// Runs a Gmsh call, turning its failures into mortise::Error naming `what`.
template <typename F>
void gmsh_call(const std::string& what, F&& call) {
  try {
    call();
    std::vector<std::string> log;
    gmsh::logger::get(log);
    std::string errors;
    for (const std::string& line : log)
      if (line.rfind("Error", 0) == 0) errors += (errors.empty() ? "" : "; ") + line;
    if (!errors.empty()) fail("Gmsh: {} failed: {}", what, errors);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail("Gmsh: {} failed: {}", what, e.what());
  } catch (...) {
    std::string last;
    gmsh::logger::getLastError(last);
    fail("Gmsh: {} failed: {}", what, last.empty() ? "unknown error" : last);
  }
}

/// Gmsh options read_gmsh() may change; they are process-wide, so they are restored after.
constexpr const char* touched_options[] = {"Mesh.ElementOrder",   "Mesh.SecondOrderIncomplete",
                                           "Mesh.MeshSizeFactor", "Mesh.SubdivisionAlgorithm",
                                           "Mesh.MeshSizeMax",    "Mesh.RecombineAll",
                                           "Mesh.Recombine3DAll"};

/// Saves the touched options on entry; restores them and clears Gmsh's models when leaving
/// read_gmsh(), also on errors.
class GmshStateGuard {
 public:
  GmshStateGuard() {
    for (std::size_t i = 0; i < std::size(touched_options); ++i)
      gmsh::option::getNumber(touched_options[i], saved_[i]);
    // Gmsh 4.8 leaves its file lock set when an exception escapes gmsh::open ("I'm busy!"
    // afterwards), so errors are collected from the logger instead of thrown.
    gmsh::option::setNumber("General.AbortOnError", 0);
    gmsh::logger::start();
  }
  ~GmshStateGuard() {
    try {
      for (std::size_t i = 0; i < std::size(touched_options); ++i)
        gmsh::option::setNumber(touched_options[i], saved_[i]);
      gmsh::logger::stop();
      gmsh::clear();
    } catch (...) {
    }
  }
  GmshStateGuard(const GmshStateGuard&) = delete;
  GmshStateGuard& operator=(const GmshStateGuard&) = delete;

 private:
  std::array<double, std::size(touched_options)> saved_{};
};

}  // namespace

bool GmshOptions::is_default() const {
  return element_order == 0 && !serendipity && volume_elements == GmshVolumeElements::as_file &&
         mesh_size_factor == 1.0 && !mesh_size_max;
}

void ensure_gmsh_initialized() {
  static const bool initialized = [] {
    const ThreadCountGuard keep_threads(1);  // gmsh::initialize() sets the OpenMP count to 1
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    return true;
  }();
  (void)initialized;
}

mesh::Mesh mesh_from_gmsh_model(const std::string& source) {
  const ThreadCountGuard keep_threads(1);
  {
    gmsh::vectorpair all_groups;
    gmsh::model::getPhysicalGroups(all_groups, -1);
    if (all_groups.empty())
      log::warning(
          "Gmsh: {}: no physical groups found: the blocks are unnamed (volume_<tag>, one per "
          "geometric volume) and there are no side sets or node sets; define Physical Volume and "
          "Physical Surface groups to name them",
          source);
  }
  std::vector<VolumeGroup> groups = collect_volume_groups(source);

  NodeNumbering numbering;
  for (const VolumeGroup& g : groups)
    for (const TypedElements& part : g.parts)
      for (GmshTag t : part.node_tags) numbering.add(t);
  numbering.finish();

  mesh::Mesh mesh;
  {
    std::vector<GmshTag> tags;
    std::vector<double> coordinates, parametric;
    gmsh::model::mesh::getNodes(tags, coordinates, parametric, -1, -1, false, false);
    mesh.coordinates.assign(3 * numbering.tags().size(), 0.0);
    std::vector<bool> found(numbering.tags().size(), false);
    for (std::size_t k = 0; k < tags.size(); ++k) {
      const Index i = numbering.index(tags[k]);
      if (i < 0) continue;
      std::copy_n(coordinates.begin() + static_cast<std::ptrdiff_t>(3 * k), 3,
                  mesh.coordinates.begin() + 3 * static_cast<std::ptrdiff_t>(i));
      found[i] = true;
    }
    const auto missing = std::find(found.begin(), found.end(), false);
    MORTISE_CHECK(missing == found.end(), "Gmsh: {}: node {} of a volume cell has no coordinates",
                  source, numbering.tags()[missing - found.begin()]);
  }

  int next_free_id = 1;
  for (const VolumeGroup& g : groups) next_free_id = std::max(next_free_id, g.tag + 1);
  for (const VolumeGroup& g : groups) {
    for (std::size_t p = 0; p < g.parts.size(); ++p) {
      const TypedElements& part = g.parts[p];
      mesh::Block block;
      block.type = part.type;
      if (g.parts.size() == 1) {
        block.name = g.name;
      } else {
        block.name = fmt::format("{}_{}", g.name, fem::name(part.type));
      }
      block.id = p == 0 ? g.tag : next_free_id++;
      const int n = fem::n_nodes(part.type);
      const auto external = fem::canonical_to_external(part.type, fem::ExternalFormat::gmsh);
      block.connectivity.resize(part.node_tags.size());
      for (std::size_t c = 0; c < part.element_tags.size(); ++c)
        for (int i = 0; i < n; ++i)
          block.connectivity[c * n + i] = numbering.index(part.node_tags[c * n + external[i]]);
      mesh.blocks.push_back(std::move(block));
    }
  }

  add_side_sets(source, numbering, mesh);
  add_node_sets(source, numbering, mesh);
  return mesh;
}

mesh::Mesh read_gmsh(const std::filesystem::path& path, const GmshOptions& options) {
  const std::string file = path.string();
  MORTISE_CHECK(std::filesystem::exists(path), "Gmsh: mesh file '{}' does not exist", file);
  const std::string extension = path.extension().string();
  MORTISE_CHECK(extension == ".msh" || extension == ".geo",
                "Gmsh: '{}' has extension '{}'; expected .msh (a mesh) or .geo (a geometry to "
                "mesh)",
                file, extension);
  const bool geo = extension == ".geo";
  MORTISE_CHECK(geo || options.is_default(),
                "Gmsh: '{}': element order/type and mesh size options apply to .geo files only; "
                "a .msh file is read as it is",
                file);
  MORTISE_CHECK(options.element_order >= 0 && options.element_order <= 2,
                "Gmsh: '{}': element_order = {} (must be 1 or 2, or 0 for the file's own)", file,
                options.element_order);
  MORTISE_CHECK(options.mesh_size_factor > 0, "Gmsh: '{}': mesh_size_factor = {} (must be > 0)",
                file, options.mesh_size_factor);
  MORTISE_CHECK(!options.mesh_size_max || *options.mesh_size_max > 0,
                "Gmsh: '{}': mesh size = {} (must be > 0)", file,
                options.mesh_size_max.value_or(0));

  if (!geo) {
    // libgmsh trusts the file: an element naming a node that does not exist crashes it
    // (gmsh_text_check.h). ASCII 2.2 and 4.1 files are checked first.
    std::ifstream in(path, std::ios::binary);
    MORTISE_CHECK(in, "Gmsh: cannot open '{}'", file);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    MORTISE_CHECK(!in.bad(), "Gmsh: reading '{}' failed", file);
    check_gmsh_text(text, file);
  }

  // Gmsh runs on the one thread it expects. Declared first, so it restores the caller's thread
  // count after the state guard's own Gmsh calls.
  const ThreadCountGuard keep_threads(1);
  ensure_gmsh_initialized();
  std::lock_guard lock(gmsh_mutex());
  GmshStateGuard restore_on_exit;
  gmsh_call("clearing the model", [] { gmsh::clear(); });
  {
    const DescriptorGuard close_left_open(path);  // libgmsh leaves damaged files open
    gmsh_call(fmt::format("opening '{}'", file), [&] { gmsh::open(file); });
  }
  if (geo) {
    gmsh_call(fmt::format("meshing '{}'", file), [&] {
      if (options.element_order > 0)
        gmsh::option::setNumber("Mesh.ElementOrder", options.element_order);
      gmsh::option::setNumber("Mesh.SecondOrderIncomplete", options.serendipity ? 1 : 0);
      gmsh::option::setNumber("Mesh.MeshSizeFactor", options.mesh_size_factor);
      if (options.mesh_size_max)
        gmsh::option::setNumber("Mesh.MeshSizeMax", *options.mesh_size_max);
      if (options.volume_elements == GmshVolumeElements::hexahedra) {
        gmsh::option::setNumber("Mesh.SubdivisionAlgorithm", 2);
      } else if (options.volume_elements == GmshVolumeElements::tetrahedra) {
        gmsh::option::setNumber("Mesh.SubdivisionAlgorithm", 0);
        gmsh::option::setNumber("Mesh.RecombineAll", 0);
        gmsh::option::setNumber("Mesh.Recombine3DAll", 0);
      }
      gmsh::model::mesh::generate(3);
    });
  }
  mesh::Mesh mesh;
  gmsh_call(fmt::format("converting '{}'", file), [&] { mesh = mesh_from_gmsh_model(file); });
  return mesh;
}

}  // namespace mortise::meshio
