// Training checkpoints: the checked container every checkpoint is read through before libtorch
// sees its payload, and the meta record's decoding (nn::training_state_from_meta) on the same
// bytes as JSON text.
#include <nlohmann/json.hpp>

#include "common/io/checksum.hpp"
#include "common/nn/training_state.hpp"
#include "tests/fuzz/fuzz_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return dnf::fuzz::check_reader(data, size, [](const std::vector<char>& b) {
    try {
      dnf::io::unwrap_checked(b, "DNFCKPT1", "dnf4d checkpoint", dnf::fuzz::kInput);
    } catch (const dnf::InputError&) {
    }
    const auto meta = nlohmann::json::parse(b.begin(), b.end(), nullptr, /*allow_exceptions=*/false);
    if (!meta.is_discarded()) dnf::nn::training_state_from_meta(meta, dnf::fuzz::kInput);
  });
}
