// extract: generated (or training) features -> animated meshes: .anime, .glb, .vdb (supplement sec. 1.3).
#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/io/vdb.hpp"
#include "common/nn/options.hpp"
#include "common/dictionary/extract.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "extract", "Meshes from features: shape level set -> mesh, moved per frame by the motion network.",
      "GENERATED (dnf.generated from sample) with --shape-dict and --motion-dict (svd-compress), or "
      "--instances to reconstruct the dictionaries' own training instances",
      "OUTDIR/<name>.anime, <name>.glb (morph-target animation), <name>.vdb (shape level set), optional "
      "per-frame OBJ/PLY, extract.json (evaluation counts, timings) and manifest.tsv (written last)",
      "extract generated.h5 --shape-dict shape-dict.h5 --motion-dict motion-dict.h5 -o meshes");
  dnf::dictionary::ExtractJob job;
  std::string interpolation = "linear";
  bool dense = false, no_vdb = false, no_glb = false;
  prog.app().add_option("input", job.input, "dnf.generated file (omit with --instances)");
  prog.app().add_option("--shape-dict", job.shape_dict, "Shape dictionary (dnf.shape-dict)")->required();
  prog.app().add_option("--motion-dict", job.motion_dict, "Motion dictionary (dnf.motion-dict); without it shapes only");
  prog.app().add_flag("--instances", job.instances, "Extract the dictionaries' training instances (reconstructions)");
  prog.app().add_option("--only", job.only, "Comma-separated sample names or indices to extract");
  prog.app()
      .add_option("--limit", job.limit, "At most this many samples (0 = all)")
      ->check(CLI::Range(int64_t(0), int64_t(1000000000)))
      ->capture_default_str();
  prog.app()
      .add_option("--frames-format", job.frames_format, "Also write every frame: none, obj or ply")
      ->check(CLI::IsMember({"none", "obj", "ply"}))
      ->capture_default_str();
  prog.app()
      .add_option("--mesh", job.mesh,
                  "Animate this mesh (OBJ, PLY, OFF, or frame 0 of a sequence) instead of the level set: its own "
                  "vertices and faces, normalised as --denormalize records (make animate)")
      ->type_name("PATH");
  prog.app().add_option("--denormalize", job.denormalize,
                        "HDF5 file whose normalization_translation/_scale attributes map meshes back to input space");
  prog.app().add_flag("--dense", dense, "Evaluate every grid point (the comparison path)");
  prog.app().add_flag("--compare-dense", job.compare_dense, "Also run the dense path and report whether the meshes agree");
  prog.app()
      .add_option("--coarse-stride", job.grid.coarse_stride, "Voxels per coarse cell (0 = auto, 1 = dense)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  prog.app()
      .add_option("--safety", job.grid.safety, "Factor on the sparse refinement bound (> 1 refines more)")
      ->check(CLI::Range(1.0, 100.0))
      ->capture_default_str();
  prog.app()
      .add_option("--fps", job.glb.fps, "Frames per second of the .glb animation")
      ->check(CLI::Range(0.01, 10000.0))
      ->capture_default_str();
  prog.app()
      .add_option("--interpolation", interpolation, "glTF weights sampler: linear or step")
      ->check(CLI::IsMember({"linear", "step"}))
      ->capture_default_str();
  prog.app().add_flag("--no-vdb", no_vdb, "Do not write the .vdb level sets");
  prog.app().add_flag("--no-glb", no_glb, "Do not write the .glb files");
  dnf::nn::add_device_option(prog, job.device);
  dnf::cli::PresetOptions opts(prog, "extract", dnf::dictionary::extract_keys());
  prog.add_output("Output folder");
  prog.add_force();
  prog.add_seed(1);
  prog.add_threads();
  return prog.run(argc, argv, [&] {
    const nlohmann::json cfg = opts.resolve();
    dnf::dictionary::apply_extract_settings(job, cfg);
    if (job.instances == !job.input.empty())
      throw dnf::UsageError(job.instances ? "--instances takes no GENERATED input" : "give a GENERATED file or --instances");
    job.grid.sparse = !dense;
    job.glb.linear = interpolation == "linear";
    job.write_vdb = !no_vdb;
    job.write_glb = !no_glb;
    job.outdir = prog.common().output;
    job.force = prog.common().force;
    job.threads = prog.common().threads;
    nlohmann::json config = cfg;
    config.update({{"shape_dict", job.shape_dict}, {"motion_dict", job.motion_dict}, {"instances", job.instances},
                   {"dense", dense}, {"coarse_stride", job.grid.coarse_stride}, {"safety", job.grid.safety},
                   {"fps", job.glb.fps}, {"interpolation", interpolation}, {"frames_format", job.frames_format},
                   {"denormalize", job.denormalize}});
    job.prov = prog.provenance(dnf::io::kLevelSetFormat, config);
    dnf::dictionary::extract(job);
  });
}
