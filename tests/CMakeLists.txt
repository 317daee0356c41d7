# Unit tests: tests/unit/<module>_<topic>_test.cpp, one GoogleTest executable per module
# (unit_<module>, linked with dnf_<module>): linking libtorch dominates small test files, so
# topics share an executable; ctest still lists every test.
include(GoogleTest)
file(GLOB unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
set(unit_modules "")
foreach(src ${unit_tests})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_.*" "" module ${name})
  list(APPEND unit_modules ${module})
  list(APPEND unit_sources_${module} ${src})
endforeach()
list(REMOVE_DUPLICATES unit_modules)
set(minimal_modules cli formats nn dictionary diffusion)
foreach(module ${unit_modules})
  if(DNF_MINIMAL AND NOT module IN_LIST minimal_modules)
    continue()
  endif()
  set(exe unit_${module})
  add_executable(${exe} ${unit_sources_${module}} ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_util.cpp)
  target_link_libraries(${exe} PRIVATE dnf_${module} dnf_cli dnf_io GTest::gtest GTest::gtest_main ${TCMALLOC_LIB})
  # What only the tests use: the glTF tests read our .glb back with assimp (an independent reader).
  if(module STREQUAL "meshing")
    target_link_libraries(${exe} PRIVATE assimp::assimp)
  endif()
  target_compile_definitions(${exe} PRIVATE DNF_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  get_target_property(pch dnf_${module} DNF_PCH)
  dnf_use_pch(${exe} "${pch}")
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${exe} DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
                       PROPERTIES ENVIRONMENT "DNF_BIN=${CMAKE_BINARY_DIR}/bin")
endforeach()

# Benchmarks: tests/bench/<name>_bench.cpp -> build/bench/bin/<name>_bench; `make bench` runs
# each and stores its JSON in build/bench/<name>.json.
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
foreach(src ${benches})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_.*" "" module ${name})
  # The reference harness's workloads span the fields, dictionaries, priors and extraction.
  set(extra_modules)
  if(module STREQUAL "reference")
    set(module diffusion)
    set(extra_modules dnf_dictionary dnf_meshing)
  endif()
  if(DNF_MINIMAL AND (extra_modules OR NOT module IN_LIST minimal_modules))
    continue()
  endif()
  add_executable(${name} ${src})
  dnf_single_file(${name})
  target_link_libraries(${name} PRIVATE dnf_${module} ${extra_modules} dnf_cli dnf_io ${TCMALLOC_LIB})
  # The synthetic-data bench also renders its contact sheet.
  if(module STREQUAL "synth")
    target_link_libraries(${name} PRIVATE dnf_render)
  endif()
  get_target_property(pch dnf_${module} DNF_PCH)
  dnf_use_pch(${name} "${pch}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench/bin)
endforeach()

# Test fixtures: tests/fixtures/<name>.cpp -> build/tests/fixtures/<name>, small torch-free
# generators of input files for the Bats tests (not programs: they stay out of build/bin).
file(GLOB fixtures CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/*.cpp)
foreach(src ${fixtures})
  get_filename_component(name ${src} NAME_WE)
  add_executable(fixture-${name} ${src})
  dnf_single_file(fixture-${name})
  target_link_libraries(fixture-${name} PRIVATE dnf_formats dnf_cli dnf_io ${TCMALLOC_LIB})
  set_target_properties(fixture-${name} PROPERTIES OUTPUT_NAME ${name}
                        RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/fixtures)
endforeach()
