// Single-mesh formats: OBJ (v/f, polygons fanned), PLY (ascii and binary) and OFF.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/io/mesh_io.hpp"

namespace dnf::io {
namespace {

// Splits text into lines and whitespace-separated tokens without copying the file.
class LineReader {
 public:
  LineReader(const std::vector<char>& bytes, size_t start = 0) : p_(bytes.data() + start), end_(bytes.data() + bytes.size()) {}
  bool next(std::string_view& line) {
    if (p_ >= end_) return false;
    const char* e = static_cast<const char*>(std::memchr(p_, '\n', end_ - p_));
    if (!e) e = end_;
    line = std::string_view(p_, e - p_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    p_ = e + 1;
    ++number_;
    return true;
  }
  int64_t number() const { return number_; }
  size_t offset(const std::vector<char>& bytes) const { return std::min<size_t>(p_ - bytes.data(), bytes.size()); }

 private:
  const char* p_;
  const char* end_;
  int64_t number_ = 0;
};

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

float parse_float(std::string_view t, const std::string& where, int64_t line) {
  std::string s(t);
  char* end = nullptr;
  const float v = std::strtof(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0')
    throw InputError("line " + std::to_string(line) + ": '" + s + "' is not a number", where);
  if (!std::isfinite(v)) throw InputError("line " + std::to_string(line) + ": coordinate is not finite", where);
  return v;
}

int64_t parse_int(std::string_view t, const std::string& where, int64_t line) {
  int64_t v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size())
    throw InputError("line " + std::to_string(line) + ": '" + std::string(t) + "' is not an integer", where);
  return v;
}

void add_polygon(Mesh& m, const std::vector<int64_t>& idx, const std::string& where, int64_t line) {
  if (idx.size() < 3) throw InputError("line " + std::to_string(line) + ": face with fewer than 3 vertices", where);
  for (int64_t k : idx)
    if (k < 0 || k > std::numeric_limits<int32_t>::max())
      throw InputError("line " + std::to_string(line) + ": vertex index " + std::to_string(k) + " out of range", where);
  for (size_t i = 1; i + 1 < idx.size(); ++i)
    m.faces.push_back({static_cast<int32_t>(idx[0]), static_cast<int32_t>(idx[i]), static_cast<int32_t>(idx[i + 1])});
}

std::string format_float(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

template <class T>
T read_le(const char*& p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}

}  // namespace

Mesh parse_obj(const std::vector<char>& bytes, const std::string& where) {
  Mesh m;
  LineReader lines(bytes);
  std::string_view line;
  std::vector<int64_t> idx;
  while (lines.next(line)) {
    const auto t = tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    if (t[0] == "v") {
      if (t.size() < 4) throw InputError("line " + std::to_string(lines.number()) + ": vertex needs 3 coordinates", where);
      m.vertices.push_back({parse_float(t[1], where, lines.number()), parse_float(t[2], where, lines.number()),
                            parse_float(t[3], where, lines.number())});
    } else if (t[0] == "f") {
      idx.clear();
      for (size_t i = 1; i < t.size(); ++i) {
        const auto slash = t[i].find('/');
        int64_t k = parse_int(t[i].substr(0, slash), where, lines.number());
        // OBJ indices are 1-based; negative ones count back from the last vertex.
        k = k < 0 ? m.num_vertices() + k : k - 1;
        if (k < 0 || k >= m.num_vertices())
          throw InputError("line " + std::to_string(lines.number()) + ": face refers to vertex " +
                               std::string(t[i].substr(0, slash)) + " but only " + std::to_string(m.num_vertices()) +
                               " are defined",
                           where);
        idx.push_back(k);
      }
      add_polygon(m, idx, where, lines.number());
    }
  }
  validate(m, where);
  return m;
}

Mesh parse_off(const std::vector<char>& bytes, const std::string& where) {
  LineReader lines(bytes);
  std::string_view line;
  // Collect all non-comment tokens; OFF allows free line breaking.
  std::vector<std::string_view> t;
  std::vector<int64_t> tline;
  while (lines.next(line)) {
    const auto hash = line.find('#');
    for (auto tok : tokens(line.substr(0, hash))) {
      t.push_back(tok);
      tline.push_back(lines.number());
    }
  }
  size_t i = 0;
  auto need = [&](size_t n) {
    if (i + n > t.size()) throw InputError("file ends early (truncated?)", where);
  };
  need(1);
  if (t[0] == "OFF") ++i;
  else if (t[0].size() > 3 && t[0].substr(t[0].size() - 3) == "OFF")
    throw InputError("OFF variant '" + std::string(t[0]) + "' is not supported", where);
  need(3);
  const int64_t nv = parse_int(t[i], where, tline[i]), nf = parse_int(t[i + 1], where, tline[i + 1]);
  i += 3;
  if (nv <= 0 || nf <= 0 || nv > std::numeric_limits<int32_t>::max() || nf > std::numeric_limits<int32_t>::max())
    throw InputError("bad counts in OFF header: " + std::to_string(nv) + " vertices, " + std::to_string(nf) + " faces", where);
  if (static_cast<int64_t>(t.size() - i) < nv * 3 + nf * 4)
    throw InputError("file ends early: header promises " + std::to_string(nv) + " vertices and " +
                         std::to_string(nf) + " faces",
                     where);
  Mesh m;
  m.vertices.resize(static_cast<size_t>(nv));
  for (int64_t v = 0; v < nv; ++v, i += 3)
    m.vertices[v] = {parse_float(t[i], where, tline[i]), parse_float(t[i + 1], where, tline[i + 1]),
                     parse_float(t[i + 2], where, tline[i + 2])};
  std::vector<int64_t> idx;
  for (int64_t f = 0; f < nf; ++f) {
    need(1);
    const int64_t n = parse_int(t[i], where, tline[i]);
    const int64_t line_no = tline[i];
    if (n < 3 || n > 1000) throw InputError("line " + std::to_string(line_no) + ": face with " + std::to_string(n) + " vertices", where);
    need(static_cast<size_t>(n) + 1);
    ++i;
    idx.clear();
    for (int64_t k = 0; k < n; ++k, ++i) idx.push_back(parse_int(t[i], where, tline[i]));
    // Colour values may follow the indices on the same line.
    while (i < t.size() && tline[i] == line_no) ++i;
    add_polygon(m, idx, where, line_no);
  }
  validate(m, where);
  return m;
}

Mesh parse_ply(const std::vector<char>& bytes, const std::string& where) {
  LineReader lines(bytes);
  std::string_view line;
  if (!lines.next(line) || line != "ply") throw InputError("not a PLY file (no 'ply' magic)", where);
  enum class Enc { Ascii, Binary } enc = Enc::Ascii;
  struct Prop {
    std::string name, type, count_type;  // count_type set for lists
  };
  struct Element {
    std::string name;
    int64_t count = 0;
    std::vector<Prop> props;
  };
  std::vector<Element> elems;
  bool ended = false;
  while (lines.next(line)) {
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (t[0] == "format") {
      if (t.size() < 2) throw InputError("bad PLY format line", where);
      if (t[1] == "ascii") enc = Enc::Ascii;
      else if (t[1] == "binary_little_endian") enc = Enc::Binary;
      else throw InputError("PLY encoding '" + std::string(t[1]) + "' is not supported", where);
    } else if (t[0] == "element") {
      if (t.size() < 3) throw InputError("bad PLY element line", where);
      Element e;
      e.name = std::string(t[1]);
      e.count = parse_int(t[2], where, lines.number());
      if (e.count < 0 || e.count > std::numeric_limits<int32_t>::max())
        throw InputError("PLY element " + e.name + " has a bad count", where);
      elems.push_back(e);
    } else if (t[0] == "property") {
      if (elems.empty()) throw InputError("PLY property before any element", where);
      if (t.size() >= 5 && t[1] == "list") elems.back().props.push_back({std::string(t[4]), std::string(t[3]), std::string(t[2])});
      else if (t.size() >= 3) elems.back().props.push_back({std::string(t[2]), std::string(t[1]), ""});
      else throw InputError("bad PLY property line", where);
    } else if (t[0] == "end_header") {
      ended = true;
      break;
    }
  }
  if (!ended) throw InputError("PLY header has no end_header", where);
  auto type_size = [&](const std::string& ty) -> int {
    if (ty == "char" || ty == "uchar" || ty == "int8" || ty == "uint8") return 1;
    if (ty == "short" || ty == "ushort" || ty == "int16" || ty == "uint16") return 2;
    if (ty == "int" || ty == "uint" || ty == "float" || ty == "int32" || ty == "uint32" || ty == "float32") return 4;
    if (ty == "double" || ty == "float64") return 8;
    throw InputError("PLY property type '" + ty + "' is not supported", where);
  };
  Mesh m;
  const char* p = bytes.data() + lines.offset(bytes);
  const char* end = bytes.data() + bytes.size();
  auto read_binary = [&](const std::string& ty) -> double {
    const int n = type_size(ty);
    if (end - p < n) throw InputError("file ends early (truncated?)", where);
    if (ty == "char" || ty == "int8") return read_le<int8_t>(p);
    if (ty == "uchar" || ty == "uint8") return read_le<uint8_t>(p);
    if (ty == "short" || ty == "int16") return read_le<int16_t>(p);
    if (ty == "ushort" || ty == "uint16") return read_le<uint16_t>(p);
    if (ty == "int" || ty == "int32") return read_le<int32_t>(p);
    if (ty == "uint" || ty == "uint32") return read_le<uint32_t>(p);
    if (ty == "float" || ty == "float32") return read_le<float>(p);
    return read_le<double>(p);
  };
  // ASCII bodies are read token by token across lines.
  std::vector<std::string_view> pending;
  size_t pend_i = 0;
  auto read_ascii = [&]() -> double {
    while (pend_i >= pending.size()) {
      if (!lines.next(line)) throw InputError("file ends early (truncated?)", where);
      pending = tokens(line);
      pend_i = 0;
    }
    std::string s(pending[pend_i++]);
    char* e = nullptr;
    const double v = std::strtod(s.c_str(), &e);
    if (e == s.c_str() || *e) throw InputError("'" + s + "' is not a number", where);
    return v;
  };
  auto value = [&](const std::string& ty) { return enc == Enc::Binary ? read_binary(ty) : read_ascii(); };
  std::vector<int64_t> idx;
  for (const auto& e : elems) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, ilist = -1;
    for (size_t k = 0; k < e.props.size(); ++k) {
      if (e.props[k].name == "x") ix = k;
      if (e.props[k].name == "y") iy = k;
      if (e.props[k].name == "z") iz = k;
      if (!e.props[k].count_type.empty() && (e.props[k].name == "vertex_indices" || e.props[k].name == "vertex_index")) ilist = k;
    }
    if (is_vertex && (ix < 0 || iy < 0 || iz < 0)) throw InputError("PLY vertex element lacks x, y or z", where);
    if (is_face && ilist < 0) throw InputError("PLY face element lacks vertex_indices", where);
    if (e.props.empty()) continue;  // rows without properties hold no bytes
    // The body must be long enough for the rows before we allocate: binary rows take their
    // fixed-size parts, ASCII rows at least two bytes ("0 ") per property.
    if (enc == Enc::Binary) {
      int64_t fixed = 0;
      for (const auto& pr : e.props) fixed += type_size(pr.count_type.empty() ? pr.type : pr.count_type);
      if (fixed > 0 && e.count > (end - p) / fixed) throw InputError("file ends early (truncated?)", where);
    } else if (e.count > (end - p) / (2 * static_cast<int64_t>(e.props.size()))) {
      throw InputError("file ends early: element " + one_line(e.name, 40) + " promises " + std::to_string(e.count) +
                           " rows",
                       where);
    }
    if (is_vertex) m.vertices.reserve(static_cast<size_t>(e.count));
    for (int64_t r = 0; r < e.count; ++r) {
      Vec3f v{};
      for (size_t k = 0; k < e.props.size(); ++k) {
        const auto& pr = e.props[k];
        if (!pr.count_type.empty()) {
          const double n = value(pr.count_type);
          // Written so that NaN fails too (a float count type can hold one).
          if (!(n >= 0 && n <= 1000) || n != std::floor(n))
            throw InputError("PLY list with " + std::to_string(n) + " entries (not an integer in [0, 1000])", where);
          idx.clear();
          for (int i = 0; i < static_cast<int>(n); ++i) {
            const double q = value(pr.type);
            if (!(std::abs(q) <= 4e18) || q != std::floor(q))
              throw InputError("PLY list entry " + std::to_string(q) + " is not an integer index", where);
            idx.push_back(static_cast<int64_t>(q));
          }
          if (is_face && static_cast<int>(k) == ilist) {
            for (int64_t q : idx)
              if (q < 0 || q >= m.num_vertices())
                throw InputError("face " + std::to_string(r) + " has vertex index " + std::to_string(q) +
                                     " out of range [0, " + std::to_string(m.num_vertices()) + ")",
                                 where);
            add_polygon(m, idx, where, r);
          }
        } else {
          const double x = value(pr.type);
          if (is_vertex && (static_cast<int>(k) == ix || static_cast<int>(k) == iy || static_cast<int>(k) == iz) &&
              !(std::abs(x) <= std::numeric_limits<float>::max()))
            throw InputError("vertex " + std::to_string(r) + " has a coordinate that is not a finite float", where);
          if (is_vertex && static_cast<int>(k) == ix) v[0] = static_cast<float>(x);
          if (is_vertex && static_cast<int>(k) == iy) v[1] = static_cast<float>(x);
          if (is_vertex && static_cast<int>(k) == iz) v[2] = static_cast<float>(x);
        }
      }
      if (is_vertex) m.vertices.push_back(v);
    }
  }
  validate(m, where);
  return m;
}

std::vector<char> encode_obj(const Mesh& m) {
  std::string s = "# written by dnf4d\n";
  s.reserve(m.vertices.size() * 40 + m.faces.size() * 24);
  for (const auto& v : m.vertices) s += "v " + format_float(v[0]) + " " + format_float(v[1]) + " " + format_float(v[2]) + "\n";
  for (const auto& f : m.faces)
    s += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " + std::to_string(f[2] + 1) + "\n";
  return std::vector<char>(s.begin(), s.end());
}

std::vector<char> encode_off(const Mesh& m) {
  std::string s = "OFF\n" + std::to_string(m.num_vertices()) + " " + std::to_string(m.num_faces()) + " 0\n";
  for (const auto& v : m.vertices) s += format_float(v[0]) + " " + format_float(v[1]) + " " + format_float(v[2]) + "\n";
  for (const auto& f : m.faces) s += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  return std::vector<char>(s.begin(), s.end());
}

std::vector<char> encode_ply(const Mesh& m) {
  const std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by dnf4d\nelement vertex " +
                             std::to_string(m.num_vertices()) +
                             "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                             std::to_string(m.num_faces()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<char> out(header.begin(), header.end());
  const size_t base = out.size();
  out.resize(base + m.vertices.size() * 12 + m.faces.size() * 13);
  char* p = out.data() + base;
  for (const auto& v : m.vertices) {
    std::memcpy(p, v.data(), 12);
    p += 12;
  }
  for (const auto& f : m.faces) {
    *p++ = 3;
    std::memcpy(p, f.data(), 12);
    p += 12;
  }
  return out;
}

Mesh read_mesh(const std::string& path) {
  const std::string ext = lowercase_extension(path);
  const std::vector<char> bytes = read_all(path);
  if (ext == ".obj") return parse_obj(bytes, path);
  if (ext == ".ply") return parse_ply(bytes, path);
  if (ext == ".off") return parse_off(bytes, path);
  throw InputError("unknown mesh file type (expected .obj, .ply or .off)", path);
}

void write_mesh(const std::string& path, const Mesh& mesh, bool force) {
  const std::string ext = lowercase_extension(path);
  if (ext == ".obj") write_all(path, encode_obj(mesh), force);
  else if (ext == ".ply") write_all(path, encode_ply(mesh), force);
  else if (ext == ".off") write_all(path, encode_off(mesh), force);
  else throw UsageError("cannot tell the mesh format from '" + path + "'", "use .obj, .ply or .off");
}

}  // namespace dnf::io
