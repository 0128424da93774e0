#include "mortise/contact/formulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

#include "mortise/base/log.h"
#include "mortise/mesh/topology.h"
#include "mortise/mortar/face.h"
#include "mortise/mortar/projection.h"
#include "mortise/mortar/search.h"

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

namespace {

/// Reference centroid of a face (parameter space).
void centroid(fem::CellType t, double* xi) {
  const double c = fem::shape(t) == fem::Shape::triangle ? 1.0 / 3.0 : 0.0;
  xi[0] = xi[1] = c;
}

bool inside_reference(fem::CellType t, const double* xi, double tolerance) {
  if (fem::shape(t) == fem::Shape::triangle)
    return xi[0] >= -tolerance && xi[1] >= -tolerance && xi[0] + xi[1] <= 1.0 + tolerance;
  return std::abs(xi[0]) <= 1.0 + tolerance && std::abs(xi[1]) <= 1.0 + tolerance;
}

/// The ray x + t d, t >= t_min, crosses the box (slab test).
bool ray_crosses_box(const Vec3& x, const Vec3& d, double t_min, const mortar::Box3& box) {
  double lo = t_min, hi = std::numeric_limits<double>::infinity();
  for (int c = 0; c < 3; ++c) {
    if (std::abs(d[c]) < 1e-300) {
      if (x[c] < box.lo[c] || x[c] > box.hi[c]) return false;
      continue;
    }
    double a = (box.lo[c] - x[c]) / d[c], b = (box.hi[c] - x[c]) / d[c];
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
    if (lo > hi) return false;
  }
  return true;
}

}  // namespace

std::vector<char> faces_on_master(const ContactSurfaces& s, std::span<const double> coordinates,
                                  std::span<const char> which) {
  // The opposition the edge-to-edge couplings accept as "face to face" (feature_coupling.cpp).
  constexpr double parallel_cosine = 0.9537169507482269;  // cos(17.5 degrees)
  constexpr double facing_cosine = 0.3;                   // the surface pairs' filter
  const std::size_t n_faces = s.slave_faces.size();
  std::vector<char> on(n_faces, 0);
  std::vector<mortar::Box3> boxes(s.master_faces.size());
  for (std::size_t m = 0; m < s.master_faces.size(); ++m) {
    boxes[m] = mortar::face_box(s.master_faces[m], coordinates);
    // A flat face has a box of zero thickness: enlarge by a little of its extent.
    double extent = 0;
    for (int c = 0; c < 3; ++c) extent = std::max(extent, boxes[m].hi[c] - boxes[m].lo[c]);
    for (int c = 0; c < 3; ++c) {
      boxes[m].lo[c] -= 1e-6 * extent;
      boxes[m].hi[c] += 1e-6 * extent;
    }
  }
  const mortar::NearestFaces tree(s.master_faces, coordinates);
  for (std::size_t f = 0; f < n_faces; ++f) {
    if (!which.empty() && !which[f]) continue;
    const mortar::Face<double> face = mortar::gather_face(s.slave_faces[f], coordinates);
    double xi[2];
    centroid(face.type, xi);
    const Vec3 x = mortar::face_point(face, xi);
    const Vec3 n = mortar::face_unit_normal(face, xi);
    double size = 0;
    for (int i = 0; i < face.n_nodes(); ++i) size = std::max(size, (face.x[i] - x).norm());
    const double behind = -0.2 * size;  // 0.1 x the face's diameter
    double nearest = std::numeric_limits<double>::infinity();
    double opposition = 0;  // n_s . n_m at the nearest hit
    // Master faces nearest first (R-tree): a hit at ray parameter t lies at distance |t| from x,
    // so faces whose box is farther than the nearest hit (or than `behind`) cannot give a nearer
    // one; without a hit among the nearest `search_limit` faces the face lies on no master face.
    constexpr int search_limit = 64;
    int visited = 0;
    tree.visit(x.data(), [&](Index m, double box_distance) {
      if (box_distance > std::max(nearest, -behind)) return false;
      if (!std::isfinite(nearest) && ++visited > search_limit) return false;
      if (!ray_crosses_box(x, n, behind, boxes[m])) return true;
      const mortar::Face<double> master = mortar::gather_face(s.master_faces[m], coordinates);
      double eta[2];
      centroid(master.type, eta);
      double t = 0;
      if (mortar::project_along(master, x, n, eta, t) != mortar::ProjectionStatus::converged)
        return true;
      if (t < behind || t >= nearest || !inside_reference(master.type, eta, 1e-8)) return true;
      const double c = n.dot(mortar::face_unit_normal(master, eta));
      if (c > -facing_cosine) return true;  // seen from behind or edge-on: not a partner
      nearest = t;
      opposition = c;
      return true;
    });
    on[f] = std::isfinite(nearest) && opposition <= -parallel_cosine;
  }
  return on;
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
  mesh::SurfaceFeatures slave = mesh::detect_features(mesh, s.slave_faces, features);
  if (formulation == Formulation::automatic) {
    // The rim of a slave face that lies on the master is where the contact zone ends, not an
    // edge that touches the master: its nodes become surface nodes (docs/contact.md). Only the
    // faces with a node on a feature edge are tested.
    std::vector<char> beside_feature(s.slave_faces.size(), 0);
    for (std::size_t f = 0; f < s.slave_faces.size(); ++f)
      for (const Index node : s.slave_faces[f].node_ids())
        if (slave.class_of(node) == mesh::NodeClass::edge ||
            slave.class_of(node) == mesh::NodeClass::vertex)
          beside_feature[f] = 1;
    const std::vector<char> on = faces_on_master(s, mesh.coordinates, beside_feature);
    const auto n_on = std::count(on.begin(), on.end(), 1);
    if (n_on > 0) {
      std::vector<Index> named = features.vertex_nodes;
      named.insert(named.end(), features.edge_nodes.begin(), features.edge_nodes.end());
      std::sort(named.begin(), named.end());
      mesh::FeatureOptions reduced = features;
      std::vector<Index> forced;
      for (std::size_t f = 0; f < s.slave_faces.size(); ++f)
        if (on[f])
          for (const Index node : s.slave_faces[f].node_ids())
            if (!std::binary_search(named.begin(), named.end(), node)) forced.push_back(node);
      std::sort(forced.begin(), forced.end());
      forced.erase(std::unique(forced.begin(), forced.end()), forced.end());
      // Before the user's surface_nodes (applied in order, the later list wins; both say surface).
      reduced.surface_nodes = forced;
      reduced.surface_nodes.insert(reduced.surface_nodes.end(), features.surface_nodes.begin(),
                                   features.surface_nodes.end());
      slave = mesh::detect_features(mesh, s.slave_faces, reduced);
      log::debug(
          "formulation auto: {} slave face(s) beside feature edges lie on the master: their {} "
          "node(s) are surface nodes",
          n_on, forced.size());
    }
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
