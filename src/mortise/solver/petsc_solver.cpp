#include "mortise/solver/petsc_solver.h"

#include "mortise/base/error.h"

#if MORTISE_HAVE_PETSC
#include <petscksp.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "mortise/base/log.h"
#include "mortise/base/timer.h"
#include "mortise/solver/pattern_record.h"
#include "mortise/solver/petsc_runtime.h"
#include "mortise/solver/processes.h"
#endif

namespace mortise::solver {

#if MORTISE_HAVE_PETSC

namespace {

using petsc::check;

std::string_view reason_name(KSPConvergedReason reason) {
  const char* s = KSPConvergedReasons[reason];
  return s ? s : "unknown";
}

}  // namespace

struct PetscSolver::Impl {
  LinearSolverSettings settings;
  PetscOptions options = nullptr;  ///< this solver's own options database
  KSP ksp = nullptr;
  Mat A = nullptr;
  Vec b = nullptr, x = nullptr;
  PatternRecord pattern;
  std::vector<int> csr_to_csc;  ///< entry k of A's rows -> its position in the CSC input
  /// The arrays of the input matrix A is a view of (share_matrix), null if A is a copy.
  struct {
    const int* outer = nullptr;
    const int* inner = nullptr;
    const double* values = nullptr;
  } shared;
  NearNullSpace null_space;
  /// Several processes: A is distributed, this process owns rows [row_begin, row_end); x_all
  /// receives the whole solution (to_all), local_row_ptr / local_cols are A's owned rows.
  bool distributed = false;
  PetscInt row_begin = 0, row_end = 0;
  RowOwnership ownership;  ///< as given (empty: equal contiguous ranges)
  /// PETSc's number of every row, and this process's rows (in PETSc order: petsc_row[
  /// owned_rows[i]] == row_begin + i); on one process of a copied matrix, every row in order.
  std::vector<PetscInt> petsc_row;
  std::vector<Index> owned_rows;
  std::vector<PetscInt> local_row_ptr, local_cols;
  std::vector<PetscScalar> local_values;
  /// Several processes: per entry of the input's column storage, its place in the distributed
  /// matrix's diagonal block (e >= 0: its value array at e), none (e == -1: a row another
  /// process owns), or in the off-diagonal block (e <= -2: at -e - 2). One index per input
  /// entry (no csr_to_csc).
  std::vector<PetscInt> entry_position;
  bool extracted_by_columns = false;  ///< the owned rows were read as columns (symmetric)
  Vec x_all = nullptr;
  VecScatter to_all = nullptr;
  int configured_symmetric = -1;  ///< the symmetry the KSP's types were chosen for
  /// The Krylov tolerances after the user's options (-ksp_rtol, -ksp_atol, -ksp_max_it win).
  PetscReal rtol = 0, atol = 0, dtol = 0;
  PetscInt max_iterations = 0;
  bool options_reported = false;

  ~Impl() {
    if (to_all) VecScatterDestroy(&to_all);
    if (x_all) VecDestroy(&x_all);
    if (x) VecDestroy(&x);
    if (b) VecDestroy(&b);
    if (A) MatDestroy(&A);  // a view of the input matrix frees none of its arrays
    if (ksp) KSPDestroy(&ksp);
    if (options) PetscOptionsDestroy(&options);
  }

  bool iterative() const { return is_iterative(settings.kind); }
  MPI_Comm communicator() const { return distributed ? PETSC_COMM_WORLD : PETSC_COMM_SELF; }

  /// A new PETSc matrix for A's pattern (compressed rows, the same entries).
  void build_matrix(const fem::SparseMatrix& M) {
    const auto n = static_cast<PetscInt>(M.rows());
    number_rows(n, 1);  // one process: every row, in its own order
    extract_owned_rows(M);
    destroy_matrix();
    check(MatCreate(PETSC_COMM_SELF, &A), "MatCreate");
    check(MatSetSizes(A, n, n, n, n), "MatSetSizes");
    const int bs = null_space.block_size;
    if (bs > 1 && n % bs == 0) check(MatSetBlockSize(A, bs), "MatSetBlockSize");
    check(MatSetType(A, MATSEQAIJ), "MatSetType");
    check(MatSeqAIJSetPreallocationCSR(A, local_row_ptr.data(), local_cols.data(),
                                       local_values.data()),
          "MatSeqAIJSetPreallocationCSR");
    // PETSc holds its own copy now; refresh_values() needs only csr_to_csc.
    local_row_ptr = {};
    local_cols = {};
    local_values = {};
    finish_matrix();
  }

