#pragma once
// The MPI processes of a run. Mortise runs on several processes (`mpirun -np N mortise run ...`)
// with a replicated mesh: every process reads the whole mesh and takes every decision (Newton,
// active sets, cutbacks) itself, identically. The mesh is partitioned (Scotch, one part per
// process); each process writes the VTU piece of its cells and process 0 the shared files.
// With a PETSc linear solver (mumps, gamg, hypre) the system is solved distributed, each
// process owning the rows of its nodes, and the assembly is distributed too: each process
// computes the cells touching its nodes, the slave nodes tied to them and the contact slave
// nodes, and only its rows of the tangent are complete there (NonlinearProblem::multiply sums
// products from them); the residual is summed over the processes. The interfaces' search and
// mortar integration are shared (each process its range of the slave faces, the results
// gathered: gather_to_all), after which every process holds whole interfaces. The SuiteSparse
// solvers solve the whole system on every process alike. Memory shrinks with N only in the
// matrices: every process holds the mesh and the whole (replicated) state vectors.
//
// Collectives (barrier, any_process, broadcast, ...) must be called by every process at the
// same point of the run; since the run is replicated they are, and a failure seen by one process
// (a result file it could not write, an element that inverted in its cells) is agreed on so that
// all stop or retry together.
//
// On one process (with or without mpirun) nothing of MPI is started before a PETSc solver is
// first used.
#include <cstddef>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace mortise::solver {

/// How many processes the launcher started (mpirun's environment: Open MPI, MPICH/Hydra, PMIx),
/// 1 if none. Readable before start_processes().
int launched_process_count();

/// Starts MPI (through PETSc) when several processes were launched; throws mortise::Error if
/// this build has no PETSc. Call once, first thing in main().
void start_processes();

/// This process's rank and the number of processes (0 and 1 until start_processes()).
int process_rank();
int process_count();

/// Waits until every process gets here; nothing on one process.
void barrier();
/// True on every process when `flag` is true on any of them (logical-or reduction); `flag` on
/// one process. Collective: every process must call it.
bool any_process(bool flag);
/// Gives every process process 0's `values` (its size too). Collective.
void broadcast(std::vector<int>& values);
/// Replaces `values` on every process by their sum over the processes (same size on all).
/// Collective.
void sum_over_processes(std::span<double> values);
/// Every process's `local` (`n_elements` of `element_size` bytes), concatenated
/// in rank order, on every process. Collective.
std::vector<std::byte> gather_to_all(const void* local, std::size_t n_elements,
                                     std::size_t element_size);
/// Replaces `values` on every process by the concatenation of every process's `values` in rank
/// order (sizes may differ). Collective.
template <class T>
void gather_to_all(std::vector<T>& values) {
  static_assert(std::is_trivially_copyable_v<T>, "gather_to_all sends the elements' bytes");
  if (process_count() <= 1) return;
  const std::vector<std::byte> all = gather_to_all(values.data(), values.size(), sizeof(T));
  values.resize(all.size() / sizeof(T));
  if (!all.empty()) std::memcpy(values.data(), all.data(), all.size());
}
/// The message of the lowest-ranked process that has one (nullopt when none has): a failure
/// seen by some processes becomes the same failure on all. Collective.
std::optional<std::string> first_error(const std::optional<std::string>& local);

}  // namespace mortise::solver
