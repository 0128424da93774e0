#include "mortise/mortar/search.h"

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <utility>

namespace mortise::mortar {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;

namespace {
using Point = bg::model::point<double, 3, bg::cs::cartesian>;
using Box = bg::model::box<Point>;
using Value = std::pair<Box, Index>;

Box to_box(const Box3& b) {
  return Box(Point(b.lo[0], b.lo[1], b.lo[2]), Point(b.hi[0], b.hi[1], b.hi[2]));
}
}  // namespace

Box3 face_box(const FaceNodes& face, std::span<const double> coordinates) {
  Box3 b{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  for (int i = 0; i < face.n_nodes(); ++i) {
    const double* x = coordinates.data() + 3 * static_cast<std::size_t>(face.nodes[i]);
    for (int c = 0; c < 3; ++c) {
      b.lo[c] = std::min(b.lo[c], x[c]);
      b.hi[c] = std::max(b.hi[c], x[c]);
    }
  }
  return b;
}

Box3 enlarged_box(const Box3& box, const SearchOptions& options) {
  double extent = 0.0;
  for (int c = 0; c < 3; ++c) extent = std::max(extent, box.hi[c] - box.lo[c]);
  const double d = options.relative_enlargement * extent + options.gap;
  Box3 out = box;
  for (int c = 0; c < 3; ++c) {
    out.lo[c] -= d;
    out.hi[c] += d;
  }
  return out;
}

std::vector<CandidatePair> find_candidate_pairs(std::span<const FaceNodes> slave_faces,
                                                std::span<const FaceNodes> master_faces,
                                                std::span<const double> coordinates,
                                                const SearchOptions& options, FaceRange slaves) {
  std::vector<Value> values;
  values.reserve(master_faces.size());
  for (std::size_t m = 0; m < master_faces.size(); ++m)
    values.emplace_back(to_box(enlarged_box(face_box(master_faces[m], coordinates), options)),
                        static_cast<Index>(m));
  const bgi::rtree<Value, bgi::quadratic<16>> tree(values.begin(), values.end());  // packed
  std::vector<CandidatePair> pairs;
  const Index first = slaves.first(slave_faces.size()), last = slaves.last(slave_faces.size());
  pairs.reserve(static_cast<std::size_t>(last - first) * 8);
  std::vector<Value> hits;
  for (Index s = first; s < last; ++s) {
    hits.clear();
    tree.query(bgi::intersects(to_box(face_box(slave_faces[s], coordinates))),
               std::back_inserter(hits));
    std::sort(hits.begin(), hits.end(),
              [](const Value& a, const Value& b) { return a.second < b.second; });
    for (const Value& h : hits) pairs.push_back({s, h.second});
  }
  return pairs;
}

struct NearestFaces::Tree {
  bgi::rtree<Value, bgi::quadratic<16>> tree;
};

NearestFaces::NearestFaces(std::span<const FaceNodes> faces, std::span<const double> coordinates) {
  std::vector<Value> values;
  values.reserve(faces.size());
  for (std::size_t m = 0; m < faces.size(); ++m)
    values.emplace_back(to_box(face_box(faces[m], coordinates)), static_cast<Index>(m));
  tree_ = std::make_unique<Tree>(Tree{{values.begin(), values.end()}});  // packed
}

NearestFaces::~NearestFaces() = default;
NearestFaces::NearestFaces(NearestFaces&&) noexcept = default;
NearestFaces& NearestFaces::operator=(NearestFaces&&) noexcept = default;

void NearestFaces::visit(const double x[3], const std::function<bool(Index, double)>& f) const {
  const Point p(x[0], x[1], x[2]);
  // Boost's nearest-neighbour iterator is incremental: it finds the next box when asked.
  for (auto it = tree_->tree.qbegin(bgi::nearest(p, static_cast<unsigned>(tree_->tree.size())));
       it != tree_->tree.qend(); ++it)
    if (!f(it->second, bg::distance(p, it->first))) return;
}

}  // namespace mortise::mortar
