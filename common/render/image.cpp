// Images and their files (see image.hpp).
#include "common/render/image.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"

namespace dnf::render {

Image::Image(int w, int h, const float background[3]) : width(w), height(h) {
  const size_t n = static_cast<size_t>(w) * h;
  rgba.resize(4 * n);
  for (size_t i = 0; i < n; ++i) {
    rgba[4 * i] = background[0];
    rgba[4 * i + 1] = background[1];
    rgba[4 * i + 2] = background[2];
    rgba[4 * i + 3] = 0.f;
  }
  depth.assign(n, std::numeric_limits<float>::infinity());
  normal.assign(3 * n, 0.f);
}

void Image::paste(const Image& src, int x0, int y0) {
  for (int y = 0; y < src.height; ++y) {
    const int ty = y0 + y;
    if (ty < 0 || ty >= height) continue;
    for (int x = 0; x < src.width; ++x) {
      const int tx = x0 + x;
      if (tx < 0 || tx >= width) continue;
      const size_t s = static_cast<size_t>(y) * src.width + x, t = static_cast<size_t>(ty) * width + tx;
      std::memcpy(&rgba[4 * t], &src.rgba[4 * s], 4 * sizeof(float));
      depth[t] = src.depth[s];
      std::memcpy(&normal[3 * t], &src.normal[3 * s], 3 * sizeof(float));
    }
  }
}

std::vector<uint8_t> Image::to_rgb8() const {
  std::vector<uint8_t> out(static_cast<size_t>(width) * height * 3);
  for (size_t i = 0; i < static_cast<size_t>(width) * height; ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = std::clamp(rgba[4 * i + c], 0.f, 1.f);
      out[3 * i + c] = static_cast<uint8_t>(std::lround(v * 255.f));
    }
  return out;
}

Image downsample(const Image& big, int factor) {
  if (factor <= 1) return big;
  const float bg[3] = {0, 0, 0};
  Image out(big.width / factor, big.height / factor, bg);
  const float inv = 1.f / (factor * factor);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      float acc[4] = {0, 0, 0, 0};
      float best = std::numeric_limits<float>::infinity();
      size_t best_i = 0;
      for (int dy = 0; dy < factor; ++dy)
        for (int dx = 0; dx < factor; ++dx) {
          const size_t i = static_cast<size_t>(y * factor + dy) * big.width + (x * factor + dx);
          for (int c = 0; c < 4; ++c) acc[c] += big.rgba[4 * i + c];
          if (big.depth[i] < best) best = big.depth[i], best_i = i;
        }
      const size_t o = static_cast<size_t>(y) * out.width + x;
      for (int c = 0; c < 4; ++c) out.rgba[4 * o + c] = acc[c] * inv;
      out.depth[o] = best;
      if (std::isfinite(best))
        for (int c = 0; c < 3; ++c) out.normal[3 * o + c] = big.normal[3 * best_i + c];
    }
  return out;
}

// ---------------------------------------------------------------------------------------- PNG
namespace {

void put_u32(std::vector<char>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<char>((v >> s) & 0xff));
}

void put_chunk(std::vector<char>& out, const char type[4], const std::vector<char>& data) {
  put_u32(out, static_cast<uint32_t>(data.size()));
  const size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(out.data() + start), static_cast<uInt>(out.size() - start));
  put_u32(out, static_cast<uint32_t>(crc));
}

uint32_t get_u32(const unsigned char* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

const unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

}  // namespace

std::vector<char> encode_png(const uint8_t* rgb, int width, int height) {
  const size_t stride = static_cast<size_t>(width) * 3;
  std::vector<unsigned char> raw((stride + 1) * height);
  for (int y = 0; y < height; ++y) {
    unsigned char* row = raw.data() + y * (stride + 1);
    const uint8_t* src = rgb + y * stride;
    row[0] = 1;  // Sub: each byte minus the byte one pixel to the left
    for (size_t i = 0; i < stride; ++i) row[1 + i] = static_cast<unsigned char>(src[i] - (i >= 3 ? src[i - 3] : 0));
  }
  uLongf zlen = compressBound(static_cast<uLong>(raw.size()));
  std::vector<char> z(zlen);
  if (compress2(reinterpret_cast<Bytef*>(z.data()), &zlen, raw.data(), static_cast<uLong>(raw.size()), 9) != Z_OK)
    throw Failure("zlib compression failed while encoding a PNG");
  z.resize(zlen);
  std::vector<char> out(kPngSignature, kPngSignature + 8);
  std::vector<char> ihdr;
  put_u32(ihdr, static_cast<uint32_t>(width));
  put_u32(ihdr, static_cast<uint32_t>(height));
  ihdr.push_back(8);  // bit depth
  ihdr.push_back(2);  // colour type RGB
  ihdr.push_back(0);  // deflate
  ihdr.push_back(0);  // adaptive filtering
  ihdr.push_back(0);  // no interlace
  put_chunk(out, "IHDR", ihdr);
  put_chunk(out, "IDAT", z);
  put_chunk(out, "IEND", {});
  return out;
}

