// Software rasterizer (see raster.hpp).
#include "common/render/raster.hpp"

#include <algorithm>
#include <cmath>

#include "common/io/error.hpp"

namespace dnf::render {
namespace {

Vec3d sub(const Vec3d& a, const Vec3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec3d& a, const Vec3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec3d normalized(const Vec3d& a) {
  const double n = std::sqrt(dot(a, a));
  return n > 0 ? Vec3d{a[0] / n, a[1] / n, a[2] / n} : a;
}

}  // namespace

View parse_view(const std::string& name) {
  if (name == "front") return View::Front;
  if (name == "side") return View::Side;
  if (name == "top") return View::Top;
  if (name == "3q") return View::ThreeQuarter;
  throw UsageError("unknown view '" + name + "'", "use front, side, top or 3q");
}

const char* view_name(View v) {
  switch (v) {
    case View::Front: return "front";
    case View::Side: return "side";
    case View::Top: return "top";
    default: return "3q";
  }
}

Camera frame_camera(const Box& box, View view, int width, int height, int up_axis, double margin) {
  // Directions in a y-up, x-forward frame (the synthetic animals face +x), then permuted so
  // that `up_axis` is up: data axis up_axis plays the role of y.
  Vec3d dir, world_up{0, 1, 0};
  switch (view) {
    case View::Front: dir = {-1, 0, 0}; break;       // looking at the face
    case View::Side: dir = {0, 0, -1}; break;        // from the animal's right side... +x to the right
    case View::Top: dir = {0, -1, 0}, world_up = {1, 0, 0}; break;
    default: dir = normalized({-0.55, -0.42, -1.0}); break;  // three-quarter from front-right, above
  }
  auto permute = [&](const Vec3d& v) -> Vec3d {
    // y-up frame (x, y, z) -> data frame with up_axis as "y": (1: identity), 2: z up (x, y, z) =
    // (x, -z, y) keeps right-handedness, 0: x up.
    if (up_axis == 2) return {v[0], -v[2], v[1]};
    if (up_axis == 0) return {v[1], v[2], v[0]};
    return v;
  };
  Camera c;
  c.width = width, c.height = height;
  c.forward = normalized(permute(dir));
  const Vec3d up = permute(world_up);
  c.right = normalized(cross(c.forward, up));
  c.up = cross(c.right, c.forward);
  c.center = {(box.lo[0] + box.hi[0]) / 2, (box.lo[1] + box.hi[1]) / 2, (box.lo[2] + box.hi[2]) / 2};
  double ex = 1e-9, ey = 1e-9, ez = 1e-9;
  for (int i = 0; i < 8; ++i) {
    const Vec3d p{i & 1 ? box.hi[0] : box.lo[0], i & 2 ? box.hi[1] : box.lo[1], i & 4 ? box.hi[2] : box.lo[2]};
    const Vec3d d = sub(p, c.center);
    ex = std::max(ex, std::abs(dot(d, c.right)));
    ey = std::max(ey, std::abs(dot(d, c.up)));
    ez = std::max(ez, std::abs(dot(d, c.forward)));
  }
  const double usable = 1.0 - 2 * margin;
  c.pixels_per_unit = std::min(usable * width / (2 * ex), usable * height / (2 * ey));
  c.depth_offset = ez + 1.0;  // depths are positive
  return c;
}

std::vector<float> vertex_normals(const float* v, int64_t nv, const std::vector<Tri>& faces) {
  std::vector<double> acc(static_cast<size_t>(nv) * 3, 0.0);
  for (const Tri& t : faces) {
    const float *a = v + 3 * t[0], *b = v + 3 * t[1], *c = v + 3 * t[2];
    const Vec3d e1{double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
    const Vec3d e2{double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
    const Vec3d n = cross(e1, e2);  // length = 2 * area: area weighting for free
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j) acc[3 * t[k] + j] += n[j];
  }
  std::vector<float> out(acc.size());
  for (int64_t i = 0; i < nv; ++i) {
    const Vec3d n = normalized({acc[3 * i], acc[3 * i + 1], acc[3 * i + 2]});
    for (int j = 0; j < 3; ++j) out[3 * i + j] = static_cast<float>(n[j]);
  }
  return out;
}

void rasterize(const float* v, int64_t nv, const std::vector<Tri>& faces, const Camera& cam, const Shading& sh,
               Image& img) {
  const std::vector<float> normals = vertex_normals(v, nv, faces);
  // Screen positions: pixel centres at integer + 0.5, y down.
  std::vector<double> sx(nv), sy(nv), sz(nv);
  for (int64_t i = 0; i < nv; ++i) {
    const Vec3d d{v[3 * i] - cam.center[0], v[3 * i + 1] - cam.center[1], v[3 * i + 2] - cam.center[2]};
    sx[i] = cam.width / 2.0 + dot(d, cam.right) * cam.pixels_per_unit;
    sy[i] = cam.height / 2.0 - dot(d, cam.up) * cam.pixels_per_unit;
    sz[i] = dot(d, cam.forward) + cam.depth_offset;
  }
  // Key light from the upper left of the viewer, a weaker fill from the right.
  const Vec3d to_cam{-cam.forward[0], -cam.forward[1], -cam.forward[2]};
  Vec3d key = normalized({to_cam[0] + 0.9 * cam.up[0] - 0.6 * cam.right[0], to_cam[1] + 0.9 * cam.up[1] - 0.6 * cam.right[1],
                          to_cam[2] + 0.9 * cam.up[2] - 0.6 * cam.right[2]});
  Vec3d fill = normalized({to_cam[0] + 0.8 * cam.right[0], to_cam[1] + 0.8 * cam.right[1], to_cam[2] + 0.8 * cam.right[2]});
  for (const Tri& t : faces) {
    const int a = t[0], b = t[1], c = t[2];
    const double area = (sx[b] - sx[a]) * (sy[c] - sy[a]) - (sx[c] - sx[a]) * (sy[b] - sy[a]);
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({sx[a], sx[b], sx[c]}))));
    const int x1 = std::min(img.width - 1, static_cast<int>(std::ceil(std::max({sx[a], sx[b], sx[c]}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({sy[a], sy[b], sy[c]}))));
    const int y1 = std::min(img.height - 1, static_cast<int>(std::ceil(std::max({sy[a], sy[b], sy[c]}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        double w0 = (sx[b] - px) * (sy[c] - py) - (sx[c] - px) * (sy[b] - py);
        double w1 = (sx[c] - px) * (sy[a] - py) - (sx[a] - px) * (sy[c] - py);
        double w2 = (sx[a] - px) * (sy[b] - py) - (sx[b] - px) * (sy[a] - py);
        w0 /= area, w1 /= area, w2 /= area;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * sz[a] + w1 * sz[b] + w2 * sz[c];
        const size_t i = static_cast<size_t>(y) * img.width + x;
        if (z >= img.depth[i]) continue;
        Vec3d n{0, 0, 0};
        for (int k = 0; k < 3; ++k) n[k] = w0 * normals[3 * a + k] + w1 * normals[3 * b + k] + w2 * normals[3 * c + k];
        n = normalized(n);
        if (dot(n, to_cam) < 0) n = {-n[0], -n[1], -n[2]};  // open meshes: light the inside too
        const double diffuse = 0.72 * std::max(0.0, dot(n, key)) + 0.22 * std::max(0.0, dot(n, fill));
        const double rim = 0.12 * std::pow(1.0 - std::max(0.0, dot(n, to_cam)), 3.0);
        const double light = sh.ambient + diffuse;
        img.depth[i] = static_cast<float>(z);
        float* p = &img.rgba[4 * i];
        for (int k = 0; k < 3; ++k) p[k] = static_cast<float>(std::min(1.0, sh.color[k] * light + rim));
        p[3] = 1.f;
        for (int k = 0; k < 3; ++k) img.normal[3 * i + k] = static_cast<float>(n[k]);
      }
  }
}

}  // namespace dnf::render
