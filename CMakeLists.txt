cmake_minimum_required(VERSION 3.25)
project(mortise VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Mortar finite elements for contact of vertices, edges and surfaces")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MORTISE_WERROR "Treat warnings as errors" OFF)
option(MORTISE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MORTISE_SANITIZE_THREAD "Build with ThreadSanitizer (clang with libomp and Archer)" OFF)
option(MORTISE_BUILD_TESTS "Build the test suite" ON)
option(MORTISE_BUILD_BENCH "Build the benchmarks" ON)
# The numerical studies of the test suite (mesh-refinement rates, the Newton order, the contact
# corpus, the examples compared across formulations and solvers, the meshio read-back): they walk
# the code the other tests walk, on more or larger meshes. OFF in the sanitizer builds, whose
# purpose is memory and undefined behaviour, not numbers (the release suite runs them).
option(MORTISE_NUMERICS_TESTS "Build and register the numerical studies of the test suite" ON)
# libFuzzer targets of the readers (fuzz/), built with clang: the library components they need
# and the targets only (no program, no tests), instrumented with -fsanitize=fuzzer,address,undefined.
option(MORTISE_FUZZ "Build the libFuzzer targets (clang; the preset `fuzz`)" OFF)
# PETSc (with MPI) for the linear solvers mumps, gamg and hypre (solver/petsc_solver.h). Debian's
# libpetsc-real-dev, installed by scripts/setup.sh. OFF: those solvers give a clear error.
option(MORTISE_WITH_PETSC "Build the PETSc linear solvers (MUMPS, GAMG, hypre)" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# LLD (Debian's lld, installed by scripts/setup.sh) links the test programs 2-3 times faster
# than the default ld.bfd; the default linker where it is missing.
option(MORTISE_USE_LLD "Link with LLD (-fuse-ld=lld) where the compiler accepts it" ON)
if(MORTISE_USE_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" MORTISE_LINKER_LLD)
  if(MORTISE_LINKER_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

include(cmake/MortiseDependencies.cmake)

# Warnings and sanitizers apply to Mortise's own targets only.
add_library(mortise_options INTERFACE)
target_compile_options(mortise_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wno-deprecated-declarations
  $<$<BOOL:${MORTISE_WERROR}>:-Werror>)
if(MORTISE_SANITIZE)
  # GCC 12 reports false maybe-uninitialized warnings in libstdc++ and Eigen under sanitizers.
  target_compile_options(mortise_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined -Wno-maybe-uninitialized)
  target_link_options(mortise_options INTERFACE -fsanitize=address,undefined)
endif()
if(MORTISE_SANITIZE_THREAD)
  # OpenMP synchronisation is visible to ThreadSanitizer only through LLVM's libomp with the
  # Archer tool (OMP_TOOL_LIBRARIES=.../libarcher.so, set by the tsan test preset): with GCC's
  # libgomp every barrier would be reported as a race.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MORTISE_SANITIZE_THREAD needs clang (the tsan preset uses clang++-14)")
  endif()
  target_compile_options(mortise_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(mortise_options INTERFACE -fsanitize=thread)
endif()

if(MORTISE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MORTISE_FUZZ needs clang (libFuzzer): use the preset `fuzz` (clang++-14)")
  endif()
  # The libraries get coverage instrumentation without libFuzzer's main (fuzzer-no-link); the
  # targets link libFuzzer (fuzz/CMakeLists.txt). UB aborts, as in the asan preset.
  target_compile_options(mortise_options INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(mortise_options INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src)
if(MORTISE_FUZZ)
  add_subdirectory(fuzz)
else()
  add_subdirectory(apps)
endif()
if(MORTISE_BUILD_TESTS AND NOT MORTISE_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MORTISE_BUILD_BENCH AND NOT MORTISE_FUZZ)
  add_subdirectory(bench)
endif()
