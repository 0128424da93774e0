#pragma once
// One slave face's mortar matrices from the pair integrals of all master faces it overlaps
// (pair_integrals.h), optionally with their derivatives:
//   dual:     A = diag(Q 1) Q^-1 with Q = sum over pairs of Q_p: the CONSISTENT dual basis,
//             biorthogonal to Ntilde in exactly the measure D and M are integrated in (the same
//             points, whatever the coverage or curvature; Cichosz & Bischoff 2011, Popp et al.
//             2013), so D is diagonal to round-off with D_jj = int_covered Ntilde_j;
//   standard: A = I;
//   then the crosspoint / edge modification A' = W A (boundary_modification.h) and
//   D = A' Q, M_p = A' R_p (one block per pair), weighted gap = A' S.
// A face covered over less than `sliver_fraction` of its area contributes nothing (its Q is too
// ill-conditioned for a dual basis; the effect on D is below that fraction).
//
// Derivatives are dense over the face's variable space: [slave coordinates (3 n) | slave
// normals (3 n) | master coordinates of pair 0 (3 n_m0) | pair 1 | ...] (or of the face's
// distinct master nodes, see master_slots below), from pair integrals
// computed in AD with the pair layout of ad.h / pair_integrals.h.
#include <span>
#include <vector>

#include "mortise/mortar/boundary_modification.h"
#include "mortise/mortar/pair_integrals.h"

namespace mortise::mortar {

struct FaceMatricesOptions {
  MultiplierKind kind = MultiplierKind::dual;
  BoundaryDistribution distribution = BoundaryDistribution::uniform;
  double sliver_fraction = 1e-6;
};

enum class FaceStatus : unsigned char {
  ok,
  uncovered,    ///< no integration points: the face contributes nothing
  sliver,       ///< covered area below sliver_fraction of the face: contributes nothing
  all_removed,  ///< every node lost its multiplier (modification): contributes nothing
};

struct FaceMatrices {
  int n = 0;  ///< slave face nodes
  FaceStatus status = FaceStatus::uncovered;
  FaceModification modification = FaceModification::unchanged;
  double covered_area = 0.0;              ///< sum of the weights
  FaceMatrix<double> A;                   ///< multiplier coefficients after the modification
  FaceMatrix<double> D;                   ///< n x n
  std::vector<CouplingMatrix<double>> M;  ///< per pair, n x n_m
  FaceVector<double> gap;                 ///< n, empty without normals

  // Derivatives (empty unless computed with them): entry (i) of a matrix X for variable v is
  // dX[v * X.size() + i] (column-major i).
  int n_variables = 0;
  std::vector<double> dD;
  std::vector<std::vector<double>> dM;  ///< empty when contracted
  std::vector<double> dgap;
  /// Contracted (pair integrals with Rz, rows z_a): per pair, d(z_a^T M_p)_l for variable v at
  /// (v * n_m + l) * n_rows + a; dM is then not computed.
  int n_rows = 0;
  std::vector<std::vector<double>> dMz;
};

/// Values only. `pairs`: the face's pair integrals (any order; M follows it). `removed`: mask of
/// local nodes without multiplier; `face_area`: the slave face's area (for the sliver test);
/// `node_integrals` (int Ntilde_i over the whole face) only for BoundaryDistribution::by_integral.
void face_matrices(fem::CellType type, std::span<const PairIntegrals<double>> pairs,
                   NodeMask removed, double face_area, const FaceMatricesOptions& options,
                   FaceMatrices& out, std::span<const double> node_integrals = {});

/// With derivatives: `pairs` computed in AD with the pair layout, `master_nodes[p]` the node
/// count of pair p's master face. BoundaryDistribution::by_integral is not supported here.
/// `master_slots` (optional): per pair p, per master node l (concatenated in pair order), the
/// node's slot among the face's distinct master nodes; the variable space then has one block
/// per slot instead of one per pair ([slave x | slave normals | slot 0 | slot 1 | ...]), so
/// master nodes shared by neighbouring master faces are one variable. Empty: one slot per pair
/// node (the layout above).
void face_matrices(fem::CellType type, std::span<const PairIntegrals<AD>> pairs,
                   std::span<const int> master_nodes, NodeMask removed, double face_area,
                   const FaceMatricesOptions& options, FaceMatrices& out,
                   std::span<const int> master_slots = {},
                   const LinearContraction* contraction = nullptr);

/// `contraction` above: the pairs come from pair_integrals_linear contracted with y_a = A'^T z_a
/// (A' from face_coefficients), and `contraction` holds the rows z_a (n_rows x n): then only
/// z_a^T dM_p is formed (dMz), from z_a^T dA' R_p + d(Rz_p).

/// The multiplier coefficients A' = W A that face_matrices computes from the summed Q (values)
/// of the face's pairs (the same operations); false if the face contributes nothing.
bool face_coefficients(fem::CellType type, const FaceMatrix<double>& Q, NodeMask removed,
                       double face_area, const FaceMatricesOptions& options, FaceMatrix<double>& A);

}  // namespace mortise::mortar
