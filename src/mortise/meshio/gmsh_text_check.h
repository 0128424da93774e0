#pragma once
// A light check of the text of an ASCII Gmsh .msh file (formats 2.2 and 4.1) before libgmsh
// reads it. libgmsh trusts what it reads: an element naming a node tag that does not exist makes
// gmsh::model::mesh::getElements dereference a null node (a segmentation fault, issue 13), and a
// tag outside the range a 4.1 section declares indexes its dense tables out of bounds. This check
// finds such files first and reports the first problem as an InputError "FILE:line N: ...":
//
//  * $Nodes: the declared counts against what the section holds (a truncated section, a missing
//    $EndNodes), positive unique node tags within a 4.1 section's declared [min, max], three
//    finite coordinates per node (plus the parametric ones of a 4.1 block that has them);
//  * $Elements: positive unique element tags (within the declared range in 4.1), the number of
//    node tags each element type needs (for the types of Gmsh's table up to order 5; unknown
//    types are left to Gmsh), node tags that $Nodes defines, the element type's dimension against
//    its 4.1 block's entity, the declared counts;
//  * 4.1 $Entities: entity lines complete, bounding entities that exist, the entities of node and
//    element blocks declared there;
//  * $PhysicalNames: dimension 0..3, a quoted name. (A named group without members is not an
//    error here: the input reader reports the empty block or set where the YAML uses it.)
//
// One entity, node or element per line, as Gmsh and other writers produce them. Binary files and
// versions 3.0 and 4.0: only $MeshFormat is looked at; the rest is left to Gmsh (whose binary
// reader trusts the counts too: tests/data/gmsh_unchecked/).
#include <string>
#include <string_view>

namespace mortise::meshio {

/// Throws mortise::InputError naming `file` and the line of the first problem found in `text`
/// (the whole .msh file). Returns true when the file was checked, false for files (or the part
/// after a $MeshFormat) it does not check: binary, versions 3.0 and 4.0, no $MeshFormat first.
/// The version is read as Gmsh reads it: below 3 the 2.x format, from 4.1 on the 4.1 format.
bool check_gmsh_text(std::string_view text, const std::string& file);

}  // namespace mortise::meshio
