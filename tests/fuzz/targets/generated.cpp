// dnf.generated (formats::read_generated_file).
#include "common/formats/generated_file.hpp"
#include "tests/fuzz/fuzz_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return dnf::fuzz::check_h5_reader(data, size, [](const dnf::h5::Reader& r) { dnf::formats::read_generated_file(r); });
}
