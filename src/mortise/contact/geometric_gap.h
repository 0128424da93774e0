#pragma once
// The geometric gap of the slave nodes: each node's signed distance to the master surface in the
// current configuration, at its closest point there, along the master's smooth normal field
// normalise(sum_l N_l n_l) of the averaged master nodal normals (positive outside the master
// body, negative behind the master side: penetration).
//
// This is what a user means by "the gap": independent of the formulation, and not the weighted
// gap g_j = int Phi_j g dA that the mortar constraint enforces (a weighted average over the
// node's multiplier function, zero for a node whose neighbours lift while it penetrates). Any
// reach: the master faces are visited nearest first (mortar::NearestFaces), so a node that passed
// through the master side is still measured.
#include <limits>
#include <span>
#include <vector>

#include "mortise/contact/contact_geometry.h"

namespace mortise::contact {

struct GeometricGap {
  /// Signed distance; NaN where the node's closest master point lies on no master face (beyond
  /// the master side's rim: the node is not over the master side).
  double distance = std::numeric_limits<double>::quiet_NaN();
  Index face = -1;             ///< the master face of the closest point (index into master_faces)
  Vec3 point = Vec3::Zero();   ///< the closest master point
  Vec3 normal = Vec3::Zero();  ///< the master's smooth unit normal there (outward)
};

/// Per slave node of `surfaces`, at `coordinates` (3 per mesh node, current configuration).
std::vector<GeometricGap> geometric_gaps(const ContactSurfaces& surfaces,
                                         std::span<const double> coordinates);

/// Whether some slave face faces a master face: their normals at their centres oppose
/// (n_s . n_m < 0) and each centre lies in front of the other face's plane (or less than
/// `tolerance` behind it). Each slave face is compared with its `nearest` nearest master faces
/// (by bounding box). False when the master side named is the far side of the master body, or a
/// side facing elsewhere.
bool sides_face_each_other(const ContactSurfaces& surfaces, std::span<const double> coordinates,
                           double tolerance, int nearest = 8);

}  // namespace mortise::contact
