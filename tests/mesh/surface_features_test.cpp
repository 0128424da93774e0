#include "mortise/mesh/surface_features.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <string>
#include <utility>

#include "mortise/base/error.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mesh/box_generator.h"
#include "mortise/mesh/topology.h"
#include "mortise/mesh/transform.h"

namespace mortise::mesh {
namespace {

using fem::CellType;

constexpr CellType all_types[] = {CellType::tet4, CellType::tet10, CellType::hex8, CellType::hex20,
                                  CellType::hex27};

bool quadratic(CellType t) {
  return t == CellType::tet10 || t == CellType::hex20 || t == CellType::hex27;
}

Mesh box(CellType type, std::array<Index, 3> n, const Vec3& max,
         std::vector<Transform> transforms = {}) {
  BoxSpec spec;
  spec.type = type;
  spec.divisions = n;
  spec.max = max;
  spec.transforms = std::move(transforms);
  return generate_box(spec);
}

std::vector<SurfaceFace> faces_of(const Mesh& mesh, const std::vector<std::string>& names) {
  std::vector<const SideSet*> sets;
  for (const std::string& n : names) {
    sets.push_back(mesh.find_side_set(n));
    EXPECT_NE(sets.back(), nullptr) << n;
  }
  return extract_surface(mesh, sets).faces;
}

std::vector<SurfaceFace> all_faces(const Mesh& mesh) {
  return faces_of(mesh, {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"});
}

/// The node at x (exact lattice coordinates up to round-off); -1 (and a failure) if none.
Index node_at(const Mesh& mesh, const Vec3& x) {
  for (Index i = 0; i < mesh.n_nodes(); ++i)
    if ((mesh.node(i) - x).norm() < 1e-9) return i;
  ADD_FAILURE() << "no node at " << x.transpose();
  return -1;
}

/// Every segment: a real edge of its face with the stored nodes, listed once, with no surface
/// node.
void check_edges(const SurfaceFeatures& features, std::span<const SurfaceFace> faces) {
  std::set<std::pair<Index, Index>> seen;
  for (const FeatureEdge& e : features.edges) {
    ASSERT_GE(e.face, 0);
    ASSERT_LT(e.face, static_cast<Index>(faces.size()));
    const SurfaceFace& face = faces[e.face];
    const auto local = fem::edge_nodes(face.type, e.local_edge);
    ASSERT_EQ(static_cast<int>(local.size()), e.n_nodes);
    for (int k = 0; k < e.n_nodes; ++k) {
      EXPECT_EQ(face.nodes[local[k]], e.nodes[k]);
      EXPECT_NE(features.class_of(e.nodes[k]), NodeClass::surface) << e.nodes[k];
    }
    EXPECT_TRUE(seen.insert(std::minmax(e.nodes[0], e.nodes[1])).second)
        << "segment " << e.nodes[0] << "-" << e.nodes[1] << " listed twice";
  }
  EXPECT_EQ(features.nodes.size(), features.node_class.size());
}

bool has_segment(const SurfaceFeatures& features, Index a, Index b) {
  for (const FeatureEdge& e : features.edges)
    if (std::minmax(e.nodes[0], e.nodes[1]) == std::minmax(a, b)) return true;
  return false;
}

struct Counts {
  Index vertex, edge, surface, segments;
};

void expect_counts(const SurfaceFeatures& f, const Counts& c) {
  EXPECT_EQ(f.count(NodeClass::vertex), c.vertex);
  EXPECT_EQ(f.count(NodeClass::edge), c.edge);
  EXPECT_EQ(f.count(NodeClass::surface), c.surface);
  EXPECT_EQ(f.count(NodeClass::none), 0);
  EXPECT_EQ(static_cast<Index>(f.edges.size()), c.segments);
}

TEST(SurfaceFeatures, TopFaceOfBlock) {
  // Slave = top of a 4 x 4 x 2 block: its rim meets the side faces at 90 degrees.
  constexpr Index n = 4;
  for (CellType type : all_types) {
    SCOPED_TRACE(fem::name(type));
    const Mesh mesh = box(type, {n, n, 2}, Vec3(4.0, 4.0, 2.0));
    const auto faces = faces_of(mesh, {"zmax"});
    const SurfaceFeatures f = detect_features(mesh, faces, {});
    check_edges(f, faces);
    // quad8 faces have no centre node; quad9 and the tri6 pairs (diagonal mid node) have one.
    const Index interior = type == CellType::hex20 ? (n - 1) * (n - 1) + 2 * n * (n - 1)
                           : quadratic(type)       ? (2 * n - 1) * (2 * n - 1)
                                                   : (n - 1) * (n - 1);
    const Index rim_edge_nodes = quadratic(type) ? 8 * n - 4 : 4 * n - 4;
    expect_counts(f, {4, rim_edge_nodes, interior, 4 * n});
    for (const FeatureEdge& e : f.edges) EXPECT_EQ(e.n_nodes, quadratic(type) ? 3 : 2);
    // Node by node from the geometry: corner -> vertex, rim -> edge, inside -> surface.
    for (std::size_t i = 0; i < f.nodes.size(); ++i) {
      const Vec3 x = mesh.node(f.nodes[i]);
      EXPECT_NEAR(x[2], 2.0, 1e-12);
      const int on_rim = (x[0] < 1e-9 || x[0] > 4.0 - 1e-9) + (x[1] < 1e-9 || x[1] > 4.0 - 1e-9);
      const NodeClass expected = on_rim == 2   ? NodeClass::vertex
                                 : on_rim == 1 ? NodeClass::edge
                                               : NodeClass::surface;
      EXPECT_EQ(f.node_class[i], expected) << "node " << f.nodes[i] << " at " << x.transpose();
    }
    // class_of: a bottom node is not a slave node.
    EXPECT_EQ(f.class_of(node_at(mesh, Vec3(0.0, 0.0, 0.0))), NodeClass::none);
    EXPECT_EQ(f.class_of(node_at(mesh, Vec3(4.0, 4.0, 2.0))), NodeClass::vertex);
  }
}

// Each feature edge lists the body's two boundary faces at it: the top face that has it and the
// side face across the rim (outward normals +z and the side's), for every element type.
TEST(SurfaceFeatures, FeatureEdgesListTheBodysTwoFacesAtThem) {
  for (CellType type : all_types) {
    SCOPED_TRACE(fem::name(type));
    const Mesh mesh = box(type, {3, 3, 2}, Vec3(3.0, 3.0, 2.0));
    const auto faces = faces_of(mesh, {"zmax"});
    const SurfaceFeatures f = detect_features(mesh, faces, {});
    ASSERT_FALSE(f.edges.empty());
    for (const FeatureEdge& e : f.edges) {
      ASSERT_EQ(e.n_body_faces, 2);
      const Vec3 a = mesh.node(e.nodes[0]), b = mesh.node(e.nodes[1]);
      int top = 0, side = 0;
      for (const SurfaceFace& body : e.body_faces) {
        int has = 0;  // both end nodes of the edge are nodes of the face
        for (Index n : body.node_ids()) has += n == e.nodes[0] || n == e.nodes[1];
        EXPECT_EQ(has, 2);
        bool all_top = true;
        for (Index n : body.node_ids()) all_top = all_top && mesh.node(n)[2] > 2.0 - 1e-9;
        top += all_top;
        side += !all_top;
      }
      EXPECT_EQ(top, 1) << a.transpose() << " - " << b.transpose();
      EXPECT_EQ(side, 1) << a.transpose() << " - " << b.transpose();
    }
  }
}

/// Classes of the boundary nodes of the cube [0, s]^3 from the geometry: number of coordinates at
/// a bound 3 -> vertex, 2 -> edge, 1 -> surface.
void expect_cube_classes(const Mesh& mesh, const SurfaceFeatures& f, double s,
                         const AffineMap& to_box = {}) {
  for (std::size_t i = 0; i < f.nodes.size(); ++i) {
    const Vec3 x = to_box(mesh.node(f.nodes[i]));
    int at_bound = 0;
    for (int c = 0; c < 3; ++c) at_bound += x[c] < 1e-9 || x[c] > s - 1e-9;
    const NodeClass expected = at_bound == 3   ? NodeClass::vertex
                               : at_bound == 2 ? NodeClass::edge
                                               : NodeClass::surface;
    EXPECT_EQ(f.node_class[i], expected) << "node " << f.nodes[i] << " at " << x.transpose();
  }
}

TEST(SurfaceFeatures, WholeCubeBoundary) {
  constexpr Index n = 2;
  for (CellType type : all_types) {
    SCOPED_TRACE(fem::name(type));
    const Mesh mesh = box(type, {n, n, n}, Vec3(2.0, 2.0, 2.0));
    const auto faces = all_faces(mesh);
    const SurfaceFeatures f = detect_features(mesh, faces, {});
    check_edges(f, faces);
    const Index edge = quadratic(type) ? 12 * (2 * n - 1) : 12 * (n - 1);
    const Index surface = type == CellType::hex20 ? 6 * ((n - 1) * (n - 1) + 2 * n * (n - 1))
                          : quadratic(type)       ? 6 * (2 * n - 1) * (2 * n - 1)
                                                  : 6 * (n - 1) * (n - 1);
    expect_counts(f, {8, edge, surface, 12 * n});
    expect_cube_classes(mesh, f, 2.0);
  }
}

TEST(SurfaceFeatures, RotatedCubeGivesTheSameFeatures) {
  const std::vector<Transform> motion = {Rotation{Vec3(1.0, 2.0, 3.0), Vec3(0.3, -0.2, 0.5), 37.0},
                                         Translation{Vec3(5.0, -1.0, 2.0)}};
  for (CellType type : {CellType::tet4, CellType::hex20, CellType::hex27}) {
    SCOPED_TRACE(fem::name(type));
    const Mesh straight = box(type, {3, 3, 3}, Vec3(3.0, 3.0, 3.0));
    const Mesh moved = box(type, {3, 3, 3}, Vec3(3.0, 3.0, 3.0), motion);
    const auto faces_straight = all_faces(straight);
    const auto faces_moved = all_faces(moved);
    const SurfaceFeatures a = detect_features(straight, faces_straight, {});
    const SurfaceFeatures b = detect_features(moved, faces_moved, {});
    check_edges(b, faces_moved);
    EXPECT_EQ(a.nodes, b.nodes);
    EXPECT_EQ(a.node_class, b.node_class);
    ASSERT_EQ(a.edges.size(), b.edges.size());
    for (std::size_t i = 0; i < a.edges.size(); ++i) EXPECT_EQ(a.edges[i].nodes, b.edges[i].nodes);
    EXPECT_EQ(b.count(NodeClass::vertex), 8);
    EXPECT_EQ(static_cast<Index>(b.edges.size()), 36);
    // Node by node against the geometry of the box before the motion.
    const AffineMap forward = compose(motion);
    expect_cube_classes(
        moved, b, 3.0,
        AffineMap{forward.linear.transpose(), -(forward.linear.transpose() * forward.offset)});
  }
}

/// A block [0,1] x [0,1] x [0,1] wrapped onto a quarter of a thick cylinder shell: x -> angle
/// (0 to 90 degrees), z -> radius (1 to 1.2), y -> axial. The top (zmax) is the outer cylinder.
Mesh cylinder_segment(CellType type, Index n_around) {
  Mesh mesh = box(type, {n_around, 2, 1}, Vec3(1.0, 1.0, 1.0));
  for (Index i = 0; i < mesh.n_nodes(); ++i) {
    const Vec3 p = mesh.node(i);
    const double theta = p[0] * std::numbers::pi / 2.0, r = 1.0 + 0.2 * p[2];
    mesh.node(i) = Vec3(r * std::cos(theta), r * std::sin(theta), p[1]);
  }
  return mesh;
}

TEST(SurfaceFeatures, FacetedCylinderHasFeaturesOnlyBelowItsFacetAngle) {
  // 6 hex8 faces around 90 degrees: neighbouring flat faces meet at 15 degrees.
  const Mesh mesh = cylinder_segment(CellType::hex8, 6);
  const auto faces = faces_of(mesh, {"zmax"});
  for (double angle : {45.0, 20.0}) {
    SCOPED_TRACE(angle);
    FeatureOptions options;
    options.angle_degrees = angle;
    const SurfaceFeatures f = detect_features(mesh, faces, options);
    check_edges(f, faces);
    // Only the rim (7 x 3 nodes); the arcs kink by 15 degrees at their nodes: edge, not vertex.
    expect_counts(f, {4, 12, 5, 16});
  }
  FeatureOptions options;
  options.angle_degrees = 10.0;
  const SurfaceFeatures f = detect_features(mesh, faces, options);
  check_edges(f, faces);
  // + the 5 inner axial lines of 2 segments; their ends on the arcs become vertices (3 edges),
  // their middles are edge nodes (straight lines).
  expect_counts(f, {14, 7, 0, 26});
}

TEST(SurfaceFeatures, CurvedQuadraticCylinderHasNoInnerFeatures) {
  // The same cylinder with hex20 / hex27: the curved faces meet smoothly (their normals at the
  // shared edge midpoints differ by well under a degree), so even 10 degrees finds only the rim.
  for (CellType type : {CellType::hex20, CellType::hex27}) {
    SCOPED_TRACE(fem::name(type));
    const Mesh mesh = cylinder_segment(type, 6);
    const auto faces = faces_of(mesh, {"zmax"});
    FeatureOptions options;
    options.angle_degrees = 10.0;
    const SurfaceFeatures f = detect_features(mesh, faces, options);
    check_edges(f, faces);
    const Index total = type == CellType::hex20 ? 13 * 5 - 6 * 2 : 13 * 5;
    expect_counts(f, {4, 28, total - 32, 16});
  }
}

/// A plate [0,2] x [0,1.5] x [0,0.2] (4 x 3 x 1 cells) whose half x > 1 is turned by 30 degrees
/// about the line x = 1, z = 0.2 of its top surface: the top has a 30-degree crease at x = 1.
Mesh bent_plate(CellType type, Index ny = 3) {
  Mesh mesh = box(type, {4, ny, 1}, Vec3(2.0, 0.5 * static_cast<double>(ny), 0.2));
  const AffineMap bend = to_affine(Rotation{Vec3::UnitY(), Vec3(1.0, 0.0, 0.2), 30.0});
  for (Index i = 0; i < mesh.n_nodes(); ++i)
    if (mesh.node(i)[0] > 1.0 + 1e-9) mesh.node(i) = bend(mesh.node(i));
  return mesh;
}

TEST(SurfaceFeatures, BentPlateCreaseIsAFeatureBelowThirtyDegrees) {
  for (CellType type : {CellType::hex8, CellType::hex27}) {
    SCOPED_TRACE(fem::name(type));
    const bool quad = type == CellType::hex27;
    const Mesh mesh = bent_plate(type);
    const auto faces = faces_of(mesh, {"zmax"});
    const Index total = quad ? 9 * 7 : 5 * 4;
    const Index rim = quad ? 28 : 14;
    const Index crease_inner = quad ? 5 : 2;  // crease nodes off the rim
    const Index crease_end_0 = node_at(mesh, Vec3(1.0, 0.0, 0.2));
    const Index crease_middle = node_at(mesh, Vec3(1.0, 0.5, 0.2));

    FeatureOptions options;  // 45 degrees
    SurfaceFeatures f = detect_features(mesh, faces, options);
    check_edges(f, faces);
    expect_counts(f, {4, rim - 4, total - rim, 14});
    // The rim kinks by 30 degrees at the crease: < 45, so an edge node.
    EXPECT_EQ(f.class_of(crease_end_0), NodeClass::edge);
    EXPECT_EQ(f.class_of(crease_middle), NodeClass::surface);

    options.angle_degrees = 20.0;
    f = detect_features(mesh, faces, options);
    check_edges(f, faces);
    expect_counts(f, {6, rim - 6 + crease_inner, total - rim - crease_inner, 17});
    EXPECT_EQ(f.class_of(crease_end_0), NodeClass::vertex);
    EXPECT_EQ(f.class_of(crease_middle), NodeClass::edge);
    EXPECT_TRUE(has_segment(f, crease_end_0, node_at(mesh, Vec3(1.0, 0.5, 0.2))));

    options.angle_degrees = 29.0;  // just below the crease angle: still found
    EXPECT_EQ(detect_features(mesh, faces, options).edges.size(), 17u);
    options.angle_degrees = 31.0;
    EXPECT_EQ(detect_features(mesh, faces, options).edges.size(), 14u);
  }
}

TEST(SurfaceFeatures, FeatureLineEndingInsideTheSlaveSurfaceEndsInAVertex) {
  // Slave = the top faces with y < 1 of a bent plate 2 long in y: the crease (and the rims
  // x = 0, x = 2) run from y = 0 to the slave set's edge y = 1 and end there.
  const Mesh mesh = bent_plate(CellType::hex8, 4);
  std::vector<SurfaceFace> faces;
  for (const SurfaceFace& face : faces_of(mesh, {"zmax"})) {
    double y = 0.0;
    for (Index v : face.node_ids()) y += mesh.node(v)[1] / 4.0;
    if (y < 1.0) faces.push_back(face);
  }
  ASSERT_EQ(faces.size(), 8u);
  const Index end_of_crease = node_at(mesh, Vec3(1.0, 1.0, 0.2));
  const Index end_of_rim = node_at(mesh, Vec3(0.0, 1.0, 0.2));
  FeatureOptions options;
  SurfaceFeatures f = detect_features(mesh, faces, options);
  check_edges(f, faces);
  // Rim segments of the body on the slave set: y = 0 (4), x = 0 (2), x = 2 (2); the slave set's
  // own edge y = 1 lies in the flat top: not a feature.
  expect_counts(f, {4, 5, 6, 8});
  EXPECT_EQ(f.class_of(end_of_rim), NodeClass::vertex);
  EXPECT_EQ(f.class_of(end_of_crease), NodeClass::surface);
  options.angle_degrees = 20.0;
  f = detect_features(mesh, faces, options);
  check_edges(f, faces);
  expect_counts(f, {6, 5, 4, 10});
  EXPECT_EQ(f.class_of(end_of_crease), NodeClass::vertex);
  EXPECT_EQ(f.class_of(node_at(mesh, Vec3(1.0, 0.5, 0.2))), NodeClass::edge);
}

TEST(SurfaceFeatures, SlaveRimIsJudgedAgainstTheBodysNeighbourFace) {
  // Slave = the flat half x < 1 of the bent plate's top: its rim x = 1 meets the (non-slave)
  // turned half at 30 degrees, so it is a feature at 20 degrees but not at 45.
  const Mesh mesh = bent_plate(CellType::hex8);
  std::vector<SurfaceFace> faces;
  for (const SurfaceFace& face : faces_of(mesh, {"zmax"})) {
    double x = 0.0;
    for (Index v : face.node_ids()) x += mesh.node(v)[0] / 4.0;
    if (x < 1.0) faces.push_back(face);
  }
  ASSERT_EQ(faces.size(), 6u);
  FeatureOptions options;
  SurfaceFeatures f = detect_features(mesh, faces, options);
  check_edges(f, faces);
  expect_counts(f, {4, 4, 4, 7});
  EXPECT_EQ(f.class_of(node_at(mesh, Vec3(1.0, 0.0, 0.2))), NodeClass::vertex);  // line end
  EXPECT_EQ(f.class_of(node_at(mesh, Vec3(1.0, 0.5, 0.2))), NodeClass::surface);
  options.angle_degrees = 20.0;
  f = detect_features(mesh, faces, options);
  check_edges(f, faces);
  expect_counts(f, {4, 6, 2, 10});
  EXPECT_EQ(f.class_of(node_at(mesh, Vec3(1.0, 0.5, 0.2))), NodeClass::edge);
}

TEST(SurfaceFeatures, OverridesPromoteAndDemoteNodes) {
  const Mesh mesh = box(CellType::hex8, {4, 4, 2}, Vec3(4.0, 4.0, 2.0));
  const auto faces = faces_of(mesh, {"zmax"});
  const auto at = [&](double x, double y) { return node_at(mesh, Vec3(x, y, 2.0)); };

  // An isolated promoted vertex: no segment (its neighbours stay surface nodes).
  FeatureOptions options;
  options.vertex_nodes = {at(2, 2)};
  SurfaceFeatures f = detect_features(mesh, faces, options);
  check_edges(f, faces);
  expect_counts(f, {5, 12, 8, 16});
  EXPECT_EQ(f.class_of(at(2, 2)), NodeClass::vertex);

  // A promoted line x = 2 across the face (its rim ends are edge nodes already) and a demoted
  // rim node (1, 0): +4 segments on the line, -2 at the demoted node.
  options.edge_nodes = {at(2, 1), at(2, 3)};
  options.surface_nodes = {at(1, 0)};
  f = detect_features(mesh, faces, options);
  check_edges(f, faces);
  expect_counts(f, {5, 13, 7, 18});
  for (double y : {0.0, 1.0, 2.0, 3.0}) EXPECT_TRUE(has_segment(f, at(2, y), at(2, y + 1))) << y;
  EXPECT_FALSE(has_segment(f, at(0, 0), at(1, 0)));
  EXPECT_FALSE(has_segment(f, at(1, 0), at(2, 0)));
  EXPECT_FALSE(has_segment(f, at(1, 1), at(2, 1)));  // (1, 1) is a surface node
  EXPECT_EQ(f.class_of(at(1, 0)), NodeClass::surface);
  EXPECT_EQ(f.class_of(at(2, 1)), NodeClass::edge);

  // Demoting a corner to edge keeps its segments; a node in two lists takes the later one.
  FeatureOptions demote;
  demote.edge_nodes = {at(0, 0)};
  demote.vertex_nodes = {at(4, 4)};
  demote.surface_nodes = {at(4, 4)};
  f = detect_features(mesh, faces, demote);
  check_edges(f, faces);
  expect_counts(f, {2, 13, 10, 14});
  EXPECT_EQ(f.class_of(at(0, 0)), NodeClass::edge);
  EXPECT_TRUE(has_segment(f, at(0, 0), at(1, 0)));
}

TEST(SurfaceFeatures, OverrideOffTheSlaveSurfaceThrowsNamingTheNode) {
  const Mesh mesh = box(CellType::hex8, {4, 4, 2}, Vec3(4.0, 4.0, 2.0));
  const auto faces = faces_of(mesh, {"zmax"});
  const Index bottom = node_at(mesh, Vec3(1.0, 3.0, 0.0));
  for (int list = 0; list < 3; ++list) {
    FeatureOptions options;
    (list == 0   ? options.vertex_nodes
     : list == 1 ? options.edge_nodes
                 : options.surface_nodes) = {bottom};
    try {
      detect_features(mesh, faces, options);
      ADD_FAILURE() << "no error for list " << list;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(fmt::format("node {} at (1, 3, 0)", bottom)));
      EXPECT_THAT(e.what(), ::testing::HasSubstr("not a node of the slave surface"));
    }
  }
  FeatureOptions out_of_range;
  out_of_range.edge_nodes = {mesh.n_nodes()};
  EXPECT_THROW(detect_features(mesh, faces, out_of_range), Error);
  out_of_range.edge_nodes = {-1};
  EXPECT_THROW(detect_features(mesh, faces, out_of_range), Error);
}

TEST(SurfaceFeatures, InvalidAngleThrows) {
  const Mesh mesh = box(CellType::hex8, {1, 1, 1}, Vec3(1.0, 1.0, 1.0));
  const auto faces = faces_of(mesh, {"zmax"});
  for (double angle : {-1.0, 180.0, std::nan("")}) {
    FeatureOptions options;
    options.angle_degrees = angle;
    EXPECT_THROW(detect_features(mesh, faces, options), Error) << angle;
  }
}

TEST(SurfaceFeatures, LargerCubeCounts) {
  // 12 x 12 x 12 hex8 cube, whole boundary (864 faces): exact counts.
  constexpr Index n = 12;
  const Mesh mesh = box(CellType::hex8, {n, n, n}, Vec3(1.0, 1.0, 1.0));
  const auto faces = all_faces(mesh);
  const SurfaceFeatures f = detect_features(mesh, faces, {});
  expect_counts(f, {8, 12 * (n - 1), 6 * (n - 1) * (n - 1), 12 * n});
}

TEST(SurfaceFeatures, EmptySlaveSurface) {
  const Mesh mesh = box(CellType::hex8, {1, 1, 1}, Vec3(1.0, 1.0, 1.0));
  const SurfaceFeatures f = detect_features(mesh, {}, {});
  EXPECT_TRUE(f.nodes.empty());
  EXPECT_TRUE(f.edges.empty());
}

}  // namespace
}  // namespace mortise::mesh
