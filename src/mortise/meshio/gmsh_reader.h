#pragma once
// Gmsh reader through Gmsh's library: .msh files (2.2 and 4.1, ASCII and binary) and .geo files
// meshed on the fly.
//
// Conversion rules:
//  * physical volume groups become blocks (id = physical tag, name = physical name or
//    "group_<tag>"). A group holding several element types is split into one block per type,
//    named "<name>_<type>" (e.g. "solid_hex8"); the first keeps the tag as id, the others get
//    ids above every physical tag. Without any physical volume group, each geometric volume
//    becomes a block "volume_<tag>". An element in two physical volume groups is an error.
//  * physical surface groups become side sets (each surface element is matched to a (cell,
//    local face) through its sorted vertex ids; on a face shared by two cells, the cell whose
//    face has the surface element's orientation is taken) and node sets of the same name;
//    physical curves and points become node sets. Ids are physical tags.
//  * nodes are renumbered compactly (only nodes of volume cells, in increasing Gmsh tag order);
//    cells are converted to Mortise's canonical node ordering.
// Before Gmsh reads an ASCII .msh (2.2 or 4.1), its text is checked (gmsh_text_check.h: unknown
// node tags, wrong node counts, truncated sections, duplicate tags, ...): libgmsh crashes on
// some such files; the check reports them as InputError "FILE:line N: ...".
// Errors (mortise::Error, naming the file): missing file, unknown extension, Gmsh failures,
// unsupported volume element types (prisms, pyramids, ... by Gmsh's name), no volume elements,
// a surface element that is not a face of any volume cell (naming the group), nodes of a
// physical group not used by any volume cell.
//
// A file without any physical group is read (blocks "volume_<tag>", no sets) with a warning
// naming the file.
//
// Gmsh is a process-wide singleton: read_gmsh() serializes calls with a mutex and clears Gmsh's
// models before and after reading. Gmsh's initialisation sets the OpenMP thread count to 1 and
// Gmsh expects it there: every function here runs Gmsh on one thread and restores the caller's
// count on return (meshio/thread_count_guard.h).
#include <filesystem>
#include <optional>
#include <string>

#include "mortise/mesh/mesh.h"

namespace mortise::meshio {

/// Element choices when meshing a .geo file (ignored-never: giving them for a .msh is an error).
enum class GmshVolumeElements {
  as_file,     ///< whatever the .geo asks for (tetrahedra by default)
  tetrahedra,  ///< plain tetrahedral meshing (turns recombination and subdivision off)
  hexahedra,   ///< all-hexahedral mesh by subdivision (Mesh.SubdivisionAlgorithm = 2)
};

struct GmshOptions {
  int element_order = 0;     ///< .geo only: 1 or 2; 0 keeps the file's Mesh.ElementOrder
  bool serendipity = false;  ///< .geo only, order 2: hex20/quad8 instead of hex27/quad9
  GmshVolumeElements volume_elements = GmshVolumeElements::as_file;  ///< .geo only
  double mesh_size_factor = 1.0;        ///< .geo only: multiplies all mesh sizes (> 0)
  std::optional<double> mesh_size_max;  ///< .geo only: largest element size (Mesh.MeshSizeMax)

  bool is_default() const;
};

/// Initializes the Gmsh library once per process (General.Terminal = 0). Code that calls the Gmsh
/// API directly (tests, tools) must call this instead of gmsh::initialize().
void ensure_gmsh_initialized();

/// Reads a .msh file or meshes a .geo file (3D) and converts it (rules above).
mesh::Mesh read_gmsh(const std::filesystem::path& path, const GmshOptions& options = {});

/// Converts the mesh of Gmsh's current model (e.g. one built with the Gmsh API) by the same
/// rules; `source` names it in error messages. The caller must hold Gmsh exclusively.
mesh::Mesh mesh_from_gmsh_model(const std::string& source);

}  // namespace mortise::meshio