  /// A PETSc matrix on M's own arrays, no copy, for a symmetric M: its compressed columns are
  /// then the compressed rows of M^T = M. M must outlive the solves (LinearSolver's contract).
  void share_matrix(const fem::SparseMatrix& M) {
    const auto n = static_cast<PetscInt>(M.rows());
    destroy_matrix();
    csr_to_csc.clear();
    check(MatCreateSeqAIJWithArrays(PETSC_COMM_SELF, n, n, const_cast<int*>(M.outerIndexPtr()),
                                    const_cast<int*>(M.innerIndexPtr()),
                                    const_cast<double*>(M.valuePtr()), &A),
          "MatCreateSeqAIJWithArrays");
    const int bs = null_space.block_size;
    if (bs > 1 && n % bs == 0) check(MatSetBlockSize(A, bs), "MatSetBlockSize");
    shared = {M.outerIndexPtr(), M.innerIndexPtr(), M.valuePtr()};
    finish_matrix();
  }

  /// Whether A is a view of M's arrays.
  bool shares(const fem::SparseMatrix& M) const {
    return shared.outer == M.outerIndexPtr() && shared.inner == M.innerIndexPtr() &&
           shared.values == M.valuePtr();
  }

  void destroy_matrix() {
    if (to_all) check(VecScatterDestroy(&to_all), "VecScatterDestroy");
    if (x_all) check(VecDestroy(&x_all), "VecDestroy");
    if (A) check(MatDestroy(&A), "MatDestroy");
    if (b) check(VecDestroy(&b), "VecDestroy");
    if (x) check(VecDestroy(&x), "VecDestroy");
    shared = {};
  }

  void finish_matrix() {
    attach_null_space();
    check(MatCreateVecs(A, &x, &b), "MatCreateVecs");
    check(KSPSetOperators(ksp, A, A), "KSPSetOperators");
  }

  /// Several processes: PETSc's numbering of M's n rows, from `ownership` or (without one)
  /// equal contiguous ranges of whole blocks of `bs` rows.
  void number_rows(PetscInt n, int bs) {
    const int ranks = process_count(), rank = process_rank();
    std::vector<int> owner;
    int owner_bs = bs;
    if (ownership.owner.empty()) {
      const PetscInt blocks = n / bs;
      owner.resize(static_cast<std::size_t>(blocks));
      for (int p = 0; p < ranks; ++p)
        for (PetscInt k = blocks * p / ranks; k < blocks * (p + 1) / ranks; ++k)
          owner[static_cast<std::size_t>(k)] = p;
    } else {
      owner_bs = ownership.block_size;
      MORTISE_CHECK(static_cast<PetscInt>(ownership.owner.size()) * owner_bs == n,
                    "internal error: the row ownership covers {} rows, the matrix has {}",
                    ownership.owner.size() * static_cast<std::size_t>(owner_bs), n);
      owner = ownership.owner;
    }
    std::vector<PetscInt> start(static_cast<std::size_t>(ranks) + 1, 0);
    for (int p : owner) {
      MORTISE_CHECK(p >= 0 && p < ranks, "internal error: rows owned by process {} of {}", p,
                    ranks);
      start[static_cast<std::size_t>(p) + 1] += owner_bs;
    }
    for (int p = 0; p < ranks; ++p) start[p + 1] += start[p];
    std::vector<PetscInt> next(start.begin(), start.end() - 1);
    petsc_row.assign(static_cast<std::size_t>(n), 0);
    owned_rows.clear();
    for (PetscInt k = 0; k < static_cast<PetscInt>(owner.size()); ++k) {
      const int p = owner[static_cast<std::size_t>(k)];
      for (int c = 0; c < owner_bs; ++c) {
        const PetscInt row = k * owner_bs + c;
        petsc_row[static_cast<std::size_t>(row)] = next[p]++;
        if (p == rank) owned_rows.push_back(static_cast<Index>(row));
      }
    }
    row_begin = start[rank];
    row_end = start[rank + 1];
  }

