// dnf4d's version (CMake's project version) and the `producer` string of every file it writes.
#pragma once
#include <string>

namespace dnf::io {

const char* version();                               // "0.2.0"
std::string producer(const std::string& program);    // "sdf-bake (dnf4d 0.2.0)"

}  // namespace dnf::io
