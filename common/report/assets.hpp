// The report page's script and style sheet, embedded in the program when it is built: the
// viewer (web/viewer/*.js bundled with three.js by esbuild) and web/viewer/report.css. Embedded
// so that the program works wherever it is copied (a cluster node, another machine).
#pragma once
#include <string_view>

namespace dnf::report {

std::string_view viewer_script();  // written next to the page as viewer.js
std::string_view page_style();     // inlined into index.html

}  // namespace dnf::report
