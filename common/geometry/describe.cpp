// anim-info's work (see describe.hpp).
#include "common/geometry/describe.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "common/geometry/topology.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/h5.hpp"
#include "common/io/mesh_io.hpp"

namespace dnf::geometry {

namespace {

using nlohmann::json;

json bounding_boxes(const MeshSequence& s) {
  json boxes = json::array();
  for (int64_t f = 0; f < s.num_frames; ++f) {
    std::array<double, 3> lo, hi;
    lo.fill(std::numeric_limits<double>::infinity());
    hi.fill(-std::numeric_limits<double>::infinity());
    const float* p = s.frame(f);
    for (int64_t v = 0; v < s.num_vertices; ++v)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min<double>(lo[k], p[3 * v + k]);
        hi[k] = std::max<double>(hi[k], p[3 * v + k]);
      }
    boxes.push_back({{"min", lo}, {"max", hi}});
  }
  return boxes;
}

json root_attributes(const h5::Reader& r) {
  json a = json::object();
  for (const auto& key : r.attr_names("")) a[key] = r.attr("", key);
  if (r.has_attr("", "config")) a["config"] = r.config();
  return a;
}

json describe_datasets(const h5::Reader& r) {
  json d = json::object();
  for (const auto& name : r.datasets()) d[name] = {{"dtype", r.dtype(name)}, {"shape", r.shape(name)}};
  return d;
}

std::string vec3(const json& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4g, %.4g, %.4g)", v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  return buf;
}

void print_text(const json& j, std::ostream& out) {
  out << "file:       " << j["file"].get<std::string>() << "\n";
  out << "format:     " << j["format"].get<std::string>() << "\n";
  if (j.contains("frames")) {
    out << "frames:     " << j["frames"] << "\n";
    out << "vertices:   " << j["vertices"] << "\n";
    out << "triangles:  " << j["triangles"] << "\n";
    const auto& t = j["topology"];
    out << "frame 0:    " << (t["closed"].get<bool>() ? "closed" : "open") << ", "
              << (t["manifold"].get<bool>() ? "manifold" : "non-manifold") << ", "
              << (t["oriented"].get<bool>() ? "consistently oriented" : "inconsistently oriented") << ", "
              << t["components"] << (t["components"] == 1 ? " component" : " components") << ", euler "
              << t["euler"] << "\n";
    if (!t["closed"].get<bool>() || !t["manifold"].get<bool>())
      out << "            boundary edges " << t["boundary_edges"] << ", non-manifold edges "
                << t["nonmanifold_edges"] << ", non-manifold vertices " << t["nonmanifold_vertices"]
                << ", degenerate faces " << t["degenerate_faces"] << "\n";
    out << "bounding box per frame:\n";
    for (size_t f = 0; f < j["bbox"].size(); ++f)
      out << "  " << f << ": " << vec3(j["bbox"][f]["min"]) << " .. " << vec3(j["bbox"][f]["max"]) << "\n";
  }
  if (j.contains("datasets")) {
    out << "datasets:\n";
    for (const auto& [name, d] : j["datasets"].items())
      out << "  " << name << ": " << d["dtype"].get<std::string>() << " " << d["shape"].dump(-1, ' ', false, json::error_handler_t::replace) << "\n";
  }
  if (j.contains("attributes") && !j["attributes"].empty()) {
    out << "attributes:\n";
    for (const auto& [k, v] : j["attributes"].items())
      out << "  " << k << ": " << (v.is_string() ? v.get<std::string>() : v.dump(-1, ' ', false, json::error_handler_t::replace)) << "\n";
  }
}

}  // namespace

json describe_file(const std::string& input) {
    const std::string where = input == "-" ? "<stdin>" : input;
    const std::vector<char> bytes = io::read_all(input);
    json j = {{"file", where}};
    MeshSequence seq;
    bool is_sequence = true;
    if (io::is_hdf5_bytes(bytes)) {
      h5::Reader r(bytes, where);
      j["format"] = r.format().empty() ? "hdf5" : r.format();
      j["root_attributes"] = root_attributes(r);
      j["datasets"] = describe_datasets(r);
      if (r.format() == io::kMeshSequenceFormat) seq = io::read_sequence_h5(r);
      else is_sequence = false;
    } else {
      const std::string ext = io::lowercase_extension(input);
      Mesh m;
      if (ext == ".obj" || ext == ".ply" || ext == ".off") {
        m = ext == ".obj" ? io::parse_obj(bytes, where)
                          : ext == ".ply" ? io::parse_ply(bytes, where) : io::parse_off(bytes, where);
        seq = MeshSequence::from_meshes({m});
        j["format"] = ext.substr(1);
      } else {
        seq = io::parse_anime(bytes, where);
        j["format"] = "anime";
      }
    }
    if (is_sequence) {
      j["frames"] = seq.num_frames;
      j["vertices"] = seq.num_vertices;
      j["triangles"] = seq.num_faces();
      const auto t = analyze(seq.faces, seq.num_vertices);
      j["topology"] = {{"closed", t.closed()},
                       {"manifold", t.manifold()},
                       {"oriented", t.oriented()},
                       {"components", t.components},
                       {"euler", t.euler()},
                       {"edges", t.edges},
                       {"boundary_edges", t.boundary_edges},
                       {"nonmanifold_edges", t.nonmanifold_edges},
                       {"nonmanifold_vertices", t.nonmanifold_vertices},
                       {"misoriented_edges", t.misoriented_edges},
                       {"degenerate_faces", t.degenerate_faces},
                       {"unreferenced_vertices", t.unreferenced_vertices}};
      j["bbox"] = bounding_boxes(seq);
      j["attributes"] = seq.attrs;
    } else {
      j["attributes"] = j["root_attributes"];
    }
  return j;
}

void print_description(const json& j, std::ostream& out) { print_text(j, out); }

}  // namespace dnf::geometry
