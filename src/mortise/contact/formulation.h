#pragma once
// Sets up a contact interface's surfaces for its formulation (docs/contact.md): the multiplier
// class of every slave node, the slave and master feature-edge segments and the per-face masks
// of the nodes without a surface multiplier. One place for ContactInterface, the benchmarks and
// the tests.
#include "mortise/contact/contact_geometry.h"
#include "mortise/mesh/mesh.h"
#include "mortise/mesh/surface_features.h"

namespace mortise::contact {

/// mortar: every node a surface node (unchanged). node_to_segment: every node a point node, no
/// basis transformation. point_line_surface: feature detection on the slave (with the user's
/// overrides in `features`) and on the master (same angle, no overrides). Throws mortise::Error
/// for bad overrides (mesh::detect_features).
void configure_formulation(ContactSurfaces& surfaces, const mesh::Mesh& mesh,
                           Formulation formulation, const mesh::FeatureOptions& features);

}  // namespace mortise::contact
