// fit-motion: train the motion field (shared MLP + a code per sequence and frame) on
// correspondence samples, with the shape codes of a trained shape field as frozen inputs.
#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/nn/fit.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "fit-motion",
      "Fit the motion auto-decoder: one shared deformation network and a code per sequence and frame (docs/stages.md, fit-motion).",
      "MOTION-SAMPLES...: dnf.motion-samples .h5 files (mesh-sample); --shape-field: dnf.shape-field .h5 "
      "(fit-shape) holding the shape codes of the same sequences",
      "a dnf.motion-field .h5 (network weights per layer, codes [I, F, L], shape_codes, names, per-epoch loss)",
      "fit-motion --preset demo work/flow/*.h5 --shape-field work/shape-field.h5 -o work/motion-field.h5");
  dnf::nn::FitJob job;
  prog.app().add_option("inputs", job.inputs, "Motion-samples files")->required()->type_name("MOTION-SAMPLES...");
  prog.app()
      .add_option("--shape-field", job.shape_field, "Shape field with the sequences' shape codes (matched by name)")
      ->required()
      ->type_name("PATH");
  prog.add_output("Motion field to write");
  prog.add_force();
  prog.add_seed(1);
  prog.add_threads();
  dnf::nn::add_device_option(prog, job.device);
  dnf::nn::add_checkpoint_options(prog, job.checkpoint);
  dnf::nn::add_scale_options(prog, job.scale);
  prog.app().add_flag("--codes-only", job.codes_only,
                      "Fit only motion codes for these sequences against the frozen network of --field");
  prog.app().add_option("--field", job.field, "Trained motion field (for --codes-only)")->type_name("PATH");
  dnf::cli::PresetOptions opts(prog, "motion_field", dnf::nn::field_keys("motion"));
  return prog.run(argc, argv, [&] {
    nlohmann::json config = opts.resolve();
    job.settings = dnf::nn::FitSettings::from_json(config, "preset " + opts.preset_name() + ": motion_field");
    dnf::cli::take_common(prog, job, config);
    config["codes_only"] = job.codes_only;
    config["shape_field"] = job.shape_field;
    if (job.codes_only) config["field"] = job.field;
    config["inputs"] = job.inputs.size();
    job.config = config;
    const auto rep = dnf::nn::fit_motion(job);
    char buf[160];
    std::snprintf(buf, sizeof buf, "%lld sequences, %lld epochs, final loss %.5f, %.1fs, %.3g point-frames/s",
                  static_cast<long long>(job.inputs.size()), static_cast<long long>(rep.epochs), rep.final_loss,
                  rep.seconds, rep.points_per_second);
    dnf::cli::info(buf);
  });
}
