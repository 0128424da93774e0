# Tests mirror the source tree: tests/<component>/<concept>_test.cpp tests
# src/mortise/<component>/<concept>.{h,cpp}. Each file is its own executable linked against its
# component only (so a missing dependency declaration fails to link), registered test by test
# with CTest. tests/integration/ links everything; tests/support/ holds what several tests share
# (a VTU reader to read back results, mesh fixtures) as the library mortise_test_support.
include(GoogleTest)

add_library(mortise_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/vtu_reader.cpp)
target_include_directories(mortise_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mortise_test_support PUBLIC mortise_output mortise_meshio GTest::gtest
  mortise_gmsh PRIVATE mortise_options)

file(GLOB_RECURSE MORTISE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# The numerical studies (MORTISE_NUMERICS_TESTS): release suite only.
set(MORTISE_NUMERICS_TEST_SOURCES convergence_test tied_convergence_test newton_rate_test
  contact_corpus_test examples_petsc_test meshio_compat_test)
if(NOT MORTISE_NUMERICS_TESTS)
  foreach(name ${MORTISE_NUMERICS_TEST_SOURCES})
    list(FILTER MORTISE_TEST_SOURCES EXCLUDE REGEX "/integration/${name}\\.cpp$")
  endforeach()
endif()

# ThreadSanitizer builds: a deliberate race that must be reported (the run fails), so that a
# clean run of the threaded tests is evidence.
if(MORTISE_SANITIZE_THREAD)
  add_executable(tsan_canary ${CMAKE_CURRENT_SOURCE_DIR}/sanitizer/tsan_canary.cpp)
  target_link_libraries(tsan_canary PRIVATE mortise_options OpenMP::OpenMP_CXX)
  set_target_properties(tsan_canary PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  add_test(NAME ThreadSanitizer.ReportsADeliberateRace COMMAND tsan_canary)
  set_tests_properties(ThreadSanitizer.ReportsADeliberateRace PROPERTIES WILL_FAIL TRUE)
endif()
foreach(src ${MORTISE_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(component ${dir} NAME)
  set(target ${component}_${name})
  add_executable(${target} ${src})
  if(TARGET mortise_${component})
    target_link_libraries(${target} PRIVATE mortise_${component})
  else()
    target_link_libraries(${target} PRIVATE mortise)
    add_dependencies(${target} mortise_app)
  endif()
  # Tests may call Gmsh, Exodus or yaml-cpp directly (independent references, fixtures).
  target_link_libraries(${target} PRIVATE GTest::gtest GTest::gtest_main GTest::gmock
    mortise_gmsh mortise_exodus yaml-cpp)
  file(READ ${src} test_text)
  if(test_text MATCHES "#include <omp.h>")  # a test that sets the thread count itself
    target_link_libraries(${target} PRIVATE OpenMP::OpenMP_CXX)
  endif()
  if(test_text MATCHES "#include \"support/")
    target_link_libraries(${target} PRIVATE mortise_test_support)
  endif()
  # Absolute paths only where a test needs them: they defeat ccache sharing between checkouts.
  if(test_text MATCHES "MORTISE_SOURCE_DIR|MORTISE_BINARY|run_example.h")
    target_compile_definitions(${target} PRIVATE
      MORTISE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      MORTISE_BINARY="${PROJECT_BINARY_DIR}/bin/mortise")
  endif()
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
endforeach()

# The Hertz refinement study (examples/hertz/study.py): the contact radius error falls with every
# refinement and the peak pressure is within 1 % of Hertz's (three meshes, about a minute).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND AND MORTISE_NUMERICS_TESTS)
  add_test(NAME HertzStudy.ContactRadiusErrorFalls
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/hertz/study.py --check --no-plot
      --mortise ${PROJECT_BINARY_DIR}/bin/mortise --factors 1.6 1.25 1.0
      -o ${PROJECT_BINARY_DIR}/hertz_study)
  set_tests_properties(HertzStudy.ContactRadiusErrorFalls PROPERTIES TIMEOUT 900)
  # Edge-to-surface contact (seed 4.9.1.3) with the three formulations: no penetration and a
  # constant line load with point/line/surface multipliers; force balance and Newton order.
  add_test(NAME EdgeContact.ThreeFormulations
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/edge_contact/compare.py
      --run ${PROJECT_BINARY_DIR}/bin/mortise ${PROJECT_BINARY_DIR}/edge_contact --check)
  set_tests_properties(EdgeContact.ThreeFormulations PROPERTIES TIMEOUT 600)
  # Crossed edges (seed fig. 4.23) at 90 and 45 degrees: point contact, normal force = reaction,
  # no penetration, one active node, quadratic Newton.
  add_test(NAME EdgeToEdgeCrossed.ForceEqualsReaction
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/edge_to_edge_crossed/check.py
      ${PROJECT_BINARY_DIR}/bin/mortise ${PROJECT_BINARY_DIR}/edge_to_edge_crossed)
  set_tests_properties(EdgeToEdgeCrossed.ForceEqualsReaction PROPERTIES TIMEOUT 300)
  add_test(NAME EdgeToEdgeCrossed.Hex20ForceEqualsReaction
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/edge_to_edge_crossed/check.py
      --hex20 ${PROJECT_BINARY_DIR}/bin/mortise ${PROJECT_BINARY_DIR}/edge_to_edge_crossed_hex20)
  set_tests_properties(EdgeToEdgeCrossed.Hex20ForceEqualsReaction PROPERTIES TIMEOUT 600)
  # Parallel edges (seed 4.9.1.4): line contact along the edge, no penetration, the same line
  # load at every active edge node, normal force = reactions, quadratic Newton.
  add_test(NAME EdgeToEdgeParallel.ConstantLineLoad
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/edge_to_edge_parallel/check.py
      ${PROJECT_BINARY_DIR}/bin/mortise ${PROJECT_BINARY_DIR}/edge_to_edge_parallel)
  set_tests_properties(EdgeToEdgeParallel.ConstantLineLoad PROPERTIES TIMEOUT 300)
  # The same with every choice of faces beside the edges as slave and master sides (one or both
  # of each cube's two faces, 9 runs): each passes, and all give the same normal force.
  add_test(NAME EdgeToEdgeParallel.AnyFaceChoiceGivesTheSameAnswer
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/edge_to_edge_parallel/check.py
      --face-choices ${PROJECT_BINARY_DIR}/bin/mortise
      ${PROJECT_BINARY_DIR}/edge_to_edge_parallel_face_choices)
  set_tests_properties(EdgeToEdgeParallel.AnyFaceChoiceGivesTheSameAnswer PROPERTIES TIMEOUT 600)
  # The same on hex20 elements (3-node edge segments on both sides).
  add_test(NAME EdgeToEdgeParallel.Hex20ConstantLineLoad
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/edge_to_edge_parallel/check.py
      --spread 1e-9 ${PROJECT_BINARY_DIR}/bin/mortise ${PROJECT_BINARY_DIR}/edge_to_edge_parallel_hex20
      ${PROJECT_SOURCE_DIR}/examples/edge_to_edge_parallel/edge_to_edge_parallel_hex20.yaml)
  set_tests_properties(EdgeToEdgeParallel.Hex20ConstantLineLoad PROPERTIES TIMEOUT 600)

  # Point, line and surface multipliers condensed (the default, dual) and as a saddle point: the
  # same active sets, multipliers, line loads, point forces and displacements to 1e-10 relative
  # (scripts/compare_contact_runs.py runs the input both ways).
  foreach(case contact_patch/contact_patch_hex8_pls edge_contact/edge_contact
      edge_to_edge_crossed/edge_to_edge_crossed edge_to_edge_parallel/edge_to_edge_parallel)
    get_filename_component(case_name ${case} NAME)
    add_test(NAME ContactCondensation.SameAsSaddlePoint_${case_name}
      COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/compare_contact_runs.py
        --run ${PROJECT_BINARY_DIR}/bin/mortise ${PROJECT_SOURCE_DIR}/examples/${case}.yaml
        ${PROJECT_BINARY_DIR}/condensation/${case_name}
        ${PROJECT_BINARY_DIR}/condensation/${case_name}_saddle_point)
    set_tests_properties(ContactCondensation.SameAsSaddlePoint_${case_name} PROPERTIES TIMEOUT 600)
  endforeach()
endif()

if(Python3_Interpreter_FOUND)
  # Mutation fuzzing of the readers through the program (scripts/fuzz.py, docs/reliability.md):
  # a fixed seed, about 300 mutated YAML, Gmsh 4.1/2.2 and Exodus inputs and the regression
  # corpus tests/data/fuzz_regressions; fails on a crash, a hang or an undocumented exit code.
  # Bounded to 60 s (inputs not reached in time are skipped, not failed).
  # Sanitizer builds: no address-space limit per call (AddressSanitizer aborts under one).
  set(fuzz_options)
  if(MORTISE_SANITIZE)
    set(fuzz_options --no-memory-limit)
  endif()
  add_test(NAME Fuzz.ReadersNeverCrash
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/fuzz.py
      --mortise ${PROJECT_BINARY_DIR}/bin/mortise --seed 13 --count 300 --time-limit 60
      --save ${PROJECT_BINARY_DIR}/fuzz_failures ${fuzz_options})
  set_tests_properties(Fuzz.ReadersNeverCrash PROPERTIES TIMEOUT 150 LABELS fuzz)
endif()