  /// What an extraction keeps besides the structure: `copy` the values, with csr_to_csc
  /// (extracted entry k -> M's entry p) to refresh them; `positions` only entry_position (p -> k,
  /// -1 for entries not extracted), which build_distributed() turns into block positions.
  enum class Extraction { copy, positions };
  void start_entry_map(const fem::SparseMatrix& M, std::size_t n_extracted, Extraction e) {
    if (e == Extraction::positions) {
      csr_to_csc = {};
      entry_position.assign(static_cast<std::size_t>(M.nonZeros()), -1);
    } else {
      csr_to_csc.assign(n_extracted, 0);
    }
  }
  void map_entry(PetscInt k, int p, Extraction e) {
    if (e == Extraction::positions)
      entry_position[static_cast<std::size_t>(p)] = k;
    else
      csr_to_csc[static_cast<std::size_t>(k)] = p;
  }
  void copy_values(const fem::SparseMatrix& M) {
    local_values.resize(csr_to_csc.size());
    for (std::size_t k = 0; k < csr_to_csc.size(); ++k)
      local_values[k] = M.valuePtr()[csr_to_csc[k]];
  }

  /// This process's rows of M (number_rows()) in compressed rows (local_row_ptr, local_cols with
  /// PETSc's column numbers; with Extraction::copy local_values, and csr_to_csc mapping each
  /// entry to its position in M's column storage), sorted in each row as PETSc stores them.
  void extract_owned_rows(const fem::SparseMatrix& M, Extraction e = Extraction::copy) {
    const auto n = static_cast<PetscInt>(M.cols());
    const int* outer = M.outerIndexPtr();
    const int* inner = M.innerIndexPtr();
    std::vector<PetscInt> local(static_cast<std::size_t>(n), -1);
    for (std::size_t i = 0; i < owned_rows.size(); ++i)
      local[static_cast<std::size_t>(owned_rows[i])] = static_cast<PetscInt>(i);
    const auto n_local = static_cast<PetscInt>(owned_rows.size());
    local_row_ptr.assign(static_cast<std::size_t>(n_local) + 1, 0);
    for (PetscInt j = 0; j < n; ++j)
      for (int p = outer[j]; p < outer[j + 1]; ++p)
        if (local[inner[p]] >= 0) ++local_row_ptr[local[inner[p]] + 1];
    for (PetscInt i = 0; i < n_local; ++i) local_row_ptr[i + 1] += local_row_ptr[i];
    const auto nnz = static_cast<std::size_t>(local_row_ptr.back());
    local_cols.assign(nnz, 0);
    start_entry_map(M, nnz, e);
    // The columns visited in PETSc's order, so that each row's entries come out sorted.
    std::vector<PetscInt> column_of(static_cast<std::size_t>(n));
    for (PetscInt j = 0; j < n; ++j) column_of[petsc_row[static_cast<std::size_t>(j)]] = j;
    std::vector<PetscInt> next(local_row_ptr.begin(), local_row_ptr.end() - 1);
    for (PetscInt jp = 0; jp < n; ++jp) {
      const PetscInt j = column_of[static_cast<std::size_t>(jp)];
      for (int p = outer[j]; p < outer[j + 1]; ++p)
        if (const PetscInt i = local[inner[p]]; i >= 0) {
          const PetscInt k = next[i]++;
          local_cols[k] = jp;
          map_entry(k, p, e);
        }
    }
    if (e == Extraction::copy) copy_values(M);
  }

