#pragma once
// Internal to the solver component (builds with PETSc): PETSc, and with it MPI, for the whole
// process, and PETSc's error codes as mortise::Error.
#include <string_view>

#include <petscsys.h>

namespace mortise::solver::petsc {

/// Initialises PETSc (and MPI: a singleton process when not started by mpirun) on first call;
/// finalised at exit. PETSc's signal handlers are not installed; its errors are returned.
void ensure_initialized();
/// Throws mortise::Error with PETSc's message if `code` is an error.
void check(PetscErrorCode code, std::string_view what);

}  // namespace mortise::solver::petsc
