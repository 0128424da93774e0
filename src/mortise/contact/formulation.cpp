#include "mortise/contact/formulation.h"

#include <algorithm>
#include <limits>
#include <unordered_map>
#include <vector>

#include "mortise/base/log.h"
#include "mortise/mesh/topology.h"

namespace mortise::contact {

FaceTargets assign_face_targets(ContactSurfaces& s, std::span<const double> coordinates) {
  s.face_removed.assign(s.slave_faces.size(), 0u);
  const std::size_t n_faces = s.slave_faces.size();
  std::vector<char> has_surface_node(n_faces, 0);
  for (std::size_t f = 0; f < n_faces; ++f) {
    const mortar::FaceNodes& face = s.slave_faces[f];
    for (int i = 0; i < face.n_nodes(); ++i)
      if (s.node_class[s.slave_local(face.nodes[i])] >= 2)
        s.face_removed[f] |= mortar::NodeMask{1} << i;
      else
        has_surface_node[f] = 1;
  }
  // A face whose nodes are all line or point nodes (a tri3 face at a corner of a tetrahedral
  // mesh) has no surface multiplier of its own: its traction goes to the surface node nearest to
  // it on the nearest face (across edges) that has one. Multi-source breadth-first search from
  // the faces with surface nodes: linear in the surface size.
  s.face_target.assign(n_faces, -1);
  std::vector<Index> source(n_faces, -1);
  std::vector<Index> queue;
  queue.reserve(n_faces);
  for (std::size_t f = 0; f < n_faces; ++f)
    if (has_surface_node[f]) {
      source[f] = static_cast<Index>(f);
      queue.push_back(static_cast<Index>(f));
    }
  if (queue.size() < n_faces) {
    const std::vector<mesh::SurfaceEdge> edges = mesh::surface_edges(s.slave_faces);
    std::vector<std::vector<Index>> neighbours(n_faces);
    for (const mesh::SurfaceEdge& e : edges)
      if (e.n_faces == 2) {
        neighbours[static_cast<std::size_t>(e.faces[0])].push_back(e.faces[1]);
        neighbours[static_cast<std::size_t>(e.faces[1])].push_back(e.faces[0]);
      }
    for (std::size_t q = 0; q < queue.size(); ++q)
      for (const Index nb : neighbours[static_cast<std::size_t>(queue[q])])
        if (source[static_cast<std::size_t>(nb)] < 0) {
          source[static_cast<std::size_t>(nb)] = source[static_cast<std::size_t>(queue[q])];
          queue.push_back(nb);
        }
  }
  const auto point = [&](Index node) { return Eigen::Map<const Vec3>(&coordinates[3 * node]); };
  FaceTargets out;
  for (std::size_t f = 0; f < n_faces; ++f) {
    if (has_surface_node[f]) continue;
    const mortar::FaceNodes& face = s.slave_faces[f];
    if (source[f] < 0) {
      if (out.without_target++ == 0) out.first_without_target = f;
      continue;
    }
    Vec3 centroid = Vec3::Zero();
    for (int i = 0; i < face.n_nodes(); ++i) centroid += point(face.nodes[i]);
    centroid /= face.n_nodes();
    const mortar::FaceNodes& src = s.slave_faces[static_cast<std::size_t>(source[f])];
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < src.n_nodes(); ++i) {
      const Index local = s.slave_local(src.nodes[i]);
      if (s.node_class[local] >= 2) continue;
      const double d = (point(src.nodes[i]) - centroid).squaredNorm();
      if (d < best) {
        best = d;
        s.face_target[f] = local;
      }
    }
    s.face_removed[f] = 0u;  // integrated with its own basis; every row goes to the target
    ++out.redirected;
  }
  return out;
}

