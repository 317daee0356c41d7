// extract's work as a library call (torch-free header): features (generated, or a dictionary's
// training instances) -> the dictionary networks as callbacks -> level set, mesh and per-frame
// motion -> files per sample in one output folder.
#pragma once
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "common/cli/settings.hpp"
#include "common/io/h5.hpp"
#include "common/meshing/gltf.hpp"
#include "common/meshing/sdf_grid.hpp"

namespace dnf::dictionary {

// The keys of the `extract` preset section.
cli::KeyTable extract_keys();

struct ExtractJob {
  std::string input;  // dnf.generated file; empty with instances
  std::string shape_dict, motion_dict;
  bool instances = false;
  std::string only;   // comma-separated names or indices
  int64_t limit = 0;  // 0 = all
  std::string outdir;
  std::string frames_format = "none";  // none | obj | ply
  std::string denormalize;             // a file with the normalisation attributes (mesh-sample output)
  // Animate this mesh (OBJ/PLY/OFF, the user's own) instead of the shape field's level set: its
  // vertices, normalised as `denormalize` records, are moved by the motion field of every frame
  // and mapped back; faces and vertex order stay the file's (make animate).
  std::string mesh;
  bool compare_dense = false;
  bool write_vdb = true, write_glb = true;
  meshing::GridOptions grid;
  meshing::GlbOptions glb;
  bool force = false;
  int threads = 0;
  // The shape network's products (Dictionary::set_precision): fp32 | bf16 | auto. The motion
  // network stays float32: bf16's rounding differs from frame to frame and would show as jitter.
  std::string precision = "fp32";
  std::string device = "auto";  // where the dictionary networks run (nn::select_device)
  h5::Provenance prov;  // for the .vdb level sets
};

// The resolved `extract` section as a job's settings.
void apply_extract_settings(ExtractJob& job, const nlohmann::json& section);

// Writes OUTDIR/<name>.{anime,glb,vdb} (+ frames), OUTDIR/extract.json (counts and timings) and
// OUTDIR/manifest.tsv, all into a temporary folder put in place at the end (io::OutputFolder).
// Returns the summary.
nlohmann::json extract(const ExtractJob& job);

}  // namespace dnf::dictionary
