#include "mortise/problem/contact_preconditioner.h"

#include <Eigen/Dense>
#include <algorithm>
#include <utility>

#include "mortise/base/error.h"

namespace mortise::problem {

namespace {

/// The normal restricted to the node's free components.
Vec3 free_part(const Vec3& v, const std::array<bool, 3>& free) {
  return Vec3(free[0] ? v[0] : 0.0, free[1] ? v[1] : 0.0, free[2] ? v[2] : 0.0);
}

}  // namespace

bool ContactPreconditioner::setup(const fem::SparseMatrix& K_r, std::vector<Row> rows,
                                  std::span<const char> is_prescribed,
                                  solver::LinearSolver& linear) {
  const Index n = K_r.rows();
  MORTISE_CHECK(K_r.cols() == n && static_cast<Index>(is_prescribed.size()) == n,
                "internal error: contact preconditioner of a {}x{} matrix with {} dof flags",
                K_r.rows(), K_r.cols(), is_prescribed.size());
  // Which dofs the null space touches: the active slave dofs (1) and their masters' (2).
  std::vector<char> role(static_cast<std::size_t>(n), 0);
  for (Row& row : rows)
    for (int c = 0; c < 3; ++c) {
      const Index d = row.dof[c];
      if (role[d] != 0) return false;
      role[d] = 1;
      row.frame.free[c] = row.frame.free[c] && !is_prescribed[d];
    }
  for (const Row& row : rows)
    for (const auto& [dofs, w] : row.masters)
      for (Index d : dofs) {
        if (role[d] == 1) return false;
        role[d] = 2;
      }
  // Per node: n_F and the map from its rows to its force.
  std::vector<Mat3> force_map;
  force_map.reserve(rows.size());
  for (const Row& row : rows) {
    const Vec3 nF = free_part(row.frame.n, row.frame.free);
    if (!row.frame.free[row.frame.slot[0]] || nF.squaredNorm() < 0.1) return false;
    Mat3 A = Mat3::Zero();
    for (int a = 1; a <= 2; ++a) {
      const int c = row.frame.slot[a];
      if (row.frame.free[c])
        A.row(c) = free_part(a == 1 ? row.frame.t1 : row.frame.t2, row.frame.free).transpose();
      else
        A(c, c) = 1.0;  // a prescribed row: the force component is the row's value
    }
    A.row(row.frame.slot[0]) = nF.transpose();  // no force along the constraint (lambda takes it)
    const Eigen::FullPivLU<Mat3> lu(A);
    if (lu.rcond() < 1e-8) return false;
    force_map.push_back(lu.inverse());
  }
  // Delta: (P u)_j = u_j - n_F (n_F . u_j) / |n_F|^2 + n_F sum_m w_m n_Fm . u_m / |n_F|^2 at the
  // active nodes' free components (n_Fm: the normal at master m's free components).
  std::vector<Eigen::Triplet<double>> t, tn;
  for (const Row& row : rows) {
    const Vec3 nF = free_part(row.frame.n, row.frame.free);
    const Vec3 e = nF / nF.squaredNorm();
    for (int a = 0; a < 3; ++a) {
      if (e[a] == 0.0) continue;
      for (int b = 0; b < 3; ++b)
        if (nF[b] != 0.0) {
          t.emplace_back(row.dof[a], row.dof[b], -e[a] * nF[b]);
          tn.emplace_back(row.dof[a], row.dof[b], e[a] * nF[b]);
        }
      for (const auto& [dofs, w] : row.masters)
        for (int b = 0; b < 3; ++b)
          if (!is_prescribed[dofs[b]] && w * row.frame.n[b] != 0.0)
            t.emplace_back(row.dof[a], dofs[b], e[a] * w * row.frame.n[b]);
    }
  }
  Delta_.resize(n, n);
  Delta_.setFromTriplets(t.begin(), t.end());
  Delta_.makeCompressed();
  Delta_t_ = Delta_.transpose();
  // P^T K P + N = K + Y, Y = K Delta + Delta^T K + Delta^T K Delta + N (K symmetric), N the
  // dummy normal components' identity.
  const fem::SparseMatrix KD = K_r * Delta_;
  fem::SparseMatrix Y = fem::SparseMatrix(KD.transpose()) + KD + fem::SparseMatrix(Delta_t_ * KD);
  fem::SparseMatrix N(n, n);
  N.setFromTriplets(tn.begin(), tn.end());
  Y += N;
  Y.makeCompressed();
  fem::sum_in_growing_pattern(pattern_, K_r, Y, S_);
  // Prescribed rows and columns: the identity (P is the identity there).
  const int* outer = S_.outerIndexPtr();
  const int* inner = S_.innerIndexPtr();
  double* values = S_.valuePtr();
  for (Index j = 0; j < n; ++j)
    for (int p = outer[j]; p < outer[j + 1]; ++p)
      if (is_prescribed[j] || is_prescribed[inner[p]]) values[p] = inner[p] == j ? 1.0 : 0.0;
  linear.factorize(S_, true);
  K_r_ = &K_r;
  linear_ = &linear;
  rows_ = std::move(rows);
  force_map_ = std::move(force_map);
  prescribed_.assign(is_prescribed.begin(), is_prescribed.end());
  return true;
}

void ContactPreconditioner::apply(const fem::Vector& r, fem::Vector& y) const {
  MORTISE_ASSERT(linear_ != nullptr && r.size() == K_r_->rows(),
                 "contact preconditioner applied before its set-up");
  // A force f with L f = r on the rows that keep forces (the node's tangential rows, its
  // masters' rows and all others), and the particular solution u_0 of the gap rows.
  f_ = r;
  u0_.setZero(r.size());
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    const Row& row = rows_[k];
    Vec3 rhs(r[row.dof[0]], r[row.dof[1]], r[row.dof[2]]);
    rhs[row.frame.slot[0]] = 0.0;
    const Vec3 f = force_map_[k] * rhs;
    const Vec3 nF = free_part(row.frame.n, row.frame.free);
    const double gamma = r[row.dof[row.frame.slot[0]]] / row.frame.gap_scale;
    for (int c = 0; c < 3; ++c) {
      f_[row.dof[c]] = f[c];
      u0_[row.dof[c]] = nF[c] * gamma / nF.squaredNorm();
    }
    for (const auto& [dofs, w] : row.masters)
      for (int c = 0; c < 3; ++c)
        if (row.frame.free[c] && !prescribed_[dofs[c]]) f_[dofs[c]] -= w * f[c];
  }
  // P^T (f - K u_0) (u_0 vanishes at the prescribed dofs; their rows of K are the identity).
  w_ = *K_r_ * u0_;
  for (Index d = 0; d < w_.size(); ++d)
    if (prescribed_[d]) w_[d] = 0.0;
  w_ = f_ - w_;
  const fem::Vector rhs = w_ + Delta_t_ * w_;
  linear_->solve(rhs, v_);
  y = v_ + Delta_ * v_ + u0_;
}

}  // namespace mortise::problem
