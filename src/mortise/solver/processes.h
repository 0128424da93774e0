#pragma once
// The MPI processes of a run. Mortise runs on several processes (`mpirun -np N mortise run ...`)
// with a replicated model: every process reads the whole mesh, assembles the whole system and
// takes every decision (Newton, active sets, cutbacks) itself, identically; the PETSc linear
// solvers (mumps, gamg, hypre) solve that system distributed, each process owning a block of its
// rows, and give every process the whole solution. The SuiteSparse solvers solve it on every
// process alike. Process 0 writes the results; the others write into a scratch directory that is
// removed at the end. The mesh, the assembly and the interfaces are not partitioned yet: memory
// does not shrink with N, and only the linear solve runs in parallel.
//
// On one process (with or without mpirun) nothing of MPI is started before a PETSc solver is
// first used.
#include <string>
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

}  // namespace mortise::solver
