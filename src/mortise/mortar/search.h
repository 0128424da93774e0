#pragma once
// Candidate (slave face, master face) pairs for mortar integration: an R-tree over the master
// faces' bounding boxes (enlarged), queried with every slave face's box. Never all pairs.
#include <algorithm>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "mortise/base/types.h"
#include "mortise/mortar/face.h"

namespace mortise::mortar {

struct SearchOptions {
  /// Master boxes are enlarged on every side by relative_enlargement * (largest box extent)
  /// + gap (length units; e.g. the largest expected normal gap in contact).
  double relative_enlargement = 0.1;
  double gap = 0.0;
};

/// Slave faces [begin, end) of a face list (clamped to it): the share of one process when several
/// evaluate an interface together; all faces by default.
struct FaceRange {
  Index begin = 0;
  Index end = std::numeric_limits<Index>::max();
  Index first(std::size_t n_faces) const {
    return std::clamp<Index>(begin, 0, static_cast<Index>(n_faces));
  }
  Index last(std::size_t n_faces) const {
    return std::clamp<Index>(end, first(n_faces), static_cast<Index>(n_faces));
  }
  /// Process `rank`'s share of `n_faces` faces among `count` processes: the rank-th of `count`
  /// consecutive ranges of (nearly) equal size, in rank order.
  static FaceRange share(std::size_t n_faces, int rank, int count) {
    const long long n = static_cast<long long>(n_faces);
    return {static_cast<Index>(n * rank / count), static_cast<Index>(n * (rank + 1) / count)};
  }
};

struct CandidatePair {
  Index slave = 0;   ///< index into the slave face list
  Index master = 0;  ///< index into the master face list
  friend bool operator==(const CandidatePair&, const CandidatePair&) = default;
  friend auto operator<=>(const CandidatePair&, const CandidatePair&) = default;
};

/// Axis-aligned bounding box of a face's nodes: lo[3], hi[3].
struct Box3 {
  double lo[3];
  double hi[3];
};
Box3 face_box(const FaceNodes& face, std::span<const double> coordinates);

/// Master box enlarged as described in SearchOptions.
Box3 enlarged_box(const Box3& box, const SearchOptions& options);

/// All pairs whose slave box intersects the enlarged master box, sorted by (slave, master), for
/// the slave faces in `slaves` (indices stay those of the whole list). `coordinates`: 3 per node
/// (current configuration for contact).
std::vector<CandidatePair> find_candidate_pairs(std::span<const FaceNodes> slave_faces,
                                                std::span<const FaceNodes> master_faces,
                                                std::span<const double> coordinates,
                                                const SearchOptions& options = {},
                                                FaceRange slaves = {});

/// Faces in order of distance from a point, by their bounding boxes (an R-tree, built once): for
/// closest-point queries of any reach, each touching only the faces near the point.
class NearestFaces {
 public:
  NearestFaces(std::span<const FaceNodes> faces, std::span<const double> coordinates);
  ~NearestFaces();
  NearestFaces(NearestFaces&&) noexcept;
  NearestFaces& operator=(NearestFaces&&) noexcept;

  /// Calls visit(face, box_distance) for the faces in increasing distance of their box from x
  /// (0 for a box containing x) until it returns false or every face was visited. A face's
  /// distance from x is at least its box's.
  void visit(const double x[3], const std::function<bool(Index, double)>& visit) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace mortise::mortar