std::vector<std::vector<mortar::FaceNodes>> ridge_faces(const mesh::SurfaceFeatures& features) {
  const std::vector<mesh::FeatureEdge>& edges = features.edges;
  std::unordered_map<Index, std::vector<std::size_t>> at_node;  // end node -> segments
  for (std::size_t e = 0; e < edges.size(); ++e)
    for (int k = 0; k < 2; ++k) at_node[edges[e].nodes[k]].push_back(e);
  std::vector<std::vector<mortar::FaceNodes>> out(edges.size());
  const auto add = [](std::vector<mortar::FaceNodes>& list, const mesh::FeatureEdge& e) {
    for (int f = 0; f < e.n_body_faces; ++f) {
      const mortar::FaceNodes& face = e.body_faces[f];
      const bool listed = std::any_of(list.begin(), list.end(), [&](const mortar::FaceNodes& g) {
        return g.type == face.type && g.nodes == face.nodes;
      });
      if (!listed) list.push_back(face);
    }
  };
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (edges[e].n_body_faces == 0) continue;  // the averaged master normals
    add(out[e], edges[e]);
    // The line's continuation through an end node that is not a vertex (exactly two segments).
    for (int k = 0; k < 2; ++k) {
      const Index node = edges[e].nodes[k];
      const std::vector<std::size_t>& there = at_node[node];
      if (features.class_of(node) == mesh::NodeClass::vertex || there.size() != 2) continue;
      add(out[e], edges[there[0] == e ? there[1] : there[0]]);
    }
  }
  return out;
}

void configure_formulation(ContactSurfaces& s, const mesh::Mesh& mesh, Formulation formulation,
                           const mesh::FeatureOptions& features) {
  const Index ns = s.n_slave();
  s.formulation = formulation;  // automatic: resolved below
  s.segments.clear();
  s.master_segments.clear();
  s.master_ridge_faces.clear();
  s.face_removed.clear();
  s.face_target.clear();
  if (formulation == Formulation::node_to_segment) {
    s.node_class.assign(ns, static_cast<unsigned char>(MultiplierClass::point));
    s.edges.clear();  // no surface multipliers: no basis transformation
    return;
  }
  s.node_class.assign(ns, static_cast<unsigned char>(MultiplierClass::surface));
  if (formulation == Formulation::mortar) return;
  const mesh::SurfaceFeatures slave = mesh::detect_features(mesh, s.slave_faces, features);
  if (formulation == Formulation::automatic) {
    // Feature edges on symmetry planes (every node with a masked normal) are the model's cut,
    // not edges of the body.
    const auto off_symmetry_plane = [&](const mesh::FeatureEdge& e) {
      for (int k = 0; k < e.n_nodes; ++k) {
        const Index j = s.slave_local(e.nodes[k]);
        if (j >= static_cast<Index>(s.normal_mask.size()) || s.normal_mask[j] == 0) return true;
      }
      return false;
    };
    const bool has_features =
        std::any_of(slave.edges.begin(), slave.edges.end(), off_symmetry_plane);
    s.formulation = has_features ? Formulation::point_line_surface : Formulation::mortar;
    if (!has_features) return;
  }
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
  const mesh::SurfaceFeatures master = mesh::detect_features(mesh, s.master_faces, master_options);
  for (const mesh::FeatureEdge& e : master.edges) {
    LineSegment seg;
    seg.n_nodes = e.n_nodes;
    seg.nodes = e.nodes;
    s.master_segments.push_back(seg);
  }
  s.master_ridge_faces = ridge_faces(master);
  const FaceTargets targets = assign_face_targets(s, mesh.coordinates);
  if (targets.redirected > 0)
    log::debug(
        "point_line_surface: {} slave face(s) without a surface node pass their traction "
        "to the nearest surface node",
        targets.redirected);
  // No surface node reachable at all (a slave surface made only of line and point nodes): the
  // traction of those faces has no multiplier.
  if (targets.without_target > 0) {
    const mortar::FaceNodes& face = s.slave_faces[targets.first_without_target];
    const double* x = &mesh.coordinates[3 * face.nodes[0]];
    log::warning(
        "point_line_surface: {} slave face(s) have only line and point nodes and no surface node "
        "is reachable from them (the first has a node at ({:.6g}, {:.6g}, {:.6g})): their "
        "traction has no surface multiplier and the contact traction is not exact there; refine "
        "the slave surface or use formulation: mortar (docs/contact.md)",
        targets.without_target, x[0], x[1], x[2]);
  }
}

}  // namespace mortise::contact
