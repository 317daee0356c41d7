// The report's 3D models (see models.hpp).
#include "common/report/models.hpp"

#include <cctype>
#include <cstdint>
#include <cstring>
#include <filesystem>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/meshing/gltf.hpp"

namespace dnf::report {

std::string base64(const std::vector<char>& bytes) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  auto byte = [&](size_t k) { return static_cast<uint32_t>(static_cast<unsigned char>(bytes[k])); };
  for (; i + 3 <= bytes.size(); i += 3) {
    const uint32_t v = byte(i) << 16 | byte(i + 1) << 8 | byte(i + 2);
    for (int s = 18; s >= 0; s -= 6) out += abc[(v >> s) & 63];
  }
  if (const size_t rest = bytes.size() - i) {
    const uint32_t v = byte(i) << 16 | (rest == 2 ? byte(i + 1) << 8 : 0);
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += rest == 2 ? abc[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

void check_glb(const std::vector<char>& bytes, const std::string& where) {
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  if (bytes.size() < 20 || u32(0) != 0x46546C67) throw InputError("not a glTF binary (no glTF header)", where);
  if (u32(4) != 2) throw InputError("glTF binary version " + std::to_string(u32(4)) + ", expected 2", where);
  if (u32(8) != bytes.size())
    throw InputError("glTF binary is " + std::to_string(bytes.size()) + " bytes, its header says " +
                         std::to_string(u32(8)) + " (truncated?)", where);
  const uint64_t json_end = 20 + static_cast<uint64_t>(u32(12));
  if (u32(16) != 0x4E4F534A || json_end > bytes.size()) throw InputError("glTF binary without a JSON chunk", where);
}

std::string model_id(const std::string& prefix, const std::string& name) {
  std::string id = prefix;
  for (char c : name) id += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') ? c : '_';
  return id;
}

void write_model(const std::string& dir, const std::string& id, const std::vector<char>& glb) {
  const std::string base = (std::filesystem::path(dir) / "models" / (id + ".glb")).string();
  std::filesystem::create_directories(std::filesystem::path(base).parent_path());
  io::write_all(base, glb, false);
  const std::string script = "// " + id + ".glb as base64, for the report page (classic script: works from file://).\n"
                             "(self.DNF_MODELS = self.DNF_MODELS || {})[\"" + id + "\"] = \"" + base64(glb) + "\";\n";
  io::write_all(base + ".js", std::vector<char>(script.begin(), script.end()), false);
}

std::vector<char> sequence_glb(const MeshSequence& seq, double fps, int64_t max_frames, const std::string& name) {
  meshing::GlbOptions opt;
  opt.fps = fps;
  opt.name = name;
  opt.generator = "dnf4d report";
  if (max_frames <= 0 || max_frames >= seq.num_frames) return meshing::encode_glb(seq, opt);
  MeshSequence cut = seq;
  cut.num_frames = max_frames;
  cut.positions.resize(static_cast<size_t>(max_frames * seq.num_vertices * 3));
  return meshing::encode_glb(cut, opt);
}

}  // namespace dnf::report
