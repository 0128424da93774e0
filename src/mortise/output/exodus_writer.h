#pragma once
// Exodus II results writer (libexodusII): the mesh once, then per step nodal and element fields.
//
// The file is closed after the mesh and after every step, and each is written to a copy
// "<path>.tmp" that is renamed over `path` when complete: a run that aborts, or a write that fails
// (a full disk), leaves the file of the last completed step, never a partial one. (The copy costs
// one read and write of the file per step.) Exodus stores scalars only: a field
// of n components becomes the variables "<name><suffix>" (component_suffixes(): _x _y _z for
// vectors, _xx _yy _zz _xy _yz _xz for Voigt tensors), which ParaView regroups. Integer fields
// are stored as doubles (exact). The set of fields is fixed by the first step.
//
// Block, node-set and side-set ids are the mesh's ids when they are positive and unique within
// their kind, otherwise 1, 2, ... in order. Names longer than 32 characters are kept (the
// database's name length is raised).
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "mortise/mesh/mesh.h"
#include "mortise/output/field.h"

namespace mortise::meshio {
class ExodusFile;
}

namespace mortise::output {

class ExodusWriter {
 public:
  /// Creates (overwrites) `path` and writes the mesh: coordinates, blocks in Exodus node
  /// ordering, node sets and side sets (Exodus side numbering). Keeps a reference to `mesh`,
  /// which must outlive the writer and keep its topology.
  ExodusWriter(std::filesystem::path path, const mesh::Mesh& mesh);

  /// Restart: continues the file `path` an earlier run with the same mesh wrote, keeping its
  /// steps with time <= `up_to_time` (later ones, written by a step whose restart point was not
  /// stored, are dropped: the file is rewritten with the mesh and the kept steps). The next
  /// write_step must give the fields of the kept steps. A missing file starts a new one (mesh
  /// only); a file of another mesh (node, cell or block counts) is an error naming it.
  ExodusWriter(std::filesystem::path path, const mesh::Mesh& mesh, double up_to_time);

  /// Appends step number n_steps() + 1 at `time` with the given point and cell fields. The first
  /// call fixes the field names, components and kinds; later calls must give the same list.
  void write_step(double time, std::span<const Field> fields);

  int n_steps() const { return n_steps_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Variable {
    std::string name;
    FieldAssociation association;
    int n_components;
  };
  /// Fixes variables_ from the first step's fields and defines them in `file`; without a file
  /// (a restart), checks them against the variables of the steps kept.
  void define_variables(std::span<const Field> fields, const meshio::ExodusFile* file);
  void append_step(const meshio::ExodusFile& file, int step, double time,
                   std::span<const Field> fields);

  std::filesystem::path path_;
  const mesh::Mesh* mesh_;
  std::vector<int> block_ids_;
  std::vector<Variable> variables_;
  /// Restart: the variable names of the kept steps (nodal, then element), until the first step.
  std::vector<std::string> resumed_nodal_, resumed_element_;
  int n_steps_ = 0;
};

/// Writes just the mesh (no steps).
void write_exodus(const std::filesystem::path& path, const mesh::Mesh& mesh);

}  // namespace mortise::output
