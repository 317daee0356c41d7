// extract: generated (or training) features -> animated meshes: .anime, .glb, .vdb (SPEC 6).
#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/nn/options.hpp"
#include "stages/extract/run.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "extract", "Meshes from features: shape level set -> mesh, moved per frame by the motion network.",
      "GENERATED (dnf.generated from sample) with --shape-dict and --motion-dict (svd-compress), or "
      "--instances to reconstruct the dictionaries' own training instances",
      "OUTDIR/<name>.anime, <name>.glb (morph-target animation), <name>.vdb (shape level set), optional "
      "per-frame OBJ/PLY, extract.json (evaluation counts, timings) and manifest.tsv (written last)",
      "extract generated.h5 --shape-dict shape-dict.h5 --motion-dict motion-dict.h5 -o meshes");
  dnf::extract::Job job;
  std::string interpolation = "linear", device = "auto";
  bool dense = false, no_vdb = false, no_glb = false;
  prog.app().add_option("input", job.input, "dnf.generated file (omit with --instances)");
  prog.app().add_option("--shape-dict", job.shape_dict, "Shape dictionary (dnf.shape-dict)")->required();
  prog.app().add_option("--motion-dict", job.motion_dict, "Motion dictionary (dnf.motion-dict); without it shapes only");
  prog.app().add_flag("--instances", job.instances, "Extract the dictionaries' training instances (reconstructions)");
  prog.app().add_option("--only", job.only, "Comma-separated sample names or indices to extract");
  prog.app().add_option("--limit", job.limit, "At most this many samples (0 = all)")->capture_default_str();
  prog.app().add_option("--frames-format", job.frames_format, "Also write every frame: none, obj or ply")->capture_default_str();
  prog.app().add_option("--denormalize", job.denormalize,
                        "HDF5 file whose normalization_translation/_scale attributes map meshes back to input space");
  prog.app().add_flag("--dense", dense, "Evaluate every grid point (the comparison path)");
  prog.app().add_flag("--compare-dense", job.compare_dense, "Also run the dense path and report whether the meshes agree");
  prog.app().add_option("--coarse-stride", job.grid.coarse_stride, "Voxels per coarse cell (0 = auto, 1 = dense)")->capture_default_str();
  prog.app().add_option("--safety", job.grid.safety, "Factor on the sparse refinement bound (> 1 refines more)")->capture_default_str();
  prog.app().add_option("--fps", job.glb.fps, "Frames per second of the .glb animation")->capture_default_str();
  prog.app().add_option("--interpolation", interpolation, "glTF weights sampler: linear or step")->capture_default_str();
  prog.app().add_flag("--no-vdb", no_vdb, "Do not write the .vdb level sets");
  prog.app().add_flag("--no-glb", no_glb, "Do not write the .glb files");
  dnf::nn::add_device_option(prog, device);
  dnf::cli::PresetOptions opts(prog.app(), "extract");
  opts.add("resolution", "Grid points per axis over [-1, 1]^3 (paper 256)");
  opts.add("min_component", "Drop mesh pieces smaller than this fraction of the largest (0 = keep all, as the paper)");
  prog.add_output("Output folder");
  prog.add_force();
  prog.add_seed(1);
  prog.add_threads();
  return prog.run(argc, argv, [&] {
    const nlohmann::json cfg = opts.resolve();
    job.grid.resolution = cfg.at("resolution").get<int>();
    job.grid.min_component = cfg.value("min_component", 0.0);
    if (job.grid.min_component < 0 || job.grid.min_component > 1)
      throw dnf::UsageError("--min-component must be in [0, 1]");
    if (job.grid.resolution < 4 || job.grid.resolution > 2048)
      throw dnf::UsageError("--resolution must be in 4..2048 (got " + std::to_string(job.grid.resolution) + ")");
    if (job.grid.coarse_stride < 0) throw dnf::UsageError("--coarse-stride must be >= 0");
    if (!(job.grid.safety >= 1.0)) throw dnf::UsageError("--safety must be >= 1");
    if (job.instances == !job.input.empty())
      throw dnf::UsageError(job.instances ? "--instances takes no GENERATED input" : "give a GENERATED file or --instances");
    if (interpolation != "linear" && interpolation != "step")
      throw dnf::UsageError("--interpolation must be linear or step");
    if (device != "auto" && device != "cpu")
      dnf::cli::info("the dictionary networks are evaluated on the CPU (--device " + device + " ignored)");
    job.grid.sparse = !dense;
    job.glb.linear = interpolation == "linear";
    job.write_vdb = !no_vdb;
    job.write_glb = !no_glb;
    job.outdir = prog.common().output;
    if (job.outdir == "-") throw dnf::UsageError("extract writes a folder: -o DIR");
    job.force = prog.common().force;
    job.threads = prog.common().threads;
    nlohmann::json config = cfg;
    config.update({{"shape_dict", job.shape_dict}, {"motion_dict", job.motion_dict}, {"instances", job.instances},
                   {"dense", dense}, {"coarse_stride", job.grid.coarse_stride}, {"safety", job.grid.safety},
                   {"fps", job.glb.fps}, {"interpolation", interpolation}, {"frames_format", job.frames_format},
                   {"denormalize", job.denormalize}});
    job.prov = prog.provenance("dnf.level-set", config);
    dnf::extract::run(job);
  });
}
