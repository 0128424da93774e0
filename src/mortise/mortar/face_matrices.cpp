// GCC 12 reports false "maybe-uninitialized" warnings inside Eigen for the AD scalar's
// fixed-capacity derivative vectors (it cannot bound their runtime size).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "mortise/mortar/face_matrices.h"

#include <algorithm>

#include <Eigen/Cholesky>

#include "mortise/base/error.h"

namespace mortise::mortar {
namespace {

using Matrix = FaceMatrix<double>;

/// W with A' = W A (identity when nothing is removed).
Matrix modification_matrix(fem::CellType type, MultiplierKind kind, NodeMask removed,
                           BoundaryDistribution distribution,
                           std::span<const double> node_integrals, FaceModification& status) {
  const int n = fem::n_nodes(type);
  MultiplierBasis<double> w{type, kind, Matrix::Identity(n, n)};
  status = modify_basis(w, removed, distribution, node_integrals);
  return w.coefficients;
}

/// Values of the summed integrals.
struct Sums {
  Matrix Q;
  FaceVector<double> S;
  bool with_gap = false;
};

/// A (before the modification) and Q^-1 from Q; false if Q is not positive definite.
bool coefficients(MultiplierKind kind, const Matrix& Q, Matrix& A, Matrix& Q_inverse) {
  const int n = static_cast<int>(Q.rows());
  if (kind == MultiplierKind::standard) {
    A = Matrix::Identity(n, n);
    return true;
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(Q);
  if (llt.info() != Eigen::Success) return false;
  Q_inverse = llt.solve(Eigen::MatrixXd::Identity(n, n));
  A = (Q * FaceVector<double>::Ones(n)).asDiagonal() * Q_inverse;
  return true;
}

/// Status from the coverage; true if the face contributes.
bool covered(double covered_area, double face_area, double sliver_fraction, FaceMatrices& out) {
  out.covered_area = covered_area;
  if (!(covered_area > 0.0)) {
    out.status = FaceStatus::uncovered;
    return false;
  }
  if (covered_area < sliver_fraction * face_area) {
    out.status = FaceStatus::sliver;
    return false;
  }
  return true;
}

void zero_outputs(int n, std::span<const int> master_nodes, bool with_gap, FaceMatrices& out) {
  out.n = n;
  out.A = Matrix::Zero(n, n);
  out.D = Matrix::Zero(n, n);
  out.M.resize(master_nodes.size());
  for (std::size_t p = 0; p < master_nodes.size(); ++p)
    out.M[p] = CouplingMatrix<double>::Zero(n, master_nodes[p]);
  out.gap = FaceVector<double>::Zero(with_gap ? n : 0);
  out.n_variables = 0;
  out.dD.clear();
  out.dM.clear();
  out.dgap.clear();
  out.n_rows = 0;
  out.dMz.clear();
}

/// Removes the (round-off) kept-kept off-diagonal entries of a dual D.
template <typename MatrixType>
void clean_dual_diagonal(NodeMask removed, MatrixType& D) {
  for (int j = 0; j < D.rows(); ++j)
    for (int k = 0; k < D.cols(); ++k)
      if (j != k && !((removed >> k) & 1u)) D(j, k) = 0.0;
}

/// What the derivative products of face_matrices read (the summed integrals' values and
/// derivatives, the coefficients).
struct DerivativeInputs {
  std::span<const PairIntegrals<AD>> pairs;
  std::span<const int> master_nodes;
  std::span<const int> local_of;  ///< per pair and master slot: the pair's local node or -1
  int n_slots;
  NodeMask removed;
  std::span<const double> dQ, dS;
  const Matrix &Q, &A, &Q_inverse, &W;  ///< A before the modification W
  std::span<const CouplingMatrix<double>> R;
  const FaceVector<double>& S;
  bool with_gap, dual;
  const LinearContraction* contraction;  ///< rows z_a, or null
};

/// Per face variable: dA' = W (diag(dQ 1) - A dQ) Q^-1 (dual) or 0 (standard), then
/// dD = dA' Q + A' dQ, dM_p = dA' R_p + A' dR_p, dgap = dA' S + A' dS. N: the slave node count
/// at compile time (fixed-size products) or Eigen::Dynamic.
template <int N>
void derivative_products(const DerivativeInputs& in, FaceMatrices& out) {
  constexpr int cap = N == Eigen::Dynamic ? fem::max_face_nodes : N;
  using MatN = Eigen::Matrix<double, N, N, Eigen::ColMajor, cap, cap>;
  using VecN = Eigen::Matrix<double, N, 1, Eigen::ColMajor, cap, 1>;
  const int n = out.n;
  const int n2 = n * n;
  const int n_variables = out.n_variables;
  const MatN Q = in.Q, A = out.A, W = in.W;
  const MatN Q_inverse = in.dual ? MatN(in.Q_inverse) : MatN::Zero(n, n);  // dual only
  const MatN A0 = in.A;
  const VecN S = in.with_gap ? VecN(in.S) : VecN::Zero(n);
  const VecN ones = VecN::Ones(n);
  const bool w_identity = W.isIdentity(0.0);  // nothing removed: skip the products with W
  MatN dA(n, n), dQv(n, n), dX(n, n);
  for (int v = 0; v < n_variables; ++v) {
    if (v >= 3 * n && v < 6 * n) {
      // A slave normal: Q and R (hence A, D and M) do not depend on it, only the gap does.
      if (in.with_gap) {
        Eigen::Map<VecN> dg(out.dgap.data() + static_cast<std::size_t>(v) * n, n);
        dg = A * Eigen::Map<const VecN>(in.dS.data() + static_cast<std::size_t>(v) * n, n);
      }
      continue;
    }
    dQv = Eigen::Map<const MatN>(in.dQ.data() + static_cast<std::size_t>(v) * n2, n, n);
    const bool q_moves = dQv.cwiseAbs().maxCoeff() != 0.0;
    if (in.dual && q_moves) {
      MatN inner = -A0 * dQv;
      inner.diagonal() += dQv * ones;
      if (w_identity)
        dA = inner * Q_inverse;
      else
        dA = (W * inner) * Q_inverse;
    } else {
      dA.setZero();
    }
    dX = dA * Q + A * dQv;
    if (in.dual) clean_dual_diagonal(in.removed, dX);
    std::copy(dX.data(), dX.data() + n2, out.dD.data() + static_cast<std::size_t>(v) * n2);
    if (in.contraction != nullptr) {
      // d(z_a^T M_p) = (z_a^T dA') R_p + d(Rz_p)_a.
      const int n_c = in.contraction->n_rows;
      double zdA[3][fem::max_face_nodes];
      for (int a = 0; a < n_c; ++a)
        for (int k = 0; k < n; ++k) {
          double t = 0.0;
          for (int j = 0; j < n; ++j) t += in.contraction->y[a * n + j] * dA(j, k);
          zdA[a][k] = t;
        }
      for (std::size_t p = 0; p < in.pairs.size(); ++p) {
        const int nm = in.master_nodes[p];
        double* dMz = out.dMz[p].data() + static_cast<std::size_t>(v) * nm * n_c;
        int local = v;
        if (v >= 6 * n) {
          const int l = in.local_of[p * in.n_slots + (v - 6 * n) / 3];
          local = l < 0 ? -1 : 3 * n + 3 * l + (v - 6 * n) % 3;
        }
        for (int l = 0; l < nm; ++l)
          for (int a = 0; a < n_c; ++a) {
            double t = 0.0;
            for (int k = 0; k < n; ++k) t += zdA[a][k] * in.R[p](k, l);
            if (local >= 0) t += derivative(in.pairs[p].Rz(a, l), local);
            dMz[l * n_c + a] = t;
          }
      }
    }
    for (std::size_t p = 0; p < in.pairs.size() && in.contraction == nullptr; ++p) {
      const int nm = in.master_nodes[p];
      Eigen::Map<CouplingMatrix<double>> dM(out.dM[p].data() + static_cast<std::size_t>(v) * n * nm,
                                            n, nm);
      dM = dA * in.R[p];
      // dR_p for this variable: its pair-local AD index (-1: not a variable of pair p).
      int local = v;
      if (v >= 6 * n) {
        const int l = in.local_of[p * in.n_slots + (v - 6 * n) / 3];
        if (l < 0) continue;
        local = 3 * n + 3 * l + (v - 6 * n) % 3;
      }
      for (int l = 0; l < nm; ++l)
        for (int i = 0; i < n; ++i) {
          const AD& r = in.pairs[p].R(i, l);
          if (local >= r.derivatives().size()) continue;
          const double dr = r.derivatives()[local];
          if (dr != 0.0) dM.col(l) += A.col(i) * dr;
        }
    }
    if (in.with_gap) {
      Eigen::Map<VecN> dg(out.dgap.data() + static_cast<std::size_t>(v) * n, n);
      dg = dA * S + A * Eigen::Map<const VecN>(in.dS.data() + static_cast<std::size_t>(v) * n, n);
    }
  }
}

}  // namespace

bool face_coefficients(fem::CellType type, const FaceMatrix<double>& Q, NodeMask removed,
                       double face_area, const FaceMatricesOptions& options,
                       FaceMatrix<double>& A) {
  FaceMatrices status;
  const Matrix W = modification_matrix(type, options.kind, removed, options.distribution, {},
                                       status.modification);
  if (!covered(Q.sum(), face_area, options.sliver_fraction, status)) return false;
  if (status.modification == FaceModification::all_removed) return false;
  Matrix A0, Q_inverse;
  if (!coefficients(options.kind, Q, A0, Q_inverse)) return false;
  A = W * A0;
  return true;
}

void face_matrices(fem::CellType type, std::span<const PairIntegrals<double>> pairs,
                   NodeMask removed, double face_area, const FaceMatricesOptions& options,
                   FaceMatrices& out, std::span<const double> node_integrals) {
  const int n = fem::n_nodes(type);
  thread_local std::vector<int> master_nodes;  // scratch, reused (no allocation per face)
  master_nodes.clear();
  for (const auto& p : pairs) master_nodes.push_back(static_cast<int>(p.R.cols()));
  const bool with_gap = !pairs.empty() && pairs[0].S.size() > 0;
  zero_outputs(n, master_nodes, with_gap, out);
  Matrix Q = Matrix::Zero(n, n);
  FaceVector<double> S = FaceVector<double>::Zero(n);
  for (const auto& p : pairs) {
    Q += p.Q;
    if (with_gap) S += p.S;
  }
  const Matrix W = modification_matrix(type, options.kind, removed, options.distribution,
                                       node_integrals, out.modification);
  if (!covered(Q.sum(), face_area, options.sliver_fraction, out)) return;
  if (out.modification == FaceModification::all_removed) {
    out.status = FaceStatus::all_removed;
    return;
  }
  Matrix A, Q_inverse;
  if (!coefficients(options.kind, Q, A, Q_inverse)) {
    out.status = FaceStatus::sliver;
    return;
  }
  out.status = FaceStatus::ok;
  out.A = W * A;
  out.D = out.A * Q;
  if (options.kind == MultiplierKind::dual) clean_dual_diagonal(removed, out.D);
  for (std::size_t p = 0; p < pairs.size(); ++p) out.M[p] = out.A * pairs[p].R;
  if (with_gap) out.gap = out.A * S;
}

void face_matrices(fem::CellType type, std::span<const PairIntegrals<AD>> pairs,
                   std::span<const int> master_nodes, NodeMask removed, double face_area,
                   const FaceMatricesOptions& options, FaceMatrices& out,
                   std::span<const int> master_slots, const LinearContraction* contraction) {
  MORTISE_CHECK(options.distribution == BoundaryDistribution::uniform,
                "face_matrices: derivatives need the uniform boundary distribution");
  const int n = fem::n_nodes(type);
  const bool with_gap = !pairs.empty() && pairs[0].S.size() > 0;
  zero_outputs(n, master_nodes, with_gap, out);
  // The face's variable space: slave x, slave normals, then the master nodes' slots.
  // Scratch reused from face to face (no allocation per face once grown).
  thread_local std::vector<int> slot_begin, slots, local_of;
  thread_local std::vector<double> dQ, dS;
  thread_local std::vector<CouplingMatrix<double>> R;
  slot_begin.resize(pairs.size() + 1);
  slot_begin[0] = 0;
  for (std::size_t p = 0; p < pairs.size(); ++p)
    slot_begin[p + 1] = slot_begin[p] + master_nodes[p];
  slots.resize(static_cast<std::size_t>(slot_begin.back()));
  int n_slots = 0;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    slots[i] = master_slots.empty() ? static_cast<int>(i) : master_slots[i];
    n_slots = std::max(n_slots, slots[i] + 1);
  }
  MORTISE_ASSERT(master_slots.empty() || master_slots.size() == slots.size(),
                 "face_matrices: one slot per pair master node");
  // Per pair and slot: the pair's local master node there, or -1.
  local_of.assign(pairs.size() * static_cast<std::size_t>(n_slots), -1);
  for (std::size_t p = 0; p < pairs.size(); ++p)
    for (int l = 0; l < master_nodes[p]; ++l) local_of[p * n_slots + slots[slot_begin[p] + l]] = l;
  const int n_variables = 6 * n + 3 * n_slots;
  // Pair-local AD index -> face variable.
  const auto face_variable = [&](std::size_t p, int local) {
    const int nm3 = 3 * master_nodes[p];
    if (local < 3 * n) return local;
    if (local < 3 * n + nm3) {
      const int m = local - 3 * n;
      return 6 * n + 3 * slots[slot_begin[p] + m / 3] + m % 3;
    }
    return 3 * n + local - 3 * n - nm3;
  };
  const int n2 = n * n;
  Matrix Q = Matrix::Zero(n, n);
  FaceVector<double> S = FaceVector<double>::Zero(n);
  dQ.assign(static_cast<std::size_t>(n_variables) * n2, 0.0);
  dS.assign(static_cast<std::size_t>(n_variables) * n, 0.0);
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const PairIntegrals<AD>& pi = pairs[p];
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j) {
        const AD& q = pi.Q(j, k);
        Q(j, k) += q.value();
        for (int d = 0; d < q.derivatives().size(); ++d)
          dQ[static_cast<std::size_t>(face_variable(p, d)) * n2 + j + n * k] += q.derivatives()[d];
      }
    if (!with_gap) continue;
    for (int j = 0; j < n; ++j) {
      const AD& s = pi.S(j);
      S(j) += s.value();
      for (int d = 0; d < s.derivatives().size(); ++d)
        dS[static_cast<std::size_t>(face_variable(p, d)) * n + j] += s.derivatives()[d];
    }
  }
  const Matrix W =
      modification_matrix(type, options.kind, removed, options.distribution, {}, out.modification);
  if (!covered(Q.sum(), face_area, options.sliver_fraction, out)) return;
  if (out.modification == FaceModification::all_removed) {
    out.status = FaceStatus::all_removed;
    return;
  }
  Matrix A, Q_inverse;
  if (!coefficients(options.kind, Q, A, Q_inverse)) {
    out.status = FaceStatus::sliver;
    return;
  }
  out.status = FaceStatus::ok;
  out.A = W * A;
  out.D = out.A * Q;
  if (options.kind == MultiplierKind::dual) clean_dual_diagonal(removed, out.D);
  R.resize(pairs.size());
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    R[p].resize(n, master_nodes[p]);
    for (int l = 0; l < master_nodes[p]; ++l)
      for (int j = 0; j < n; ++j) R[p](j, l) = pairs[p].R(j, l).value();
    out.M[p] = out.A * R[p];
  }
  if (with_gap) out.gap = out.A * S;

  // dA' = W (diag(dQ 1) - A dQ) Q^-1 (dual) or 0 (standard), then the products.
  out.n_variables = n_variables;
  out.dD.assign(static_cast<std::size_t>(n_variables) * n2, 0.0);
  if (contraction != nullptr) {
    out.n_rows = contraction->n_rows;
    out.dMz.resize(pairs.size());
    for (std::size_t p = 0; p < pairs.size(); ++p)
      out.dMz[p].assign(static_cast<std::size_t>(n_variables) * master_nodes[p] * out.n_rows, 0.0);
  } else {
    out.dM.resize(pairs.size());
    for (std::size_t p = 0; p < pairs.size(); ++p)
      out.dM[p].assign(static_cast<std::size_t>(n_variables) * n * master_nodes[p], 0.0);
  }
  if (with_gap) out.dgap.assign(static_cast<std::size_t>(n_variables) * n, 0.0);
  const DerivativeInputs in{pairs,
                            master_nodes,
                            local_of,
                            n_slots,
                            removed,
                            dQ,
                            dS,
                            Q,
                            A,
                            Q_inverse,
                            W,
                            R,
                            S,
                            with_gap,
                            options.kind == MultiplierKind::dual,
                            contraction};
  // Fixed-size kernels for the linear faces (tri3, quad4), dynamic ones otherwise.
  if (n == 4)
    derivative_products<4>(in, out);
  else if (n == 3)
    derivative_products<3>(in, out);
  else
    derivative_products<Eigen::Dynamic>(in, out);
}

}  // namespace mortise::mortar
