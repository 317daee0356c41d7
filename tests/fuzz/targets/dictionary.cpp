// dnf.shape-dict and dnf.motion-dict, with their networks (formats::read_dictionary_file).
#include "common/formats/dictionary_file.hpp"
#include "tests/fuzz/fuzz_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return dnf::fuzz::check_h5_reader(data, size,
                                    [](const dnf::h5::Reader& r) { dnf::formats::read_dictionary_file(r, "", true); });
}
