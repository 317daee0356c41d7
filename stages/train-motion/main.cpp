// train-motion: the motion diffusion transformer (supplement sec. 1.2-1.3) on windows of motion-dictionary
// features, conditioned on each sequence's shape feature.
#include <cstdio>

#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/diffusion/train.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "train-motion", "Train the motion diffusion transformer on windows of motion-dictionary features (supplement sec. 1.2-1.3).",
      "MOTION-DICT: a dnf.motion-dict .h5 with features [I, F, Dm]; --shape: the dnf.shape-dict of the same sequences",
      "a dnf.motion-prior .h5 (transformer weights under model/, config, loss curve)",
      "train-motion --preset demo work/motion-dict.h5 --shape work/shape-dict.h5 -o work/motion-prior.h5");
  dnf::diffusion::TrainJob job;
  prog.app().add_option("input", job.input, "Motion dictionary with the training features")->required()->type_name("MOTION-DICT");
  prog.app().add_option("--shape", job.shape_input, "Shape dictionary of the same sequences (matched by name): the condition")
      ->required()
      ->type_name("SHAPE-DICT");
  prog.add_output("Motion prior to write");
  prog.add_force();
  prog.add_seed(1);
  prog.add_threads();
  dnf::nn::add_device_option(prog, job.device);
  dnf::nn::add_checkpoint_options(prog, job.checkpoint);
  dnf::nn::add_scale_options(prog, job.scale);
  dnf::cli::PresetOptions opts(prog, "motion_diffusion", dnf::diffusion::diffusion_keys(true));
  return prog.run(argc, argv, [&] {
    nlohmann::json config = opts.resolve();
    job.settings = dnf::diffusion::TrainSettings::from_json(config, true, "preset " + opts.preset_name() + ": motion_diffusion");
    dnf::cli::take_common(prog, job, config);
    config["input"] = job.input;
    config["shape"] = job.shape_input;
    job.config = config;
    const auto rep = dnf::diffusion::train_motion_prior(job);
    char buf[200];
    std::snprintf(buf, sizeof buf, "%lld windows, %lld parameters, %lld epochs (%lld steps), final loss %.5f, %.1fs, %.2f steps/s",
                  (long long)rep.examples, (long long)rep.parameters, (long long)rep.epochs, (long long)rep.steps,
                  rep.final_loss, rep.seconds, rep.steps_per_second);
    dnf::cli::info(buf);
  });
}
