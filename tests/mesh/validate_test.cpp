#include "mortise/mesh/validate.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "mesh_checks.h"
#include "mortise/base/error.h"
#include "mortise/fem/reference_cell.h"
#include "mortise/mesh/box_generator.h"

namespace mortise::mesh {
namespace {

using fem::CellType;

Mesh box(CellType type, std::array<Index, 3> n = {2, 2, 2}) {
  BoxSpec spec;
  spec.divisions = n;
  spec.type = type;
  spec.block_name = "body";
  spec.block_id = 7;
  return generate_box(spec);
}

/// Runs validate and returns the message (empty if it did not throw).
std::string message_of(const Mesh& mesh, const std::string& source = "model/part.exo") {
  try {
    validate(mesh, source);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void expect_contains(const std::string& what, const std::vector<std::string>& parts) {
  ASSERT_FALSE(what.empty()) << "validate() did not throw";
  for (const std::string& p : parts)
    EXPECT_NE(what.find(p), std::string::npos) << "missing '" << p << "' in: " << what;
}

TEST(Validate, PrintsExampleMessages) {
  Mesh mesh = box(CellType::hex8, {2, 1, 1});
  mesh.side_sets.push_back(SideSet{"glue", 11, {Side{0, 0, 1}}});
  std::printf("interior side: %s\n", message_of(mesh).c_str());
  mesh.side_sets.pop_back();
  std::swap(mesh.blocks[0].connectivity[8], mesh.blocks[0].connectivity[12]);
  std::printf("inverted: %s\n", message_of(mesh).c_str());
  mesh.blocks[0].connectivity[3] = 99;
  std::printf("dangling: %s\n", message_of(mesh).c_str());
  mesh.node(2).x() = NAN;
  std::printf("nan: %s\n", message_of(mesh).c_str());
  EXPECT_NE(message_of(mesh), "");
}

TEST(Validate, AcceptsGeneratedBoxes) {
  for (CellType type : test::volume_types) EXPECT_EQ(message_of(box(type)), "") << fem::name(type);
}

TEST(Validate, CatchesInvertedCell) {
  for (CellType type : test::volume_types) {
    Mesh mesh = box(type);
    // Mirror cell 3: swap its bottom and top layers (hex) or two vertices (tet) -> det J < 0.
    auto& conn = mesh.blocks[0].connectivity;
    const std::size_t first = 3 * static_cast<std::size_t>(fem::n_nodes(type));
    if (fem::is_simplex(type)) {
      // Swapping vertices 1 and 2 reflects the cell; mids (0-1)<->(2-0) and (1-3)<->(2-3) follow.
      std::swap(conn[first + 1], conn[first + 2]);
      if (type == CellType::tet10) {
        std::swap(conn[first + 4], conn[first + 6]);
        std::swap(conn[first + 8], conn[first + 9]);
      }
    } else {
      // Exchanging z-: (0,1,2,3) with z+: (4,5,6,7) mirrors in z; mids follow.
      for (int v = 0; v < 4; ++v) std::swap(conn[first + v], conn[first + 4 + v]);
      if (type != CellType::hex8)
        for (int e = 0; e < 4; ++e) std::swap(conn[first + 8 + e], conn[first + 12 + e]);
      if (type == CellType::hex27) std::swap(conn[first + 24], conn[first + 25]);
    }
    // The reflected cell keeps its shape: volume magnitude unchanged, so det J = -(original).
    const auto volume = test::integrate_volume(mesh);
    EXPECT_LT(volume.min_det, 0.0);
    expect_contains(message_of(mesh),
                    {"model/part.exo", "block 'body' (id 7)", "cell 3:", "inverted", "det J = -"});
  }
}

TEST(Validate, CatchesDegenerateCell) {
  Mesh mesh = box(CellType::hex8, {2, 1, 1});
  // Flatten cell 1: move its top face down onto its bottom face (det J = 0 everywhere).
  const auto cell = mesh.blocks[0].cell(1);
  const std::vector<Index> nodes(cell.begin(), cell.end());
  for (int v = 4; v < 8; ++v) mesh.node(nodes[v]).z() = 0.0;
  expect_contains(message_of(mesh), {"cell 1:", "degenerate", "det J = 0", "body"});

  // A tet collapsed onto a triangle: its 4th vertex repeats its 1st (det J = 0 exactly).
  Mesh tets = box(CellType::tet4, {1, 1, 1});
  auto& conn = tets.blocks[0].connectivity;
  conn[4 * 4 + 3] = conn[4 * 4 + 0];
  expect_contains(message_of(tets), {"cell 4:", "degenerate", "det J = 0"});
}

TEST(Validate, CatchesQuadraticCellInvertedAtAQuadraturePointOnly) {
  Mesh mesh = box(CellType::hex20, {1, 1, 1});
  const auto cell = mesh.blocks[0].cell(0);
  // Mid-edge node 8 of edge (0-1), at (0.5, 0, 0), slid along the edge towards corner 0: past
  // the quarter point det J turns negative at the corner, and near the corner it turns negative
  // at the first Gauss point too, while the cell centre keeps det J = 1/8.
  const Index mid = cell[8];
  ASSERT_NEAR(mesh.node(mid).x(), 0.5, 1e-15);
  mesh.node(mid).x() = 0.3;  // still valid
  EXPECT_EQ(message_of(mesh), "");
  mesh.node(mid).x() = 0.05;
  const double centre[3] = {0, 0, 0};
  EXPECT_NEAR(test::jacobian_determinant(mesh, mesh.blocks[0], 0, centre), 0.125, 1e-14);
  expect_contains(message_of(mesh), {"cell 0:", "inverted", "quadrature point 0"});
}

TEST(Validate, CatchesDanglingNode) {
  Mesh mesh = box(CellType::tet10);
  const Index n_nodes = mesh.n_nodes();
  auto& conn = mesh.blocks[0].connectivity;
  conn[5 * 10 + 7] = n_nodes + 3;
  expect_contains(message_of(mesh),
                  {"model/part.exo", "block 'body' (id 7)", "cell 5:", "local node 7",
                   fmt::format("node {}", n_nodes + 3), "dangling"});
  conn[5 * 10 + 7] = -1;
  expect_contains(message_of(mesh), {"cell 5:", "node -1", "dangling"});
}

TEST(Validate, CatchesNonFiniteCoordinate) {
  Mesh mesh = box(CellType::hex8);
  mesh.node(4).y() = std::numeric_limits<double>::quiet_NaN();
  expect_contains(message_of(mesh, "mesh.msh"), {"mesh.msh", "node 4", "y = nan", "block 'body'"});
  mesh.node(4).y() = std::numeric_limits<double>::infinity();
  expect_contains(message_of(mesh), {"node 4", "inf"});
}

TEST(Validate, CatchesInteriorSideSetFace) {
  Mesh mesh = box(CellType::hex8, {2, 1, 1});
  // Face 1 (x+) of cell 0 is the interface with cell 1: not a boundary face.
  mesh.side_sets.push_back(SideSet{"glue", 11, {Side{0, 1, 5}, Side{0, 0, 1}}});
  expect_contains(message_of(mesh), {"side set 'glue' (id 11)", "side 1", "cell 0, face 1",
                                     "not on the boundary", "cell 1, face 3"});
}

TEST(Validate, CatchesInteriorTetSideSetFace) {
  Mesh mesh = box(CellType::tet4, {1, 1, 1});
  // Every Kuhn tet has the main diagonal (0-6); face 0 of tet 0 (0, 1, 6) is interior.
  mesh.side_sets.push_back(SideSet{"inner", 3, {Side{0, 0, 0}}});
  expect_contains(message_of(mesh), {"side set 'inner'", "not on the boundary"});
}

TEST(Validate, CatchesSideSetReferencingMissingEntities) {
  Mesh mesh = box(CellType::hex8);
  mesh.side_sets.push_back(SideSet{"bad", 2, {Side{0, 0, 6}}});
  expect_contains(message_of(mesh), {"side set 'bad'", "face 6 does not exist"});
  mesh.side_sets.back().sides = {Side{0, 8, 0}};
  expect_contains(message_of(mesh), {"side set 'bad'", "no cell 8"});
  mesh.side_sets.back().sides = {Side{1, 0, 0}};
  expect_contains(message_of(mesh), {"side set 'bad'", "block index 1 does not exist"});
  mesh.side_sets.back().sides.clear();  // empty sets are fine
  EXPECT_EQ(message_of(mesh), "");
  mesh.node_sets.push_back(NodeSet{"far", 9, {0, 1000}});
  expect_contains(message_of(mesh), {"node set 'far'", "node 1000"});
}

TEST(Validate, ReportsFirstBadCellDeterministically) {
  // Big enough for the parallel path: 20^3 hexes.
  Mesh mesh = box(CellType::hex8, {20, 20, 20});
  auto& conn = mesh.blocks[0].connectivity;
  for (Index c : {7000, 123, 5000}) {
    const std::size_t first = 8 * static_cast<std::size_t>(c);
    for (int v = 0; v < 4; ++v) std::swap(conn[first + v], conn[first + 4 + v]);
  }
  for (int repeat = 0; repeat < 5; ++repeat)
    expect_contains(message_of(mesh), {"cell 123:", "inverted"});
}

// A large mesh through the threaded checks (ThreadSanitizer runs this one, make tsan); the time
// is printed, not asserted (speed goals live in bench/).
TEST(Validate, AcceptsALargeBox) {
  const Mesh mesh = box(CellType::hex8, {50, 50, 40});
  const auto start = std::chrono::steady_clock::now();
  EXPECT_NO_THROW(validate(mesh, "large"));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("validate: %d hex8 cells in %.3f s (%.2e cells/s)\n", mesh.n_cells(), seconds,
              mesh.n_cells() / seconds);
}

TEST(Validate, JacobianSamplerUsesRuleOfDegreeTwiceTheOrder) {
  for (CellType type : test::volume_types) {
    const JacobianSampler s = jacobian_sampler(type);
    const fem::QuadratureRule& rule = fem::quadrature(fem::shape(type), 2 * fem::order(type));
    EXPECT_EQ(s.n_points, rule.n_points());
    EXPECT_EQ(s.n_nodes, fem::n_nodes(type));
    // On the reference cell itself det J = 1 at every point.
    std::vector<double> coords;
    const auto ref = fem::reference_nodes(type);
    coords.assign(ref.begin(), ref.end());
    std::vector<Index> cell(fem::n_nodes(type));
    for (Index i = 0; i < fem::n_nodes(type); ++i) cell[i] = i;
    EXPECT_NEAR(min_jacobian_determinant(s, coords, cell).value, 1.0, 1e-13) << fem::name(type);
  }
  EXPECT_THROW(jacobian_sampler(CellType::quad4), Error);
}

}  // namespace
}  // namespace mortise::mesh
