# dnf4d: dictionary-based neural fields for 4D generation. Top-level build.
cmake_minimum_required(VERSION 3.25)
project(dnf4d VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ccache when present (make deps installs it). Paths relative to the source folder and the
# sloppiness precompiled headers need let two checkouts or worktrees share one cache.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime ${CCACHE_PROGRAM})
endif()

# DNF_MINIMAL: only the libtorch modules (nn, dictionary, diffusion and what they stand on), their
# programs, unit tests and benches, for machines that have a libtorch (e.g. a GPU machine with
# PyTorch) but not our other dependencies (pipelines/gpu-check.sh). Torch_DIR (or make
# TORCH_DIR=...) picks any libtorch, including the one inside a PyTorch installation.
option(DNF_MINIMAL "Build only the libtorch modules, their programs and tests" OFF)

find_package(HDF5 REQUIRED COMPONENTS C HL)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(GTest REQUIRED)
find_package(Torch REQUIRED)
if(NOT DNF_MINIMAL)
  # OpenVDB ships its Find module in its own cmake folder.
  list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(OpenVDB REQUIRED)
  find_package(OpenEXR REQUIRED)
  find_package(CGAL REQUIRED)
  find_package(assimp REQUIRED)
endif()
find_library(TCMALLOC_LIB NAMES tcmalloc_minimal)
if(NOT TCMALLOC_LIB)
  set(TCMALLOC_LIB "")
endif()

# A libtorch with CUDA (TorchConfig sets TORCH_CUDA_LIBRARIES) compiles the GPU paths and tests.
if(TORCH_CUDA_LIBRARIES)
  add_compile_definitions(DNF_WITH_CUDA=1)
  message(STATUS "dnf4d: libtorch has CUDA: GPU paths and tests are built")
endif()
# libtorch fixes the C++ ABI of everything that passes std::string to it, which is all of our
# code (some PyTorch wheels use the old one). Every target gets the same definition, so that the
# OpenVDB precompiled header is also valid in the torch-linked files that use it.
if(TORCH_CXX_FLAGS MATCHES "_GLIBCXX_USE_CXX11_ABI=([01])")
  add_compile_options(-D_GLIBCXX_USE_CXX11_ABI=${CMAKE_MATCH_1})
endif()

# Everything that uses libtorch links this; nothing else sees torch's headers.
add_library(dnf_torch_base INTERFACE)
target_link_libraries(dnf_torch_base INTERFACE ${TORCH_LIBRARIES})

# Precompiled headers: parsing torch/torch.h costs 20-60 s per translation unit and OpenVDB's
# headers 5-15 s, so each is compiled once (in these two carrier targets) and reused by every
# target that includes it (dnf_use_pch in cmake/dnf.cmake). DNF_PCH=OFF compiles without.
option(DNF_PCH "Precompile the libtorch and OpenVDB headers" ON)
if(DNF_PCH)
  add_library(dnf_torch_pch STATIC cmake/pch_carrier.cpp)
  target_link_libraries(dnf_torch_pch PUBLIC ${TORCH_LIBRARIES})
  target_precompile_headers(dnf_torch_pch PRIVATE <torch/torch.h>)
  if(NOT DNF_MINIMAL)
    add_library(dnf_vdb_pch STATIC cmake/pch_carrier.cpp)
    target_link_libraries(dnf_vdb_pch PUBLIC OpenVDB::openvdb TBB::tbb)
    target_precompile_headers(dnf_vdb_pch PRIVATE <openvdb/openvdb.h> <openvdb/tools/VolumeToMesh.h>)
  endif()
endif()

# Unity builds: each target's sources are compiled in batches of up to 8 files per translation
# unit. A libtorch translation unit costs about 20 s before its own code (loading the precompiled
# header and instantiating what it declares), so one unit of six nn files compiles in about the
# time of one of them. DNF_UNITY=OFF compiles each file on its own (for a quick warm rebuild of
# one file, or to find a file that does not compile alone).
option(DNF_UNITY "Compile each target's sources in batches (unity build)" ON)
if(DNF_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-sign-compare -Winvalid-pch)
include(cmake/dnf.cmake)

# Presets are compiled in so `--preset demo` works from any directory.
dnf_embed_presets(${CMAKE_SOURCE_DIR}/pipelines/presets ${CMAKE_BINARY_DIR}/generated/presets.cpp)

# common/<module>/CMakeLists.txt declares one library each (dnf_<module>).
file(GLOB DNF_COMMON_MODULES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/common/*/CMakeLists.txt)
# io first: everything else depends on it.
add_subdirectory(common/io)
add_subdirectory(common/cli)
foreach(cm ${DNF_COMMON_MODULES})
  get_filename_component(dir ${cm} DIRECTORY)
  get_filename_component(name ${dir} NAME)
  if(NOT name STREQUAL "io" AND NOT name STREQUAL "cli")
    list(APPEND DNF_OTHER_MODULES ${name})
  endif()
endforeach()
# Sorted so dependencies between modules are resolvable in a fixed order list.
set(DNF_MODULE_ORDER formats geometry nn dictionary diffusion plan metrics meshing render synth report)
if(DNF_MINIMAL)
  set(DNF_MODULE_ORDER formats nn dictionary diffusion plan)
  set(DNF_OTHER_MODULES "")
endif()
foreach(name ${DNF_MODULE_ORDER})
  if(name IN_LIST DNF_OTHER_MODULES)
    add_subdirectory(common/${name})
    list(REMOVE_ITEM DNF_OTHER_MODULES ${name})
  endif()
endforeach()
foreach(name ${DNF_OTHER_MODULES})
  add_subdirectory(common/${name})
endforeach()

# stages/<program>/CMakeLists.txt declares one program each.
file(GLOB DNF_STAGES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/stages/*/CMakeLists.txt)
set(DNF_MINIMAL_STAGES fit-shape fit-motion svd-compress train-shape train-motion sample plan)
foreach(st ${DNF_STAGES})
  get_filename_component(dir ${st} DIRECTORY)
  get_filename_component(stage ${dir} NAME)
  if(NOT DNF_MINIMAL OR stage IN_LIST DNF_MINIMAL_STAGES)
    add_subdirectory(${dir})
  endif()
endforeach()

enable_testing()
add_subdirectory(tests)

