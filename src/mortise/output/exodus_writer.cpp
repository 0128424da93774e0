#include "mortise/output/exodus_writer.h"

#include <exodusII.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <set>

#include "mortise/base/error.h"
#include "mortise/fem/node_ordering.h"
#include "mortise/meshio/exodus_file.h"

namespace mortise::output {

using meshio::ExodusFile;

namespace {

/// The items' own ids when all are positive and unique, else 1, 2, ...
template <typename T>
std::vector<int> exodus_ids(const std::vector<T>& items) {
  std::vector<int> ids;
  std::set<int> seen;
  bool usable = true;
  for (const T& item : items) {
    ids.push_back(item.id);
    usable = usable && item.id > 0 && seen.insert(item.id).second;
  }
  if (!usable)
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i) + 1;
  return ids;
}

void put_names(const ExodusFile& file, ex_entity_type type, const std::vector<int>& ids,
               const auto& items, const char* what) {
  for (std::size_t i = 0; i < ids.size(); ++i)
    file.check(ex_put_name(file.id(), type, ids[i], items[i].name.c_str()),
               fmt::format("writing the name of {} '{}'", what, items[i].name));
}

std::size_t longest_name(const mesh::Mesh& mesh) {
  std::size_t n = 32;
  for (const auto& b : mesh.blocks) n = std::max(n, b.name.size());
  for (const auto& s : mesh.node_sets) n = std::max(n, s.name.size());
  for (const auto& s : mesh.side_sets) n = std::max(n, s.name.size());
  return n;
}

void write_mesh(const ExodusFile& file, const mesh::Mesh& mesh, const std::vector<int>& block_ids) {
  const int exoid = file.id();
  file.check(ex_set_max_name_length(exoid, static_cast<int>(longest_name(mesh))),
             "setting the name length");
  file.check(ex_put_init(exoid, "Mortise mesh", 3, mesh.n_nodes(), mesh.n_cells(),
                         static_cast<int64_t>(mesh.blocks.size()),
                         static_cast<int64_t>(mesh.node_sets.size()),
                         static_cast<int64_t>(mesh.side_sets.size())),
             "writing the header");
  const Index n_nodes = mesh.n_nodes();
  std::vector<double> x(n_nodes), y(n_nodes), z(n_nodes);
  for (Index i = 0; i < n_nodes; ++i) {
    x[i] = mesh.coordinates[3 * i];
    y[i] = mesh.coordinates[3 * i + 1];
    z[i] = mesh.coordinates[3 * i + 2];
  }
  file.check(ex_put_coord(exoid, x.data(), y.data(), z.data()), "writing coordinates");
  const char* coordinate_names[] = {"x", "y", "z"};
  file.check(ex_put_coord_names(exoid, const_cast<char**>(coordinate_names)),
             "writing coordinate names");

  std::vector<Index> block_offsets;  // global 0-based number of each block's first cell
  Index offset = 0;
  for (std::size_t b = 0; b < mesh.blocks.size(); ++b) {
    const mesh::Block& block = mesh.blocks[b];
    block_offsets.push_back(offset);
    offset += block.n_cells();
    const int n = fem::n_nodes(block.type);
    file.check(ex_put_block(exoid, EX_ELEM_BLOCK, block_ids[b], fem::exodus_type_name(block.type),
                            block.n_cells(), n, 0, 0, 0),
               fmt::format("writing block '{}'", block.name));
    if (block.n_cells() == 0) continue;
    const auto external = fem::canonical_to_external(block.type, fem::ExternalFormat::exodus);
    std::vector<int> connectivity(block.connectivity.size());
    for (Index c = 0; c < block.n_cells(); ++c) {
      const auto cell = block.cell(c);
      for (int i = 0; i < n; ++i)
        connectivity[static_cast<std::size_t>(c) * n + external[i]] = cell[i] + 1;
    }
    file.check(
        ex_put_conn(exoid, EX_ELEM_BLOCK, block_ids[b], connectivity.data(), nullptr, nullptr),
        fmt::format("writing the connectivity of block '{}'", block.name));
  }
  put_names(file, EX_ELEM_BLOCK, block_ids, mesh.blocks, "block");

  const std::vector<int> node_set_ids = exodus_ids(mesh.node_sets);
  for (std::size_t s = 0; s < mesh.node_sets.size(); ++s) {
    const mesh::NodeSet& set = mesh.node_sets[s];
    std::vector<int> nodes;
    for (Index node : set.nodes) {
      MORTISE_CHECK(node >= 0 && node < n_nodes,
                    "Exodus writer ({}): node set '{}' holds node {} of {}", file.file(), set.name,
                    node, n_nodes);
      nodes.push_back(node + 1);
    }
    file.check(ex_put_set_param(exoid, EX_NODE_SET, node_set_ids[s], set.nodes.size(), 0),
               fmt::format("writing node set '{}'", set.name));
    if (!nodes.empty())
      file.check(ex_put_set(exoid, EX_NODE_SET, node_set_ids[s], nodes.data(), nullptr),
                 fmt::format("writing node set '{}'", set.name));
  }
  put_names(file, EX_NODE_SET, node_set_ids, mesh.node_sets, "node set");

  const std::vector<int> side_set_ids = exodus_ids(mesh.side_sets);
  for (std::size_t s = 0; s < mesh.side_sets.size(); ++s) {
    const mesh::SideSet& set = mesh.side_sets[s];
    std::vector<int> elements, sides;
    for (const mesh::Side& side : set.sides) {
      MORTISE_CHECK(side.block >= 0 && side.block < static_cast<Index>(mesh.blocks.size()) &&
                        side.cell >= 0 && side.cell < mesh.blocks[side.block].n_cells(),
                    "Exodus writer ({}): side set '{}' refers to cell {} of block {}, which "
                    "does not exist",
                    file.file(), set.name, side.cell, side.block);
      elements.push_back(block_offsets[side.block] + side.cell + 1);
      sides.push_back(fem::facet_to_exodus_side(mesh.blocks[side.block].type, side.face));
    }
    file.check(ex_put_set_param(exoid, EX_SIDE_SET, side_set_ids[s], set.sides.size(), 0),
               fmt::format("writing side set '{}'", set.name));
    if (!elements.empty())
      file.check(ex_put_set(exoid, EX_SIDE_SET, side_set_ids[s], elements.data(), sides.data()),
                 fmt::format("writing side set '{}'", set.name));
  }
  put_names(file, EX_SIDE_SET, side_set_ids, mesh.side_sets, "side set");
}

/// Defines the nodal and element variables (every element variable on every block).
void put_variables(const ExodusFile& file, std::vector<std::string> nodal,
                   std::vector<std::string> element, std::size_t n_blocks) {
  const int exoid = file.id();
  std::size_t longest = 32;
  for (const auto* list : {&nodal, &element})
    for (const std::string& n : *list) longest = std::max(longest, n.size());
  auto check = [&](int status, const char* what) { file.check(status, what); };
  check(ex_set_max_name_length(exoid, static_cast<int>(longest)), "setting the name length");
  for (auto [type, list] : {std::pair{EX_NODAL, &nodal}, std::pair{EX_ELEM_BLOCK, &element}}) {
    if (list->empty()) continue;
    check(ex_put_variable_param(exoid, type, static_cast<int>(list->size())), "defining variables");
    std::vector<char*> pointers;
    for (std::string& n : *list) pointers.push_back(n.data());
    check(ex_put_variable_names(exoid, type, static_cast<int>(list->size()), pointers.data()),
          "writing variable names");
  }
  if (!element.empty() && n_blocks > 0) {
    std::vector<int> truth(n_blocks * element.size(), 1);
    check(ex_put_truth_table(exoid, EX_ELEM_BLOCK, static_cast<int>(n_blocks),
                             static_cast<int>(element.size()), truth.data()),
          "writing the element truth table");
  }
}

std::vector<std::string> variable_names(const ExodusFile& file, ex_entity_type type, int max_name) {
  int n = 0;
  file.check(ex_get_variable_param(file.id(), type, &n), "reading variable counts");
  std::vector<std::vector<char>> buffers(n,
                                         std::vector<char>(static_cast<std::size_t>(max_name) + 1));
  std::vector<char*> pointers;
  for (auto& b : buffers) pointers.push_back(b.data());
  if (n > 0)
    file.check(ex_get_variable_names(file.id(), type, n, pointers.data()),
               "reading variable names");
  std::vector<std::string> names;
  for (auto& b : buffers) names.emplace_back(b.data());
  return names;
}

std::filesystem::path temporary(const std::filesystem::path& path) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  return tmp;
}

