# The report page (torch-free). Its viewer script is web/viewer/*.js bundled with three.js by
# esbuild from web/node_modules (make deps installs them: npm ci --prefix web).
dnf_library(report DEPS dnf_io dnf_formats dnf_meshing nlohmann_json::nlohmann_json)

set(web ${CMAKE_SOURCE_DIR}/web)
set(esbuild ${web}/node_modules/.bin/esbuild)
if(NOT EXISTS ${esbuild} OR NOT EXISTS ${web}/node_modules/three/package.json)
  message(FATAL_ERROR "the report viewer needs three.js and esbuild in web/node_modules: run `make deps` "
                      "(or `npm ci --prefix web`)")
endif()
set(bundle ${CMAKE_BINARY_DIR}/generated/report-viewer.js)
file(GLOB viewer_sources CONFIGURE_DEPENDS ${web}/viewer/*.js)
add_custom_command(
  OUTPUT ${bundle}
  COMMAND ${esbuild} ${web}/viewer/main.js --bundle --format=iife --minify --legal-comments=eof --target=es2020
          --log-level=warning --outfile=${bundle}
  DEPENDS ${viewer_sources} ${web}/node_modules/.package-lock.json
  WORKING_DIRECTORY ${web}
  COMMENT "Bundling the report viewer with three.js (esbuild)"
  VERBATIM)
add_custom_target(dnf_report_viewer DEPENDS ${bundle})
add_dependencies(dnf_report dnf_report_viewer)
set_source_files_properties(assets.cpp PROPERTIES
  OBJECT_DEPENDS "${bundle};${web}/viewer/report.css"
  COMPILE_DEFINITIONS "DNF_REPORT_VIEWER_JS=\"${bundle}\";DNF_REPORT_CSS=\"${web}/viewer/report.css\"")
