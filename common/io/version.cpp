// The version comes from CMakeLists.txt's project(VERSION) through DNF_VERSION (io's CMakeLists).
#include "common/io/version.hpp"

namespace dnf::io {

const char* version() { return DNF_VERSION; }
std::string producer(const std::string& program) { return program + " (dnf4d " + version() + ")"; }

}  // namespace dnf::io
