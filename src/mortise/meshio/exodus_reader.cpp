#include "mortise/meshio/exodus_reader.h"

#include <exodusII.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string_view>

#include "mortise/base/error.h"
#include "mortise/fem/node_ordering.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/meshio/exodus_file.h"
#include "mortise/meshio/exodus_layout_check.h"

namespace mortise::meshio {

namespace {

std::string entity_name(const ExodusFile& file, ex_entity_type type, int id, int max_name,
                        const char* fallback_prefix) {
  std::vector<char> buffer(static_cast<std::size_t>(max_name) + 1, '\0');
  file.check(ex_get_name(file.id(), type, id, buffer.data()), "reading a name");
  std::string name(buffer.data());
  while (!name.empty() && name.back() == ' ') name.pop_back();
  return name.empty() ? fmt::format("{}_{}", fallback_prefix, id) : name;
}

/// A count the file declares (nodes x dimension, connectivity entries, set entries) is refused
/// before anything is allocated for it when a file of its size cannot hold that many values,
/// even compressed 64-fold (max_declared_values; a few bytes per value uncompressed): a corrupt
/// or hostile header must give a clear error, not an 8 GB allocation.
void check_declared(const ExodusFile& file, std::uintmax_t file_size, long long count,
                    std::string_view what) {
  MORTISE_CHECK(count >= 0, "Exodus: {}: {} is negative ({})", file.file(), what, count);
  MORTISE_CHECK(static_cast<std::uintmax_t>(count) <= max_declared_values(file_size),
                "Exodus: {}: the file declares {} {}, more than a file of {} bytes can hold: it "
                "is corrupt or truncated",
                file.file(), count, what, file_size);
}

}  // namespace

mesh::Mesh read_exodus(const std::filesystem::path& path) {
  ExodusFile file(path, ExodusFile::Mode::read);
  const int exoid = file.id();
  const int max_name = file.prepare_names();
  char title[MAX_LINE_LENGTH + 1] = {};
  int n_dim = 0, n_nodes = 0, n_elements = 0, n_blocks = 0, n_node_sets = 0, n_side_sets = 0;
  file.check(ex_get_init(exoid, title, &n_dim, &n_nodes, &n_elements, &n_blocks, &n_node_sets,
                         &n_side_sets),
             "reading the header");
  MORTISE_CHECK(n_dim >= 1 && n_dim <= 3, "Exodus: {}: unsupported dimension {}", file.file(),
                n_dim);

  std::error_code size_error;
  const std::uintmax_t file_size = std::filesystem::file_size(path, size_error);
  const std::uintmax_t size = size_error ? 0 : file_size;
  check_declared(file, size, static_cast<long long>(n_nodes) * n_dim, "node coordinates");
  check_declared(file, size, n_elements, "elements");

  mesh::Mesh mesh;
  std::vector<double> x(n_nodes), y(n_nodes), z(n_nodes, 0.0);
  if (n_nodes > 0)
    file.check(ex_get_coord(exoid, x.data(), n_dim >= 2 ? y.data() : nullptr,
                            n_dim >= 3 ? z.data() : nullptr),
               "reading coordinates");
  if (n_dim < 2) std::fill(y.begin(), y.end(), 0.0);
  mesh.coordinates.resize(3 * static_cast<std::size_t>(n_nodes));
  for (int i = 0; i < n_nodes; ++i) {
    mesh.coordinates[3 * i] = x[i];
    mesh.coordinates[3 * i + 1] = y[i];
    mesh.coordinates[3 * i + 2] = z[i];
  }

  std::vector<Index> block_offsets;
  Index offset = 0;
  for (int id : file.ids(EX_ELEM_BLOCK, EX_INQ_ELEM_BLK)) {
    char type_name[MAX_STR_LENGTH + 1] = {};
    int n_cells = 0, n_per_cell = 0, n_edges = 0, n_faces = 0, n_attributes = 0;
    file.check(ex_get_block(exoid, EX_ELEM_BLOCK, id, type_name, &n_cells, &n_per_cell, &n_edges,
                            &n_faces, &n_attributes),
               fmt::format("reading block {}", id));
    mesh::Block block;
    block.id = id;
    block.name = entity_name(file, EX_ELEM_BLOCK, id, max_name, "block");
    const auto type = fem::cell_type_from_exodus(type_name, n_per_cell);
    MORTISE_CHECK(type.has_value(),
                  "Exodus: {}: block '{}' (id {}) has element type '{}' with {} nodes, which "
                  "Mortise does not support",
                  file.file(), block.name, id, type_name, n_per_cell);
    block.type = *type;
    check_declared(file, size, static_cast<long long>(n_cells) * n_per_cell,
                   fmt::format("connectivity entries in block {}", id));
    std::vector<int> connectivity(static_cast<std::size_t>(n_cells) * n_per_cell);
    if (n_cells > 0)
      file.check(ex_get_conn(exoid, EX_ELEM_BLOCK, id, connectivity.data(), nullptr, nullptr),
                 fmt::format("reading the connectivity of block {}", id));
    const auto external = fem::canonical_to_external(block.type, fem::ExternalFormat::exodus);
    block.connectivity.resize(connectivity.size());
    for (int c = 0; c < n_cells; ++c)
      for (int i = 0; i < n_per_cell; ++i) {
        const int node = connectivity[static_cast<std::size_t>(c) * n_per_cell + external[i]];
        MORTISE_CHECK(node >= 1 && node <= n_nodes,
                      "Exodus: {}: element {} of block {} refers to node {} of {}", file.file(),
                      c + 1, id, node, n_nodes);
        block.connectivity[static_cast<std::size_t>(c) * n_per_cell + i] = node - 1;
      }
    block_offsets.push_back(offset);
    offset += n_cells;
    mesh.blocks.push_back(std::move(block));
  }

  for (int id : file.ids(EX_NODE_SET, EX_INQ_NODE_SETS)) {
    int n_entries = 0, n_factors = 0;
    file.check(ex_get_set_param(exoid, EX_NODE_SET, id, &n_entries, &n_factors),
               fmt::format("reading node set {}", id));
    check_declared(file, size, n_entries, fmt::format("entries in node set {}", id));
    std::vector<int> nodes(n_entries);
    if (n_entries > 0)
      file.check(ex_get_set(exoid, EX_NODE_SET, id, nodes.data(), nullptr),
                 fmt::format("reading node set {}", id));
    mesh::NodeSet set;
    set.id = id;
    set.name = entity_name(file, EX_NODE_SET, id, max_name, "nodeset");
    for (int node : nodes) {
      MORTISE_CHECK(node >= 1 && node <= n_nodes, "Exodus: {}: node set '{}' holds node {} of {}",
                    file.file(), set.name, node, n_nodes);
      set.nodes.push_back(node - 1);
    }
    mesh.node_sets.push_back(std::move(set));
  }

  for (int id : file.ids(EX_SIDE_SET, EX_INQ_SIDE_SETS)) {
    int n_entries = 0, n_factors = 0;
    file.check(ex_get_set_param(exoid, EX_SIDE_SET, id, &n_entries, &n_factors),
               fmt::format("reading side set {}", id));
    check_declared(file, size, n_entries, fmt::format("entries in side set {}", id));
    std::vector<int> elements(n_entries), sides(n_entries);
    if (n_entries > 0)
      file.check(ex_get_set(exoid, EX_SIDE_SET, id, elements.data(), sides.data()),
                 fmt::format("reading side set {}", id));
    mesh::SideSet set;
    set.id = id;
    set.name = entity_name(file, EX_SIDE_SET, id, max_name, "sideset");
    for (int k = 0; k < n_entries; ++k) {
      const int element = elements[k] - 1;
      MORTISE_CHECK(element >= 0 && element < offset,
                    "Exodus: {}: side set '{}' refers to element {} of {}", file.file(), set.name,
                    elements[k], offset);
      const auto block =
          static_cast<Index>(std::upper_bound(block_offsets.begin(), block_offsets.end(), element) -
                             block_offsets.begin() - 1);
      const fem::CellType type = mesh.blocks[block].type;
      MORTISE_CHECK(sides[k] >= 1 && sides[k] <= fem::n_facets(type),
                    "Exodus: {}: side set '{}' gives side {} of element {} ({} has {} sides)",
                    file.file(), set.name, sides[k], elements[k], fem::name(type),
                    fem::n_facets(type));
      mesh::Side side;
      side.block = block;
      side.cell = element - block_offsets[block];
      side.face = fem::exodus_side_to_facet(type, sides[k]);
      set.sides.push_back(side);
    }
    mesh.side_sets.push_back(std::move(set));
  }
  return mesh;
}

}  // namespace mortise::meshio
