# One libFuzzer executable per reader: <reader>_fuzz.cc -> <build>/fuzz/<reader>_fuzz, its seed
# corpus in corpus/<reader>/ (tests/fuzz/run builds and runs them: `make fuzz`).
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
add_custom_target(fuzz_targets)
foreach(src ${fuzz_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE bodyspace_hw bodyspace_io)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE BODYSPACE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(fuzz_targets ${name})
endforeach()

add_executable(bodyspace_fuzz_seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds.cc)
target_link_libraries(bodyspace_fuzz_seeds PRIVATE bodyspace_hw bodyspace_io)
set_target_properties(bodyspace_fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
add_dependencies(fuzz_targets bodyspace_fuzz_seeds)
