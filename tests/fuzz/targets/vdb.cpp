// OpenVDB level sets (io::parse_level_set).
#include "common/io/vdb.hpp"
#include "tests/fuzz/fuzz_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return dnf::fuzz::check_reader(data, size,
                                 [](const std::vector<char>& b) { dnf::io::parse_level_set(b, dnf::fuzz::kInput); });
}
