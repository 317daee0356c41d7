// train-shape: the shape diffusion transformer (supplement sec. 1.2-1.3) on the features of a shape dictionary.
#include <cstdio>

#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/diffusion/train.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog("train-shape", "Train the shape diffusion transformer on shape-dictionary features (supplement sec. 1.2-1.3).",
                         "SHAPE-DICT: a dnf.shape-dict .h5 (svd-compress) with features [I, Ds] and token_layout",
                         "a dnf.shape-prior .h5 (transformer weights under model/, config, loss curve)",
                         "train-shape --preset demo work/shape-dict.h5 -o work/shape-prior.h5");
  dnf::diffusion::TrainJob job;
  prog.app().add_option("input", job.input, "Shape dictionary with the training features")->required()->type_name("SHAPE-DICT");
  prog.add_output("Shape prior to write");
  prog.add_force();
  prog.add_seed(1);
  prog.add_threads();
  dnf::nn::add_device_option(prog, job.device);
  dnf::nn::add_checkpoint_options(prog, job.checkpoint);
  dnf::nn::add_scale_options(prog, job.scale);
  dnf::cli::PresetOptions opts(prog, "shape_diffusion", dnf::diffusion::diffusion_keys(false));
  return prog.run(argc, argv, [&] {
    nlohmann::json config = opts.resolve();
    job.settings = dnf::diffusion::TrainSettings::from_json(config, false, "preset " + opts.preset_name() + ": shape_diffusion");
    dnf::cli::take_common(prog, job, config);
    config["input"] = job.input;
    job.config = config;
    const auto rep = dnf::diffusion::train_shape_prior(job);
    char buf[200];
    std::snprintf(buf, sizeof buf, "%lld shapes, %lld parameters, %lld epochs (%lld steps), final loss %.5f, %.1fs, %.2f steps/s",
                  (long long)rep.examples, (long long)rep.parameters, (long long)rep.epochs, (long long)rep.steps,
                  rep.final_loss, rep.seconds, rep.steps_per_second);
    dnf::cli::info(buf);
  });
}
