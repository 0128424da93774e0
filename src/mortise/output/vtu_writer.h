#pragma once
// VTK XML UnstructuredGrid (.vtu) writer: one file per result step.
//
// Nodes are written in VTK's ordering of each cell type (hex27 = VTK_TRIQUADRATIC_HEXAHEDRON (29),
// hex20 = 25, tet10 = 24, quad9 = 28, ...). Data arrays are Float64 (double fields, coordinates)
// or Int32 (integer fields); connectivity and offsets Int64, types UInt8. With the default
// encoding the arrays are inline base64 ("binary", header_type UInt64, uncompressed), which
// ParaView, VisIt and meshio read; ASCII writes doubles with 17 significant digits, so both
// encodings round-trip bit-exactly through read_vtu().
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "mortise/mesh/mesh.h"
#include "mortise/output/field.h"

namespace mortise::output {

enum class VtuEncoding { base64, ascii };

struct VtuOptions {
  VtuEncoding encoding = VtuEncoding::base64;
  /// Adds the Int32 cell array "mortise_block" (block index of each cell), from which
  /// mesh_from_vtu() rebuilds the blocks; ParaView can colour by it.
  bool write_block_ids = true;
  /// Named integers written as the dataset's FieldData, one Int32 array of one value each (e.g.
  /// "block 1: lower.box" = 1): ParaView lists them by name in its Information panel and
  /// spreadsheet view, and readers without VTK's string arrays (meshio) read them too.
  std::vector<std::pair<std::string, std::int32_t>> named_values = {};
};

/// Name of the cell array holding block indices (see VtuOptions::write_block_ids).
inline constexpr const char* vtu_block_array_name = "mortise_block";

/// Writes `mesh` and `fields` to `path`. The file is written to "<path>.tmp" and renamed, so
/// `path` is never left half-written. Throws mortise::Error on an invalid field (wrong size,
/// empty or duplicate name) or when the file cannot be written.
void write_vtu(const std::filesystem::path& path, const mesh::Mesh& mesh,
               std::span<const Field> fields, const VtuOptions& options = {});

}  // namespace mortise::output
