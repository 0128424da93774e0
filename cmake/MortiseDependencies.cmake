# All third-party dependencies, found once. Every one is a Debian 12 package (scripts/packages.txt).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(muparser REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Boost 1.74 REQUIRED)
find_package(netCDF REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# SuiteSparse 5.12 ships no CMake config.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
find_library(COLAMD_LIBRARY colamd REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(mortise_suitesparse INTERFACE)
target_include_directories(mortise_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(mortise_suitesparse INTERFACE ${UMFPACK_LIBRARY} ${CHOLMOD_LIBRARY}
  ${AMD_LIBRARY} ${COLAMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

# Gmsh: header + library, no CMake config.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
add_library(mortise_gmsh INTERFACE)
target_include_directories(mortise_gmsh SYSTEM INTERFACE ${GMSH_INCLUDE_DIR})
target_link_libraries(mortise_gmsh INTERFACE ${GMSH_LIBRARY})

# Exodus II 6.02: static libexoIIv2c.a on top of netCDF.
find_path(EXODUS_INCLUDE_DIR exodusII.h REQUIRED)
find_library(EXODUS_LIBRARY NAMES libexoIIv2c.a exoIIv2c REQUIRED)
add_library(mortise_exodus INTERFACE)
target_include_directories(mortise_exodus SYSTEM INTERFACE ${EXODUS_INCLUDE_DIR})
target_link_libraries(mortise_exodus INTERFACE ${EXODUS_LIBRARY} netCDF::netcdf)

# PETSc 3.18 (Debian: libpetsc-real-dev, with OpenMPI, MUMPS, hypre): pkg-config, no CMake
# config; its headers include mpi.h, which pkg-config does not point to, so MPI is found too.
add_library(mortise_petsc INTERFACE)
if(MORTISE_WITH_PETSC)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET petsc)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only, not OpenMPI's deprecated C++ bindings
  find_package(MPI REQUIRED COMPONENTS CXX)
  # Scotch (under PETSc's PT-Scotch): partitions the mesh over the processes, called directly
  # for its deterministic mode (solver/graph_partition.h).
  find_path(SCOTCH_INCLUDE_DIR scotch.h PATH_SUFFIXES scotch REQUIRED)
  find_library(SCOTCH_LIBRARY scotch REQUIRED)
  target_include_directories(mortise_petsc SYSTEM INTERFACE ${SCOTCH_INCLUDE_DIR})
  target_link_libraries(mortise_petsc INTERFACE PkgConfig::PETSC MPI::MPI_CXX ${SCOTCH_LIBRARY})
  target_compile_definitions(mortise_petsc INTERFACE MORTISE_HAVE_PETSC=1)
  message(STATUS "PETSc ${PETSC_VERSION}: linear solvers mumps, gamg, hypre; Scotch partitioner")
else()
  target_compile_definitions(mortise_petsc INTERFACE MORTISE_HAVE_PETSC=0)
  message(STATUS "PETSc: off (MORTISE_WITH_PETSC=OFF)")
endif()

if(MORTISE_BUILD_TESTS AND NOT MORTISE_FUZZ)
  find_package(GTest REQUIRED)
endif()
if(MORTISE_BUILD_BENCH AND NOT MORTISE_FUZZ)
  find_package(benchmark REQUIRED)
endif()
