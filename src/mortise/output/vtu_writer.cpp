#include "mortise/output/vtu_writer.h"

#include <cctype>

#include <fmt/format.h>

#include <cstring>
#include <fstream>
#include <set>
#include <string>

#include "mortise/base/error.h"
#include "mortise/fem/node_ordering.h"
#include "mortise/output/atomic_file.h"
#include "mortise/output/base64.h"

namespace mortise::output {

namespace {

/// `text` with XML's special characters as entities (an attribute value in double quotes).
std::string xml_escaped(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// Writes one <DataArray> with `n` values produced by value(i), of VTK type `vtk_type` held in C++
/// type T.
template <typename T, typename Get>
void write_data_array(std::string& out, const char* vtk_type, const std::string& name,
                      int n_components, std::size_t n, Get value, VtuEncoding encoding,
                      const std::vector<std::string>& suffixes = {}) {
  out += fmt::format("        <DataArray type=\"{}\"", vtk_type);
  if (!name.empty()) out += fmt::format(" Name=\"{}\"", name);
  if (n_components != 1) out += fmt::format(" NumberOfComponents=\"{}\"", n_components);
  // Component names ParaView shows instead of 0..5 (the Exodus suffixes, upper case: XX .. XZ,
  // X Y Z, or the field's own names).
  if (n_components > 1)
    for (std::size_t c = 0; c < suffixes.size(); ++c) {
      std::string label = suffixes[c].substr(suffixes[c].front() == '_' ? 1 : 0);
      for (char& ch : label) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
      out += fmt::format(" ComponentName{}=\"{}\"", c, label);
    }
  if (encoding == VtuEncoding::ascii) {
    out += " format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) {
      if constexpr (std::is_floating_point_v<T>)
        out += fmt::format("{:.17g}", value(i));
      else
        out += fmt::format("{}", static_cast<long long>(value(i)));
      out += (i + 1) % 9 == 0 || i + 1 == n ? '\n' : ' ';
    }
  } else {
    out += " format=\"binary\">\n";
    std::vector<std::uint8_t> bytes(n * sizeof(T));
    for (std::size_t i = 0; i < n; ++i) {
      const T v = static_cast<T>(value(i));
      std::memcpy(bytes.data() + i * sizeof(T), &v, sizeof(T));
    }
    // VTK convention: the byte-count header and the data are two separate base64 runs.
    const std::uint64_t n_bytes = bytes.size();
    std::uint8_t header[sizeof n_bytes];
    std::memcpy(header, &n_bytes, sizeof n_bytes);
    base64_encode(header, out);
    base64_encode(bytes, out);
    out += '\n';
  }
  out += "        </DataArray>\n";
}

bool is_little_endian() {
  const std::uint16_t one = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

}  // namespace

void write_vtu(const std::filesystem::path& path, const mesh::Mesh& mesh,
               std::span<const Field> fields, const VtuOptions& options) {
  const std::string context = fmt::format("VTU writer ({})", path.string());
  std::set<std::string> point_names, cell_names;
  for (const Field& f : fields) {
    check_field(f, mesh, context);
    MORTISE_CHECK(f.name.find_first_of("<>&\"'") == std::string::npos,
                  "{}: field name '{}' contains an XML special character", context, f.name);
    auto& names = f.association == FieldAssociation::point ? point_names : cell_names;
    MORTISE_CHECK(names.insert(f.name).second, "{}: two {} fields are named '{}'", context,
                  f.association == FieldAssociation::point ? "point" : "cell", f.name);
  }
  MORTISE_CHECK(!(options.write_block_ids && cell_names.count(vtu_block_array_name)),
                "{}: cell field name '{}' is reserved for block ids", context,
                vtu_block_array_name);

  const VtuEncoding enc = options.encoding;
  const std::size_t n_nodes = static_cast<std::size_t>(mesh.n_nodes());
  const std::size_t n_cells = static_cast<std::size_t>(mesh.n_cells());

  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += fmt::format(
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"{}\" "
      "header_type=\"UInt64\">\n",
      is_little_endian() ? "LittleEndian" : "BigEndian");
  out += "  <UnstructuredGrid>\n";
  if (!options.named_values.empty()) {
    out += "    <FieldData>\n";
    for (const auto& [array_name, value] : options.named_values)
      out += fmt::format(
          "      <DataArray type=\"Int32\" Name=\"{}\" NumberOfTuples=\"1\" "
          "format=\"ascii\">{}</DataArray>\n",
          xml_escaped(array_name), value);
    out += "    </FieldData>\n";
  }
  out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n_nodes, n_cells);

