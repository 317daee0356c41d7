# Unit tests: tests/unit/<module>_<topic>_test.cpp -> one GoogleTest executable each, linked
# with dnf_<module> (the prefix before the first underscore).
include(GoogleTest)
file(GLOB unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
foreach(src ${unit_tests})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_.*" "" module ${name})
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_util.cpp)
  target_link_libraries(${name} PRIVATE dnf_${module} dnf_cli dnf_io GTest::gtest GTest::gtest_main ${TCMALLOC_LIB})
  target_compile_definitions(${name} PRIVATE DNF_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
                       PROPERTIES ENVIRONMENT "DNF_BIN=${CMAKE_BINARY_DIR}/bin")
endforeach()

# Benchmarks: tests/bench/<name>_bench.cpp -> build/bench/bin/<name>_bench; `make bench` runs
# each and stores its JSON in build/bench/<name>.json.
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
foreach(src ${benches})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_.*" "" module ${name})
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE dnf_${module} dnf_cli dnf_io ${TCMALLOC_LIB})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench/bin)
endforeach()

# Test fixtures: tests/fixtures/<name>.cpp -> build/tests/fixtures/<name>, small torch-free
# generators of input files for the Bats tests (not programs: they stay out of build/bin).
file(GLOB fixtures CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/*.cpp)
foreach(src ${fixtures})
  get_filename_component(name ${src} NAME_WE)
  add_executable(fixture-${name} ${src})
  target_link_libraries(fixture-${name} PRIVATE dnf_cli dnf_io ${TCMALLOC_LIB})
  set_target_properties(fixture-${name} PROPERTIES OUTPUT_NAME ${name}
                        RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/fixtures)
endforeach()
