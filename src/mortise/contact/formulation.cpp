#include "mortise/contact/formulation.h"

#include "mortise/base/log.h"

namespace mortise::contact {

void configure_formulation(ContactSurfaces& s, const mesh::Mesh& mesh, Formulation formulation,
                           const mesh::FeatureOptions& features) {
  const Index ns = s.n_slave();
  s.formulation = formulation;
  s.segments.clear();
  s.master_segments.clear();
  s.face_removed.clear();
  if (formulation == Formulation::node_to_segment) {
    s.node_class.assign(ns, static_cast<unsigned char>(MultiplierClass::point));
    s.edges.clear();  // no surface multipliers: no basis transformation
    return;
  }
  s.node_class.assign(ns, static_cast<unsigned char>(MultiplierClass::surface));
  if (formulation != Formulation::point_line_surface) return;
  const mesh::SurfaceFeatures slave = mesh::detect_features(mesh, s.slave_faces, features);
  for (Index j = 0; j < ns; ++j) {
    const mesh::NodeClass c = slave.class_of(s.slave_nodes[j]);
    s.node_class[j] =
        static_cast<unsigned char>(c == mesh::NodeClass::vertex ? MultiplierClass::point
                                   : c == mesh::NodeClass::edge ? MultiplierClass::line
                                                                : MultiplierClass::surface);
  }
  for (const mesh::FeatureEdge& e : slave.edges) {
    LineSegment seg;
    seg.n_nodes = e.n_nodes;
    for (int k = 0; k < e.n_nodes; ++k) seg.nodes[k] = s.slave_local(e.nodes[k]);
    s.segments.push_back(seg);
  }
  // The master's feature edges (ridges), for edge-to-edge contact: global node ids.
  mesh::FeatureOptions master_options;
  master_options.angle_degrees = features.angle_degrees;
  for (const mesh::FeatureEdge& e :
       mesh::detect_features(mesh, s.master_faces, master_options).edges) {
    LineSegment seg;
    seg.n_nodes = e.n_nodes;
    seg.nodes = e.nodes;
    s.master_segments.push_back(seg);
  }
  s.face_removed.assign(s.slave_faces.size(), 0u);
  std::size_t without_surface_node = 0, first = 0;
  for (std::size_t f = 0; f < s.slave_faces.size(); ++f) {
    const mortar::FaceNodes& face = s.slave_faces[f];
    for (int i = 0; i < face.n_nodes(); ++i)
      if (s.node_class[s.slave_local(face.nodes[i])] >= 2)
        s.face_removed[f] |= mortar::NodeMask{1} << i;
    if (s.face_removed[f] == (mortar::NodeMask{1} << face.n_nodes()) - 1 &&
        without_surface_node++ == 0)
      first = f;
  }
  // A face whose nodes are all line or point nodes has no surface multiplier to carry its
  // traction (tri3 faces at a corner of a tetrahedral mesh): the modified surface basis is zero
  // there and the constant-pressure patch test is no longer exact (measured with tet4: 6 % stress
  // error, open corners).
  if (without_surface_node > 0) {
    const mortar::FaceNodes& face = s.slave_faces[first];
    const double* x = &mesh.coordinates[3 * face.nodes[0]];
    log::warning(
        "point_line_surface: {} slave face(s) have only line and point nodes (the first has a "
        "node at ({:.6g}, {:.6g}, {:.6g})): their traction has no surface multiplier and the "
        "contact traction is not exact there; use a slave mesh in which every face has a surface "
        "node (hexahedra; tetrahedra whose corner faces reach an interior node), or formulation: "
        "mortar (docs/contact.md)",
        without_surface_node, x[0], x[1], x[2]);
  }
}

}  // namespace mortise::contact
