#include "mortise/contact/formulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "mortise/mesh/box_generator.h"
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

}  // namespace
}  // namespace mortise::contact
