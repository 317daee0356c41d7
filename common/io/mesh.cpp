// Mesh and MeshSequence helpers and validation.
#include "common/io/mesh.hpp"

#include <cmath>

#include "common/io/error.hpp"

namespace dnf {

Mesh MeshSequence::mesh(int64_t f) const {
  Mesh m;
  m.faces = faces;
  m.vertices.resize(static_cast<size_t>(num_vertices));
  const float* p = frame(f);
  for (int64_t v = 0; v < num_vertices; ++v) m.vertices[v] = {p[3 * v], p[3 * v + 1], p[3 * v + 2]};
  return m;
}

MeshSequence MeshSequence::from_meshes(const std::vector<Mesh>& frames) {
  MeshSequence s;
  if (frames.empty()) return s;
  s.num_frames = static_cast<int64_t>(frames.size());
  s.num_vertices = frames[0].num_vertices();
  s.faces = frames[0].faces;
  s.positions.reserve(static_cast<size_t>(s.num_frames * s.num_vertices * 3));
  for (size_t f = 0; f < frames.size(); ++f) {
    if (frames[f].num_vertices() != s.num_vertices || frames[f].faces != s.faces)
      throw InputError("frame " + std::to_string(f) + " has a different topology than frame 0", "");
    for (const auto& v : frames[f].vertices) s.positions.insert(s.positions.end(), v.begin(), v.end());
  }
  return s;
}

static void validate_faces(const std::vector<Tri>& faces, int64_t nv, const std::string& where) {
  for (size_t i = 0; i < faces.size(); ++i)
    for (int32_t k : faces[i])
      if (k < 0 || k >= nv)
        throw InputError("face " + std::to_string(i) + " has vertex index " + std::to_string(k) +
                             " out of range [0, " + std::to_string(nv) + ")",
                         where);
}

void validate(const Mesh& m, const std::string& where) {
  if (m.vertices.empty()) throw InputError("mesh has no vertices", where);
  if (m.faces.empty()) throw InputError("mesh has no faces", where);
  validate_faces(m.faces, m.num_vertices(), where);
  for (size_t i = 0; i < m.vertices.size(); ++i)
    for (float c : m.vertices[i])
      if (!std::isfinite(c)) throw InputError("vertex " + std::to_string(i) + " is not finite", where);
}

void validate(const MeshSequence& s, const std::string& where) {
  if (s.num_frames <= 0) throw InputError("sequence has no frames", where);
  if (s.num_vertices <= 0) throw InputError("sequence has no vertices", where);
  if (s.faces.empty()) throw InputError("sequence has no faces", where);
  if (static_cast<int64_t>(s.positions.size()) != s.num_frames * s.num_vertices * 3)
    throw InputError("vertex array size does not match frames x vertices", where);
  validate_faces(s.faces, s.num_vertices, where);
  for (int64_t f = 0; f < s.num_frames; ++f) {
    const float* p = s.frame(f);
    for (int64_t i = 0; i < s.num_vertices * 3; ++i)
      if (!std::isfinite(p[i]))
        throw InputError("frame " + std::to_string(f) + " vertex " + std::to_string(i / 3) + " is not finite",
                         where);
  }
}

}  // namespace dnf
