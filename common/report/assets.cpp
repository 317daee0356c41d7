// Embeds the files named by DNF_REPORT_VIEWER_JS and DNF_REPORT_CSS (set by CMake, which also
// makes this file recompile when they change) with the assembler's .incbin.
#include "common/report/assets.hpp"

#include <cstddef>

#define DNF_EMBED(sym, file)                                             \
  ".section .rodata\n"                                                   \
  ".balign 16\n"                                                         \
  ".global " #sym "\n.hidden " #sym "\n" #sym ":\n"                      \
  ".incbin \"" file "\"\n"                                               \
  ".global " #sym "_end\n.hidden " #sym "_end\n" #sym "_end:\n"          \
  ".byte 0\n"                                                            \
  ".previous\n"

__asm__(DNF_EMBED(dnf_report_viewer_js, DNF_REPORT_VIEWER_JS) DNF_EMBED(dnf_report_css, DNF_REPORT_CSS));

extern "C" const char dnf_report_viewer_js[], dnf_report_viewer_js_end[];
extern "C" const char dnf_report_css[], dnf_report_css_end[];

namespace dnf::report {

std::string_view viewer_script() {
  return {dnf_report_viewer_js, static_cast<size_t>(dnf_report_viewer_js_end - dnf_report_viewer_js)};
}

std::string_view page_style() { return {dnf_report_css, static_cast<size_t>(dnf_report_css_end - dnf_report_css)}; }

}  // namespace dnf::report
