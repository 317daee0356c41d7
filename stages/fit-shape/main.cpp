// fit-shape: train the shape field (shared MLP + one code per sequence) on SDF samples.
#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/nn/fit.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "fit-shape", "Fit the shape auto-decoder: one shared SDF network and a code per sequence (docs/stages.md, fit-shape).",
      "SDF-SAMPLES...: dnf.sdf-samples .h5 files (sdf-bake), one per sequence",
      "a dnf.shape-field .h5 (network weights per layer, codes [I, L], names, per-epoch loss)",
      "fit-shape --preset demo work/sdf/*.h5 -o work/shape-field.h5");
  dnf::nn::FitJob job;
  prog.app().add_option("inputs", job.inputs, "SDF-samples files")->required()->type_name("SDF-SAMPLES...");
  prog.add_output("Shape field to write");
  prog.add_force();
  prog.add_seed(1);
  prog.add_threads();
  dnf::nn::add_device_option(prog, job.device);
  dnf::nn::add_checkpoint_options(prog, job.checkpoint);
  dnf::nn::add_scale_options(prog, job.scale);
  prog.app().add_flag("--codes-only", job.codes_only,
                      "Fit only codes for these sequences against the frozen network of --field");
  prog.app().add_option("--field", job.field, "Trained shape field (for --codes-only)")->type_name("PATH");
  dnf::cli::PresetOptions opts(prog, "shape_field", dnf::nn::field_keys("shape"));
  return prog.run(argc, argv, [&] {
    nlohmann::json config = opts.resolve();
    job.settings = dnf::nn::FitSettings::from_json(config, "preset " + opts.preset_name() + ": shape_field");
    dnf::cli::take_common(prog, job, config);
    config["codes_only"] = job.codes_only;
    if (job.codes_only) config["field"] = job.field;
    config["inputs"] = job.inputs.size();
    job.config = config;
    const auto rep = dnf::nn::fit_shape(job);
    char buf[160];
    std::snprintf(buf, sizeof buf, "%lld sequences, %lld epochs, final loss %.5f, %.1fs, %.3g points/s",
                  static_cast<long long>(job.inputs.size()), static_cast<long long>(rep.epochs), rep.final_loss,
                  rep.seconds, rep.points_per_second);
    dnf::cli::info(buf);
  });
}
