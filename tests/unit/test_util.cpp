// Test fixtures: temporary folders and analytic meshes (see test_util.hpp).
#include "tests/unit/test_util.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <stdexcept>

namespace dnf::test {

TempDir::TempDir() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "dnf-test-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

bool file_exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

Mesh make_sphere(float radius, int subdivisions) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<Vec3f> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Tri> f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                        {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                        {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  auto normalize = [](Vec3f p) {
    const float n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    return Vec3f{p[0] / n, p[1] / n, p[2] / n};
  };
  for (auto& p : v) p = normalize(p);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const Vec3f p = normalize({(v[a][0] + v[b][0]) / 2, (v[a][1] + v[b][1]) / 2, (v[a][2] + v[b][2]) / 2});
      v.push_back(p);
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Tri> next;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f = next;
  }
  Mesh m;
  for (auto& p : v) m.vertices.push_back({p[0] * radius, p[1] * radius, p[2] * radius});
  m.faces = f;
  return m;
}

Mesh make_box(float hx, float hy, float hz) {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back({(i & 1 ? hx : -hx), (i & 2 ? hy : -hy), (i & 4 ? hz : -hz)});
  // Outward-facing quads (counter-clockwise seen from outside), split into triangles.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.push_back({q[0], q[1], q[2]});
    m.faces.push_back({q[0], q[2], q[3]});
  }
  return m;
}

Mesh make_torus(float major, float minor, int nu, int nv) {
  Mesh m;
  const float pi = 3.14159265358979f;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const float u = 2 * pi * i / nu, w = 2 * pi * j / nv;
      const float r = major + minor * std::cos(w);
      m.vertices.push_back({r * std::cos(u), r * std::sin(u), minor * std::sin(w)});
    }
  auto id = [&](int i, int j) { return ((i + nu) % nu) * nv + (j + nv) % nv; };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

Mesh make_capsule(float radius, float half_length, int segments) {
  // A UV sphere whose upper and lower hemispheres are pushed apart along z.
  Mesh m;
  const float pi = 3.14159265358979f;
  const int rings = segments;  // even number of latitude bands
  m.vertices.push_back({0, 0, half_length + radius});
  for (int r = 1; r < rings; ++r) {
    const float phi = pi * r / rings;
    const float z = radius * std::cos(phi) + (r <= rings / 2 ? half_length : -half_length);
    for (int s = 0; s < segments; ++s) {
      const float th = 2 * pi * s / segments;
      m.vertices.push_back({radius * std::sin(phi) * std::cos(th), radius * std::sin(phi) * std::sin(th), z});
    }
  }
  m.vertices.push_back({0, 0, -half_length - radius});
  const int bottom = static_cast<int>(m.vertices.size()) - 1;
  auto ring = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) m.faces.push_back({0, ring(1, s), ring(1, s + 1)});
  for (int r = 1; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      m.faces.push_back({ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)});
      m.faces.push_back({ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)});
    }
  for (int s = 0; s < segments; ++s) m.faces.push_back({bottom, ring(rings - 1, s + 1), ring(rings - 1, s)});
  return m;
}

h5::Provenance provenance(const std::string& format, const std::string& producer) {
  h5::Provenance p;
  p.format = format;
  p.producer = producer;
  return p;
}

double worst_window_difference(const std::vector<float>& a, const std::vector<float>& b, size_t window) {
  double worst = 0;
  for (size_t e = 0; e + window <= a.size() && e + window <= b.size(); e += window) {
    double ma = 0, mb = 0;
    for (size_t i = e; i < e + window; ++i) ma += a[i], mb += b[i];
    worst = std::max(worst, std::abs(mb - ma) / ma);
  }
  return worst;
}

}  // namespace dnf::test
