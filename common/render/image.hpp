// Rendered pictures: a float RGBA beauty layer plus depth and normal layers, and their files
// (PNG through zlib, OpenEXR with layers beauty / depth / normal).
#pragma once
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace dnf::render {

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgba;    // (H, W, 4): colour composited over the background, alpha = coverage
  std::vector<float> depth;   // (H, W): camera depth of the nearest surface, +inf where none
  std::vector<float> normal;  // (H, W, 3): world-space unit normal of that surface, 0 where none

  Image() = default;
  Image(int w, int h, const float background[3]);
  float* pixel(int x, int y) { return rgba.data() + 4 * (static_cast<size_t>(y) * width + x); }
  const float* pixel(int x, int y) const { return rgba.data() + 4 * (static_cast<size_t>(y) * width + x); }
  // Copies `src` into this image with its top-left corner at (x0, y0) (clipped).
  void paste(const Image& src, int x0, int y0);
  // 8-bit sRGB-ish colour (gamma 2.2 is NOT applied: values are display-referred already).
  std::vector<uint8_t> to_rgb8() const;
};

// Box-filters an image rendered at `factor` times the size (anti-aliasing). Depth keeps the
// nearest sample and the normal of that sample.
Image downsample(const Image& big, int factor);

// PNG: 8-bit RGB, zlib-compressed, rows filtered with the "Sub" filter.
std::vector<char> encode_png(const uint8_t* rgb, int width, int height);
struct DecodedPng {
  int width = 0, height = 0, channels = 0;
  std::vector<uint8_t> pixels;  // (H, W, channels)
};
// Reads 8-bit greyscale / RGB / RGBA non-interlaced PNGs (enough for our own and most files).
DecodedPng decode_png(const std::vector<char>& bytes, const std::string& where);
void write_png(const std::string& path, const Image& img, bool force);

// OpenEXR, float channels: R G B A (beauty, the default layer), depth.Z, normal.X/Y/Z.
// `attributes` become string attributes of the header (producer, command, view, ...).
void write_exr(const std::string& path, const Image& img, bool force,
               const std::vector<std::pair<std::string, std::string>>& attributes = {});
Image read_exr(const std::string& path);

}  // namespace dnf::render
