// glTF 2.0 binary writer with morph-target animation (see gltf.hpp; the layout follows the
// glTF 2.0 specification: 12-byte header, a JSON chunk padded with spaces, a BIN chunk padded
// with zeros, every buffer view 4-byte aligned).
#include "common/meshing/gltf.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

#include <nlohmann/json.hpp>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"

namespace dnf::meshing {

using nlohmann::json;

namespace {
constexpr int kFloat = 5126, kUInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

struct Builder {
  std::vector<char> bin;
  json views = json::array(), accessors = json::array();

  int add_view(const void* data, size_t bytes, int target) {
    while (bin.size() % 4) bin.push_back(0);
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
    if (target) v["target"] = target;
    const char* p = static_cast<const char*>(data);
    bin.insert(bin.end(), p, p + bytes);
    views.push_back(v);
    return static_cast<int>(views.size()) - 1;
  }
  int add_accessor(int view, int component, size_t count, const std::string& type, json min = nullptr,
                   json max = nullptr) {
    json a = {{"bufferView", view}, {"componentType", component}, {"count", count}, {"type", type}};
    if (!min.is_null()) a["min"] = min;
    if (!max.is_null()) a["max"] = max;
    accessors.push_back(a);
    return static_cast<int>(accessors.size()) - 1;
  }
  int add_vec3(const std::vector<float>& xyz) {
    float lo[3], hi[3];
    for (int k = 0; k < 3; ++k) lo[k] = std::numeric_limits<float>::max(), hi[k] = -lo[k];
    for (size_t i = 0; i < xyz.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], xyz[i]);
      hi[i % 3] = std::max(hi[i % 3], xyz[i]);
    }
    if (xyz.empty()) std::fill(lo, lo + 3, 0.0f), std::fill(hi, hi + 3, 0.0f);
    const int v = add_view(xyz.data(), xyz.size() * sizeof(float), kArrayBuffer);
    return add_accessor(v, kFloat, xyz.size() / 3, "VEC3", {lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]});
  }
};

void append_u32(std::vector<char>& out, uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);
  out.insert(out.end(), b, b + 4);
}
}  // namespace

std::vector<char> encode_glb(const MeshSequence& seq, const GlbOptions& opt) {
  if (seq.num_frames < 1 || seq.num_vertices < 1 || seq.faces.empty())
    throw Failure("cannot write an empty mesh sequence as glTF");
  if (!(opt.fps > 0)) throw UsageError("--fps must be positive");
  Builder b;
  const int64_t V = seq.num_vertices;
  std::vector<float> base(seq.frame(0), seq.frame(0) + 3 * V);
  const int position = b.add_vec3(base);
  std::vector<uint32_t> idx;
  idx.reserve(seq.faces.size() * 3);
  for (const auto& t : seq.faces)
    for (int k = 0; k < 3; ++k) idx.push_back(static_cast<uint32_t>(t[k]));
  const int iv = b.add_view(idx.data(), idx.size() * 4, kElementArrayBuffer);
  const int indices = b.add_accessor(iv, kUInt, idx.size(), "SCALAR");

  json primitive = {{"attributes", {{"POSITION", position}}}, {"indices", indices}, {"mode", 4}};
  json mesh = {{"name", opt.name}, {"primitives", json::array()}};
  json node = {{"name", opt.name}, {"mesh", 0}};
  json root = {{"asset", {{"version", "2.0"}, {"generator", opt.generator}}},
               {"scene", 0},
               {"scenes", json::array({{{"nodes", json::array({0})}}})}};
  const int64_t targets = seq.num_frames - 1;
  if (targets > 0) {
    json tlist = json::array(), names = json::array();
    std::vector<float> delta(3 * V);
    for (int64_t f = 1; f < seq.num_frames; ++f) {
      const float* p = seq.frame(f);
      for (int64_t i = 0; i < 3 * V; ++i) delta[i] = p[i] - base[i];
      tlist.push_back({{"POSITION", b.add_vec3(delta)}});
      names.push_back("frame" + std::to_string(f));
    }
    primitive["targets"] = tlist;
    mesh["weights"] = std::vector<float>(targets, 0.0f);
    mesh["extras"] = {{"targetNames", names}};
    // Keyframe f at time f / fps: weights one-hot on target f-1 (all zero at frame 0).
    std::vector<float> times(seq.num_frames), weights(seq.num_frames * targets, 0.0f);
    for (int64_t f = 0; f < seq.num_frames; ++f) {
      times[f] = static_cast<float>(f / opt.fps);
      if (f > 0) weights[f * targets + (f - 1)] = 1.0f;
    }
    const int tv = b.add_view(times.data(), times.size() * 4, 0);
    const int input = b.add_accessor(tv, kFloat, times.size(), "SCALAR", {times.front()}, {times.back()});
    const int wv = b.add_view(weights.data(), weights.size() * 4, 0);
    const int output = b.add_accessor(wv, kFloat, weights.size(), "SCALAR");
    root["animations"] = json::array(
        {{{"name", "frames"},
          {"channels", json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}})},
          {"samplers", json::array({{{"input", input}, {"output", output},
                                     {"interpolation", opt.linear ? "LINEAR" : "STEP"}}})}}});
  }
  mesh["primitives"].push_back(primitive);
  root["nodes"] = json::array({node});
  root["meshes"] = json::array({mesh});
  while (b.bin.size() % 4) b.bin.push_back(0);
  root["buffers"] = json::array({{{"byteLength", b.bin.size()}}});
  root["bufferViews"] = b.views;
  root["accessors"] = b.accessors;

  std::string text = root.dump();
  while (text.size() % 4) text.push_back(' ');
  std::vector<char> out;
  const size_t total = 12 + 8 + text.size() + 8 + b.bin.size();
  if (total > std::numeric_limits<uint32_t>::max()) throw Failure("glTF binary would exceed 4 GiB");
  out.reserve(total);
  append_u32(out, 0x46546C67);  // "glTF"
  append_u32(out, 2);
  append_u32(out, static_cast<uint32_t>(total));
  append_u32(out, static_cast<uint32_t>(text.size()));
  append_u32(out, 0x4E4F534A);  // "JSON"
  out.insert(out.end(), text.begin(), text.end());
  append_u32(out, static_cast<uint32_t>(b.bin.size()));
  append_u32(out, 0x004E4942);  // "BIN\0"
  out.insert(out.end(), b.bin.begin(), b.bin.end());
  return out;
}

void write_glb(const std::string& path, const MeshSequence& seq, const GlbOptions& opt, bool force) {
  io::write_all(path, encode_glb(seq, opt), force);
}

}  // namespace dnf::meshing
