// sdf-bake's work as a library call: signed-distance samples of a sequence's frame 0
// (dnf.sdf-samples) and optionally its narrow-band level set (.vdb).
#pragma once
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "common/cli/settings.hpp"
#include "common/geometry/sdf_samples.hpp"
#include "common/io/h5.hpp"

namespace dnf::geometry {

// The keys of the `sdf_bake` preset section.
cli::KeyTable sdf_bake_keys();

struct SdfBakeJob {
  std::string input;     // a sequence or mesh ("-" = stdin); frame 0 is used
  std::string output;    // dnf.sdf-samples ("-" = stdout)
  std::string grid_out;  // optional .vdb level set
  bool force = false;
  uint64_t seed = 1;
  SdfSampling sampling;
  int resolution = 128;  // of the level set (recorded in the samples too)
  double band = 0.1;     // half-width of the level set's narrow band
  h5::Provenance prov;   // of both outputs (format set by each writer)
};

// The resolved `sdf_bake` section as a job's settings.
void apply_sdf_bake_settings(SdfBakeJob& job, const nlohmann::json& section);
// Reads, checks and normalises the input, samples it, writes the outputs (both or neither).
void sdf_bake(const SdfBakeJob& job);

}  // namespace dnf::geometry
