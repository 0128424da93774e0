// The R-tree search returns exactly the box-overlapping pairs (brute force in the test only) and
// every pair with a positive mortar overlap.
#include "mortise/mortar/search.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "mortise/mortar/segment_integration.h"
#include "test_surfaces.h"

namespace mortise::mortar {
namespace {

using fem::CellType;

bool boxes_intersect(const Box3& a, const Box3& b) {
  for (int c = 0; c < 3; ++c)
    if (a.hi[c] < b.lo[c] || b.hi[c] < a.lo[c]) return false;
  return true;
}

TEST(Search, FindsExactlyTheBoxOverlapsOnThousandsOfFaces) {
  testing::Surface all = testing::grid_surface(CellType::quad4, 50, 40, 0.3, 1);
  const std::vector<FaceNodes> slave = all.faces;
  std::vector<FaceNodes> master;
  testing::append(all, testing::grid_surface(CellType::tri3, 37, 45, 0.3, 2, 0.01, true), &master);
  ASSERT_GT(slave.size() + master.size(), 5000u);
  const SearchOptions options{.relative_enlargement = 0.1, .gap = 0.02};
  const auto pairs = find_candidate_pairs(slave, master, all.coordinates, options);

  std::vector<CandidatePair> brute;
  std::vector<Box3> master_boxes;
  for (const auto& m : master)
    master_boxes.push_back(enlarged_box(face_box(m, all.coordinates), options));
  for (std::size_t s = 0; s < slave.size(); ++s) {
    const Box3 b = face_box(slave[s], all.coordinates);
    for (std::size_t m = 0; m < master.size(); ++m)
      if (boxes_intersect(b, master_boxes[m]))
        brute.push_back({static_cast<Index>(s), static_cast<Index>(m)});
  }
  EXPECT_EQ(pairs, brute);
  EXPECT_GT(pairs.size(), slave.size() * 4);

  // Every geometrically overlapping pair (plain boxes intersect and positive overlap area) is a
  // candidate.
  int n_overlapping = 0;
  for (std::size_t s = 0; s < slave.size(); s += 7) {
    const Face<double> fs = gather_face(slave[s], all.coordinates);
    const Box3 b = face_box(slave[s], all.coordinates);
    for (std::size_t m = 0; m < master.size(); ++m) {
      Box3 mb = face_box(master[m], all.coordinates);
      mb.lo[2] -= 0.02;  // the two sides are 0.01 apart
      mb.hi[2] += 0.02;
      if (!boxes_intersect(b, mb)) continue;
      if (overlap_area(fs, gather_face(master[m], all.coordinates)) <= 0.0) continue;
      ++n_overlapping;
      EXPECT_TRUE(std::binary_search(pairs.begin(), pairs.end(),
                                     CandidatePair{static_cast<Index>(s), static_cast<Index>(m)}));
    }
  }
  EXPECT_GT(n_overlapping, 1000);
}

TEST(Search, FarAwayMasterIsNotACandidate) {
  testing::Surface all = testing::grid_surface(CellType::quad4, 3, 3, 0.0, 1);
  const std::vector<FaceNodes> slave = all.faces;
  std::vector<FaceNodes> master;
  testing::append(all, testing::grid_surface(CellType::quad4, 3, 3, 0.0, 1, 0.5, true), &master);
  EXPECT_TRUE(find_candidate_pairs(slave, master, all.coordinates, {}).empty());
  EXPECT_EQ(find_candidate_pairs(slave, master, all.coordinates, {.gap = 0.6}).size(), 9u * 9u);
}

/// Distance from x to a box (0 inside).
double box_distance(const Box3& b, const double* x) {
  double d2 = 0.0;
  for (int c = 0; c < 3; ++c) {
    const double d = std::max({b.lo[c] - x[c], 0.0, x[c] - b.hi[c]});
    d2 += d * d;
  }
  return std::sqrt(d2);
}

TEST(Search, NearestFacesVisitsEveryFaceInOrderOfItsBoxDistance) {
  testing::Surface all = testing::grid_surface(CellType::tri3, 12, 9, 0.3, 5);
  const NearestFaces nearest(all.faces, all.coordinates);
  for (const std::array<double, 3>& x :
       {std::array<double, 3>{0.31, 0.62, 0.2}, std::array<double, 3>{-4.0, 7.0, -30.0},
        std::array<double, 3>{0.5, 0.5, 0.0}}) {
    std::vector<Index> seen;
    double last = 0.0;
    nearest.visit(x.data(), [&](Index m, double d) {
      EXPECT_NEAR(d, box_distance(face_box(all.faces[m], all.coordinates), x.data()), 1e-12);
      EXPECT_GE(d, last - 1e-15) << "not in increasing order";
      last = d;
      seen.push_back(m);
      return true;
    });
    std::sort(seen.begin(), seen.end());
    ASSERT_EQ(seen.size(), all.faces.size());
    for (std::size_t m = 0; m < seen.size(); ++m) EXPECT_EQ(seen[m], static_cast<Index>(m));
    // Stopping after three visits visits three.
    int n = 0;
    nearest.visit(x.data(), [&](Index, double) { return ++n < 3; });
    EXPECT_EQ(n, 3);
  }
}

}  // namespace
}  // namespace mortise::mortar
