# dnf4d: dictionary-based neural fields for 4D generation. Top-level build.
cmake_minimum_required(VERSION 3.25)
project(dnf4d VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# OpenVDB ships its Find module in its own cmake folder.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C HL)
find_package(OpenVDB REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(CGAL REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(assimp REQUIRED)
find_package(GTest REQUIRED)
find_package(Torch REQUIRED)
find_library(TCMALLOC_LIB NAMES tcmalloc_minimal REQUIRED)

# Everything that uses libtorch links this; nothing else sees torch's headers.
add_library(dnf_torch_base INTERFACE)
target_link_libraries(dnf_torch_base INTERFACE ${TORCH_LIBRARIES})

add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-sign-compare)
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
set(DNF_MODULE_ORDER geometry nn dictionary diffusion metrics meshing render synth report)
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
foreach(st ${DNF_STAGES})
  get_filename_component(dir ${st} DIRECTORY)
  add_subdirectory(${dir})
endforeach()

enable_testing()
add_subdirectory(tests)