DecodedPng decode_png(const std::vector<char>& bytes, const std::string& where) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < 8 || std::memcmp(p, kPngSignature, 8) != 0) throw InputError("not a PNG file", where);
  DecodedPng png;
  std::vector<unsigned char> z;
  size_t pos = 8;
  int depth = 0, ctype = 0, interlace = 0;
  while (pos + 12 <= bytes.size()) {
    const uint32_t len = get_u32(p + pos);
    if (pos + 12 + len > bytes.size()) throw InputError("truncated PNG chunk", where);
    const std::string type(reinterpret_cast<const char*>(p + pos + 4), 4);
    const unsigned char* data = p + pos + 8;
    const uLong crc = crc32(0L, p + pos + 4, len + 4);
    if (crc != get_u32(data + len)) throw InputError("PNG chunk " + type + " has a bad CRC", where);
    if (type == "IHDR") {
      png.width = static_cast<int>(get_u32(data));
      png.height = static_cast<int>(get_u32(data + 4));
      depth = data[8], ctype = data[9], interlace = data[12];
    } else if (type == "IDAT") {
      z.insert(z.end(), data, data + len);
    } else if (type == "IEND") {
      break;
    }
    pos += 12 + len;
  }
  png.channels = ctype == 0 ? 1 : ctype == 2 ? 3 : ctype == 6 ? 4 : 0;
  if (depth != 8 || png.channels == 0 || interlace != 0 || png.width <= 0 || png.height <= 0)
    throw InputError("unsupported PNG (only 8-bit grey/RGB/RGBA, not interlaced)", where);
  const size_t stride = static_cast<size_t>(png.width) * png.channels;
  std::vector<unsigned char> raw((stride + 1) * png.height);
  uLongf rawlen = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &rawlen, z.data(), static_cast<uLong>(z.size())) != Z_OK || rawlen != raw.size())
    throw InputError("PNG image data does not decompress to its size", where);
  png.pixels.resize(stride * png.height);
  const int bpp = png.channels;
  for (int y = 0; y < png.height; ++y) {
    const unsigned char* row = raw.data() + y * (stride + 1);
    const int filter = row[0];
    uint8_t* out = png.pixels.data() + y * stride;
    const uint8_t* up = y > 0 ? out - stride : nullptr;
    for (size_t i = 0; i < stride; ++i) {
      const int a = i >= static_cast<size_t>(bpp) ? out[i - bpp] : 0;
      const int b = up ? up[i] : 0;
      const int c = (up && i >= static_cast<size_t>(bpp)) ? up[i - bpp] : 0;
      int pred = 0;
      switch (filter) {
        case 0: pred = 0; break;
        case 1: pred = a; break;
        case 2: pred = b; break;
        case 3: pred = (a + b) / 2; break;
        case 4: {
          const int pp = a + b - c, pa = std::abs(pp - a), pb = std::abs(pp - b), pc = std::abs(pp - c);
          pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
          break;
        }
        default: throw InputError("PNG row " + std::to_string(y) + " has unknown filter " + std::to_string(filter), where);
      }
      out[i] = static_cast<uint8_t>(row[1 + i] + pred);
    }
  }
  return png;
}

void write_png(const std::string& path, const Image& img, bool force) {
  const std::vector<uint8_t> rgb = img.to_rgb8();
  io::write_all(path, encode_png(rgb.data(), img.width, img.height), force);
}

// ---------------------------------------------------------------------------------------- EXR
void write_exr(const std::string& path, const Image& img, bool force,
               const std::vector<std::pair<std::string, std::string>>& attributes) {
  if (path == "-") throw UsageError("EXR output cannot go to stdout; give a file name");
  io::AtomicFile file(path, force);
  try {
    Imf::Header header(img.width, img.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const char* c : {"R", "G", "B", "A", "depth.Z", "normal.X", "normal.Y", "normal.Z"})
      header.channels().insert(c, Imf::Channel(Imf::FLOAT));
    for (const auto& [k, v] : attributes) header.insert(k, Imf::StringAttribute(v));
    Imf::OutputFile out(file.temp_path().c_str(), header);
    Imf::FrameBuffer fb;
    const size_t px = sizeof(float);
    auto* base = const_cast<float*>(img.rgba.data());
    const char* names[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c)
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(base + c), 4 * px, 4 * px * img.width));
    fb.insert("depth.Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(img.depth.data())), px,
                                    px * img.width));
    auto* nbase = const_cast<float*>(img.normal.data());
    const char* nn[3] = {"normal.X", "normal.Y", "normal.Z"};
    for (int c = 0; c < 3; ++c)
      fb.insert(nn[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(nbase + c), 3 * px, 3 * px * img.width));
    out.setFrameBuffer(fb);
    out.writePixels(img.height);
  } catch (const std::exception& e) {
    throw Failure(std::string("cannot write EXR: ") + e.what() + " (" + path + ")");
  }
  file.commit();
}

Image read_exr(const std::string& path) {
  try {
    Imf::InputFile in(path.c_str());
    const auto dw = in.header().dataWindow();
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    const float bg[3] = {0, 0, 0};
    Image img(w, h, bg);
    for (const char* c : {"R", "G", "B", "A", "depth.Z", "normal.X", "normal.Y", "normal.Z"})
      if (!in.header().channels().findChannel(c))
        throw InputError(std::string("EXR file lacks channel ") + c, path);
    Imf::FrameBuffer fb;
    const size_t px = sizeof(float);
    char* origin = reinterpret_cast<char*>(img.rgba.data()) - (dw.min.x + dw.min.y * w) * 4 * px;
    const char* names[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c) fb.insert(names[c], Imf::Slice(Imf::FLOAT, origin + c * px, 4 * px, 4 * px * w));
    char* dorigin = reinterpret_cast<char*>(img.depth.data()) - (dw.min.x + dw.min.y * w) * px;
    fb.insert("depth.Z", Imf::Slice(Imf::FLOAT, dorigin, px, px * w));
    char* norigin = reinterpret_cast<char*>(img.normal.data()) - (dw.min.x + dw.min.y * w) * 3 * px;
    const char* nn[3] = {"normal.X", "normal.Y", "normal.Z"};
    for (int c = 0; c < 3; ++c) fb.insert(nn[c], Imf::Slice(Imf::FLOAT, norigin + c * px, 3 * px, 3 * px * w));
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    return img;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string("cannot read EXR: ") + e.what(), path);
  }
}

}  // namespace dnf::render
