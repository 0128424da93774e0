#include "mortise/mesh/topology.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <set>

#include "mortise/base/error.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mesh/box_generator.h"

namespace mortise::mesh {
namespace {

using fem::CellType;

Mesh box(CellType type, std::array<Index, 3> n) {
  BoxSpec spec;
  spec.divisions = n;
  spec.type = type;
  spec.max = Vec3(2.0, 3.0, 1.0);
  return generate_box(spec);
}

/// Two unit hex8 cells side by side along x (cell 0 at x in [0,1], cell 1 at [1,2]).
Mesh two_hexes() {
  Mesh mesh;
  for (double z : {0.0, 1.0})
    for (double y : {0.0, 1.0})
      for (double x : {0.0, 1.0, 2.0}) mesh.coordinates.insert(mesh.coordinates.end(), {x, y, z});
  // node id = x + 3 y + 6 z
  auto id = [](int x, int y, int z) { return x + 3 * y + 6 * z; };
  Block block;
  block.name = "pair";
  block.type = CellType::hex8;
  for (int c = 0; c < 2; ++c)
    block.connectivity.insert(block.connectivity.end(),
                              {id(c, 0, 0), id(c + 1, 0, 0), id(c + 1, 1, 0), id(c, 1, 0),
                               id(c, 0, 1), id(c + 1, 0, 1), id(c + 1, 1, 1), id(c, 1, 1)});
  mesh.blocks.push_back(block);
  return mesh;
}

TEST(Topology, FaceKeyIsSortedVertices) {
  const Mesh mesh = two_hexes();
  // Face 1 of cell 0 (x = 1) is (1, 2, 6, 5) locally: nodes 1, 4, 10, 7.
  EXPECT_EQ(face_key(mesh.blocks[0], 0, 1), (FaceKey{1, 4, 7, 10}));
  const Mesh tets = box(CellType::tet10, {1, 1, 1});
  const FaceKey k = face_key(tets.blocks[0], 0, 0);
  EXPECT_LT(k[0], k[1]);
  EXPECT_LT(k[1], k[2]);
  EXPECT_EQ(k[3], face_key_padding);
}

TEST(Topology, FaceAdjacencyOfTwoHexes) {
  const Mesh mesh = two_hexes();
  const FaceAdjacency adjacency = face_adjacency(mesh);
  EXPECT_EQ(adjacency.n_slots(), 12);
  // x+ face of cell 0 (facet 1) touches the x- face of cell 1 (facet 3).
  const auto n = adjacency.neighbour_of(mesh, Side{0, 0, 1});
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(*n, (Side{0, 1, 3}));
  EXPECT_EQ(*adjacency.neighbour_of(mesh, Side{0, 1, 3}), (Side{0, 0, 1}));
  for (int f : {0, 2, 3, 4, 5}) EXPECT_FALSE(adjacency.neighbour_of(mesh, Side{0, 0, f}));
  EXPECT_EQ(boundary_faces(mesh).size(), 10u);
}

TEST(Topology, BoundaryFaceCountsOfBoxes) {
  const std::array<Index, 3> n = {3, 2, 4};
  const Index quads = 2 * (n[0] * n[1] + n[1] * n[2] + n[0] * n[2]);
  for (CellType type : {CellType::hex8, CellType::hex20, CellType::hex27})
    EXPECT_EQ(static_cast<Index>(boundary_faces(box(type, n)).size()), quads);
  for (CellType type : {CellType::tet4, CellType::tet10})
    EXPECT_EQ(static_cast<Index>(boundary_faces(box(type, n)).size()), 2 * quads);
}

TEST(Topology, AdjacentFacesShareTheirNodes) {
  for (CellType type : {CellType::tet10, CellType::hex27}) {
    const Mesh mesh = box(type, {2, 2, 2});
    const Block& block = mesh.blocks[0];
    const FaceAdjacency adjacency = face_adjacency(mesh);
    std::int64_t pairs = 0;
    for (Index c = 0; c < block.n_cells(); ++c)
      for (int f = 0; f < fem::n_faces(type); ++f) {
        const auto other = adjacency.neighbour_of(mesh, Side{0, c, f});
        if (!other) continue;
        ++pairs;
        EXPECT_NE(other->cell, c);
        // All face nodes (mid-edge and centre nodes too) coincide as sets.
        std::set<Index> a, b;
        for (int l : fem::face_nodes(type, f)) a.insert(block.cell(c)[l]);
        for (int l : fem::face_nodes(type, other->face)) b.insert(block.cell(other->cell)[l]);
        EXPECT_EQ(a, b);
      }
    const std::int64_t total = static_cast<std::int64_t>(block.n_cells()) * fem::n_faces(type);
    EXPECT_EQ(pairs + static_cast<std::int64_t>(boundary_faces(mesh).size()), total);
  }
}

TEST(Topology, BoundaryOfASubsetOfBlocks) {
  // Split a 2-cell box into two blocks: each block alone has 6 boundary faces, together 10.
  Mesh mesh = two_hexes();
  Block second = mesh.blocks[0];
  second.name = "right";
  second.connectivity.erase(second.connectivity.begin(), second.connectivity.begin() + 8);
  mesh.blocks[0].connectivity.resize(8);
  mesh.blocks.push_back(second);
  const std::vector<Index> left = {0}, right = {1};
  EXPECT_EQ(boundary_faces(mesh, left).size(), 6u);
  EXPECT_EQ(boundary_faces(mesh, right).size(), 6u);
  EXPECT_EQ(boundary_faces(mesh).size(), 10u);
  const FaceAdjacency adjacency = face_adjacency(mesh);
  EXPECT_EQ(*adjacency.neighbour_of(mesh, Side{0, 0, 1}), (Side{1, 0, 3}));
  const std::vector<Index> bad = {2};
  EXPECT_THROW(boundary_faces(mesh, bad), Error);
}

TEST(Topology, NonManifoldFaceIsAnError) {
  Mesh mesh = two_hexes();
  // A third cell duplicating cell 1: the face x = 1 is now shared by three cells.
  const std::vector<Index> copy(mesh.blocks[0].connectivity.begin() + 8,
                                mesh.blocks[0].connectivity.end());
  mesh.blocks[0].connectivity.insert(mesh.blocks[0].connectivity.end(), copy.begin(), copy.end());
  try {
    face_adjacency(mesh);
    FAIL() << "non-manifold face accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("non-manifold"), std::string::npos) << what;
    EXPECT_NE(what.find("(1, 4, 7, 10)"), std::string::npos) << what;
  }
}

TEST(Topology, ExtractSurface) {
  const Mesh mesh = box(CellType::hex20, {2, 3, 1});
  const SideSet& set = *mesh.find_side_set("zmax");
  const SurfaceMesh surface = extract_surface(mesh, set);
  EXPECT_EQ(surface.name, "zmax");
  ASSERT_EQ(surface.faces.size(), 6u);
  for (std::size_t i = 0; i < surface.faces.size(); ++i) {
    const SurfaceFace& face = surface.faces[i];
    EXPECT_EQ(face.type, CellType::quad8);
    EXPECT_EQ(face.n_nodes(), 8);
    EXPECT_EQ(face.side, set.sides[i]);
    for (Index node : face.node_ids()) EXPECT_DOUBLE_EQ(mesh.node(node).z(), 1.0);
  }
  EXPECT_EQ(surface.nodes, mesh.side_set_nodes(set));
  EXPECT_EQ(surface.nodes, mesh.find_node_set("zmax")->nodes);

  SideSet bad = set;
  bad.sides[1].face = 6;
  EXPECT_THROW(extract_surface(mesh, bad), Error);
  bad = set;
  bad.sides[0].cell = 99;
  EXPECT_THROW(extract_surface(mesh, bad), Error);
  bad = set;
  bad.sides[0].block = 1;
  EXPECT_THROW(extract_surface(mesh, bad), Error);
}

TEST(Topology, SurfaceEdgesOfQuadAndTriangleGrids) {
  const Index nx = 3, ny = 2;
  for (CellType type : {CellType::hex8, CellType::hex27, CellType::tet4, CellType::tet10}) {
    const Mesh mesh = box(type, {nx, ny, 2});
    const SurfaceMesh surface = extract_surface(mesh, *mesh.find_side_set("zmin"));
    const std::vector<SurfaceEdge> edges = surface_edges(surface);
    const bool tri = fem::is_simplex(type);
    const Index grid_edges = nx * (ny + 1) + (nx + 1) * ny;
    EXPECT_EQ(static_cast<Index>(edges.size()), grid_edges + (tri ? nx * ny : 0))
        << fem::name(type);
    Index rim = 0;
    for (const SurfaceEdge& e : edges) {
      EXPECT_TRUE(e.n_faces == 1 || e.n_faces == 2);
      rim += e.n_faces == 1;
      EXPECT_EQ(e.n_nodes, fem::order(type) + 1);
      if (e.n_faces == 2) {
        EXPECT_NE(e.faces[0], e.faces[1]);
        // The edge runs in opposite directions in the two faces (consistent orientation).
        const auto& f1 = surface.faces[e.faces[1]];
        const auto local = fem::edge_nodes(f1.type, e.local_edges[1]);
        EXPECT_EQ(f1.nodes[local[0]], e.nodes[1]);
        EXPECT_EQ(f1.nodes[local[1]], e.nodes[0]);
      }
      if (e.n_nodes == 3) {
        const Vec3 mid = 0.5 * (mesh.node(e.nodes[0]) + mesh.node(e.nodes[1]));
        EXPECT_LT((mesh.node(e.nodes[2]) - mid).norm(), 1e-14);
      }
    }
    EXPECT_EQ(rim, 2 * (nx + ny)) << fem::name(type);
  }
}

TEST(Topology, NodeCellIncidence) {
  const std::array<Index, 3> n = {2, 2, 2};
  const Mesh hexes = box(CellType::hex8, n);
  const NodeCellIncidence h = node_cell_incidence(hexes);
  EXPECT_EQ(h.cells.size(), 8u * hexes.n_cells());
  // Node ids are lexicographic on the 3x3x3 lattice: 0 is a corner, 13 the centre.
  EXPECT_EQ(h.cells_of(0).size(), 1u);
  EXPECT_EQ(h.cells_of(13).size(), 8u);
  EXPECT_EQ(h.cells_of(4).size(), 4u);  // centre of the z = 0 face
  for (Index node = 0; node < hexes.n_nodes(); ++node)
    for (const CellRef& c : h.cells_of(node)) {
      const auto cell = hexes.blocks[c.block].cell(c.cell);
      EXPECT_NE(std::find(cell.begin(), cell.end(), node), cell.end());
    }

  // Kuhn tets: the interior vertex is corner 0 or 6 of two hexes (6 tets each) and another
  // corner of six hexes (2 tets each): 24 tets.
  const Mesh tets = box(CellType::tet4, n);
  const NodeCellIncidence t = node_cell_incidence(tets);
  EXPECT_EQ(t.cells.size(), 4u * tets.n_cells());
  EXPECT_EQ(t.cells_of(13).size(), 24u);

  // A node repeated in a cell is listed once.
  Mesh collapsed = hexes;
  auto& conn = collapsed.blocks[0].connectivity;
  conn[1] = conn[0];
  const NodeCellIncidence c = node_cell_incidence(collapsed);
  EXPECT_EQ(c.cells.size(), 8u * hexes.n_cells() - 1);
  EXPECT_EQ(c.cells_of(conn[0]).size(), 1u);
}

TEST(Topology, LargeBoxBoundary) {
  // 64000 cells (face matching is linear-time; the time is printed, speed goals live in bench/).
  const Mesh mesh = box(CellType::hex8, {40, 40, 40});
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Side> boundary = boundary_faces(mesh);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(boundary.size(), 6u * 40 * 40);
  std::printf("boundary_faces of %d hex8 cells: %.3f s (%.2e cells/s)\n", mesh.n_cells(), seconds,
              mesh.n_cells() / seconds);
}

}  // namespace
}  // namespace mortise::mesh
