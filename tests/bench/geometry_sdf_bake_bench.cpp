// sdf-bake speed: samples/s and seconds per shape at paper size (50,000 uniform + 150,000 near
// samples; level set at resolution 256) and demo size (8,000 + 24,000; resolution 128) on a
// 5,120-triangle torus. The samples never depend on the grid (it is built only for --grid), so
// both are timed separately. Prints one JSON object.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>
#include <tbb/info.h>

#include "common/geometry/level_set.hpp"
#include "common/geometry/sdf_samples.hpp"
#include "common/io/mesh.hpp"

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

dnf::Mesh torus() {
  const int nu = 80, nv = 32;  // 5,120 triangles, longest side 1.8 like a normalised shape
  dnf::Mesh m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, w = 2 * M_PI * j / nv, r = 0.65 + 0.25 * std::cos(w);
      m.vertices.push_back({float(r * std::cos(u)), float(r * std::sin(u)), float(0.25 * std::sin(w))});
    }
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
      m.faces.push_back({a, b, c});
      m.faces.push_back({a, c, d});
    }
  return m;
}

nlohmann::json run(const dnf::Mesh& m, int64_t uniform, int64_t near, int resolution) {
  namespace geo = dnf::geometry;
  const double t0 = now();
  const geo::SignedDistance sd(m);
  const double t1 = now();
  geo::SdfSampling opts;
  opts.uniform = uniform;
  opts.near = near;
  const auto s = geo::sample_sdf(m.vertices[0].data(), m.num_vertices(), m.faces, sd, opts, 1, "bench");
  const double t2 = now();
  const auto grid = geo::bake_level_set(m.vertices[0].data(), m.num_vertices(), m.faces, sd.distance(), sd.winding(),
                                        resolution, 0.1);
  const double t3 = now();
  // Per-query costs on one thread, near the surface (the near samples' points).
  double dsum = 0;
  const int64_t q = std::min<int64_t>(near, 20000);
  const double t4 = now();
  for (int64_t i = uniform; i < uniform + q; ++i) dsum += sd.distance().distance({s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]});
  const double t5 = now();
  for (int64_t i = uniform; i < uniform + q; ++i) dsum += sd.winding().inside({s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]});
  const double t6 = now();
  return {{"distance_query_us", (t5 - t4) / q * 1e6},
          {"winding_query_us", (t6 - t5) / q * 1e6},
          {"checksum", dsum},{"uniform", uniform},
          {"near", near},
          {"resolution", resolution},
          {"build_s", t1 - t0},
          {"samples_s", t2 - t1},
          {"samples_per_s", (uniform + near) / (t2 - t1)},
          {"s_per_sequence_without_grid", t2 - t0},
          {"grid_s", t3 - t2},
          {"grid_active_voxels", grid->activeVoxelCount()},
          {"s_per_sequence_with_grid", t3 - t0}};
}

}  // namespace

int main() {
  const auto m = torus();
  nlohmann::json j = {{"bench", "geometry_sdf_bake"},
                      {"triangles", m.num_faces()},
                      {"threads", tbb::info::default_concurrency()}};
  j["demo"] = run(m, 8000, 24000, 128);
  j["paper"] = run(m, 50000, 150000, 256);
  std::printf("%s\n", j.dump(2).c_str());
}
