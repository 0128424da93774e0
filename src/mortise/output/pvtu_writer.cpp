#include "mortise/output/pvtu_writer.h"

#include <cctype>

#include "mortise/base/error.h"
#include "mortise/output/atomic_file.h"

namespace mortise::output {

std::span<const Field> FieldRestriction::restrict(const mesh::Mesh& mesh,
                                                  std::span<const Field> fields) {
  doubles_.resize(fields.size());
  ints_.resize(fields.size());
  fields_.clear();
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const Field& f = fields[k];
    check_field(f, mesh, "piece output");
    const std::vector<Index>& entities =
        f.association == FieldAssociation::point ? piece_.nodes : piece_.cells;
    const auto nc = static_cast<std::size_t>(f.n_components);
    Field out{f.name, f.association, f.n_components, std::span<const double>{}, f.components};
    const auto gather = [&](auto& buffer, auto values) {
      buffer.resize(entities.size() * nc);
      for (std::size_t e = 0; e < entities.size(); ++e)
        for (std::size_t c = 0; c < nc; ++c)
          buffer[e * nc + c] = values[static_cast<std::size_t>(entities[e]) * nc + c];
    };
    if (const auto* ints = std::get_if<std::span<const std::int32_t>>(&f.values)) {
      gather(ints_[k], *ints);
      out.values = std::span<const std::int32_t>(ints_[k]);
    } else {
      gather(doubles_[k], std::get<std::span<const double>>(f.values));
      out.values = std::span<const double>(doubles_[k]);
    }
    fields_.push_back(std::move(out));
  }
  return fields_;
}

namespace {
std::string upper(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

void declare(std::string& out, const char* type, const std::string& name, int n_components,
             const std::vector<std::string>& suffixes) {
  out += fmt::format("      <PDataArray type=\"{}\" Name=\"{}\"", type, name);
  if (n_components != 1) out += fmt::format(" NumberOfComponents=\"{}\"", n_components);
  if (n_components > 1)
    for (std::size_t c = 0; c < suffixes.size(); ++c)
      out += fmt::format(" ComponentName{}=\"{}\"", c,
                         upper(suffixes[c].substr(suffixes[c].front() == '_' ? 1 : 0)));
  out += "/>\n";
}
}  // namespace

void write_pvtu(const std::filesystem::path& path, std::span<const Field> fields,
                std::span<const std::string> pieces, const VtuOptions& options) {
  const std::string context = fmt::format("PVTU writer ({})", path.string());
  MORTISE_CHECK(!pieces.empty(), "{}: no pieces", context);
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out +=
      "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n";
  out += "  <PUnstructuredGrid GhostLevel=\"0\">\n";
  out += "    <PPoints>\n      <PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n";
  out += "    </PPoints>\n";
  for (FieldAssociation a : {FieldAssociation::point, FieldAssociation::cell}) {
    out += a == FieldAssociation::point ? "    <PPointData>\n" : "    <PCellData>\n";
    for (const Field& f : fields)
      if (f.association == a) {
        MORTISE_CHECK(f.name.find_first_of("<>&\"'") == std::string::npos,
                      "{}: field name '{}' contains an XML special character", context, f.name);
        declare(out, f.is_integer() ? "Int32" : "Float64", f.name, f.n_components, f.suffixes());
      }
    if (a == FieldAssociation::cell && options.write_block_ids)
      declare(out, "Int32", vtu_block_array_name, 1, {});
    out += a == FieldAssociation::point ? "    </PPointData>\n" : "    </PCellData>\n";
  }
  for (const std::string& piece : pieces) {
    MORTISE_CHECK(piece.find_first_of("<>&\"'") == std::string::npos,
                  "{}: piece name '{}' contains an XML special character", context, piece);
    out += fmt::format("    <Piece Source=\"{}\"/>\n", piece);
  }
  out += "  </PUnstructuredGrid>\n</VTKFile>\n";
  write_file_atomically(path, out, context);
}

}  // namespace mortise::output
