// evaluate: MMD / COV / 1-NNA of generated mesh sequences against references (SPEC 7).
#include <iostream>

#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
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
  double emd_epsilon = 1e-5;
  prog.app().add_option("--generated", generated, "Generated sequences: folder of .anime or manifest.tsv")->required();
  prog.app().add_option("--reference", reference, "Reference sequences: folder of .anime or manifest.tsv")->required();
  prog.app().add_option("--train", train, "Training sequences, for the nearest-training-sequence (copy) report");
  prog.app().add_option("--split", split, "Keep only manifest rows of this split (generated and reference)");
  prog.app()
      .add_option("--train-split", train_split, "Split of the --train manifest's rows to use")
      ->capture_default_str();
  prog.app().add_option("--frames", frames, "Compare the first N frames (0: all; sequences must agree)")->capture_default_str();
  prog.app().add_flag("--emd", emd, "Also compute the EMD versions (auction algorithm; slow: O(points^2) per frame pair)");
  prog.app().add_option("--emd-epsilon", emd_epsilon, "EMD accuracy: mean matching cost within this of optimal")->capture_default_str();
  dnf::cli::PresetOptions opts(prog.app(), "evaluate");
  opts.add("points", "Surface points per frame");
  prog.add_output("Output JSON ('-' = stdout)");
  prog.add_force();
  prog.add_seed(1);
  prog.add_threads();
  return prog.run(argc, argv, [&] {
    const nlohmann::json cfg = opts.resolve();
    dnf::metrics::EvaluateOptions opt;
    opt.points = cfg.at("points").get<int64_t>();
    if (opt.points < 1) throw dnf::UsageError("--points must be positive");
    if (frames < 0) throw dnf::UsageError("--frames must be >= 0");
    if (!(emd_epsilon > 0)) throw dnf::UsageError("--emd-epsilon must be positive");
    opt.frames = frames;
    opt.seed = prog.common().seed;
    opt.emd = emd;
    opt.emd_epsilon = emd_epsilon;
    const std::string out = prog.common().output;
    if (out != "-") dnf::io::check_output_path(out, prog.common().force);
    const auto gen = dnf::metrics::load_set(dnf::metrics::list_sequences(generated, split), opt, "generated");
    const auto ref = dnf::metrics::load_set(dnf::metrics::list_sequences(reference, split), opt, "reference");
    dnf::metrics::PreparedSet tr;
    if (!train.empty()) tr = dnf::metrics::load_set(dnf::metrics::list_sequences(train, train_split), opt, "train");
    nlohmann::json j = dnf::metrics::evaluate_sets(gen, ref, tr, opt);
    nlohmann::json config = cfg;
    config.update({{"generated", generated}, {"reference", reference}, {"train", train}, {"split", split},
                   {"train_split", train_split}, {"frames", frames}, {"emd", emd}, {"emd_epsilon", emd_epsilon}});
    const auto prov = prog.provenance("dnf.metrics", config);
    nlohmann::json doc = {{"format", prov.format},     {"format_version", prov.version}, {"producer", prov.producer},
                          {"command", prov.command},   {"config", prov.config},          {"seed", prov.seed}};
    doc.update(j);
    const std::string text = doc.dump(2) + "\n";
    if (out == "-") std::cout << text << std::flush;  // JSON is text: fine on a terminal
    else dnf::io::write_all(out, std::vector<char>(text.begin(), text.end()), prog.common().force);
    dnf::cli::info("MMD-CD " + std::to_string(j["MMD-CD"].get<double>()) + ", COV-CD " +
                   std::to_string(j["COV-CD"].get<double>()) + ", 1-NNA-CD " +
                   std::to_string(j["1-NNA-CD"].get<double>()) + " -> " + out);
  });
}