  out += "      <Points>\n";
  write_data_array<double>(
      out, "Float64", "Points", 3, 3 * n_nodes, [&](std::size_t i) { return mesh.coordinates[i]; },
      enc);
  out += "      </Points>\n";

  // Cells in VTK ordering: external_nodes[external[i]] = canonical_nodes[i].
  std::vector<std::int64_t> connectivity, offsets;
  std::vector<std::uint8_t> types;
  std::vector<std::int32_t> block_ids;
  connectivity.reserve(mesh.n_cells() * 8);
  offsets.reserve(n_cells);
  types.reserve(n_cells);
  for (std::size_t b = 0; b < mesh.blocks.size(); ++b) {
    const mesh::Block& block = mesh.blocks[b];
    const int n = fem::n_nodes(block.type);
    const auto external = fem::canonical_to_external(block.type, fem::ExternalFormat::vtk);
    const auto vtk_type = static_cast<std::uint8_t>(fem::vtk_type_id(block.type));
    for (Index c = 0; c < block.n_cells(); ++c) {
      const auto cell = block.cell(c);
      const std::size_t start = connectivity.size();
      connectivity.resize(start + n);
      for (int i = 0; i < n; ++i) connectivity[start + external[i]] = cell[i];
      offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
      types.push_back(vtk_type);
      block_ids.push_back(static_cast<std::int32_t>(b));
    }
  }
  out += "      <Cells>\n";
  write_data_array<std::int64_t>(
      out, "Int64", "connectivity", 1, connectivity.size(),
      [&](std::size_t i) { return connectivity[i]; }, enc);
  write_data_array<std::int64_t>(
      out, "Int64", "offsets", 1, offsets.size(), [&](std::size_t i) { return offsets[i]; }, enc);
  write_data_array<std::uint8_t>(
      out, "UInt8", "types", 1, types.size(), [&](std::size_t i) { return types[i]; }, enc);
  out += "      </Cells>\n";

  for (FieldAssociation a : {FieldAssociation::point, FieldAssociation::cell}) {
    out += a == FieldAssociation::point ? "      <PointData>\n" : "      <CellData>\n";
    for (const Field& f : fields) {
      if (f.association != a) continue;
      if (const auto* ints = std::get_if<std::span<const std::int32_t>>(&f.values))
        write_data_array<std::int32_t>(
            out, "Int32", f.name, f.n_components, ints->size(),
            [&](std::size_t i) { return (*ints)[i]; }, enc, f.suffixes());
      else {
        const auto& doubles = std::get<std::span<const double>>(f.values);
        write_data_array<double>(
            out, "Float64", f.name, f.n_components, doubles.size(),
            [&](std::size_t i) { return doubles[i]; }, enc, f.suffixes());
      }
    }
    if (a == FieldAssociation::cell && options.write_block_ids)
      write_data_array<std::int32_t>(
          out, "Int32", vtu_block_array_name, 1, block_ids.size(),
          [&](std::size_t i) { return block_ids[i]; }, enc);
    out += a == FieldAssociation::point ? "      </PointData>\n" : "      </CellData>\n";
  }
  out += "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";

  write_file_atomically(path, out, context);
}

}  // namespace mortise::output
