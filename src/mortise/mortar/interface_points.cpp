#include "mortise/mortar/interface_points.h"

#include <algorithm>

#include "mortise/base/error.h"
#include "mortise/fem/reference_cell.h"

namespace mortise::mortar {

namespace {

/// Total polynomial degree of a face's shape functions in its parameters.
int total_degree(fem::CellType t) {
  switch (t) {
    case fem::CellType::tri3:
      return 1;
    case fem::CellType::quad4:
      return 2;
    case fem::CellType::tri6:
      return 2;
    case fem::CellType::quad8:
      return 3;
    case fem::CellType::quad9:
      return 4;
    default:
      return 2;
  }
}

}  // namespace

int exact_cell_degree(std::span<const FaceNodes> slave_faces,
                      std::span<const FaceNodes> master_faces) {
  int slave = 1, master = 1;
  for (const auto& f : slave_faces) slave = std::max(slave, total_degree(f.type));
  for (const auto& f : master_faces) master = std::max(master, total_degree(f.type));
  // Phi_j has the slave's degree; D needs Phi N_slave, M needs Phi N_master.
  return std::max(5, slave + std::max(slave, master));
}

Vec3 face_centre_normal(const Face<double>& face) {
  const double centre[2] = {fem::shape(face.type) == fem::Shape::triangle ? 1.0 / 3.0 : 0.0,
                            fem::shape(face.type) == fem::Shape::triangle ? 1.0 / 3.0 : 0.0};
  return face_unit_normal(face, centre);
}

InterfacePoints integrate_interface(std::span<const FaceNodes> slave_faces,
                                    std::span<const FaceNodes> master_faces,
                                    std::span<const double> coordinates,
                                    const InterfacePointsOptions& options) {
  InterfacePoints out;
  integrate_interface(slave_faces, master_faces, coordinates, options, out);
  return out;
}

void integrate_interface(std::span<const FaceNodes> slave_faces,
                         std::span<const FaceNodes> master_faces,
                         std::span<const double> coordinates, const InterfacePointsOptions& options,
                         InterfacePoints& out, std::span<const char> overlap_only,
                         FaceRange slaves) {
  out.storage.clear();
  out.pairs.clear();
  out.statistics = {};
  const std::vector<CandidatePair> candidates =
      find_candidate_pairs(slave_faces, master_faces, coordinates, options.search, slaves);
  out.statistics.candidates = static_cast<Index>(candidates.size());
  std::vector<MortarPoint<double>> buffer(max_points(options.segment));
  struct Range {
    Index slave, master, begin, count;
  };
  std::vector<Range> ranges;
  Index current_slave = -1;
  Face<double> s;
  Vec3 slave_normal = Vec3::Zero();
  for (const CandidatePair& c : candidates) {
    if (c.slave != current_slave) {
      s = gather_face(slave_faces[c.slave], coordinates);
      if (options.opposing_only) slave_normal = face_centre_normal(s);
      current_slave = c.slave;
    }
    const Face<double> m = gather_face(master_faces[c.master], coordinates);
    if (options.opposing_only &&
        !(slave_normal.dot(face_centre_normal(m)) < -options.opposing_limit))
      continue;
    SegmentStatus status = SegmentStatus::ok;
    if (!overlap_only.empty() && overlap_only[c.slave]) {
      const int cells = count_cells(s, m, options.segment, &status);
      if (status == SegmentStatus::degenerate) ++out.statistics.degenerate;
      if (cells > 0)
        ranges.push_back({c.slave, c.master, static_cast<Index>(out.storage.size()), 0});
      continue;
    }
    const int n = integrate_pair(s, m, options.segment, std::span(buffer), &status);
    MORTISE_CHECK(status != SegmentStatus::buffer_too_small,
                  "internal error: mortar integration point buffer too small");
    if (status == SegmentStatus::projection_failed) ++out.statistics.projection_failures;
    if (status == SegmentStatus::degenerate) ++out.statistics.degenerate;
    if (n == 0) continue;
    ranges.push_back({c.slave, c.master, static_cast<Index>(out.storage.size()), n});
    out.storage.insert(out.storage.end(), buffer.begin(), buffer.begin() + n);
  }
  out.statistics.overlapping = static_cast<Index>(ranges.size());
  out.pairs.reserve(ranges.size());
  for (const Range& r : ranges)
    out.pairs.push_back({r.slave, r.master,
                         std::span<const MortarPoint<double>>(out.storage.data() + r.begin,
                                                              static_cast<std::size_t>(r.count))});
  // Candidates come sorted by (slave, master): the pairs are grouped by slave face.
  out.face_begin.assign(slave_faces.size() + 1, 0);
  for (const PairPoints& p : out.pairs) ++out.face_begin[p.slave_face + 1];
  for (std::size_t f = 0; f < slave_faces.size(); ++f) out.face_begin[f + 1] += out.face_begin[f];
}

}  // namespace mortise::mortar
