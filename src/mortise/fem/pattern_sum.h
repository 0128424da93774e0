#pragma once
// A system matrix whose pattern is kept between assemblies while its values are rewritten as
// the sum of a large matrix with a fixed pattern (the structure's tangent) and a small one
// whose pattern follows the state (contact terms, constraint blocks).
//
// The pattern only grows (the union of every pattern seen), so the linear solver can reuse its
// symbolic analysis once it has settled, and an assembly neither allocates nor copies the
// large matrix: one pass over the system's columns writes A + B into it.
#include <vector>

#include "mortise/base/types.h"
#include "mortise/fem/sparsity.h"

namespace mortise::fem {

/// The structure of a compressed-column matrix, without values: rows of each column strictly
/// increasing.
struct Pattern {
  Index rows = 0, cols = 0;
  std::vector<int> outer, inner;
  bool empty() const { return outer.empty(); }
};

/// Whether `S` (compressed) has exactly `pattern`'s structure.
bool has_pattern(const SparseMatrix& S, const Pattern& pattern);

/// Gives `S` `pattern`'s structure with zero values (reusing its storage when the sizes fit).
void adopt_pattern(const Pattern& pattern, SparseMatrix& S);

/// Grows `pattern` (of size rows x cols, or empty) to the union with A's structure, placed at
/// the top left, and B's (rows x cols). A and B compressed, rows sorted in each column.
void grow_pattern(Pattern& pattern, Index rows, Index cols, const SparseMatrix& A,
                  const SparseMatrix& B);

/// Writes A + B into S's values (A at the top left, B of S's size; both compressed, rows
/// sorted). Returns false if an entry of A or B lies outside S's pattern (then S's values are
/// unspecified). Columns are summed in parallel, each in the same order on any thread count.
bool sum_into_pattern(const SparseMatrix& A, const SparseMatrix& B, SparseMatrix& S);

/// S = A + B (A at the top left, S of B's size) in `pattern`, the union of the patterns so far:
/// S is given the pattern if it lacks it, and the pattern grows (and S with it) only when an
/// entry of A or B falls outside it. A pattern of another size is started afresh.
void sum_in_growing_pattern(Pattern& pattern, const SparseMatrix& A, const SparseMatrix& B,
                            SparseMatrix& S);

}  // namespace mortise::fem
