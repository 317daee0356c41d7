// evaluate: MMD / COV / 1-NNA of generated mesh sequences against references (docs/stages.md, evaluate).
#include <iostream>

#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/formats/metrics_file.hpp"
#include "common/io/atomic_file.hpp"
#include "common/metrics/evaluate.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "evaluate", "MMD, COV and 1-NNA (Chamfer; EMD with --emd) of generated sequences against references.",
      "--generated and --reference (and --train): folders of .anime files or manifest.tsv files "
      "(tab-separated, a `file` column, optional `split` and `name`)",
      "a JSON report (-o): metrics, counts, points, seed, normalisation, per-sample nearest reference/train",
      "evaluate --generated out/meshes --reference data/manifest.tsv --split test -o metrics.json");
  std::string generated, reference, train, split, train_split = "train";
  bool emd = false;
  int64_t frames = 0;
  double emd_epsilon = 1e-5, confidence = 0.95;
  int64_t bootstrap = 1000, train_draws = 0;
  prog.app().add_option("--generated", generated, "Generated sequences: folder of .anime or manifest.tsv")->required();
  prog.app().add_option("--reference", reference, "Reference sequences: folder of .anime or manifest.tsv")->required();
  prog.app().add_option("--train", train, "Training sequences, for the nearest-training-sequence (copy) report");
  prog.app().add_option("--split", split, "Keep only manifest rows of this split (generated and reference)");
  prog.app()
      .add_option("--train-split", train_split, "Split of the --train manifest's rows to use")
      ->capture_default_str();
  prog.app()
      .add_option("--frames", frames, "Compare the first N frames (0: all; sequences must agree)")
      ->check(CLI::Range(int64_t(0), int64_t(100000)))
      ->capture_default_str();
  prog.app().add_flag("--emd", emd, "Also compute the EMD versions (auction algorithm; slow: O(points^2) per frame pair)");
  prog.app()
      .add_option("--emd-epsilon", emd_epsilon, "EMD accuracy: mean matching cost within this of optimal")
      ->check(CLI::Range(1e-12, 1.0))
      ->capture_default_str();
  prog.app()
      .add_option("--bootstrap", bootstrap, "Bootstrap resamples for the metrics' confidence intervals (0: none)")
      ->check(CLI::Range(int64_t(0), int64_t(1000000)))
      ->capture_default_str();
  prog.app()
      .add_option("--confidence", confidence, "Level of the confidence intervals")
      ->check(CLI::Range(0.5, 0.999))
      ->capture_default_str();
  prog.app()
      .add_option("--train-draws", train_draws,
                  "With --train: also score this many random draws of training sequences (as many as the samples) "
                  "against the references: what reproducing the training data scores at this set size (0: none)")
      ->check(CLI::Range(int64_t(0), int64_t(100000)))
      ->capture_default_str();
  dnf::cli::PresetOptions opts(prog, "evaluate", dnf::metrics::evaluate_keys());
  prog.add_output("Output JSON ('-' = stdout)");
  prog.add_force();
  prog.add_seed(1);
  prog.add_threads();
  return prog.run(argc, argv, [&] {
    const nlohmann::json cfg = opts.resolve();
    dnf::metrics::EvaluateOptions opt;
    opt.points = cfg.at("points").get<int64_t>();
    opt.frames = frames;
    opt.seed = prog.common().seed;
    opt.emd = emd;
    opt.emd_epsilon = emd_epsilon;
    opt.bootstrap = bootstrap;
    opt.confidence = confidence;
    opt.train_draws = train_draws;
    if (train_draws > 0 && train.empty()) throw dnf::UsageError("--train-draws needs --train");
    const std::string out = prog.common().output;
    if (out != "-") dnf::io::check_output_path(out, prog.common().force);
    const auto gen = dnf::metrics::load_set(dnf::metrics::list_sequences(generated, split), opt, "generated");
    const auto ref = dnf::metrics::load_set(dnf::metrics::list_sequences(reference, split), opt, "reference");
    dnf::metrics::PreparedSet tr;
    if (!train.empty()) tr = dnf::metrics::load_set(dnf::metrics::list_sequences(train, train_split), opt, "train");
    nlohmann::json j = dnf::metrics::evaluate_sets(gen, ref, tr, opt);
    nlohmann::json config = cfg;
    config.update({{"generated", generated}, {"reference", reference}, {"train", train}, {"split", split},
                   {"train_split", train_split}, {"frames", frames}, {"emd", emd}, {"emd_epsilon", emd_epsilon},
                   {"bootstrap", bootstrap}, {"confidence", confidence},
                   {"train_draws", train_draws}});
    const nlohmann::json doc = dnf::formats::metrics_document(j, prog.provenance("", config));
    const std::string text = doc.dump(2) + "\n";
    if (out == "-") std::cout << text << std::flush;  // JSON is text: fine on a terminal
    else dnf::io::write_all(out, std::vector<char>(text.begin(), text.end()), prog.common().force);
    auto with_interval = [&](const std::string& key) {
      std::string t = key + " " + std::to_string(j[key].get<double>());
      if (j.contains("intervals"))
        t += " [" + std::to_string(j["intervals"][key][0].get<double>()) + ", " +
             std::to_string(j["intervals"][key][1].get<double>()) + "]";
      return t;
    };
    dnf::cli::info(with_interval("MMD-CD") + ", " + with_interval("COV-CD") + ", " + with_interval("1-NNA-CD") +
                   " -> " + out);
  });
}
