// dnf.mesh-sequence HDF5 files (io::read_sequence_h5).
#include "common/io/mesh_io.hpp"
#include "tests/fuzz/fuzz_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return dnf::fuzz::check_h5_reader(data, size, [](const dnf::h5::Reader& r) { dnf::io::read_sequence_h5(r); });
}
