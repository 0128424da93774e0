# libmortise is one static library per component folder (folder = namespace = component), plus
# the umbrella target `mortise` that links them all. Each component declares the components and
# the third-party libraries it uses and nothing more, so the layering is enforced by the build:
# a component that uses code of one it does not list fails to link (each test executable links
# its own component only).
#
#   base <- fem <- mesh, mechanics, solver;  mesh <- mortar
#   mesh <- meshio (Gmsh, Exodus readers) <- output (VTU/PVD/Exodus writers)
#   mortar + mesh + solver <- tying, contact
#   mechanics + mortar + solver + mesh <- input (the YAML schema parses into their types)
#   everything <- problem (the driver)
set(MORTISE_COMPONENTS base fem mesh mechanics mortar solver tying contact input meshio output
    problem)

# component: internal dependencies (PUBLIC) | third-party libraries used in its headers (PUBLIC)
# | third-party libraries used only in its sources (PRIVATE)
set(MORTISE_DEPS_base)
set(MORTISE_PUBLIC_base Eigen3::Eigen fmt::fmt)
set(MORTISE_PRIVATE_base muparser::muparser)
set(MORTISE_DEPS_fem base)
set(MORTISE_PRIVATE_fem OpenMP::OpenMP_CXX)
set(MORTISE_DEPS_mesh fem)
set(MORTISE_PRIVATE_mesh OpenMP::OpenMP_CXX)
set(MORTISE_DEPS_mechanics fem)
set(MORTISE_PUBLIC_mechanics OpenMP::OpenMP_CXX)
set(MORTISE_DEPS_mortar mesh)
set(MORTISE_PRIVATE_mortar Boost::boost OpenMP::OpenMP_CXX)
set(MORTISE_DEPS_solver fem)
set(MORTISE_PRIVATE_solver mortise_suitesparse mortise_petsc OpenMP::OpenMP_CXX ${CMAKE_DL_LIBS})
set(MORTISE_DEPS_tying mortar mesh solver)
set(MORTISE_DEPS_contact mortar mesh solver)
set(MORTISE_PRIVATE_contact OpenMP::OpenMP_CXX)
set(MORTISE_DEPS_input mesh meshio mechanics mortar solver tying contact)
set(MORTISE_PRIVATE_input yaml-cpp)
set(MORTISE_DEPS_meshio mesh)
set(MORTISE_PRIVATE_meshio mortise_gmsh mortise_exodus OpenMP::OpenMP_CXX)
set(MORTISE_DEPS_output meshio)
set(MORTISE_PRIVATE_output mortise_exodus)
set(MORTISE_DEPS_problem input meshio output mechanics solver tying contact)
set(MORTISE_PUBLIC_problem OpenMP::OpenMP_CXX)
set(MORTISE_PRIVATE_problem nlohmann_json::nlohmann_json yaml-cpp)

add_library(mortise INTERFACE)
add_library(mortise::mortise ALIAS mortise)
foreach(component ${MORTISE_COMPONENTS})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mortise/${component}/*.cpp)
  set(target mortise_${component})
  set(deps)
  foreach(d ${MORTISE_DEPS_${component}})
    list(APPEND deps mortise_${d})
  endforeach()
  if(sources)
    add_library(${target} STATIC ${sources})
    target_link_libraries(${target}
      PUBLIC ${deps} ${MORTISE_PUBLIC_${component}} mortise_options
      PRIVATE ${MORTISE_PRIVATE_${component}})
    target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${target} PUBLIC MORTISE_VERSION="${PROJECT_VERSION}"
                                                EIGEN_DONT_PARALLELIZE)
  else()
    add_library(${target} INTERFACE)
    target_link_libraries(${target} INTERFACE ${deps} ${MORTISE_PUBLIC_${component}}
                                              mortise_options)
    target_include_directories(${target} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
  target_link_libraries(mortise INTERFACE ${target})
endforeach()
