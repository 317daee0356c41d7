// mesh-sample speed: samples/s and seconds per sequence (normalise, sample, evaluate every frame,
// write the HDF5 file) at paper size (200,000 points x 16 frames) and demo size (20,000 x 16) on a
// 5,120-triangle torus that bends and turns over the frames. Prints one JSON object.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>
#include <tbb/info.h>

#include "common/formats/samples.hpp"
#include "common/geometry/motion_samples.hpp"
#include "common/geometry/normalize.hpp"
#include "common/io/mesh.hpp"

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

dnf::MeshSequence bending_torus(int frames) {
  const int nu = 80, nv = 32;  // 5,120 triangles
  dnf::MeshSequence s;
  s.num_frames = frames;
  s.num_vertices = nu * nv;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
      s.faces.push_back({a, b, c});
      s.faces.push_back({a, c, d});
    }
  s.positions.resize(static_cast<size_t>(frames) * s.num_vertices * 3);
  for (int f = 0; f < frames; ++f)
    for (int i = 0; i < nu; ++i)
      for (int j = 0; j < nv; ++j) {
        const double u = 2 * M_PI * i / nu, w = 2 * M_PI * j / nv, r = 0.6 + 0.2 * std::cos(w);
        double x = r * std::cos(u), y = r * std::sin(u), z = 0.2 * std::sin(w) + 0.1 * f / frames * x * x;
        const double t = 0.05 * f;
        float* p = s.frame(f) + 3 * (i * nv + j);
        p[0] = static_cast<float>(std::cos(t) * x - std::sin(t) * y + 3);
        p[1] = static_cast<float>(std::sin(t) * x + std::cos(t) * y - 1);
        p[2] = static_cast<float>(z + 2);
      }
  return s;
}

nlohmann::json run(const dnf::MeshSequence& input, int64_t points, int repeats) {
  namespace geo = dnf::geometry;
  double compute = 1e30, total = 1e30;
  for (int r = 0; r < repeats; ++r) {
    const double t0 = now();
    auto seq = input;
    const auto n = geo::compute_normalization(seq, "bench");
    geo::apply_normalization(seq, n);
    geo::SurfaceSampling opts;
    opts.count = points;
    const auto ms = geo::sample_motion(seq, opts, 1, "bench");
    const double t1 = now();
    const std::string path = "/tmp/dnf_mesh_sample_bench_" + std::to_string(points) + ".h5";
    dnf::h5::Writer w(path, dnf::h5::Provenance(), true);
    dnf::formats::write_motion_samples(w, {"bench", n, {}, ms});
    w.commit();
    const double t2 = now();
    std::remove(path.c_str());
    compute = std::min(compute, t1 - t0);
    total = std::min(total, t2 - t0);
  }
  const double evaluated = static_cast<double>(points) * input.num_frames;
  return {{"points", points},
          {"frames", input.num_frames},
          {"compute_s", compute},
          {"s_per_sequence", total},
          {"samples_per_s", points / compute},
          {"frame_points_per_s", evaluated / compute}};
}

}  // namespace

int main() {
  const auto seq = bending_torus(16);
  nlohmann::json j = {{"bench", "geometry_mesh_sample"},
                      {"triangles", seq.num_faces()},
                      {"vertices", seq.num_vertices},
                      {"threads", tbb::info::default_concurrency()}};
  j["paper"] = run(seq, 200000, 2);
  j["demo"] = run(seq, 20000, 3);
  std::printf("%s\n", j.dump(2).c_str());
}