/// Runs `write` (which writes `tmp`) and renames `tmp` over `path`; on failure `tmp` is removed
/// and `path` is left as it was.
template <typename F>
void replace_file(const std::filesystem::path& tmp, const std::filesystem::path& path, F&& write) {
  std::error_code ec;
  try {
    write();
    std::filesystem::rename(tmp, path);
  } catch (...) {
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

}  // namespace

ExodusWriter::ExodusWriter(std::filesystem::path path, const mesh::Mesh& mesh)
    : path_(std::move(path)), mesh_(&mesh), block_ids_(exodus_ids(mesh.blocks)) {
  const std::filesystem::path tmp = temporary(path_);
  replace_file(tmp, path_, [&] {
    ExodusFile file(tmp, ExodusFile::Mode::create);
    write_mesh(file, mesh, block_ids_);
    file.close();
  });
}

ExodusWriter::ExodusWriter(std::filesystem::path path, const mesh::Mesh& mesh, double up_to_time)
    : path_(std::move(path)), mesh_(&mesh), block_ids_(exodus_ids(mesh.blocks)) {
  const std::filesystem::path tmp = temporary(path_);
  std::error_code ec;
  if (!std::filesystem::exists(path_, ec)) {
    replace_file(tmp, path_, [&] {
      ExodusFile file(tmp, ExodusFile::Mode::create);
      write_mesh(file, mesh, block_ids_);
      file.close();
    });
    return;
  }
  int kept = 0;
  std::vector<std::string> nodal, element;
  replace_file(tmp, path_, [&] {
    const ExodusFile old(path_, ExodusFile::Mode::read);
    const int in = old.id();
    const int max_name = old.prepare_names();
    const auto n_nodes = ex_inquire_int(in, EX_INQ_NODES);
    const auto n_cells = ex_inquire_int(in, EX_INQ_ELEM);
    const auto n_blocks = ex_inquire_int(in, EX_INQ_ELEM_BLK);
    const std::vector<int> old_ids = old.ids(EX_ELEM_BLOCK, EX_INQ_ELEM_BLK);
    MORTISE_CHECK(n_nodes == mesh.n_nodes() && n_cells == mesh.n_cells() &&
                      n_blocks == static_cast<int64_t>(mesh.blocks.size()) && old_ids == block_ids_,
                  "Exodus writer: '{}' cannot be continued: it holds a mesh of {} nodes, {} cells "
                  "and {} blocks, this run's has {}, {} and {}",
                  path_.string(), n_nodes, n_cells, n_blocks, mesh.n_nodes(), mesh.n_cells(),
                  mesh.blocks.size());
    std::vector<double> times(
        static_cast<std::size_t>(std::max<int64_t>(ex_inquire_int(in, EX_INQ_TIME), 0)));
    if (!times.empty()) old.check(ex_get_all_times(in, times.data()), "reading times");
    while (kept < static_cast<int>(times.size()) && times[kept] <= up_to_time) ++kept;
    nodal = variable_names(old, EX_NODAL, max_name);
    element = variable_names(old, EX_ELEM_BLOCK, max_name);

    ExodusFile file(tmp, ExodusFile::Mode::create);
    const int out = file.id();
    write_mesh(file, mesh, block_ids_);
    if (kept > 0) put_variables(file, nodal, element, mesh.blocks.size());
    std::vector<double> values;
    for (int step = 1; step <= kept; ++step) {
      file.check(ex_put_time(out, step, &times[step - 1]),
                 fmt::format("writing the time of step {}", step));
      values.resize(mesh.n_nodes());
      for (int v = 1; v <= static_cast<int>(nodal.size()); ++v) {
        old.check(ex_get_var(in, step, EX_NODAL, v, 1, mesh.n_nodes(), values.data()),
                  fmt::format("reading nodal variable {} of step {}", v, step));
        file.check(ex_put_var(out, step, EX_NODAL, v, 1, mesh.n_nodes(), values.data()),
                   fmt::format("writing nodal variable {} of step {}", v, step));
      }
      for (int v = 1; v <= static_cast<int>(element.size()); ++v)
        for (std::size_t b = 0; b < mesh.blocks.size(); ++b) {
          const Index n = mesh.blocks[b].n_cells();
          if (n == 0) continue;
          values.resize(n);
          old.check(ex_get_var(in, step, EX_ELEM_BLOCK, v, block_ids_[b], n, values.data()),
                    fmt::format("reading element variable {} of step {}", v, step));
          file.check(ex_put_var(out, step, EX_ELEM_BLOCK, v, block_ids_[b], n, values.data()),
                     fmt::format("writing element variable {} of step {}", v, step));
        }
    }
    file.close();
  });
  n_steps_ = kept;
  if (kept > 0) {
    resumed_nodal_ = std::move(nodal);
    resumed_element_ = std::move(element);
  }
}

void ExodusWriter::define_variables(std::span<const Field> fields, const ExodusFile* file) {
  std::vector<std::string> nodal, element;
  std::set<std::string> names;
  std::vector<Variable> variables;
  for (const Field& f : fields) {
    variables.push_back({f.name, f.association, f.n_components});
    auto& list = f.association == FieldAssociation::point ? nodal : element;
    for (const std::string& suffix : f.suffixes()) {
      const std::string name = f.name + suffix;
      MORTISE_CHECK(names.insert(name).second,
                    "Exodus writer ({}): two fields give the variable name '{}'", path_.string(),
                    name);
      list.push_back(name);
    }
  }
  if (file) {
    put_variables(*file, std::move(nodal), std::move(element), mesh_->blocks.size());
  } else {
    // Restart: the fields must be those of the steps kept in the file.
    MORTISE_CHECK(nodal == resumed_nodal_ && element == resumed_element_,
                  "Exodus writer: '{}' cannot be continued: its {} nodal and {} element variables "
                  "differ from the {} and {} of this run",
                  path_.string(), resumed_nodal_.size(), resumed_element_.size(), nodal.size(),
                  element.size());
  }
  variables_ = std::move(variables);
}

void ExodusWriter::write_step(double time, std::span<const Field> fields) {
  const std::string context = fmt::format("Exodus writer ({})", path_.string());
  for (const Field& f : fields) check_field(f, *mesh_, context);
  const std::filesystem::path tmp = temporary(path_);
  const int step = n_steps_ + 1;
  errno = 0;
  try {
    replace_file(tmp, path_, [&] {
      std::filesystem::copy_file(path_, tmp, std::filesystem::copy_options::overwrite_existing);
      ExodusFile file(tmp, ExodusFile::Mode::append);
      append_step(file, step, time, fields);
      file.close();
    });
  } catch (const Error& e) {
    // libexodusII's status says which call failed, not why: a write the system refused (a full
    // disk, a quota, a file size limit) is named. `path` keeps the steps before.
    const int error = errno;
    const bool refused = error == ENOSPC || error == EFBIG || error == EDQUOT || error == EIO;
    fail("Exodus writer: writing step {} (t = {}) to '{}' failed{}: {}", step, time, path_.string(),
         refused ? fmt::format(": {}", std::strerror(error)) : std::string(), e.what());
  }
  n_steps_ = step;
}

void ExodusWriter::append_step(const ExodusFile& file, int step, double time,
                               std::span<const Field> fields) {
  const std::string context = fmt::format("Exodus writer ({})", path_.string());
  const int exoid = file.id();
  if (n_steps_ == 0) {
    define_variables(fields, &file);
  } else {
    if (variables_.empty()) define_variables(fields, nullptr);
    bool same = fields.size() == variables_.size();
    for (std::size_t i = 0; same && i < fields.size(); ++i)
      same = fields[i].name == variables_[i].name &&
             fields[i].association == variables_[i].association &&
             fields[i].n_components == variables_[i].n_components;
    MORTISE_CHECK(same,
                  "{}: step {} gives {} fields, differing from the {} fields of step 1 (the same "
                  "names, kinds and components are needed in every step)",
                  context, step, fields.size(), variables_.size());
  }
  file.check(ex_put_time(exoid, step, &time), fmt::format("writing the time of step {}", step));
  int nodal_index = 0, element_index = 0;
  std::vector<double> values;
  for (const Field& f : fields) {
    const int n_comp = f.n_components;
    for (int c = 0; c < n_comp; ++c) {
      if (f.association == FieldAssociation::point) {
        const Index n = mesh_->n_nodes();
        values.resize(n);
        for (Index i = 0; i < n; ++i) values[i] = f.value(static_cast<std::size_t>(i) * n_comp + c);
        file.check(ex_put_var(exoid, step, EX_NODAL, ++nodal_index, 1, n, values.data()),
                   fmt::format("writing nodal field '{}' at step {}", f.name, step));
      } else {
        ++element_index;
        std::size_t cell = 0;
        for (std::size_t b = 0; b < mesh_->blocks.size(); ++b) {
          const Index n = mesh_->blocks[b].n_cells();
          values.resize(n);
          for (Index i = 0; i < n; ++i, ++cell) values[i] = f.value(cell * n_comp + c);
          if (n > 0)
            file.check(ex_put_var(exoid, step, EX_ELEM_BLOCK, element_index, block_ids_[b], n,
                                  values.data()),
                       fmt::format("writing element field '{}' at step {}", f.name, step));
        }
      }
    }
  }
}

void write_exodus(const std::filesystem::path& path, const mesh::Mesh& mesh) {
  ExodusWriter writer(path, mesh);
}

}  // namespace mortise::output
