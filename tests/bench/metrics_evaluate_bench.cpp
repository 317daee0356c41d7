// evaluate's cost: 100 generated x 100 reference sequences of 16 frames, 2,048 points per frame
// (SPEC 7): sampling + normalisation, then the Chamfer matrices (gen x ref, ref x ref, gen x gen)
// and MMD / COV / 1-NNA. Prints one JSON object.
//   metrics_evaluate_bench [sequences=100] [frames=16] [points=2048]
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <vector>

#include <nlohmann/json.hpp>
#include <tbb/info.h>

#include "common/cli/program.hpp"
#include "common/io/random.hpp"
#include "common/metrics/chamfer.hpp"
#include "common/metrics/evaluate.hpp"

namespace {
// An icosahedron-free fixture: a box of 12 triangles, stretched per sequence and swaying per frame.
dnf::MeshSequence sequence(int i, int frames, uint64_t salt) {
  dnf::Rng r(salt * 1000 + i);
  const float sx = 0.5f + r.uniform(), sy = 0.3f + 0.5f * r.uniform(), sz = 0.2f + 0.4f * r.uniform();
  dnf::Mesh box;
  for (int v = 0; v < 8; ++v) box.vertices.push_back({(v & 1 ? sx : -sx), (v & 2 ? sy : -sy), (v & 4 ? sz : -sz)});
  box.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
               {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  std::vector<dnf::Mesh> f;
  for (int t = 0; t < frames; ++t) {
    dnf::Mesh m = box;
    for (auto& v : m.vertices) v[0] += 0.05f * t * v[2];
    f.push_back(m);
  }
  return dnf::MeshSequence::from_meshes(f);
}
}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 100;
  const int frames = argc > 2 ? std::atoi(argv[2]) : 16;
  dnf::metrics::EvaluateOptions opt;
  opt.points = argc > 3 ? std::atoll(argv[3]) : 2048;
  std::vector<dnf::MeshSequence> g, r;
  std::vector<std::string> names, paths;
  for (int i = 0; i < n; ++i) {
    g.push_back(sequence(i, frames, 1));
    r.push_back(sequence(i, frames, 2));
    names.push_back("s" + std::to_string(i));
    paths.push_back(names.back());
  }
  const std::clock_t c0 = std::clock();
  const double t0 = dnf::cli::now_seconds();
  const auto gs = dnf::metrics::prepare_set(g, names, paths, opt);
  const auto rs = dnf::metrics::prepare_set(r, names, paths, opt);
  const double t1 = dnf::cli::now_seconds();
  // One frame pair alone, for the per-pair cost.
  const int reps = 200;
  double sink = 0;
  for (int k = 0; k < reps; ++k)
    sink += dnf::metrics::chamfer_sq(gs.packed[0].frame(0), opt.points, gs.packed[0].padded,
                                     rs.packed[k % n].frame(0), opt.points, rs.packed[0].padded);
  const double t2 = dnf::cli::now_seconds();
  const auto j = dnf::metrics::evaluate_sets(gs, rs, dnf::metrics::PreparedSet{}, opt);
  const double t3 = dnf::cli::now_seconds();
  const double pairs = (double(n) * n + 2.0 * n * (n - 1) / 2) * frames;
  std::printf("%s\n", nlohmann::json{{"bench", "metrics_evaluate"},
                                     {"sequences", n},
                                     {"frames", frames},
                                     {"points", opt.points},
                                     {"threads", tbb::info::default_concurrency()},
                                     {"prepare_seconds", t1 - t0},
                                     {"metrics_seconds", t3 - t2},
                                     {"total_seconds", (t1 - t0) + (t3 - t2)},
                                     {"process_cpu_seconds", double(std::clock() - c0) / CLOCKS_PER_SEC},
                                     {"frame_pairs", pairs},
                                     {"chamfer_ms_per_frame_pair_1thread", 1e3 * (t2 - t1) / reps},
                                     {"MMD-CD", j["MMD-CD"]},
                                     {"COV-CD", j["COV-CD"]},
                                     {"1-NNA-CD", j["1-NNA-CD"]},
                                     {"checksum", sink}}
                          .dump()
                          .c_str());
}
