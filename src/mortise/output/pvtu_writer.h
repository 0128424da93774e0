#pragma once
// Parallel VTK (.pvtu): a dataset written in pieces, one .vtu per process, and the small
// .pvtu file that lists them and declares their arrays (ParaView reads the pieces as one mesh).
// The fields of a whole mesh are restricted to a piece (a mesh::SubMesh) by FieldRestriction.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "mortise/mesh/partition.h"
#include "mortise/output/field.h"
#include "mortise/output/vtu_writer.h"

namespace mortise::output {

/// The values of fields of the whole mesh on a piece of it (point fields at the piece's nodes,
/// cell fields at its cells). Keeps its buffers between calls.
class FieldRestriction {
 public:
  explicit FieldRestriction(const mesh::SubMesh& piece) : piece_(piece) {}
  /// The restricted fields; valid until the next call. Throws mortise::Error for a field whose
  /// size does not fit the whole mesh (`mesh`).
  std::span<const Field> restrict(const mesh::Mesh& mesh, std::span<const Field> fields);

 private:
  const mesh::SubMesh& piece_;
  std::vector<std::vector<double>> doubles_;
  std::vector<std::vector<std::int32_t>> ints_;
  std::vector<Field> fields_;
};

/// Writes the .pvtu at `path` listing `pieces` (file names relative to its directory) with the
/// arrays of `fields` (names, types, components; their values are not read). Atomic like
/// write_vtu(). `options.write_block_ids` declares the block-id cell array as the pieces have it.
void write_pvtu(const std::filesystem::path& path, std::span<const Field> fields,
                std::span<const std::string> pieces, const VtuOptions& options = {});

}  // namespace mortise::output