  /// extract_owned_rows() of a symmetric M, read as its columns (row i is column i, contiguous in
  /// M's storage): a distributed assembly may complete only those (LinearSolver::
  /// set_row_ownership).
  void extract_owned_columns(const fem::SparseMatrix& M, Extraction e = Extraction::copy) {
    const int* outer = M.outerIndexPtr();
    const int* inner = M.innerIndexPtr();
    const auto n_local = static_cast<PetscInt>(owned_rows.size());
    local_row_ptr.assign(static_cast<std::size_t>(n_local) + 1, 0);
    for (PetscInt i = 0; i < n_local; ++i) {
      const auto j = static_cast<std::size_t>(owned_rows[static_cast<std::size_t>(i)]);
      local_row_ptr[i + 1] = local_row_ptr[i] + (outer[j + 1] - outer[j]);
    }
    const auto nnz = static_cast<std::size_t>(local_row_ptr.back());
    local_cols.assign(nnz, 0);
    start_entry_map(M, nnz, e);
    std::vector<std::pair<PetscInt, int>> row;
    for (PetscInt i = 0; i < n_local; ++i) {
      const auto j = static_cast<std::size_t>(owned_rows[static_cast<std::size_t>(i)]);
      row.clear();
      for (int p = outer[j]; p < outer[j + 1]; ++p)
        row.emplace_back(petsc_row[static_cast<std::size_t>(inner[p])], p);
      std::sort(row.begin(), row.end());
      for (std::size_t r = 0; r < row.size(); ++r) {
        local_cols[static_cast<std::size_t>(local_row_ptr[i]) + r] = row[r].first;
        map_entry(local_row_ptr[i] + static_cast<PetscInt>(r), row[r].second, e);
      }
    }
    if (e == Extraction::copy) copy_values(M);
  }

  /// Several processes: a distributed matrix of M's rows, this process's rows of them (whole
  /// nodal blocks), copied. Every process holds M: all of it (the replicated model,
  /// processes.h), or complete in its own rows (a distributed assembly; of a symmetric M, in its
  /// own columns).
  void build_distributed(const fem::SparseMatrix& M, bool symmetric) {
    const auto n = static_cast<PetscInt>(M.rows());
    const int bs =
        (null_space.block_size > 1 && n % null_space.block_size == 0) ? null_space.block_size : 1;
    number_rows(n, bs);
    if (symmetric)
      extract_owned_columns(M, Extraction::positions);
    else
      extract_owned_rows(M, Extraction::positions);
    extracted_by_columns = symmetric;
    const PetscInt n_local = row_end - row_begin;
    destroy_matrix();
    check(MatCreate(PETSC_COMM_WORLD, &A), "MatCreate");
    check(MatSetSizes(A, n_local, n_local, n, n), "MatSetSizes");
    if (bs > 1) check(MatSetBlockSize(A, bs), "MatSetBlockSize");
    check(MatSetType(A, MATMPIAIJ), "MatSetType");
    // The structure only (zeros); refresh_distributed() writes the values.
    check(MatMPIAIJSetPreallocationCSR(A, local_row_ptr.data(), local_cols.data(), nullptr),
          "MatMPIAIJSetPreallocationCSR");
    // Each row's entries are sorted by PETSc's column, and PETSc keeps that order in both
    // blocks (the off-diagonal block's compacted columns follow the global order): an entry's
    // place in its block is its row's start there plus the entries of that block before it.
    // Written over local_cols (PETSc has the structure), in entry_position's code.
    PetscInt diagonal = 0, off_diagonal = 0;
    for (PetscInt i = 0; i + row_begin < row_end; ++i)
      for (PetscInt k = local_row_ptr[i]; k < local_row_ptr[i + 1]; ++k) {
        const bool in_diagonal = local_cols[k] >= row_begin && local_cols[k] < row_end;
        local_cols[k] = in_diagonal ? diagonal++ : -(off_diagonal++) - 2;
      }
    Mat Ad = nullptr, Ao = nullptr;
    check(MatMPIAIJGetSeqAIJ(A, &Ad, &Ao, nullptr), "MatMPIAIJGetSeqAIJ");
    MatInfo info_d, info_o;
    check(MatGetInfo(Ad, MAT_LOCAL, &info_d), "MatGetInfo");
    check(MatGetInfo(Ao, MAT_LOCAL, &info_o), "MatGetInfo");
    MORTISE_CHECK(static_cast<PetscInt>(info_d.nz_used) == diagonal &&
                      static_cast<PetscInt>(info_o.nz_used) == off_diagonal,
                  "internal error: PETSc's distributed matrix holds {} + {} entries, {} + {} given",
                  info_d.nz_used, info_o.nz_used, diagonal, off_diagonal);
    // PETSc holds the structure now; the values go straight into its blocks.
    for (PetscInt& e : entry_position)
      if (e >= 0) e = local_cols[static_cast<std::size_t>(e)];
    local_row_ptr = {};
    local_cols = {};
    refresh_distributed(M);
    finish_matrix();
    check(VecScatterCreateToAll(x, &to_all, &x_all), "VecScatterCreateToAll");
  }

