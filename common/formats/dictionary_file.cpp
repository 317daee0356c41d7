// Dictionary files (see dictionary_file.hpp).
#include "common/formats/dictionary_file.hpp"

#include <map>

#include "common/formats/check.hpp"
#include "common/formats/json_attr.hpp"
#include "common/io/error.hpp"

namespace dnf::formats {

using nlohmann::json;

namespace {
constexpr int kDictionaryMajor = 1;
std::string dictionary_layer_group(size_t l) { return "dictionary/layer" + std::to_string(l) + "/"; }
}  // namespace

std::string dictionary_format(const std::string& kind) { return "dnf." + kind + "-dict"; }

void write_dictionary_file(h5::Writer& w, const DictionaryFile& f) {
  const bool shared = !f.shared_coefficients.data.empty();
  w.set_format(dictionary_format(f.config.kind), shared || f.variant != "dnf" ? "1.1" : "1.0");
  json network = f.config.to_json();
  network["k"] = f.k;
  network["r"] = f.r;
  network["ranks"] = f.config.kept_ranks(f.k);
  if (shared || f.variant != "dnf") network["variant"] = f.variant;
  w.set_attr("network", network.dump());
  w.set_attr("token_layout", layout_to_json(f.layout).dump());
  for (size_t l = 0; l < f.layers.size(); ++l) {
    const DictionaryLayer& L = f.layers[l];
    const std::string g = dictionary_layer_group(l);
    w.write(g + "U", L.U);
    w.write(g + "Vt", L.Vt);
    w.write(g + "bias", L.bias);
    w.write(g + "Ru", L.Ru);
    w.write(g + "Rv", L.Rv);
  }
  if (shared) w.write("dictionary/shared_coefficients", f.shared_coefficients);
  w.write("features", f.features);
  w.write("codes", f.codes);
  if (f.config.kind == "motion") w.write("shape_codes", f.shape_codes);
  w.write_strings("names", f.names);
  if (!f.energy.empty()) w.write("energy", f.energy);
  w.write("loss", f.loss);
  // The reconstruction report is optional (hand-made dictionaries have none).
  if (!f.quality_field.data.empty()) w.write("quality/field", f.quality_field);
  if (!f.quality_before.data.empty()) w.write("quality/before", f.quality_before);
  if (!f.quality_after.data.empty()) w.write("quality/after", f.quality_after);
  w.set_attr("quality", f.quality.dump());
}

DictionaryFile read_dictionary_file(const h5::Reader& r, const std::string& kind, bool with_network) {
  const std::string fmt = r.format();
  if (fmt != "dnf.shape-dict" && fmt != "dnf.motion-dict")
    throw InputError("not a dictionary file: format is '" + fmt + "', expected dnf.shape-dict or dnf.motion-dict",
                     r.path(), "give the output of svd-compress");
  const std::string got = fmt == "dnf.shape-dict" ? "shape" : "motion";
  if (!kind.empty() && got != kind)
    throw InputError("is a " + got + " dictionary, expected a " + kind + " dictionary", r.path());
  r.expect_format(fmt, kDictionaryMajor);
  DictionaryFile f;
  const std::string where = r.path() + ": network";
  const json net = json_object(r.attr("", "network"), "network", where);
  f.config = FieldConfig::from_json(net, where);
  if (f.config.kind != got) throw InputError("network kind '" + f.config.kind + "' does not match the format", r.path());
  f.k = json_get<int64_t>(net, "k", where);
  f.r = json_get<int64_t>(net, "r", where);
  if (f.k < 1 || f.k > kMaxFieldWidth || f.r < 0 || f.r > kMaxFieldWidth)
    throw InputError("dictionary sizes k " + std::to_string(f.k) + ", r " + std::to_string(f.r) + " out of range", where);
  f.ranks = f.config.kept_ranks(f.k);
  f.variant = net.contains("variant") ? json_get<std::string>(net, "variant", where) : "dnf";
  if (f.variant != "dnf" && f.variant != "svd" && f.variant != "latent")
    throw InputError("variant '" + f.variant + "' is not dnf, svd or latent", where);
  const bool shared = r.has("dictionary/shared_coefficients");
  if (shared == (f.variant == "dnf"))
    throw InputError(shared ? "a dnf dictionary with shared coefficients" : "variant " + f.variant + " without shared coefficients",
                     r.path() + ": dictionary/shared_coefficients");
  f.layout = layout_from_json(r.attr("", "token_layout"), r.path() + ": token_layout");
  const TokenLayout expected = shared ? code_layout(f.config) : token_layout(f.config, f.k, f.r);
  if (!same_layout(expected, f.layout))
    throw InputError("token_layout " + layout_text(f.layout) + " does not match the network (" + layout_text(expected) + ")",
                     r.path());
  if (with_network) {
    const auto shapes = f.config.layer_shapes();
    for (size_t l = 0; l < shapes.size(); ++l) {
      const std::string g = dictionary_layer_group(l);
      const int64_t out = shapes[l].out, in = shapes[l].in, kl = f.ranks[l];
      DictionaryLayer L;
      L.U = r.read_f32(g + "U", {out, kl});
      L.Vt = r.read_f32(g + "Vt", {kl, in});
      L.bias = r.read_f32(g + "bias", {out});
      L.Ru = r.read_f32(g + "Ru", {out, f.r});
      L.Rv = r.read_f32(g + "Rv", {f.r, in});
      for (const auto* a : {&L.U, &L.Vt, &L.bias, &L.Ru, &L.Rv}) check_finite(a->data, r.path() + ": " + g);
      f.layers.push_back(std::move(L));
    }
  }
  if (shared) {
    int64_t C = 0;
    for (int64_t kl : f.ranks) C += kl + f.r;
    f.shared_coefficients = r.read_f32("dictionary/shared_coefficients", {C});
    check_finite(f.shared_coefficients.data, r.path() + ": dictionary/shared_coefficients");
  }
  const int64_t D = layout_size(f.layout);
  f.features = got == "shape" ? r.read_f32("features", {-1, D}) : r.read_f32("features", {-1, -1, D});
  const int64_t I = f.features.dim(0);
  if (I < 1) throw InputError("no instances", r.path() + ": features");
  if (got == "motion" && f.features.dim(1) < 1) throw InputError("no frames", r.path() + ": features");
  check_finite(f.features.data, r.path() + ": features");
  f.names = r.read_strings("names", I);
  std::map<std::string, int> seen;
  for (const auto& n : f.names)
    if (seen[n]++) throw InputError("name '" + n + "' appears twice", r.path() + ": names");
  if (got == "shape") {
    f.codes = r.read_f32("codes", {I, f.config.code_dims[0]});
  } else {
    f.codes = r.read_f32("codes", {I, f.features.dim(1), f.config.code_dims[1]});
    f.shape_codes = r.read_f32("shape_codes", {I, f.config.code_dims[0]});
    check_finite(f.shape_codes.data, r.path() + ": shape_codes");
  }
  if (r.has("energy")) f.energy = r.read_f64("energy", {f.config.num_layers()}).data;
  if (r.has("loss")) f.loss = r.read_f32("loss", {-1}).data;
  const h5::Shape per = got == "shape" ? h5::Shape{I} : h5::Shape{I, f.features.dim(1)};
  if (r.has("quality/field")) f.quality_field = r.read_f32("quality/field", per);
  if (r.has("quality/before")) f.quality_before = r.read_f32("quality/before", per);
  if (r.has("quality/after")) f.quality_after = r.read_f32("quality/after", per);
  if (r.has_attr("", "quality")) f.quality = json_object(r.attr("", "quality"), "quality", r.path());
  return f;
}

DictionaryFile read_dictionary_file(const std::string& path, const std::string& kind, bool with_network) {
  return read_dictionary_file(h5::Reader(path), kind, with_network);
}

}  // namespace dnf::formats
