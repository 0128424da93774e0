#pragma once
// Feature detection on contact slave surfaces: which slave nodes lie on sharp edges (feature
// lines) and corners (vertices) of the body, and which feature-line segments there are.
//
// The dihedral angle of an edge of a slave face is measured between that face and the OTHER
// boundary face of the body sharing the edge (boundary faces of the whole mesh, i.e. faces of
// exactly one cell; that face may or may not be a slave face). Both unit outward normals are
// evaluated at the midpoint of the shared edge in each face's own parametric coordinates, so
// curved quadratic faces are compared where they meet. An edge is a feature edge when that angle
// exceeds FeatureOptions::angle_degrees; an edge with no (or more than one, non-manifold) other
// boundary face is a feature edge too. Edges are matched by hashing their sorted end-vertex pair
// (mesh/topology.h): the cost is linear in the number of boundary faces.
//
// Node classes: a node on no feature edge is a surface node (so is a face-interior node such as
// the quad9 centre); the mid node of a quadratic feature edge is an edge node; a corner node on
// feature edges is an edge node unless it is a vertex: exactly one feature edge ends there (the
// end of a feature line), three or more meet there, or exactly two meet and the angle between
// the directions in which the line continues through the node exceeds angle_degrees.
//
// User overrides are applied after detection, in the order vertex_nodes, edge_nodes,
// surface_nodes (a node listed twice takes the class of the later list); they change only the
// listed nodes (neighbours are not reclassified). The feature edges after overrides are the
// detected segments none of whose nodes ended up a surface node, plus the slave face edges all
// of whose nodes are edge or vertex nodes and at least one of whose nodes is named in
// vertex_nodes or edge_nodes.
#include <array>
#include <span>
#include <vector>

#include "mortise/base/types.h"
#include "mortise/mesh/mesh.h"
#include "mortise/mesh/topology.h"

namespace mortise::mesh {

enum class NodeClass : unsigned char { none = 0, surface = 1, edge = 2, vertex = 3 };

/// "none", "surface", "edge", "vertex".
const char* name(NodeClass c);

struct FeatureOptions {
  /// Dihedral angle (between outward normals, degrees, in [0, 180)) above which an edge is a
  /// feature edge; also the largest kink of a feature line through a non-vertex node.
  double angle_degrees = 45.0;
  /// User overrides, global node ids (each must be a node of a slave face).
  std::vector<Index> vertex_nodes, edge_nodes, surface_nodes;
};

/// One segment of a feature line = one edge of a slave face.
struct FeatureEdge {
  int n_nodes = 2;                         ///< 2 (linear) or 3 (quadratic)
  std::array<Index, 3> nodes{-1, -1, -1};  ///< [end0, end1, mid], global ids, in `face`'s order
  Index face = -1;      ///< index into the given slave face list (a face that has the edge)
  int local_edge = -1;  ///< its local edge number in that face (fem::edge_nodes)
  /// The body's boundary faces sharing the edge (outward oriented; whether or not they belong to
  /// the given face list): 2 on a manifold edge, fewer where the edge is not on the body's
  /// boundary or is non-manifold (then none are listed). They define the normal of a ridge whose
  /// face list holds one of its faces only (contact: docs/contact.md "Edge-to-edge").
  std::array<SurfaceFace, 2> body_faces{};
  int n_body_faces = 0;
};

struct SurfaceFeatures {
  std::vector<Index> nodes;           ///< all slave face nodes, sorted, unique (global ids)
  std::vector<NodeClass> node_class;  ///< one per entry of `nodes`
  /// Each feature segment once, sorted by its sorted end-node ids (surface_edges order).
  std::vector<FeatureEdge> edges;

  /// Class of a global node id; NodeClass::none if it is not a slave node.
  NodeClass class_of(Index global) const;
  /// Number of slave nodes of class c.
  Index count(NodeClass c) const;
};

/// Detects the features of the surface made of `slave_faces` (tri3, tri6, quad4, quad8, quad9
/// faces of `mesh`, as extract_surface returns them). Throws mortise::Error for an angle outside
/// [0, 180), a face type that is not a surface face, a degenerate face (zero normal), or an
/// override node that is not a slave node (naming its id and coordinates).
SurfaceFeatures detect_features(const Mesh& mesh, std::span<const SurfaceFace> slave_faces,
                                const FeatureOptions& options);

}  // namespace mortise::mesh