  /// Several processes: M's new values (same pattern) into this process's rows of A, written
  /// into its diagonal and off-diagonal blocks' value arrays.
  void refresh_distributed(const fem::SparseMatrix& M) {
    Mat Ad = nullptr, Ao = nullptr;
    check(MatMPIAIJGetSeqAIJ(A, &Ad, &Ao, nullptr), "MatMPIAIJGetSeqAIJ");
    PetscScalar *ad = nullptr, *ao = nullptr;
    check(MatSeqAIJGetArray(Ad, &ad), "MatSeqAIJGetArray");
    check(MatSeqAIJGetArray(Ao, &ao), "MatSeqAIJGetArray");
    MORTISE_CHECK(static_cast<std::size_t>(M.nonZeros()) == entry_position.size(),
                  "internal error: {} entries for a distributed matrix built from {}", M.nonZeros(),
                  entry_position.size());
    const double* v = M.valuePtr();
    for (std::size_t p = 0; p < entry_position.size(); ++p) {
      const PetscInt e = entry_position[p];
      if (e >= 0)
        ad[e] = v[p];
      else if (e <= -2)
        ao[-e - 2] = v[p];
    }
    check(MatSeqAIJRestoreArray(Ao, &ao), "MatSeqAIJRestoreArray");
    check(MatSeqAIJRestoreArray(Ad, &ad), "MatSeqAIJRestoreArray");
    // The blocks' states changed; an assembly (nothing stashed: no communication of values)
    // increases the distributed matrix's too, so that the KSP sets its preconditioner (or
    // factorisation) up again.
    check(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
    check(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
  }

  /// Copies the values of M (same pattern as A) into A.
  void refresh_values(const fem::SparseMatrix& M) {
    PetscScalar* a = nullptr;
    check(MatSeqAIJGetArray(A, &a), "MatSeqAIJGetArray");
    const double* v = M.valuePtr();
    for (std::size_t k = 0; k < csr_to_csc.size(); ++k) a[k] = v[csr_to_csc[k]];
    check(MatSeqAIJRestoreArray(A, &a), "MatSeqAIJRestoreArray");
  }

  /// The near-null space, orthonormalised, on A (the AMG reads it at set-up).
  void attach_null_space() {
    if (!iterative() || null_space.vectors.empty() || !A) return;
    PetscInt n = 0;
    check(MatGetSize(A, &n, nullptr), "MatGetSize");
    std::vector<fem::Vector> basis;
    for (const fem::Vector& v : null_space.vectors) {
      if (v.size() != n) return;  // stale (another system): none rather than a wrong one
      fem::Vector w = v;
      for (int pass = 0; pass < 2; ++pass)  // modified Gram-Schmidt, twice for orthogonality
        for (const fem::Vector& q : basis) w -= q.dot(w) * q;
      const double norm = w.norm();
      if (norm > 1e-10 * v.norm() && norm > 0) basis.push_back(w / norm);
    }
    std::vector<Vec> vecs(basis.size());
    for (std::size_t k = 0; k < basis.size(); ++k) {
      check(MatCreateVecs(A, &vecs[k], nullptr), "MatCreateVecs");
      PetscInt lo = 0, hi = 0;
      check(VecGetOwnershipRange(vecs[k], &lo, &hi), "VecGetOwnershipRange");
      PetscScalar* a = nullptr;
      check(VecGetArray(vecs[k], &a), "VecGetArray");
      if (distributed)  // this process's rows, in PETSc's order
        for (std::size_t i = 0; i < owned_rows.size(); ++i) a[i] = basis[k][owned_rows[i]];
      else
        std::copy(basis[k].data() + lo, basis[k].data() + hi, a);
      check(VecRestoreArray(vecs[k], &a), "VecRestoreArray");
    }
    MatNullSpace space = nullptr;
    check(MatNullSpaceCreate(communicator(), PETSC_FALSE, static_cast<PetscInt>(vecs.size()),
                             vecs.data(), &space),
          "MatNullSpaceCreate");
    check(MatSetNearNullSpace(A, space), "MatSetNearNullSpace");
    check(MatNullSpaceDestroy(&space), "MatNullSpaceDestroy");
    for (Vec& v : vecs) check(VecDestroy(&v), "VecDestroy");
  }

  /// The KSP's method and preconditioner for a symmetric or non-symmetric matrix, then the
  /// user's options on top.
  void configure(bool symmetric) {
    PC pc = nullptr;
    check(KSPGetPC(ksp, &pc), "KSPGetPC");
    switch (settings.kind) {
      case LinearSolverKind::mumps:
        check(KSPSetType(ksp, KSPPREONLY), "KSPSetType");
        check(PCSetType(pc, symmetric ? PCCHOLESKY : PCLU), "PCSetType");
        check(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS), "PCFactorSetMatSolverType");
        break;
      case LinearSolverKind::gamg:
      case LinearSolverKind::hypre:
        if (symmetric) {
          check(KSPSetType(ksp, KSPCG), "KSPSetType");
        } else {
          check(KSPSetType(ksp, KSPGMRES), "KSPSetType");
          check(KSPGMRESSetRestart(ksp, 100), "KSPGMRESSetRestart");
          check(KSPSetPCSide(ksp, PC_RIGHT), "KSPSetPCSide");  // the true residual's norm
        }
        check(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
        if (settings.kind == LinearSolverKind::gamg) {
          check(PCSetType(pc, PCGAMG), "PCSetType");
        } else {
          check(PCSetType(pc, PCHYPRE), "PCSetType");
          check(PCHYPRESetType(pc, "boomeramg"), "PCHYPRESetType");
        }
        break;
      default:
        throw Error(fmt::format("internal error: {} is not a PETSc solver", name(settings.kind)));
    }
    check(KSPSetTolerances(ksp, settings.rtol, 0.0, PETSC_DEFAULT, settings.max_iterations),
          "KSPSetTolerances");
    check(KSPSetFromOptions(ksp), "KSPSetFromOptions (solver.linear.petsc_options)");
    check(KSPGetTolerances(ksp, &rtol, &atol, &dtol, &max_iterations), "KSPGetTolerances");
    configured_symmetric = symmetric ? 1 : 0;
  }

  /// Options of solver.linear.petsc_options that PETSc did not use (a typo, or one for another
  /// solver type): one warning each, once.
  void report_unused_options() {
    if (options_reported || settings.petsc_options.empty()) return;
    options_reported = true;
    PetscInt n = 0;
    char** names = nullptr;
    char** values = nullptr;
    check(PetscOptionsLeftGet(options, &n, &names, &values), "PetscOptionsLeftGet");
    for (PetscInt i = 0; i < n; ++i)
      log::warning(
          "linear solver: PETSc option -{}{}{} was not used (misspelt, or not one of the "
          "{} solver's options)",
          names[i], values[i] ? " " : "", values[i] ? values[i] : "", name(settings.kind));
    check(PetscOptionsLeftRestore(options, &n, &names, &values), "PetscOptionsLeftRestore");
  }
};

PetscSolver::PetscSolver(const LinearSolverSettings& settings) : impl_(std::make_unique<Impl>()) {
  petsc::ensure_initialized();
  Impl& s = *impl_;
  s.settings = settings;
  check(PetscOptionsCreate(&s.options), "PetscOptionsCreate");
  check(PetscOptionsInsertString(s.options, settings.petsc_options.c_str()),
        "reading solver.linear.petsc_options");
  s.distributed = process_count() > 1;
  check(KSPCreate(s.communicator(), &s.ksp), "KSPCreate");
  check(PetscObjectSetOptions(reinterpret_cast<PetscObject>(s.ksp), s.options),
        "PetscObjectSetOptions");
}

PetscSolver::~PetscSolver() = default;

void PetscSolver::factorize(const fem::SparseMatrix& M, bool symmetric, LinearSolverTimes& times) {
  Impl& s = *impl_;
  MORTISE_CHECK(M.rows() == M.cols(), "internal error: a {}x{} system matrix", M.rows(), M.cols());
  // A symmetric matrix is used in place (its column storage is its row storage); any other is
  // copied into compressed rows.
  // Several processes: each copies its block of rows into the distributed matrix.
  const bool share = symmetric && !s.distributed;
  const bool same = s.A && s.pattern.matches(M) && (share ? s.shares(M) : !s.shared.values) &&
                    (!s.distributed || s.extracted_by_columns == symmetric);
  if (!same) {
    Timer timer;
    if (s.distributed)
      s.build_distributed(M, symmetric);
    else if (share)
      s.share_matrix(M);
    else
      s.build_matrix(M);
    s.pattern.record(M);
    times.symbolic += timer.seconds();
    ++times.n_symbolic;
  } else if (s.distributed) {
    s.refresh_distributed(M);
  } else if (share) {
    // The values changed in place: a get/restore of the array tells PETSc so (its state
    // increases, the preconditioner or factorisation is set up again).
    PetscScalar* a = nullptr;
    check(MatSeqAIJGetArray(s.A, &a), "MatSeqAIJGetArray");
    check(MatSeqAIJRestoreArray(s.A, &a), "MatSeqAIJRestoreArray");
  } else {
    s.refresh_values(M);
  }
  check(MatSetOption(s.A, MAT_SYMMETRIC, symmetric ? PETSC_TRUE : PETSC_FALSE), "MatSetOption");
  if (s.configured_symmetric != (symmetric ? 1 : 0)) s.configure(symmetric);
  Timer timer;
  check(KSPSetUp(s.ksp), "setting up the linear solver");
  PC pc = nullptr;
  check(KSPGetPC(s.ksp, &pc), "KSPGetPC");
  PCFailedReason failed = PC_NOERROR;
  check(PCGetFailedReason(pc, &failed), "PCGetFailedReason");
  times.numeric += timer.seconds();
  ++times.n_numeric;
  s.report_unused_options();
  MORTISE_CHECK(failed == PC_NOERROR,
                "the {}x{} system matrix is singular ({} could not factorise it: {}): a body is "
                "free to move (check its supports) or a constraint is redundant",
                M.rows(), M.cols(), name(s.settings.kind), PCFailedReasons[failed]);
}

void PetscSolver::solve(const fem::Vector& rhs, fem::Vector& sol, double residual_target,
                        LinearSolverTimes& times) {
  Impl& s = *impl_;
  MORTISE_CHECK(s.A, "internal error: PETSc solve before factorize");
  Timer timer;
  sol.setZero(rhs.size());
  check(KSPSetTolerances(s.ksp, s.rtol, std::max(s.atol, 1e-3 * residual_target), s.dtol,
                         s.max_iterations),
        "KSPSetTolerances");
  if (s.distributed) {
    // This process's rows of b in, the whole x out (to every process).
    PetscScalar* a = nullptr;
    check(VecGetArray(s.b, &a), "VecGetArray");
    for (std::size_t i = 0; i < s.owned_rows.size(); ++i) a[i] = rhs[s.owned_rows[i]];
    check(VecRestoreArray(s.b, &a), "VecRestoreArray");
    check(KSPSolve(s.ksp, s.b, s.x), "KSPSolve");
    check(VecScatterBegin(s.to_all, s.x, s.x_all, INSERT_VALUES, SCATTER_FORWARD),
          "VecScatterBegin");
    check(VecScatterEnd(s.to_all, s.x, s.x_all, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
    const PetscScalar* all = nullptr;
    check(VecGetArrayRead(s.x_all, &all), "VecGetArrayRead");
    for (Eigen::Index row = 0; row < rhs.size(); ++row)
      sol[row] = all[s.petsc_row[static_cast<std::size_t>(row)]];
    check(VecRestoreArrayRead(s.x_all, &all), "VecRestoreArrayRead");
  } else {
    check(VecPlaceArray(s.b, const_cast<double*>(rhs.data())), "VecPlaceArray");  // read only
    check(VecPlaceArray(s.x, sol.data()), "VecPlaceArray");
    const PetscErrorCode code = KSPSolve(s.ksp, s.b, s.x);
    VecResetArray(s.b);
    VecResetArray(s.x);
    check(code, "KSPSolve");
  }
  KSPConvergedReason reason = KSP_CONVERGED_ITERATING;
  PetscInt iterations = 0;
  check(KSPGetConvergedReason(s.ksp, &reason), "KSPGetConvergedReason");
  check(KSPGetIterationNumber(s.ksp, &iterations), "KSPGetIterationNumber");
  times.solve += timer.seconds();
  ++times.n_solves;
  if (s.iterative()) times.krylov_iterations += static_cast<int>(iterations);  // not PREONLY
  if (reason >= 0) return;
  if (reason == KSP_DIVERGED_PC_FAILED)
    throw Error(
        fmt::format("the {0}x{0} system matrix is singular ({1} failed): a body is free "
                    "to move (check its supports) or a constraint is redundant",
                    rhs.size(), name(s.settings.kind)));
  PetscReal residual = 0;
  check(KSPGetResidualNorm(s.ksp, &residual), "KSPGetResidualNorm");
  throw Error(fmt::format(
      "linear solver {}: the Krylov iteration did not converge ({}) in {} iterations, residual "
      "{:.3e} of |b| = {:.3e}; raise solver.linear.max_iterations or choose a direct solver "
      "(umfpack, mumps)",
      name(s.settings.kind), reason_name(reason), iterations, residual, rhs.norm()));
}

void PetscSolver::set_near_null_space(NearNullSpace space) {
  impl_->null_space = std::move(space);
  impl_->pattern = {};  // the next factorize() builds a matrix with the space (and block size)
}

void PetscSolver::set_row_ownership(RowOwnership ownership) {
  impl_->ownership = std::move(ownership);
  impl_->pattern = {};  // the next factorize() builds a matrix with these rows
}

std::string_view PetscSolver::backend() const {
  return name(impl_->settings.kind);
}

#else  // no PETSc in this build

struct PetscSolver::Impl {};

PetscSolver::PetscSolver(const LinearSolverSettings& settings) {
  throw Error(fmt::format(
      "linear solver '{}' needs PETSc, and this build of Mortise has none (configured with "
      "MORTISE_WITH_PETSC=OFF, or PETSc was not found): use auto, cholmod or umfpack, or rebuild "
      "with libpetsc-real-dev installed (scripts/setup.sh installs it)",
      name(settings.kind)));
}
PetscSolver::~PetscSolver() = default;
void PetscSolver::factorize(const fem::SparseMatrix&, bool, LinearSolverTimes&) {}
void PetscSolver::solve(const fem::Vector&, fem::Vector&, double, LinearSolverTimes&) {}
void PetscSolver::set_near_null_space(NearNullSpace) {}
void PetscSolver::set_row_ownership(RowOwnership) {}
std::string_view PetscSolver::backend() const {
  return "none";
}

#endif

}  // namespace mortise::solver
