// A small software rasterizer: orthographic camera framed on a bounding box, z-buffer,
// smooth-shaded (interpolated vertex normals) Lambert lighting with a fixed key light.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/io/mesh.hpp"
#include "common/render/image.hpp"

namespace dnf::render {

using Vec3d = std::array<double, 3>;

enum class View { Front, Side, Top, ThreeQuarter };
View parse_view(const std::string& name);  // front | side | top | 3q
const char* view_name(View v);

struct Box {
  Vec3d lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  void add(const float* p) {
    for (int k = 0; k < 3; ++k) lo[k] = std::min<double>(lo[k], p[k]), hi[k] = std::max<double>(hi[k], p[k]);
  }
  bool empty() const { return lo[0] > hi[0]; }
};

// Orthographic camera: screen x = right . (p - center), screen y = up . (p - center) (pointing
// up on the picture), depth = forward . (p - center) + offset (bigger = farther).
struct Camera {
  Vec3d forward{0, 0, -1}, right{1, 0, 0}, up{0, 1, 0};
  Vec3d center{0, 0, 0};
  double pixels_per_unit = 1;
  double depth_offset = 0;
  int width = 1, height = 1;
};

// `up_axis`: 0, 1 or 2 = which world axis points up in the data (the synthetic animals: y).
// The whole box fits the picture with `margin` (fraction of the size) on each side.
Camera frame_camera(const Box& box, View view, int width, int height, int up_axis = 1, double margin = 0.06);

struct Shading {
  std::array<float, 3> color{0.80f, 0.60f, 0.42f};
  float ambient = 0.28f;
};

// Draws the triangles into `img` (z-tested against what is there).
void rasterize(const float* vertices, int64_t num_vertices, const std::vector<Tri>& faces, const Camera& cam,
               const Shading& shading, Image& img);

// Area-weighted vertex normals (unit; zero for isolated vertices).
std::vector<float> vertex_normals(const float* vertices, int64_t num_vertices, const std::vector<Tri>& faces);

}  // namespace dnf::render
