// The geometric gap (signed nodal distance to the master surface, any reach) against its
// definition: exact distances to a flat master above and behind it, NaN beyond its rim, the
// nearest-first search against a brute-force closest point over every face of a curved master;
// and the facing test of the two sides.
#include "mortise/contact/geometric_gap.h"

#include <gtest/gtest.h>

#include <cmath>

#include "../mortar/test_surfaces.h"
#include "mortise/contact/feature_coupling.h"
#include "mortise/mortar/nodal_normals.h"

namespace mortise::contact {
namespace {

using fem::CellType;

/// A master grid on [0,1]^2 at z = 0 (normal +z, optionally warped by `warp`) and a slave grid
/// (nodes after the master's) offset by (dx, 0, dz), normal -z unless `slave_up`.
struct Pair {
  std::vector<double> x;
  ContactSurfaces surfaces;
};

Pair make_pair(CellType master_type, CellType slave_type, double dx, double dz, double warp = 0.0,
               bool slave_up = false) {
  mortar::testing::Surface m = mortar::testing::grid_surface(master_type, 7, 6, 0.2, 3);
  mortar::testing::Surface s =
      mortar::testing::grid_surface(slave_type, 5, 4, 0.2, 4, 0.0, !slave_up);
  Pair p;
  p.x = m.coordinates;
  for (std::size_t i = 0; i < p.x.size(); i += 3)
    p.x[i + 2] = warp * std::sin(3.0 * p.x[i]) * std::cos(2.0 * p.x[i + 1]);
  const Index offset = static_cast<Index>(m.coordinates.size() / 3);
  for (std::size_t i = 0; i < s.coordinates.size(); i += 3) {
    p.x.push_back(s.coordinates[i] + dx);
    p.x.push_back(s.coordinates[i + 1]);
    p.x.push_back(s.coordinates[i + 2] + dz);
  }
  for (mortar::FaceNodes& f : s.faces)
    for (int k = 0; k < f.n_nodes(); ++k) f.nodes[k] += offset;
  p.surfaces = make_contact_surfaces(s.faces, m.faces, mortar::MultiplierKind::dual, p.x);
  return p;
}

TEST(GeometricGap, DistanceToAFlatMasterAboveAndBehindIt) {
  for (double dz : {0.3, 1e-12, -0.05, -0.7, -25.0}) {  // -25: far through the master side
    const Pair p = make_pair(CellType::quad4, CellType::tri3, 0.0, dz);
    const std::vector<GeometricGap> gaps = geometric_gaps(p.surfaces, p.x);
    ASSERT_EQ(gaps.size(), p.surfaces.slave_nodes.size());
    for (const GeometricGap& g : gaps) {
      ASSERT_TRUE(std::isfinite(g.distance)) << dz;
      EXPECT_NEAR(g.distance, dz, 1e-13 * (1 + std::abs(dz)));
      EXPECT_NEAR(g.normal.z(), 1.0, 1e-14);
      EXPECT_NEAR(g.point.z(), 0.0, 1e-14);
    }
  }
}

TEST(GeometricGap, NotANumberBeyondTheMastersRim) {
  // Shifted by 0.5: the slave nodes with x > 1 lie beside the master, not over it.
  const Pair p = make_pair(CellType::quad4, CellType::quad4, 0.5, 0.2);
  const std::vector<GeometricGap> gaps = geometric_gaps(p.surfaces, p.x);
  int over = 0, beside = 0;
  for (std::size_t j = 0; j < gaps.size(); ++j) {
    const double x = p.x[3 * p.surfaces.slave_nodes[j]];
    if (x < 0.99) {
      ++over;
      EXPECT_NEAR(gaps[j].distance, 0.2, 1e-13);
    } else if (x > 1.01) {
      ++beside;
      EXPECT_TRUE(std::isnan(gaps[j].distance)) << x;
      EXPECT_LT(gaps[j].face, 0);
    }
  }
  EXPECT_GT(over, 0);
  EXPECT_GT(beside, 0);
}

TEST(GeometricGap, NearestFirstSearchFindsTheClosestPointOfEveryFace) {
  // A warped master (the faces are not flat and their boxes overlap): the nearest-first search
  // must end at the closest inside projection found over all faces, above and below.
  for (CellType type : {CellType::quad4, CellType::tri6, CellType::quad8})
    for (double dz : {0.15, -0.08, -0.6}) {
      const Pair p = make_pair(type, CellType::quad4, 0.0, dz, 0.05);
      const std::vector<GeometricGap> gaps = geometric_gaps(p.surfaces, p.x);
      std::vector<Index> all(p.surfaces.master_faces.size());
      for (std::size_t m = 0; m < all.size(); ++m) all[m] = static_cast<Index>(m);
      const mortar::NodalNormals normals = mortar::nodal_normals(p.surfaces.master_faces, p.x);
      int measured = 0;
      for (std::size_t j = 0; j < gaps.size(); ++j) {
        const Vec3 x = Eigen::Map<const Vec3>(&p.x[3 * p.surfaces.slave_nodes[j]]);
        const MasterPoint brute = nearest_master_point(p.surfaces.master_faces, all, p.x, x);
        if (!brute.inside) {
          EXPECT_TRUE(std::isnan(gaps[j].distance));
          continue;
        }
        ++measured;
        ASSERT_TRUE(std::isfinite(gaps[j].distance));
        EXPECT_NEAR((gaps[j].point - x).norm(), brute.distance, 1e-12)
            << fem::name(type) << " dz " << dz << " node " << j;
        // Its sign: below the warped surface is behind it.
        EXPECT_EQ(gaps[j].distance < 0, dz < 0) << fem::name(type) << " dz " << dz;
      }
      EXPECT_GT(measured, 0);
    }
}

TEST(GeometricGap, SidesFaceEachOtherOnlyWithOpposingNormals) {
  // The slave's bottom (normal -z) above the master's top: facing. The slave's other side (normal
  // +z, pointing away) or a slave below the master (behind it): not.
  EXPECT_TRUE(sides_face_each_other(make_pair(CellType::quad4, CellType::quad4, 0.0, 0.1).surfaces,
                                    make_pair(CellType::quad4, CellType::quad4, 0.0, 0.1).x, 1e-3));
  const Pair away = make_pair(CellType::quad4, CellType::quad4, 0.0, 0.1, 0.0, true);
  EXPECT_FALSE(sides_face_each_other(away.surfaces, away.x, 1e-3));
  const Pair behind = make_pair(CellType::quad4, CellType::quad4, 0.0, -0.5);
  EXPECT_FALSE(sides_face_each_other(behind.surfaces, behind.x, 1e-3));
}

}  // namespace
}  // namespace mortise::contact
