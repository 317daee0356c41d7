// Presets (cli::parse_preset), each section checked against the keys of the program that reads it.
#include "common/cli/preset.hpp"
#include "common/dictionary/compress.hpp"
#include "common/dictionary/extract.hpp"
#include "common/diffusion/train.hpp"
#include "common/geometry/motion_samples.hpp"
#include "common/geometry/sdf_bake.hpp"
#include "common/metrics/evaluate.hpp"
#include "common/nn/fit.hpp"
#include "tests/fuzz/fuzz_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace dnf;
  static const std::vector<std::pair<std::string, cli::KeyTable>> sections = {
      {"mesh_sample", geometry::mesh_sample_keys()},     {"sdf_bake", geometry::sdf_bake_keys()},
      {"shape_field", nn::field_keys("shape")},          {"motion_field", nn::field_keys("motion")},
      {"shape_dict", dictionary::compress_keys()},       {"motion_dict", dictionary::compress_keys()},
      {"shape_diffusion", diffusion::diffusion_keys(false)}, {"motion_diffusion", diffusion::diffusion_keys(true)},
      {"sample", diffusion::sample_keys()},              {"extract", dictionary::extract_keys()},
      {"evaluate", metrics::evaluate_keys()}};
  return fuzz::check_reader(data, size, [](const std::vector<char>& b) {
    const nlohmann::json all = cli::parse_preset(std::string(b.begin(), b.end()), fuzz::kInput, "fuzz");
    for (const auto& [section, keys] : sections) {
      try {
        cli::check_preset_section(all, section, keys, fuzz::kInput);
      } catch (const InputError& e) {
        if (std::string(e.what()).find(fuzz::kInput) == std::string::npos) throw std::runtime_error(e.what());
      }
    }
  });
}
