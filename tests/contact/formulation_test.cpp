#include "mortise/contact/formulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "mortise/mesh/box_generator.h"
#include "mortise/mesh/merge.h"
#include "mortise/mesh/surface_features.h"
#include "mortise/mesh/topology.h"

namespace mortise::contact {
namespace {

using fem::CellType;

// The ridge faces of the rim segments of a block's top face (its feature edges): the top face
// and the side face at the segment, and the same two of the segment that continues the rim
// line through each end node that is not a corner. So a rim segment next to a corner has 4
// faces, one between two rim segments 6, each face once, every face at an end node of the
// segment; a master side made of the top face alone gets the side faces' normals at its rim.
TEST(RidgeFaces, SegmentFacesAndTheirContinuations) {
  for (CellType type : {CellType::hex8, CellType::hex20, CellType::tet4}) {
    SCOPED_TRACE(fem::name(type));
    mesh::BoxSpec spec;
    spec.type = type;
    spec.divisions = {3, 3, 1};
    spec.max = Vec3(3.0, 3.0, 1.0);
    const mesh::Mesh m = mesh::generate_box(spec);
    const mesh::SideSet* top = m.find_side_set("zmax");
    ASSERT_NE(top, nullptr);
    const std::vector<mesh::SurfaceFace> faces = mesh::extract_surface(m, *top).faces;
    const mesh::SurfaceFeatures features = mesh::detect_features(m, faces, {});
    const std::vector<std::vector<mortar::FaceNodes>> ridge = ridge_faces(features);
    ASSERT_EQ(ridge.size(), features.edges.size());
    ASSERT_FALSE(ridge.empty());
    for (std::size_t e = 0; e < ridge.size(); ++e) {
      const mesh::FeatureEdge& edge = features.edges[e];
      int inner_ends = 0;
      for (int k = 0; k < 2; ++k)
        inner_ends += features.class_of(edge.nodes[k]) != mesh::NodeClass::vertex;
      // tet4: each rim segment has one top and one side triangle, as hex8 has quads.
      EXPECT_EQ(ridge[e].size(), static_cast<std::size_t>(2 + 2 * inner_ends)) << "segment " << e;
      std::set<std::vector<Index>> seen;
      int top_faces = 0;
      for (const mortar::FaceNodes& f : ridge[e]) {
        std::vector<Index> ids(f.node_ids().begin(), f.node_ids().end());
        std::sort(ids.begin(), ids.end());
        EXPECT_TRUE(seen.insert(ids).second) << "a face listed twice";
        bool at_end = false, all_top = true;
        for (Index n : f.node_ids()) {
          at_end = at_end || n == edge.nodes[0] || n == edge.nodes[1];
          all_top = all_top && m.node(n)[2] > 1.0 - 1e-9;
        }
        EXPECT_TRUE(at_end);
        top_faces += all_top;
      }
      EXPECT_EQ(top_faces, 1 + inner_ends) << "segment " << e;
    }
  }
}

/// Two box bodies in one mesh ("slave." and "master." parts) and the contact surfaces of the
/// named side sets of each.
struct TwoBodies {
  mesh::Mesh mesh;
  ContactSurfaces surfaces;
};

TwoBodies two_bodies(const mesh::BoxSpec& slave, const std::vector<std::string>& slave_sets,
                     const mesh::BoxSpec& master, const std::vector<std::string>& master_sets) {
  TwoBodies b;
  mesh::append_mesh(b.mesh, mesh::generate_box(slave), "slave.");
  mesh::append_mesh(b.mesh, mesh::generate_box(master), "master.");
  const auto faces = [&](const std::string& part, const std::vector<std::string>& sets) {
    std::vector<mortar::FaceNodes> out;
    for (const std::string& name : sets) {
      const mesh::SideSet* set = b.mesh.find_side_set(part + name);
      EXPECT_NE(set, nullptr) << part + name;
      const std::vector<mesh::SurfaceFace> f = mesh::extract_surface(b.mesh, *set).faces;
      out.insert(out.end(), f.begin(), f.end());
    }
    return out;
  };
  b.surfaces = make_contact_surfaces(faces("slave.", slave_sets), faces("master.", master_sets),
                                     mortar::MultiplierKind::dual, b.mesh.coordinates);
  return b;
}

/// The issue-25 punch: 1 x 1 x 0.5 (3 x 3 x 2 cells) on a 2 x 2 x 1 block (6 x 6 x 2), `lift`
/// above it, tilted by `tilt` degrees about its bottom edge y = 0.5 (the side y > 0.5 lifts).
TwoBodies punch_on_block(CellType type, double lift = 0.0, double tilt = 0.0,
                         const std::vector<std::string>& slave_sets = {"zmin"}) {
  mesh::BoxSpec punch, block;
  punch.type = block.type = type;
  punch.min = Vec3(0.5, 0.5, 1.0 + lift);
  punch.max = Vec3(1.5, 1.5, 1.5 + lift);
  punch.divisions = {3, 3, 2};
  if (tilt != 0.0)
    punch.transforms.push_back(mesh::Rotation{Vec3::UnitX(), Vec3(0, 0.5, 1.0 + lift), tilt});
  block.max = Vec3(2, 2, 1);
  block.divisions = {6, 6, 2};
  return two_bodies(punch, slave_sets, block, {"zmax"});
}

Index count(const ContactSurfaces& s, MultiplierClass c) {
  return static_cast<Index>(
      std::count(s.node_class.begin(), s.node_class.end(), static_cast<unsigned char>(c)));
}

// A face lying on the master (the punch's bottom) is in face contact: its rim is where the
// contact zone ends, not an edge that touches. `auto` makes its nodes surface nodes and, with no
// feature edge left, resolves to mortar (a block's rim as point and line nodes let the punch's
// centre penetrate by 1.31e-3, issue 25). An explicit point_line_surface keeps the rim's line
// and point nodes. Also for bodies that start apart (no distance limit) and slightly tilted
// ones (10 degrees, within the 17.5 of "lying on").
TEST(Formulation, AutoIsMortarForAFaceLyingOnTheMaster) {
  for (CellType type : {CellType::hex8, CellType::hex20, CellType::tet4}) {
    for (const auto& [lift, tilt] : {std::pair{0.0, 0.0}, {0.3, 0.0}, {0.0, 10.0}}) {
      SCOPED_TRACE(std::string(fem::name(type)) + " lift " + std::to_string(lift) + " tilt " +
                   std::to_string(tilt));
      TwoBodies b = punch_on_block(type, lift, tilt);
      const std::vector<char> on = faces_on_master(b.surfaces, b.mesh.coordinates);
      EXPECT_EQ(std::count(on.begin(), on.end(), 1), static_cast<long>(on.size()));
      configure_formulation(b.surfaces, b.mesh, Formulation::automatic, {});
      EXPECT_EQ(b.surfaces.formulation, Formulation::mortar);
      EXPECT_EQ(count(b.surfaces, MultiplierClass::surface), b.surfaces.n_slave());
      EXPECT_TRUE(b.surfaces.segments.empty());
      configure_formulation(b.surfaces, b.mesh, Formulation::point_line_surface, {});
      EXPECT_EQ(b.surfaces.formulation, Formulation::point_line_surface);
      EXPECT_EQ(count(b.surfaces, MultiplierClass::point), 4);
      EXPECT_GT(count(b.surfaces, MultiplierClass::line), 0);
    }
  }
}

// Tilted by 30 degrees the punch touches with its bottom edge first: an edge in contact, so
// auto keeps point_line_surface with the same classes as the explicit choice.
TEST(Formulation, AutoKeepsPointLineSurfaceForATiltedFace) {
  TwoBodies b = punch_on_block(CellType::hex8, 0.0, 30.0);
  const std::vector<char> on = faces_on_master(b.surfaces, b.mesh.coordinates);
  EXPECT_EQ(std::count(on.begin(), on.end(), 1), 0);
  configure_formulation(b.surfaces, b.mesh, Formulation::automatic, {});
  EXPECT_EQ(b.surfaces.formulation, Formulation::point_line_surface);
  const std::vector<unsigned char> automatic = b.surfaces.node_class;
  configure_formulation(b.surfaces, b.mesh, Formulation::point_line_surface, {});
  EXPECT_EQ(b.surfaces.node_class, automatic);
  EXPECT_EQ(count(b.surfaces, MultiplierClass::point), 4);
}

// The edge examples' geometry: a cube turned 45 degrees about x and z, its lowest edge just above
// a plate. The faces beside the edge meet the plate at 45 degrees: no face lies on it, and auto
// gives point_line_surface with the explicit choice's classes, whether the slave side is both
// faces beside the edge or one of them (then the edge is the slave side's rim).
TEST(Formulation, AutoKeepsPointLineSurfaceForAnEdgeOnAPlate) {
  for (const std::vector<std::string>& sides :
       {std::vector<std::string>{"ymin", "zmin"}, std::vector<std::string>{"ymin"}}) {
    SCOPED_TRACE(sides.size());
    mesh::BoxSpec cube, plate;
    cube.min = Vec3(-1, -1, -1);
    cube.max = Vec3(1, 1, 1);
    cube.divisions = {4, 4, 4};
    cube.transforms = {mesh::Rotation{Vec3::UnitX(), Vec3::Zero(), 45.0},
                       mesh::Rotation{Vec3::UnitZ(), Vec3::Zero(), 45.0},
                       mesh::Translation{Vec3(0, 0, 1.4371135623730951)}};
    plate.min = Vec3(-0.75, -0.75, -0.5);
    plate.max = Vec3(0.75, 0.75, 0);
    plate.divisions = {6, 6, 2};
    TwoBodies b = two_bodies(cube, sides, plate, {"zmax"});
    const std::vector<char> on = faces_on_master(b.surfaces, b.mesh.coordinates);
    EXPECT_EQ(std::count(on.begin(), on.end(), 1), 0);
    configure_formulation(b.surfaces, b.mesh, Formulation::automatic, {});
    EXPECT_EQ(b.surfaces.formulation, Formulation::point_line_surface);
    const std::vector<unsigned char> automatic = b.surfaces.node_class;
    const std::size_t n_segments = b.surfaces.segments.size();
    configure_formulation(b.surfaces, b.mesh, Formulation::point_line_surface, {});
    EXPECT_EQ(b.surfaces.node_class, automatic);
    EXPECT_EQ(b.surfaces.segments.size(), n_segments);
  }
}

// The whole punch (bottom and sides) as the slave side: the bottom lies on the block, so its
// nodes (rim and corners included) are surface nodes; the vertical edges between the side faces
// stay feature edges (line nodes above the bottom), so auto is point_line_surface.
TEST(Formulation, AutoMakesTheNodesOfAFaceOnTheMasterSurfaceNodes) {
  TwoBodies b = punch_on_block(CellType::hex8, 0.0, 0.0, {"zmin", "xmin", "xmax", "ymin", "ymax"});
  configure_formulation(b.surfaces, b.mesh, Formulation::automatic, {});
  EXPECT_EQ(b.surfaces.formulation, Formulation::point_line_surface);
  int bottom = 0, vertical_edge = 0;
  for (Index j = 0; j < b.surfaces.n_slave(); ++j) {
    const double* x = &b.mesh.coordinates[3 * b.surfaces.slave_nodes[j]];
    const bool at_corner_line = (std::abs(x[0] - 0.5) < 1e-9 || std::abs(x[0] - 1.5) < 1e-9) &&
                                (std::abs(x[1] - 0.5) < 1e-9 || std::abs(x[1] - 1.5) < 1e-9);
    if (std::abs(x[2] - 1.0) < 1e-9) {
      ++bottom;
      EXPECT_EQ(b.surfaces.node_class[j], static_cast<unsigned char>(MultiplierClass::surface))
          << "bottom node at (" << x[0] << ", " << x[1] << ")";
    } else if (at_corner_line && x[2] < 1.5 - 1e-9) {
      ++vertical_edge;
      EXPECT_EQ(b.surfaces.node_class[j], static_cast<unsigned char>(MultiplierClass::line))
          << "vertical edge node at (" << x[0] << ", " << x[1] << ", " << x[2] << ")";
    }
  }
  EXPECT_EQ(bottom, 16);
  EXPECT_EQ(vertical_edge, 4);
}

// A slave side larger than the master (the swapped patch test's): the faces under the master lie
// on it, the faces beyond it see no master face; the slave's outer rim stays a feature edge
// (those nodes never touch), so auto is point_line_surface, with surface nodes on every face
// that lies on the master.
TEST(Formulation, AutoOnASlaveLargerThanTheMaster) {
  mesh::BoxSpec big, small;
  big.max = Vec3(2, 2, 1);
  big.divisions = {6, 6, 2};
  small.min = Vec3(0.4, 0.4, 1);
  small.max = Vec3(1.6, 1.6, 1.5);
  small.divisions = {3, 3, 2};
  TwoBodies b = two_bodies(big, {"zmax"}, small, {"zmin"});
  const std::vector<char> on = faces_on_master(b.surfaces, b.mesh.coordinates);
  for (std::size_t f = 0; f < on.size(); ++f) {
    Vec3 c = Vec3::Zero();
    for (const Index n : b.surfaces.slave_faces[f].node_ids()) c += b.mesh.node(n);
    c /= b.surfaces.slave_faces[f].n_nodes();
    const bool under = c.x() > 0.4 && c.x() < 1.6 && c.y() > 0.4 && c.y() < 1.6;
    EXPECT_EQ(on[f], under ? 1 : 0) << "face centre (" << c.x() << ", " << c.y() << ")";
  }
  configure_formulation(b.surfaces, b.mesh, Formulation::automatic, {});
  EXPECT_EQ(b.surfaces.formulation, Formulation::point_line_surface);
  for (std::size_t f = 0; f < on.size(); ++f) {
    if (!on[f]) continue;
    for (const Index n : b.surfaces.slave_faces[f].node_ids()) {
      EXPECT_EQ(b.surfaces.node_class[b.surfaces.slave_local(n)],
                static_cast<unsigned char>(MultiplierClass::surface));
    }
  }
}

}  // namespace
}  // namespace mortise::contact
