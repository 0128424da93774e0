#pragma once
// Sets up a contact interface's surfaces for its formulation (docs/contact.md): the multiplier
// class of every slave node, the slave and master feature-edge segments and the per-face masks
// of the nodes without a surface multiplier. One place for ContactInterface, the benchmarks and
// the tests.
#include <cstddef>
#include <span>
#include <vector>

#include "mortise/contact/contact_geometry.h"
#include "mortise/mesh/mesh.h"
#include "mortise/mesh/surface_features.h"

namespace mortise::contact {

/// What assign_face_targets did.
struct FaceTargets {
  std::size_t redirected = 0;      ///< faces without a surface node that got a target
  std::size_t without_target = 0;  ///< faces without a surface node and no reachable target
  std::size_t first_without_target = 0;
};

/// From s.node_class: the per-face masks of the line and point nodes (s.face_removed) and, for
/// the faces whose nodes are all line or point nodes, the surface node that carries their
/// traction (s.face_target): the surface node nearest to the face's centroid (`coordinates`, 3
/// per mesh node) on the nearest face, across edges, that has one.
FaceTargets assign_face_targets(ContactSurfaces& surfaces, std::span<const double> coordinates);

/// Per feature segment of a master surface (ContactSurfaces::master_ridge_faces): the body's
/// boundary faces sharing it and those sharing the segments that continue its feature line
/// through its end nodes (an end node that is not a vertex has exactly one other segment), each
/// face once. Empty for a segment without two body faces (averaged master normals there).
std::vector<std::vector<mortar::FaceNodes>> ridge_faces(const mesh::SurfaceFeatures& features);

/// Per slave face flagged in `which` (all faces if empty): 1 if the face lies on the master side
/// (face contact, not edge contact), 0 otherwise. A face lies on the master when the ray from its
/// centre along its outward unit normal first meets, among the master faces that face it
/// (n_s . n_m < -0.3 at the hit point), a master face whose normal there is opposed to n_s within
/// 17.5 degrees (n_s . n_m <= -cos 17.5 deg), at any distance in front of the face or at most
/// 0.1 x its size behind it (a slight initial penetration). `coordinates`: 3 per mesh node (the
/// reference configuration at set-up). The master faces are visited nearest first
/// (mortar::NearestFaces) up to the nearest hit, at most 64 without one; only those whose
/// bounding box the ray crosses are projected on.
std::vector<char> faces_on_master(const ContactSurfaces& surfaces,
                                  std::span<const double> coordinates,
                                  std::span<const char> which = {});

/// mortar: every node a surface node (unchanged). node_to_segment: every node a point node, no
/// basis transformation. point_line_surface: feature detection on the slave (with the user's
/// overrides in `features`) and on the master (same angle, no overrides). automatic: the same
/// with the nodes of the slave faces beside feature edges that lie on the master
/// (faces_on_master) made surface nodes, as `features.surface_nodes` would (the nodes the user
/// names in `features.vertex_nodes` or `edge_nodes` excepted): the rim of a face in face contact
/// is where the contact zone ends, not an edge in contact (docs/contact.md). point_line_surface
/// if a feature segment is left that has a node off symmetry planes (surfaces.normal_mask == 0;
/// set it before), mortar otherwise. surfaces.formulation is the resolved formulation
/// afterwards. Throws mortise::Error for bad overrides (mesh::detect_features).
void configure_formulation(ContactSurfaces& surfaces, const mesh::Mesh& mesh,
                           Formulation formulation, const mesh::FeatureOptions& features);

}  // namespace mortise::contact
