// synth-animals: a seeded, DeformingThings4D-like data set of animated animals (.anime files
// and manifest.tsv), for the demo, the tests and anyone without the real data.
#include <sstream>

#include "common/cli/program.hpp"
#include "common/geometry/topology.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/mesh_io.hpp"
#include "common/synth/dataset.hpp"

namespace {

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ','))
    if (!part.empty()) out.push_back(part);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "synth-animals", "Generate a seeded data set of animated synthetic animals (rigged, skinned, closed meshes).",
      "nothing (everything comes from --seed)",
      "DIR/<identity>_<motion>.anime (or .h5) per sequence and DIR/manifest.tsv (file, identity, body_plan, "
      "motion, split)",
      "synth-animals --out data/synth --identities 8 --motions 3 --frames 16 --seed 1");
  dnf::synth::DatasetOptions opt;
  std::string out_dir, plans, motion_list, format = "anime";
  auto& app = prog.app();
  app.add_option("--out", out_dir, "Output folder (written whole at the end; an existing one needs --force)")->required();
  app.add_option("--identities", opt.identities, "Number of animals (identity i gets body plan i mod #plans)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  app.add_option("--motions", opt.motions,
                 "Motions per animal: the first N of walk, idle, jump, trot, tailwag, gallop")
      ->check(CLI::Range(1, 6))
      ->capture_default_str();
  app.add_option("--frames", opt.frames, "Frames per sequence")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--body-plans", plans, "Comma-separated plans to cycle through (default: dog,horse,biped,dachshund,snake,bear)");
  app.add_option("--motion-list", motion_list, "Comma-separated motions instead of the first --motions");
  app.add_option("--vertices", opt.target_vertices, "Target vertex count of each mesh")
      ->check(CLI::Range(int64_t(100), int64_t(10000000)))
      ->capture_default_str();
  app.add_option("--test-fraction", opt.test_fraction, "Share of sequences held out as test (whole sequences)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--holdout-identities", opt.holdout_identities, "Identities whose every sequence is test")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  app.add_option("--format", format, "Sequence file format: anime or h5")->capture_default_str()->check(
      CLI::IsMember({"anime", "h5"}));
  prog.add_force();
  prog.add_seed(1);
  prog.add_threads();
  return prog.run(argc, argv, [&] {
    opt.seed = prog.common().seed;
    opt.body_plans = split_list(plans);
    opt.motion_list = split_list(motion_list);
    opt.extension = format == "h5" ? ".h5" : ".anime";
    if (!opt.motion_list.empty()) opt.motions = static_cast<int>(opt.motion_list.size());
    // The whole folder at the end, or nothing (refused up front when it exists without --force).
    dnf::io::OutputFolder folder(out_dir, prog.common().force);
    if (opt.motions == 1 && opt.test_fraction > 0 && opt.holdout_identities == 0)
      dnf::cli::warn("with one motion per identity no sequence can be held out; every sequence is train "
                     "(use --holdout-identities for a test set)");
    const double t0 = dnf::cli::now_seconds();
    std::vector<dnf::synth::Identity> ids;
    const auto items = dnf::synth::make_dataset(opt, &ids);
    const nlohmann::json config = {{"identities", opt.identities}, {"motions", opt.motions}, {"frames", opt.frames},
                                   {"body_plans", plans}, {"motion_list", motion_list},
                                   {"vertices", opt.target_vertices}, {"test_fraction", opt.test_fraction},
                                   {"holdout_identities", opt.holdout_identities}, {"format", format}};
    for (const auto& it : items)
      dnf::io::write_sequence(folder.file(it.file), it.sequence, prog.provenance(dnf::io::kMeshSequenceFormat, config),
                              true);
    const std::string manifest = dnf::synth::manifest_tsv(items);
    dnf::io::write_all(folder.file("manifest.tsv"), std::vector<char>(manifest.begin(), manifest.end()), true);
    folder.commit();
    for (const auto& id : ids) {
      const auto t = dnf::geometry::analyze(id.rest);
      dnf::cli::info(id.name + ": " + id.plan.kind + ", " + std::to_string(id.rest.num_vertices()) + " vertices, " +
                     std::to_string(id.rest.num_faces()) + " triangles, " + std::to_string(id.plan.bones.size()) +
                     " bones, " + (t.closed() && t.manifold() ? "closed manifold" : "NOT closed/manifold") + ", " +
                     std::to_string(t.components) + " component(s)");
    }
    int test = 0;
    for (const auto& it : items) test += it.split == "test";
    char buf[160];
    std::snprintf(buf, sizeof buf, "wrote %zu sequences (%d test) of %lld frames to %s in %.1f s", items.size(), test,
                  static_cast<long long>(opt.frames), out_dir.c_str(), dnf::cli::now_seconds() - t0);
    dnf::cli::info(buf);
  });
}
