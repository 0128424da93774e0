#pragma once
// The whole-interface integration pipeline: search (candidate pairs by bounding boxes) ->
// segment-based integration of every candidate pair -> the integration points grouped by slave
// face. Used by mesh tying (reference configuration), contact (current configuration),
// benchmarks and tests alike.
#include <span>
#include <vector>

#include "mortise/mortar/face.h"
#include "mortise/mortar/search.h"
#include "mortise/mortar/segment_integration.h"

namespace mortise::mortar {

/// The integration points of one slave/master face pair.
struct PairPoints {
  Index slave_face = 0;   ///< index into the slave faces
  Index master_face = 0;  ///< index into the master faces
  std::span<const MortarPoint<double>> points;
};

struct InterfacePointsOptions {
  SegmentOptions segment;
  SearchOptions search;
  /// Skip pairs whose faces do not face each other (slave normal . master normal >= 0 at the
  /// face centres): the back side of a master body is never a partner (contact).
  bool opposing_only = false;
  /// With opposing_only: pairs are kept when n_s . n_m < -opposing_limit (face-centre normals);
  /// contact uses 0.1 (faces more than about 96 degrees apart), so that faces meeting at a
  /// right angle (the sides of two touching edges) are not paired.
  double opposing_limit = 0.0;
};

struct InterfaceStatistics {
  Index candidates = 0;           ///< pairs found by the search
  Index overlapping = 0;          ///< pairs with integration points
  Index projection_failures = 0;  ///< pairs where some points could not be projected
  Index degenerate = 0;           ///< pairs skipped as degenerate
};

/// All points of an interface. `pairs` are sorted by (slave face, master face) and view
/// `storage`; face_pairs(f) gives the pairs of slave face f.
struct InterfacePoints {
  std::vector<MortarPoint<double>> storage;
  std::vector<PairPoints> pairs;
  std::vector<Index> face_begin;  ///< per slave face + 1: first pair of the face (CSR)
  InterfaceStatistics statistics;

  std::span<const PairPoints> face_pairs(Index slave_face) const {
    return {pairs.data() + face_begin[slave_face],
            static_cast<std::size_t>(face_begin[slave_face + 1] - face_begin[slave_face])};
  }
};

/// Runs the pipeline on `coordinates` (3 per node). Throws mortise::Error only for an internal
/// failure (an integration buffer too small).
InterfacePoints integrate_interface(std::span<const FaceNodes> slave_faces,
                                    std::span<const FaceNodes> master_faces,
                                    std::span<const double> coordinates,
                                    const InterfacePointsOptions& options = {});

/// The same into `out` (overwritten; its storage keeps its memory, for callers that integrate
/// the same interface repeatedly). `overlap_only` (empty, or one flag per slave face): for a
/// flagged face only which pairs overlap is needed (the caller integrates them itself): its
/// pairs are listed without points, every pair with an integration cell (count_cells; no
/// projections, so projection failures are not counted for them). `slaves`: only these slave
/// faces are searched and integrated (the others have no pairs; the statistics count these).
void integrate_interface(std::span<const FaceNodes> slave_faces,
                         std::span<const FaceNodes> master_faces,
                         std::span<const double> coordinates, const InterfacePointsOptions& options,
                         InterfacePoints& out, std::span<const char> overlap_only = {},
                         FaceRange slaves = {});

/// The cell-rule degree that integrates D and M exactly on flat faces with affine
/// parametrisation: deg(Phi) + max(deg N_slave, deg N_master), at least 5 (tri3/quad4 5, quad8 6,
/// quad9 8).
int exact_cell_degree(std::span<const FaceNodes> slave_faces,
                      std::span<const FaceNodes> master_faces);

/// Normal of a face at its parameter centre.
Vec3 face_centre_normal(const Face<double>& face);

}  // namespace mortise::mortar
