// Field files (see field_file.hpp).
#include "common/formats/field_file.hpp"

#include <cmath>

#include "common/formats/check.hpp"
#include "common/io/error.hpp"

namespace dnf::formats {

namespace {
constexpr int kFieldMajor = 1;
std::string field_layer_group(size_t l) { return "network/layer" + std::to_string(l) + "/"; }
}  // namespace

const char* field_format(const std::string& kind) { return kind == "motion" ? "dnf.motion-field" : "dnf.shape-field"; }

std::string field_file_kind(const h5::Reader& r) {
  const std::string f = r.format();
  if (f == "dnf.shape-field") return "shape";
  if (f == "dnf.motion-field") return "motion";
  throw InputError("not a field file: format is '" + f + "', expected dnf.shape-field or dnf.motion-field", r.path(),
                   "give the output of fit-shape or fit-motion");
}

void write_field_file(h5::Writer& w, const FieldFile& f) {
  w.set_format(field_format(f.config.kind), "1.0");
  w.set_attr("network", f.config.to_json().dump());
  for (size_t l = 0; l < f.layers.size(); ++l) {
    const FieldLayer& L = f.layers[l];
    const std::string g = field_layer_group(l);
    if (L.weight_norm) {
      w.write(g + "weight_v", L.weight);
      w.write(g + "weight_g", L.g);
    } else {
      w.write(g + "weight", L.weight);
    }
    w.write(g + "bias", L.bias);
  }
  w.write("codes", f.codes);
  if (f.config.kind == "motion") w.write("shape_codes", f.shape_codes);
  w.write_strings("names", f.names);
  w.write("loss", f.loss);
}

FieldFile read_field_file(const h5::Reader& r, const std::string& kind) {
  const std::string got = field_file_kind(r);
  if (!kind.empty() && got != kind)
    throw InputError("is a " + got + " field, expected a " + kind + " field", r.path());
  r.expect_format(field_format(got), kFieldMajor);
  FieldFile f;
  f.config = FieldConfig::from_json(r.attr("", "network"), r.path() + ": network");
  if (f.config.kind != got) throw InputError("network kind '" + f.config.kind + "' does not match the format", r.path());
  for (int64_t l = 0; l < f.config.num_layers(); ++l) {
    const std::string g = field_layer_group(l);
    const int64_t out = f.config.layer_out(l), in = f.config.layer_in(l);
    FieldLayer L;
    L.weight_norm = r.has(g + "weight_v");
    if (L.weight_norm) {
      L.weight = r.read_f32(g + "weight_v", {out, in});
      L.g = r.read_f32(g + "weight_g", {out});
    } else {
      L.weight = r.read_f32(g + "weight", {out, in});
    }
    L.bias = r.read_f32(g + "bias", {out});
    check_finite(L.weight.data, r.path() + ": " + g + "weights");
    check_finite(L.g.data, r.path() + ": " + g + "weight_g");
    check_finite(L.bias.data, r.path() + ": " + g + "bias");
    f.layers.push_back(std::move(L));
  }
  f.names = r.read_strings("names");
  const int64_t I = static_cast<int64_t>(f.names.size());
  if (I < 1) throw InputError("no sequences", r.path() + ": names");
  if (got == "shape") {
    f.codes = r.read_f32("codes", {I, f.config.code_dims[0]});
  } else {
    f.codes = r.read_f32("codes", {I, -1, f.config.code_dims[1]});
    if (f.codes.dim(1) < 1) throw InputError("no frames", r.path() + ": codes");
    f.shape_codes = r.read_f32("shape_codes", {I, f.config.code_dims[0]});
    check_finite(f.shape_codes.data, r.path() + ": shape_codes");
  }
  check_finite(f.codes.data, r.path() + ": codes");
  if (r.has("loss")) f.loss = r.read_f32("loss", {-1}).data;
  return f;
}

FieldFile read_field_file(const std::string& path, const std::string& kind) {
  return read_field_file(h5::Reader(path), kind);
}

}  // namespace dnf::formats
