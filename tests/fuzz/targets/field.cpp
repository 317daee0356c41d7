// dnf.shape-field and dnf.motion-field (formats::read_field_file).
#include "common/formats/field_file.hpp"
#include "tests/fuzz/fuzz_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return dnf::fuzz::check_h5_reader(data, size, [](const dnf::h5::Reader& r) { dnf::formats::read_field_file(r); });
}
