# Helpers shared by common/, stages/ and tests/.

# dnf_library(NAME DEPS ... [TORCH]) : common/<name>/*.cpp -> static library dnf_<name>.
function(dnf_library name)
  cmake_parse_arguments(A "TORCH" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_library(dnf_${name} STATIC ${srcs})
  target_include_directories(dnf_${name} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(dnf_${name} PUBLIC ${A_DEPS})
  if(A_TORCH)
    target_link_libraries(dnf_${name} PUBLIC dnf_torch_base)
  endif()
endfunction()

# dnf_program(NAME DEPS ...) : stages/<name>/*.cpp -> build/bin/<name>.
function(dnf_program name)
  cmake_parse_arguments(A "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE ${A_DEPS} dnf_cli dnf_io ${TCMALLOC_LIB})
  set_property(GLOBAL APPEND PROPERTY DNF_PROGRAMS ${name})
endfunction()

# Turn pipelines/presets/*.json into a translation unit with the texts.
function(dnf_embed_presets dir out)
  file(GLOB presets CONFIGURE_DEPENDS ${dir}/*.json)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${presets})
  set(body "// Generated from pipelines/presets/*.json by CMake; do not edit.\n#include <map>\n#include <string>\nnamespace dnf::cli {\nconst std::map<std::string, std::string>& embedded_presets() {\n  static const std::map<std::string, std::string> presets = {\n")
  foreach(p ${presets})
    get_filename_component(n ${p} NAME_WE)
    file(READ ${p} text)
    string(APPEND body "    {\"${n}\", R\"__dnf__(${text})__dnf__\"},\n")
  endforeach()
  string(APPEND body "  };\n  return presets;\n}\n}  // namespace dnf::cli\n")
  file(WRITE ${out}.tmp "${body}")
  file(COPY_FILE ${out}.tmp ${out} ONLY_IF_DIFFERENT)
endfunction()
