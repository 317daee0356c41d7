// In-memory triangle meshes and fixed-topology mesh sequences.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dnf {

using Vec3f = std::array<float, 3>;
using Tri = std::array<int32_t, 3>;

struct Mesh {
  std::vector<Vec3f> vertices;
  std::vector<Tri> faces;
  int64_t num_vertices() const { return static_cast<int64_t>(vertices.size()); }
  int64_t num_faces() const { return static_cast<int64_t>(faces.size()); }
};

// F frames of V vertices sharing one triangle list. Frame 0 is the rest shape ("identity").
struct MeshSequence {
  int64_t num_frames = 0;
  int64_t num_vertices = 0;
  std::vector<float> positions;  // (F, V, 3), frame-major
  std::vector<Tri> faces;        // (T, 3)
  // Free-form metadata carried into HDF5 attributes: name, source, fps, normalisation, ...
  nlohmann::json attrs = nlohmann::json::object();

  int64_t num_faces() const { return static_cast<int64_t>(faces.size()); }
  const float* frame(int64_t f) const { return positions.data() + f * num_vertices * 3; }
  float* frame(int64_t f) { return positions.data() + f * num_vertices * 3; }
  Vec3f vertex(int64_t f, int64_t v) const {
    const float* p = frame(f) + v * 3;
    return {p[0], p[1], p[2]};
  }
  Mesh mesh(int64_t f) const;
  static MeshSequence from_meshes(const std::vector<Mesh>& frames);  // same topology required
};

// Checks face indices and finite coordinates; throws InputError naming `where`.
void validate(const Mesh& m, const std::string& where);
void validate(const MeshSequence& s, const std::string& where);

}  // namespace dnf
