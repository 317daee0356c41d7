# libFuzzer targets for every reader of dnf4d's inputs, built with clang (Debian's clang-15 and
# libfuzzer-15-dev) with AddressSanitizer and UndefinedBehaviorSanitizer. A project of its own
# (make fuzz configures it into build-fuzz/): it compiles the torch-free reader sources of common/
# again with coverage and sanitizers, and none of libtorch.
cmake_minimum_required(VERSION 3.25)
project(dnf4d_fuzz LANGUAGES C CXX)
get_filename_component(DNF_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
file(STRINGS ${DNF_ROOT}/CMakeLists.txt version_line REGEX "^project\\(dnf4d VERSION")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" DNF_VERSION "${version_line}")

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (make fuzz uses clang++-15)")
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

# vptr is left out: OpenVDB's types come from an uninstrumented library.
set(DNF_SANITIZE address,undefined)
add_compile_options(-g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,${DNF_SANITIZE}
                    -fno-sanitize=vptr -fno-sanitize-recover=all)
add_link_options(-fsanitize=${DNF_SANITIZE} -fno-sanitize=vptr)

include(${DNF_ROOT}/cmake/dnf.cmake)
dnf_embed_presets(${DNF_ROOT}/pipelines/presets ${CMAKE_BINARY_DIR}/generated/presets.cpp)

# The readers and what they stand on (torch-free files only).
set(reader_sources
    io/anime_io.cpp io/atomic_file.cpp io/checksum.cpp io/h5.cpp io/isolate.cpp io/mesh.cpp io/mesh_formats.cpp io/tsv.cpp
    io/vdb.cpp io/version.cpp
    cli/preset.cpp cli/program.cpp cli/settings.cpp
    nn/fit_settings.cpp nn/training_state.cpp
    geometry/settings.cpp
    dictionary/compress_settings.cpp dictionary/extract_settings.cpp
    diffusion/settings.cpp metrics/evaluate_settings.cpp)
file(GLOB format_sources ${DNF_ROOT}/common/formats/*.cpp)
list(TRANSFORM reader_sources PREPEND ${DNF_ROOT}/common/)
add_library(dnf_fuzz_readers STATIC ${reader_sources} ${format_sources} ${CMAKE_BINARY_DIR}/generated/presets.cpp)
target_include_directories(dnf_fuzz_readers PUBLIC ${DNF_ROOT})
target_compile_definitions(dnf_fuzz_readers PRIVATE DNF_VERSION="${DNF_VERSION}")
target_link_libraries(dnf_fuzz_readers PUBLIC hdf5::hdf5 nlohmann_json::nlohmann_json CLI11::CLI11
                      OpenVDB::openvdb Blosc::blosc ZLIB::ZLIB TBB::tbb)

# targets/<name>.cpp -> bin/fuzz-<name>
file(GLOB targets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/targets/*.cpp)
foreach(t ${targets})
  get_filename_component(name ${t} NAME_WE)
  add_executable(fuzz-${name} ${t})
  target_link_libraries(fuzz-${name} PRIVATE dnf_fuzz_readers)
  target_link_options(fuzz-${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# Not a fuzz target: a check (tests/cli/fuzz.bats) that a sanitizer error in a trial-read child
# ends the program, where the answer for a damaged file would hide it from a fuzzer.
add_executable(trial-selftest trial_selftest.cpp)
target_link_libraries(trial-selftest PRIVATE dnf_fuzz_readers)
