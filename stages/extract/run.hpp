// extract's work: features (generated, or a dictionary's training instances) -> the dictionary
// networks as callbacks -> level set, mesh and per-frame motion -> files per sample.
#pragma once
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "common/io/h5.hpp"
#include "common/meshing/gltf.hpp"
#include "common/meshing/sdf_grid.hpp"

namespace dnf::extract {

struct Job {
  std::string input;  // dnf.generated file; empty with instances
  std::string shape_dict, motion_dict;
  bool instances = false;
  std::string only;   // comma-separated names or indices
  int64_t limit = 0;  // 0 = all
  std::string outdir;
  std::string frames_format = "none";  // none | obj | ply
  std::string denormalize;             // HDF5 file with normalization_translation/_scale attrs
  bool compare_dense = false;
  bool write_vdb = true, write_glb = true;
  meshing::GridOptions grid;
  meshing::GlbOptions glb;
  bool force = false;
  int threads = 0;
  h5::Provenance prov;  // for the .vdb level sets
};

// Writes OUTDIR/<name>.{anime,glb,vdb} (+ frames), OUTDIR/extract.json (counts and timings)
// and, last, OUTDIR/manifest.tsv. Returns the summary.
nlohmann::json run(const Job& job);

}  // namespace dnf::extract
