#include "mortise/fem/pattern_sum.h"

#include <algorithm>
#include <cstddef>

#include "mortise/base/error.h"

namespace mortise::fem {

bool has_pattern(const SparseMatrix& S, const Pattern& pattern) {
  if (pattern.empty() || !S.isCompressed() || S.rows() != pattern.rows ||
      S.cols() != pattern.cols || static_cast<std::size_t>(S.nonZeros()) != pattern.inner.size())
    return false;
  return std::equal(pattern.outer.begin(), pattern.outer.end(), S.outerIndexPtr()) &&
         std::equal(pattern.inner.begin(), pattern.inner.end(), S.innerIndexPtr());
}

void adopt_pattern(const Pattern& pattern, SparseMatrix& S) {
  MORTISE_ASSERT(!pattern.empty() && static_cast<Index>(pattern.outer.size()) == pattern.cols + 1,
                 "adopt_pattern: an incomplete pattern");
  S.resize(pattern.rows, pattern.cols);  // keeps the storage's capacity
  S.resizeNonZeros(static_cast<Index>(pattern.inner.size()));
  std::copy(pattern.outer.begin(), pattern.outer.end(), S.outerIndexPtr());
  std::copy(pattern.inner.begin(), pattern.inner.end(), S.innerIndexPtr());
  std::fill(S.valuePtr(), S.valuePtr() + S.nonZeros(), 0.0);
}

void grow_pattern(Pattern& pattern, Index rows, Index cols, const SparseMatrix& A,
                  const SparseMatrix& B) {
  MORTISE_ASSERT(A.isCompressed() && B.isCompressed() && A.rows() <= rows && A.cols() <= cols &&
                     B.rows() == rows && B.cols() == cols,
                 "grow_pattern: compressed matrices that fit the pattern");
  MORTISE_ASSERT(pattern.empty() || (pattern.rows == rows && pattern.cols == cols),
                 "grow_pattern: a pattern of another size");
  Pattern grown;
  grown.rows = rows;
  grown.cols = cols;
  grown.outer.assign(static_cast<std::size_t>(cols) + 1, 0);
  grown.inner.reserve(
      std::max<std::size_t>(pattern.inner.size(), static_cast<std::size_t>(A.nonZeros())) +
      static_cast<std::size_t>(B.nonZeros()));
  const auto column = [](const SparseMatrix& m, Index j) {
    const int* begin = m.innerIndexPtr() + m.outerIndexPtr()[j];
    return std::pair<const int*, const int*>(begin, m.innerIndexPtr() + m.outerIndexPtr()[j + 1]);
  };
  for (Index j = 0; j < cols; ++j) {
    const int* p0 = nullptr;
    const int* p1 = nullptr;
    if (!pattern.empty()) {
      p0 = pattern.inner.data() + pattern.outer[j];
      p1 = pattern.inner.data() + pattern.outer[j + 1];
    }
    auto [a0, a1] = j < A.cols() ? column(A, j) : std::pair<const int*, const int*>();
    auto [b0, b1] = column(B, j);
    // Three sorted lists merged, each row once.
    while (p0 != p1 || a0 != a1 || b0 != b1) {
      int r = static_cast<int>(rows);
      if (p0 != p1) r = std::min(r, *p0);
      if (a0 != a1) r = std::min(r, *a0);
      if (b0 != b1) r = std::min(r, *b0);
      grown.inner.push_back(r);
      if (p0 != p1 && *p0 == r) ++p0;
      if (a0 != a1 && *a0 == r) ++a0;
      if (b0 != b1 && *b0 == r) ++b0;
    }
    grown.outer[j + 1] = static_cast<int>(grown.inner.size());
  }
  pattern = std::move(grown);
}

bool sum_into_pattern(const SparseMatrix& A, const SparseMatrix& B, SparseMatrix& S) {
  MORTISE_ASSERT(A.isCompressed() && B.isCompressed() && S.isCompressed() && A.rows() <= S.rows() &&
                     A.cols() <= S.cols() && B.rows() == S.rows() && B.cols() == S.cols(),
                 "sum_into_pattern: compressed matrices that fit the system");
  const int* s_outer = S.outerIndexPtr();
  const int* s_inner = S.innerIndexPtr();
  double* s_values = S.valuePtr();
  // Adds one compressed column into S's column [begin, end): both sorted, so one forward pass.
  const auto add = [&](const SparseMatrix& m, Index j, int begin, int end) {
    int p = begin;
    for (int q = m.outerIndexPtr()[j]; q < m.outerIndexPtr()[j + 1]; ++q) {
      const int r = m.innerIndexPtr()[q];
      while (p < end && s_inner[p] < r) ++p;
      if (p == end || s_inner[p] != r) return false;
      s_values[p] += m.valuePtr()[q];
    }
    return true;
  };
  const Index n = S.cols();
  int ok = 1;
#pragma omp parallel for schedule(static) reduction(min : ok) if (n > 4096)
  for (Index j = 0; j < n; ++j) {
    const int begin = s_outer[j];
    const int end = s_outer[j + 1];
    std::fill(s_values + begin, s_values + end, 0.0);
    if (j < A.cols() && !add(A, j, begin, end)) ok = 0;
    if (!add(B, j, begin, end)) ok = 0;
  }
  return ok != 0;
}

void sum_in_growing_pattern(Pattern& pattern, const SparseMatrix& A, const SparseMatrix& B,
                            SparseMatrix& S) {
  if (!pattern.empty() && (pattern.rows != B.rows() || pattern.cols != B.cols())) pattern = {};
  if (!has_pattern(S, pattern)) {
    if (pattern.empty()) grow_pattern(pattern, B.rows(), B.cols(), A, B);
    adopt_pattern(pattern, S);
  }
  if (sum_into_pattern(A, B, S)) return;
  grow_pattern(pattern, B.rows(), B.cols(), A, B);
  adopt_pattern(pattern, S);
  [[maybe_unused]] const bool fits = sum_into_pattern(A, B, S);
  MORTISE_ASSERT(fits, "the grown pattern holds A + B");
}

}  // namespace mortise::fem
