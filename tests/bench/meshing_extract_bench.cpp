// Extraction cost: field evaluations and time, dense vs sparse, at resolution 128 and 256.
// The field is a clamped torus SDF (like the shape network, saturating at +-0.1); with --mlp a
// negligible term from a small ReLU MLP (width 32, 8 layers) is added so each evaluation costs
// about what a small network costs (slow: ~1 minute dense at 256). Prints one JSON object.
//   meshing_extract_bench [--mlp] [resolutions...]   (default 128 256)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/cli/program.hpp"
#include "common/geometry/level_set.hpp"
#include "common/meshing/sdf_grid.hpp"

namespace {
struct Mlp {
  int width = 32, depth = 8;
  std::vector<std::vector<float>> w;
  Mlp() {
    uint64_t state = 7;
    auto uniform = [&state] {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      return static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0);
    };
    for (int l = 0; l <= depth; ++l) {
      const int in = l == 0 ? 3 : width, out = l == depth ? 1 : width;
      std::vector<float> m(in * out);
      for (auto& v : m) v = static_cast<float>((uniform() * 2 - 1) / std::sqrt(in));
      w.push_back(m);
    }
  }
  void eval(const float* x, int64_t n, float* out) const {
    std::vector<float> a(width), b(width);
    for (int64_t p = 0; p < n; ++p) {
      const float* xi = x + 3 * p;
      int in = 3;
      std::copy(xi, xi + 3, a.begin());
      for (int l = 0; l <= depth; ++l) {
        const int o = l == depth ? 1 : width;
        for (int j = 0; j < o; ++j) {
          float s = 0;
          for (int i = 0; i < in; ++i) s += w[l][j * in + i] * a[i];
          b[j] = l == depth ? s : std::max(s, 0.0f);
        }
        std::swap(a, b);
        in = o;
      }
      out[p] = a[0];
    }
  }
};
}  // namespace

int main(int argc, char** argv) {
  std::vector<int> res;
  bool with_mlp = false;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--mlp") with_mlp = true;
    else res.push_back(std::atoi(argv[i]));
  }
  if (res.empty()) res = {128, 256};
  const Mlp mlp;
  int64_t calls = 0;
  dnf::meshing::SdfFunction field = [&](const float* xyz, int64_t n, float* out) {
    if (with_mlp) mlp.eval(xyz, n, out);
    else std::fill(out, out + n, 0.0f);
    for (int64_t i = 0; i < n; ++i) {
      const float* p = xyz + 3 * i;
      const float q = std::sqrt(p[0] * p[0] + p[1] * p[1]) - 0.5f;
      const float d = std::sqrt(q * q + p[2] * p[2]) - 0.2f;
      out[i] = std::max(-0.1f, std::min(0.1f, d)) + 1e-7f * out[i];
    }
    calls += n;
  };
  nlohmann::json runs = nlohmann::json::array();
  for (int r : res) {
    for (bool sparse : {true, false}) {
      dnf::meshing::GridOptions opt;
      opt.resolution = r;
      opt.sparse = sparse;
      const double t0 = dnf::cli::now_seconds();
      const auto g = dnf::meshing::evaluate_sdf(field, opt);
      const double t1 = dnf::cli::now_seconds();
      const auto m = dnf::geometry::mesh_level_set(*g.grid);
      const double t2 = dnf::cli::now_seconds();
      runs.push_back({{"resolution", r},
                      {"path", sparse ? "sparse" : "dense"},
                      {"stride", g.stats.stride},
                      {"evaluations", g.stats.evaluations},
                      {"dense_evaluations", g.stats.dense_evaluations},
                      {"fraction", double(g.stats.evaluations) / g.stats.dense_evaluations},
                      {"evaluate_seconds", t1 - t0},
                      {"mesh_seconds", t2 - t1},
                      {"vertices", m.num_vertices()},
                      {"faces", m.num_faces()}});
      std::fprintf(stderr, "res %d %s: %lld evaluations, %.2f s + mesh %.2f s\n", r, sparse ? "sparse" : "dense",
                   static_cast<long long>(g.stats.evaluations), t1 - t0, t2 - t1);
    }
  }
  std::printf("%s\n", nlohmann::json{{"bench", "meshing_extract"},
                                     {"field", with_mlp ? "clamped torus SDF + width-32 depth-8 MLP cost per point" : "clamped torus SDF"},
                                     {"runs", runs}}
                          .dump()
                          .c_str());
}
