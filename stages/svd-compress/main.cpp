// svd-compress: the SVD dictionary of a trained field, fine-tuned per instance (supplement sec. 1.1; docs/formats.md, dictionaries); writes
// the features the diffusion models learn.
#include <cstdio>

#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/dictionary/compress.hpp"
#include "common/io/atomic_file.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "svd-compress",
      "Factorise every layer of a trained shape or motion field by SVD (k components + a shared residual of "
      "rank r) and fine-tune per-instance coefficients (supplement sec. 1.1; docs/formats.md, dictionaries).",
      "--field: a dnf.shape-field or dnf.motion-field (fit-shape / fit-motion); SAMPLES...: the dnf.sdf-samples "
      "(shape) or dnf.motion-samples (motion) files of the field's sequences",
      "a dnf.shape-dict or dnf.motion-dict .h5: dictionary layers, features [I, D] or [I, F, D] with their "
      "token layout, names, codes, energy kept per layer, reconstruction quality before/after",
      "svd-compress --preset demo --field work/shape-field.h5 work/sdf/*.h5 -o work/shape-dict.h5");
  dnf::dictionary::CompressJob job;
  prog.app().add_option("--field", job.field, "Trained shape or motion field")->required()->type_name("PATH");
  prog.app().add_option("samples", job.samples, "Samples of the field's sequences")->required()->type_name("SAMPLES...");
  prog.add_output("Dictionary file to write");
  prog.add_force();
  prog.add_seed(1);
  prog.add_threads();
  dnf::nn::add_device_option(prog, job.device);
  dnf::nn::add_checkpoint_options(prog, job.checkpoint);
  dnf::nn::add_scale_options(prog, job.scale);
  std::string path = "auto", report;
  prog.app()
      .add_option("--variant", job.variant,
                  "dnf: fine-tuned coefficients and residual (the method); svd / latent (ablation baselines): "
                  "features of the code alone, every layer the shared field's SVD truncated to k (svd) or "
                  "whole (latent), no residual, no fine-tuning")
      ->check(CLI::IsMember({"dnf", "svd", "latent"}))
      ->capture_default_str();
  prog.app()
      .add_option("--dictionary", job.dictionary,
                  "Fit new instances against this trained dictionary (its shared parts, k, r and variant frozen; "
                  "only their coefficients are fine-tuned); --field is then their codes-only fit")
      ->type_name("PATH");
  prog.app().add_option("--report", report, "Also write the run's report as JSON (quality, energy, token layout, speed)")
      ->type_name("PATH");
  prog.app()
      .add_option("--path", path, "Layer evaluation in training: auto (by points per instance), factorised, composed")
      ->check(CLI::IsMember({"auto", "factorised", "composed"}))
      ->capture_default_str();
  // The section (shape_dict or motion_dict) follows the field's kind, known after parsing.
  dnf::cli::PresetOptions opts(prog, "shape_dict|motion_dict", dnf::dictionary::compress_keys());
  return prog.run(argc, argv, [&] {
    const std::string kind = dnf::dictionary::field_kind(job.field);
    const std::string section = kind + "_dict";
    nlohmann::json config = opts.resolve(section);
    const std::string where = "preset " + opts.preset_name() + ": " + section;
    job.settings = dnf::dictionary::CompressSettings::from_json(config, kind, where);
    job.path = path == "factorised" ? dnf::dictionary::EvalPath::kFactorised
               : path == "composed" ? dnf::dictionary::EvalPath::kComposed
                                    : dnf::dictionary::EvalPath::kAuto;
    dnf::cli::take_common(prog, job, config);
    config["kind"] = kind;
    config["path"] = path;
    config["variant"] = job.variant;
    if (!job.dictionary.empty()) config["dictionary"] = job.dictionary;
    config["field"] = job.field;
    config["inputs"] = job.samples.size();
    job.config = config;
    if (!report.empty() && report == job.output) throw dnf::UsageError("--report must differ from -o");
    const auto rep = dnf::dictionary::svd_compress(job);
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "%lld %s instances, feature %lld values; %s: field %.5f, dictionary before %.5f, after %.5f "
                  "(%lld epochs, %.1fs, %.3g steps/s, %.3g points/s)",
                  static_cast<long long>(rep.instances), rep.kind.c_str(), static_cast<long long>(rep.feature_dim),
                  rep.metric.c_str(), rep.error_field, rep.error_before, rep.error_after,
                  static_cast<long long>(rep.epochs), rep.seconds, rep.steps_per_second, rep.points_per_second);
    dnf::cli::info(buf);
    if (!report.empty()) {
      const std::string text = dnf::dictionary::report_json(rep).dump(2) + "\n";
      dnf::io::write_all(report, std::vector<char>(text.begin(), text.end()), true);
    }
  });
}
