#include "mortise/mesh/surface_features.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <unordered_map>

#include <Eigen/Geometry>

#include "mortise/base/error.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/fem/shape_functions.h"

namespace mortise::mesh {

namespace {

/// Hash key of an edge: its sorted end-node pair.
std::uint64_t edge_key(Index a, Index b) {
  if (b < a) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

std::uint64_t edge_key(const SurfaceFace& face, int e) {
  const auto local = fem::edge_nodes(face.type, e);
  return edge_key(face.nodes[local[0]], face.nodes[local[1]]);
}

FaceKey key_of(const SurfaceFace& face) {
  return face_key(std::span<const Index>(face.nodes.data(), fem::n_vertices(face.type)));
}

/// Unit normal a_1 x a_2 / |a_1 x a_2| of a face at reference point xi. (The same as
/// mortar::face_unit_normal, which mesh cannot use: mortar is built on mesh.)
Vec3 unit_normal(const Mesh& mesh, const SurfaceFace& face, const double* xi) {
  std::array<double, 2 * fem::max_face_nodes> dN{};
  fem::shape_gradients<double>(face.type, xi, dN.data());
  Vec3 a1 = Vec3::Zero(), a2 = Vec3::Zero();
  for (int i = 0; i < face.n_nodes(); ++i) {
    const Vec3 x = mesh.node(face.nodes[i]);
    a1 += x * dN[2 * i];
    a2 += x * dN[2 * i + 1];
  }
  const Vec3 n = a1.cross(a2);
  const double length = n.norm();
  if (!(length > 0.0))
    fail("detect_features: degenerate {} face of block {} cell {} face {} (zero normal)",
         fem::name(face.type), face.side.block, face.side.cell, face.side.face);
  return n / length;
}

/// Unit normal of a face at the midpoint of its local edge e (in its reference coordinates).
Vec3 normal_at_edge_midpoint(const Mesh& mesh, const SurfaceFace& face, int e) {
  const auto ref = fem::reference_nodes(face.type);
  const auto local = fem::edge_nodes(face.type, e);
  const double xi[2] = {0.5 * (ref[2 * local[0]] + ref[2 * local[1]]),
                        0.5 * (ref[2 * local[0] + 1] + ref[2 * local[1] + 1])};
  return unit_normal(mesh, face, xi);
}

double angle_degrees_between(const Vec3& a, const Vec3& b) {
  const double c = std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

/// Direction in which an edge leaves its end k (0 or 1): the tangent of the line2/line3 edge.
Vec3 outgoing_direction(const Mesh& mesh, const FeatureEdge& edge, int k) {
  const fem::CellType type = edge.n_nodes == 3 ? fem::CellType::line3 : fem::CellType::line2;
  const double xi = k == 0 ? -1.0 : 1.0;
  std::array<double, 3> dN{};
  fem::shape_gradients<double>(type, &xi, dN.data());
  Vec3 t = Vec3::Zero();
  for (int i = 0; i < edge.n_nodes; ++i) t += mesh.node(edge.nodes[i]) * dN[i];
  return k == 0 ? t : Vec3(-t);
}

}  // namespace

const char* name(NodeClass c) {
  switch (c) {
    case NodeClass::none:
      return "none";
    case NodeClass::surface:
      return "surface";
    case NodeClass::edge:
      return "edge";
    case NodeClass::vertex:
      return "vertex";
  }
  return "?";
}

NodeClass SurfaceFeatures::class_of(Index global) const {
  const auto it = std::lower_bound(nodes.begin(), nodes.end(), global);
  if (it == nodes.end() || *it != global) return NodeClass::none;
  return node_class[static_cast<std::size_t>(it - nodes.begin())];
}

Index SurfaceFeatures::count(NodeClass c) const {
  return static_cast<Index>(std::count(node_class.begin(), node_class.end(), c));
}

SurfaceFeatures detect_features(const Mesh& mesh, std::span<const SurfaceFace> slave_faces,
                                const FeatureOptions& options) {
  const double threshold = options.angle_degrees;
  if (!std::isfinite(threshold) || threshold < 0.0 || threshold >= 180.0)
    fail("detect_features: feature angle {} degrees outside [0, 180)", threshold);
  const Index n_mesh_nodes = mesh.n_nodes();
  for (std::size_t f = 0; f < slave_faces.size(); ++f) {
    const SurfaceFace& face = slave_faces[f];
    const fem::Shape shape = fem::shape(face.type);
    if (shape != fem::Shape::triangle && shape != fem::Shape::quadrilateral)
      fail("detect_features: slave face {} has type '{}', not a surface face type", f,
           fem::name(face.type));
    for (Index n : face.node_ids())
      if (n < 0 || n >= n_mesh_nodes)
        fail("detect_features: slave face {} references node {} out of range [0, {})", f, n,
             n_mesh_nodes);
  }

  // The slave nodes and a dense map global id -> position in `nodes`.
  SurfaceFeatures result;
  for (const SurfaceFace& face : slave_faces)
    result.nodes.insert(result.nodes.end(), face.nodes.begin(),
                        face.nodes.begin() + face.n_nodes());
  std::sort(result.nodes.begin(), result.nodes.end());
  result.nodes.erase(std::unique(result.nodes.begin(), result.nodes.end()), result.nodes.end());
  const std::size_t n_slave_nodes = result.nodes.size();
  std::vector<Index> position(static_cast<std::size_t>(n_mesh_nodes), -1);
  for (std::size_t i = 0; i < n_slave_nodes; ++i) position[result.nodes[i]] = static_cast<Index>(i);
  result.node_class.assign(n_slave_nodes, NodeClass::surface);
  if (slave_faces.empty()) return result;

  // Boundary faces of the whole mesh and their edges, hashed by sorted end-vertex pair.
  SideSet all_boundary;
  all_boundary.name = "boundary";
  all_boundary.sides = boundary_faces(mesh);
  const SurfaceMesh boundary = extract_surface(mesh, all_boundary);
  const std::vector<SurfaceEdge> boundary_edges = surface_edges(boundary.faces);
  std::unordered_map<std::uint64_t, Index> boundary_edge_of;
  boundary_edge_of.reserve(boundary_edges.size());
  for (std::size_t i = 0; i < boundary_edges.size(); ++i) {
    const SurfaceEdge& e = boundary_edges[i];
    boundary_edge_of.emplace(edge_key(e.nodes[0], e.nodes[1]), static_cast<Index>(i));
  }

  // Is local edge e of slave face `face` a feature edge?
  const auto is_feature = [&](const SurfaceFace& face, int e) {
    const auto it = boundary_edge_of.find(edge_key(face, e));
    if (it == boundary_edge_of.end()) return true;
    const SurfaceEdge& be = boundary_edges[it->second];
    if (be.n_faces > 2) return true;  // non-manifold edge
    const FaceKey own = key_of(face);
    int other = -1, n_other = 0;
    for (int k = 0; k < be.n_faces; ++k)
      if (key_of(boundary.faces[be.faces[k]]) != own) {
        other = k;
        ++n_other;
      }
    if (n_other != 1) return true;
    const Vec3 n_own = normal_at_edge_midpoint(mesh, face, e);
    const Vec3 n_other_face =
        normal_at_edge_midpoint(mesh, boundary.faces[be.faces[other]], be.local_edges[other]);
    return angle_degrees_between(n_own, n_other_face) > threshold;
  };

  // Detection on the unique slave edges.
  const std::vector<SurfaceEdge> slave_edges = surface_edges(slave_faces);
  std::vector<bool> detected(slave_edges.size(), false);
  std::vector<int> n_ending(n_slave_nodes, 0);
  std::vector<std::array<Vec3, 2>> directions(n_slave_nodes);
  const auto to_feature_edge = [&](const SurfaceEdge& se) {
    FeatureEdge fe;
    fe.n_nodes = se.n_nodes;
    fe.nodes = se.nodes;
    fe.face = se.faces[0];
    fe.local_edge = se.local_edges[0];
    const auto it = boundary_edge_of.find(edge_key(se.nodes[0], se.nodes[1]));
    if (it != boundary_edge_of.end() && boundary_edges[it->second].n_faces == 2) {
      const SurfaceEdge& be = boundary_edges[it->second];
      for (int k = 0; k < 2; ++k) fe.body_faces[k] = boundary.faces[be.faces[k]];
      fe.n_body_faces = 2;
    }
    return fe;
  };
  for (std::size_t i = 0; i < slave_edges.size(); ++i) {
    const SurfaceEdge& se = slave_edges[i];
    if (!is_feature(slave_faces[se.faces[0]], se.local_edges[0])) continue;
    detected[i] = true;
    const FeatureEdge fe = to_feature_edge(se);
    for (int k = 0; k < 2; ++k) {
      const Index p = position[fe.nodes[k]];
      if (n_ending[p] < 2) directions[p][n_ending[p]] = outgoing_direction(mesh, fe, k);
      ++n_ending[p];
    }
    if (fe.n_nodes == 3) result.node_class[position[fe.nodes[2]]] = NodeClass::edge;
  }
  for (std::size_t p = 0; p < n_slave_nodes; ++p) {
    const int n = n_ending[p];
    if (n == 0) continue;
    bool vertex = n == 1 || n >= 3;
    if (n == 2) vertex = angle_degrees_between(-directions[p][0], directions[p][1]) > threshold;
    result.node_class[p] = vertex ? NodeClass::vertex : NodeClass::edge;
  }

  // Overrides.
  std::vector<bool> named(n_slave_nodes, false);  // in vertex_nodes or edge_nodes
  const auto apply_override = [&](const std::vector<Index>& ids, NodeClass c, const char* list) {
    for (Index id : ids) {
      if (id < 0 || id >= n_mesh_nodes)
        fail("detect_features: {} override node {} is not a node of the mesh ({} nodes)", list, id,
             n_mesh_nodes);
      const Index p = position[id];
      if (p < 0) {
        const Vec3 x = mesh.node(id);
        fail(
            "detect_features: {} override node {} at ({}, {}, {}) is not a node of the slave "
            "surface",
            list, id, x[0], x[1], x[2]);
      }
      result.node_class[p] = c;
      if (c != NodeClass::surface) named[p] = true;
    }
  };
  apply_override(options.vertex_nodes, NodeClass::vertex, "vertex_nodes");
  apply_override(options.edge_nodes, NodeClass::edge, "edge_nodes");
  apply_override(options.surface_nodes, NodeClass::surface, "surface_nodes");

  // Feature edges after overrides.
  for (std::size_t i = 0; i < slave_edges.size(); ++i) {
    const SurfaceEdge& se = slave_edges[i];
    bool all_feature_nodes = true, any_named = false;
    for (int k = 0; k < se.n_nodes; ++k) {
      const Index p = position[se.nodes[k]];
      all_feature_nodes = all_feature_nodes && result.node_class[p] != NodeClass::surface;
      any_named = any_named || named[p];
    }
    if (all_feature_nodes && (detected[i] || any_named))
      result.edges.push_back(to_feature_edge(se));
  }
  return result;
}

}  // namespace mortise::mesh
