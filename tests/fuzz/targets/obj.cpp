// OBJ meshes (io::parse_obj).
#include "common/io/mesh_io.hpp"
#include "tests/fuzz/fuzz_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return dnf::fuzz::check_reader(data, size, [](const std::vector<char>& b) { dnf::io::parse_obj(b, dnf::fuzz::kInput); });
}
