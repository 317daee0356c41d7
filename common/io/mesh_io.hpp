// Readers and writers for meshes and mesh sequences: DeformingThings4D .anime, our HDF5 mesh
// sequence (dnf.mesh-sequence), and single meshes in OBJ, PLY and OFF. Readers validate
// everything before trusting it and throw InputError (exit 3) naming the file.
#pragma once
#include <string>
#include <vector>

#include "common/io/h5.hpp"
#include "common/io/mesh.hpp"

namespace dnf::io {

inline constexpr const char* kMeshSequenceFormat = "dnf.mesh-sequence";
inline constexpr int kMeshSequenceMajor = 1;

enum class SequenceFormat { Auto, Anime, Hdf5, Obj, Ply, Off };
SequenceFormat parse_sequence_format(const std::string& name);  // "auto", "anime", "h5", ...

// Any supported file: .anime, HDF5 (by content), or one OBJ/PLY/OFF mesh as a 1-frame sequence.
// "-" reads stdin and tells HDF5 from .anime by the HDF5 signature.
MeshSequence read_sequence(const std::string& path);
// Auto picks by extension; "-" defaults to HDF5 (self-describing). OBJ/PLY/OFF take frame 0.
void write_sequence(const std::string& path, const MeshSequence& seq, const h5::Provenance& prov,
                    bool force, SequenceFormat format = SequenceFormat::Auto);

MeshSequence parse_anime(const std::vector<char>& bytes, const std::string& where);
std::vector<char> encode_anime(const MeshSequence& seq);
MeshSequence read_sequence_h5(const h5::Reader& r);
void write_sequence_h5(h5::Writer& w, const MeshSequence& seq);

Mesh read_mesh(const std::string& path);  // OBJ, PLY (ascii or binary), OFF by extension
void write_mesh(const std::string& path, const Mesh& mesh, bool force);
Mesh parse_obj(const std::vector<char>& bytes, const std::string& where);
Mesh parse_ply(const std::vector<char>& bytes, const std::string& where);
Mesh parse_off(const std::vector<char>& bytes, const std::string& where);
std::vector<char> encode_obj(const Mesh& m);
std::vector<char> encode_ply(const Mesh& m);  // binary little-endian
std::vector<char> encode_off(const Mesh& m);

}  // namespace dnf::io
