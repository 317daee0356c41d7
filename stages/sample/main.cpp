// sample: generate shape features and motion features of any length from the two priors.
#include <cstdio>
#include <sstream>

#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/diffusion/train.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "sample", "Sample 4D features: shapes by DDIM, then motions by sliding-window out-painting (supplement sec. 1.3).",
      "--shape-prior: a dnf.shape-prior (train-shape); --motion-prior: a dnf.motion-prior (train-motion); "
      "optionally --shapes: a dnf.shape-dict whose shapes to animate",
      "a dnf.generated .h5: shape_features [N, Ds], motion_features [N, T, Dm], names",
      "sample --shape-prior work/shape-prior.h5 --motion-prior work/motion-prior.h5 --count 8 --frames 16 -o work/generated.h5");
  dnf::diffusion::SampleJob job;
  std::string names;
  prog.app().add_option("--shape-prior", job.shape_prior, "Shape prior (not needed with --shapes)")->type_name("PATH");
  prog.app().add_option("--motion-prior", job.motion_prior, "Motion prior")->required()->type_name("PATH");
  auto* count = prog.app().add_option("--count", job.count, "Sequences to sample")->capture_default_str();
  auto* shapes = prog.app().add_option("--shapes", job.shapes, "Animate the shapes of this dnf.shape-dict instead of sampling shapes")
                     ->type_name("SHAPE-DICT");
  prog.app().add_option("--names", names, "With --shapes: comma-separated sequence names to animate (default all)")
      ->needs(shapes)
      ->type_name("A,B,...");
  count->excludes(shapes);
  prog.app().add_option("--batch", job.batch, "Sequences denoised together")->capture_default_str();
  prog.app()
      .add_option("--context-mode", job.context_mode,
                  "Out-painting context: renoise (supplement sec. 1.3: noised to each step), clean (priors trained with "
                  "--context-training), auto (clean when the prior allows it)")
      ->capture_default_str();
  prog.app()
      .add_option("--eta", job.eta,
                  "DDIM stochasticity: 0 = deterministic (the paper), 1 = fresh noise each step as DDPM's sampler")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  prog.add_output("Generated features to write");
  prog.add_force();
  prog.add_seed(1);
  prog.add_threads();
  dnf::nn::add_device_option(prog, job.device);
  dnf::cli::PresetOptions opts(prog, "sample", dnf::diffusion::sample_keys());
  return prog.run(argc, argv, [&] {
    nlohmann::json config = opts.resolve();
    job.steps = config["steps"];
    job.precision = config["precision"];
    job.context = config["context"];
    job.frames = config["frames"];
    std::stringstream ss(names);
    for (std::string n; std::getline(ss, n, ',');)
      if (!n.empty()) job.names.push_back(n);
    dnf::cli::take_common(prog, job, config);
    config["count"] = job.count;
    config["shape_prior"] = job.shape_prior;
    config["motion_prior"] = job.motion_prior;
    config["shapes"] = job.shapes;
    config["names"] = job.names;
    config["context_mode"] = job.context_mode;
    config["eta"] = job.eta;
    job.config = config;
    const auto rep = dnf::diffusion::sample(job);
    char buf[160];
    std::snprintf(buf, sizeof buf, "%lld sequences of %lld frames (%lld window passes each, %s context), %.2fs",
                  (long long)rep.count, (long long)rep.frames, (long long)rep.passes, rep.context_mode.c_str(), rep.seconds);
    dnf::cli::info(buf);
  });
}
