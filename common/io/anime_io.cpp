// DeformingThings4D .anime and the HDF5 mesh sequence, plus format dispatch.
//
// .anime layout (little endian): int32 nf, nv, nt; float32 frame-0 vertices [nv, 3];
// int32 faces [nt, 3]; float32 offsets [nf - 1, nv, 3] with frame t = frame 0 + offset[t - 1].
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/io/mesh_io.hpp"

namespace dnf::io {

SequenceFormat parse_sequence_format(const std::string& name) {
  if (name == "auto") return SequenceFormat::Auto;
  if (name == "anime") return SequenceFormat::Anime;
  if (name == "h5" || name == "hdf5") return SequenceFormat::Hdf5;
  if (name == "obj") return SequenceFormat::Obj;
  if (name == "ply") return SequenceFormat::Ply;
  if (name == "off") return SequenceFormat::Off;
  throw UsageError("unknown mesh format '" + name + "'", "use auto, anime, h5, obj, ply or off");
}

MeshSequence parse_anime(const std::vector<char>& bytes, const std::string& where) {
  if (bytes.size() < 12) throw InputError("file too short for an .anime header", where);
  int32_t header[3];
  std::memcpy(header, bytes.data(), 12);
  const int64_t nf = header[0], nv = header[1], nt = header[2];
  if (nf <= 0 || nv <= 0 || nt <= 0)
    throw InputError("bad .anime header: frames " + std::to_string(nf) + ", vertices " + std::to_string(nv) +
                         ", triangles " + std::to_string(nt) + " (all must be positive)",
                     where);
  // Counts up to 2^31 each: the frame offsets alone can pass 2^63 bytes, so the size is compared
  // in floating point first (exact enough to tell "far too large"), then exactly.
  const double need = 12.0 + 12.0 * double(nv) + 12.0 * double(nt) + 12.0 * double(nf - 1) * double(nv);
  const int64_t expected = need < 9e15 ? 12 + nv * 12 + nt * 12 + (nf - 1) * nv * 12 : -1;
  if (static_cast<int64_t>(bytes.size()) != expected) {
    char needed[32];
    std::snprintf(needed, sizeof needed, "%.0f", need);
    throw InputError("file size " + std::to_string(bytes.size()) + " does not match its header (" +
                         std::to_string(nf) + " frames, " + std::to_string(nv) + " vertices, " +
                         std::to_string(nt) + " triangles need " + needed + " bytes)",
                     where);
  }
  MeshSequence s;
  s.num_frames = nf;
  s.num_vertices = nv;
  s.positions.resize(static_cast<size_t>(nf * nv * 3));
  s.faces.resize(static_cast<size_t>(nt));
  const char* p = bytes.data() + 12;
  std::memcpy(s.positions.data(), p, nv * 12);
  p += nv * 12;
  std::memcpy(s.faces.data(), p, nt * 12);
  p += nt * 12;
  std::vector<float> offsets(static_cast<size_t>((nf - 1) * nv * 3));
  if (!offsets.empty()) std::memcpy(offsets.data(), p, offsets.size() * 4);
  for (int64_t f = 1; f < nf; ++f) {
    float* dst = s.frame(f);
    const float* off = offsets.data() + (f - 1) * nv * 3;
    for (int64_t i = 0; i < nv * 3; ++i) dst[i] = s.positions[i] + off[i];
  }
  validate(s, where);
  return s;
}

std::vector<char> encode_anime(const MeshSequence& seq) {
  const int64_t nf = seq.num_frames, nv = seq.num_vertices, nt = seq.num_faces();
  if (nf > std::numeric_limits<int32_t>::max() || nv > std::numeric_limits<int32_t>::max() ||
      nt > std::numeric_limits<int32_t>::max())
    throw Failure("sequence too large for the .anime format");
  std::vector<char> out(static_cast<size_t>(12 + nv * 12 + nt * 12 + (nf - 1) * nv * 12));
  const int32_t header[3] = {static_cast<int32_t>(nf), static_cast<int32_t>(nv), static_cast<int32_t>(nt)};
  char* p = out.data();
  std::memcpy(p, header, 12);
  p += 12;
  std::memcpy(p, seq.frame(0), nv * 12);
  p += nv * 12;
  std::memcpy(p, seq.faces.data(), nt * 12);
  p += nt * 12;
  std::vector<float> off(static_cast<size_t>(nv * 3));
  for (int64_t f = 1; f < nf; ++f) {
    const float* cur = seq.frame(f);
    for (int64_t i = 0; i < nv * 3; ++i) off[i] = cur[i] - seq.positions[i];
    std::memcpy(p, off.data(), nv * 12);
    p += nv * 12;
  }
  return out;
}

static const std::set<std::string>& standard_attrs() {
  static const std::set<std::string> names = {"format", "format_version", "producer", "command", "config", "seed"};
  return names;
}

MeshSequence read_sequence_h5(const h5::Reader& r) {
  r.expect_format(kMeshSequenceFormat, kMeshSequenceMajor);
  const auto v = r.read_f32("vertices", {-1, -1, 3});
  const auto f = r.read_i32("faces", {-1, 3});
  MeshSequence s;
  s.num_frames = v.dim(0);
  s.num_vertices = v.dim(1);
  s.positions = v.data;
  s.faces.resize(static_cast<size_t>(f.dim(0)));
  if (!f.data.empty()) std::memcpy(s.faces.data(), f.data.data(), f.data.size() * 4);
  if (r.has_attr("", "attributes")) {
    const auto a = r.attr("", "attributes");
    try {
      s.attrs = nlohmann::json::parse(a.get<std::string>());
    } catch (const std::exception&) {
      throw InputError("attribute 'attributes' is not a JSON object", r.path());
    }
  }
  validate(s, r.path());
  return s;
}

void write_sequence_h5(h5::Writer& w, const MeshSequence& seq) {
  w.write("vertices", seq.positions.data(), {seq.num_frames, seq.num_vertices, 3});
  w.write("faces", reinterpret_cast<const int32_t*>(seq.faces.data()), {seq.num_faces(), 3});
  // The sequence's metadata travels as one JSON attribute (exact round trip) and, for h5py
  // users, each scalar entry also as its own root attribute.
  w.set_attr("attributes", seq.attrs.dump());
  for (const auto& [key, value] : seq.attrs.items())
    if (!standard_attrs().count(key) && key != "attributes" && (value.is_primitive() || value.is_array()))
      w.set_attr(key, value);
}

MeshSequence read_sequence(const std::string& path) {
  const std::string where = path == "-" ? "<stdin>" : path;
  const std::vector<char> bytes = read_all(path);
  if (is_hdf5_bytes(bytes)) return read_sequence_h5(h5::Reader(bytes, where));
  const std::string ext = lowercase_extension(path);
  Mesh m;
  if (ext == ".obj") m = parse_obj(bytes, where);
  else if (ext == ".ply") m = parse_ply(bytes, where);
  else if (ext == ".off") m = parse_off(bytes, where);
  else if (ext == ".h5" || ext == ".hdf5") throw InputError("not an HDF5 file", where);
  else return parse_anime(bytes, where);
  MeshSequence s = MeshSequence::from_meshes({m});
  return s;
}

void write_sequence(const std::string& path, const MeshSequence& seq, const h5::Provenance& prov, bool force,
                    SequenceFormat format) {
  if (format == SequenceFormat::Auto) {
    const std::string ext = lowercase_extension(path);
    if (ext == ".anime") format = SequenceFormat::Anime;
    else if (ext == ".obj") format = SequenceFormat::Obj;
    else if (ext == ".ply") format = SequenceFormat::Ply;
    else if (ext == ".off") format = SequenceFormat::Off;
    else if (ext == ".h5" || ext == ".hdf5" || path == "-") format = SequenceFormat::Hdf5;
    else
      throw UsageError("cannot tell the output format from '" + path + "'",
                       "use .anime, .h5, .obj, .ply or .off, or pass --format");
  }
  switch (format) {
    case SequenceFormat::Anime: write_all(path, encode_anime(seq), force); return;
    case SequenceFormat::Obj: write_all(path, encode_obj(seq.mesh(0)), force); return;
    case SequenceFormat::Ply: write_all(path, encode_ply(seq.mesh(0)), force); return;
    case SequenceFormat::Off: write_all(path, encode_off(seq.mesh(0)), force); return;
    default: break;
  }
  h5::Provenance p = prov;
  p.format = kMeshSequenceFormat;
  h5::Writer w(path, p, force);
  write_sequence_h5(w, seq);
  w.commit();
}

}  // namespace dnf::io
