# libFuzzer targets (MORTISE_FUZZ=ON, clang only; docs/reliability.md "Coverage-guided fuzzing").
# Each links only the library components its reader needs; scripts/fuzz_targets.py builds the
# seed corpora and runs them (`make fuzz`).
set(MORTISE_FUZZ_TARGETS)
foreach(spec "yaml_input:mortise_input" "gmsh_msh:mortise_meshio" "exodus:mortise_meshio")
  string(REPLACE ":" ";" parts ${spec})
  list(GET parts 0 name)
  list(GET parts 1 library)
  set(target fuzz_${name})
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzz.cpp)
  target_link_libraries(${target} PRIVATE ${library} mortise_options)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  list(APPEND MORTISE_FUZZ_TARGETS ${target})
endforeach()
add_custom_target(fuzz_targets DEPENDS ${MORTISE_FUZZ_TARGETS})
