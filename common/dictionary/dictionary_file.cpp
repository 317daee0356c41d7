// dnf.shape-dict / dnf.motion-dict reader and writer (see dictionary_file.hpp).
#include "common/dictionary/dictionary_file.hpp"

#include <cmath>

#include "common/io/error.hpp"

namespace dnf::dictionary {

using nlohmann::json;

namespace {

json parsed(const json& j) {
  if (j.is_string()) {
    try {
      return json::parse(j.get<std::string>());
    } catch (const json::parse_error&) {
    }
  }
  return j;
}

void write_f32(h5::Writer& w, const std::string& name, const torch::Tensor& t) {
  const torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
  w.write(name, c.data_ptr<float>(), h5::Shape(c.sizes().begin(), c.sizes().end()));
}

}  // namespace

DictionaryFile read_dictionary_file(const std::string& path) {
  h5::Reader r(path);
  DictionaryFile f;
  f.path = r.path();
  const std::string fmt = r.format();
  if (fmt != "dnf.shape-dict" && fmt != "dnf.motion-dict")
    throw InputError("not a dictionary file: format is '" + fmt + "', expected dnf.shape-dict or dnf.motion-dict",
                     f.path);
  r.expect_format(fmt, 1);
  const json net = parsed(r.attr("", "network"));
  f.config = FieldConfig::from_json(net, f.path + ": network");
  if (dict_format(f.config.kind) != fmt)
    throw InputError("network kind '" + f.config.kind + "' does not match format " + fmt, f.path);
  if (!net.contains("k") || !net["k"].is_number_integer() || net["k"].get<int64_t>() <= 0 || !net.contains("r") ||
      !net["r"].is_number_integer() || net["r"].get<int64_t>() < 0)
    throw InputError("network attribute lacks the dictionary sizes k and r", f.path + ": network");
  f.k = net["k"].get<int64_t>();
  f.r = net["r"].get<int64_t>();
  f.net = DictionaryNetwork(f.config, f.k, f.r);
  f.net->read(r);
  f.layout = token_layout_from_json(r.attr("", "token_layout"), f.path + ": token_layout");
  const auto expected = token_layout(f.config, f.k, f.r);
  bool same = expected.size() == f.layout.size();
  for (size_t i = 0; same && i < expected.size(); ++i)
    same = expected[i].name == f.layout[i].name && expected[i].length == f.layout[i].length;
  if (!same)
    throw InputError("token_layout " + token_layout_json(f.layout).dump() + " does not match the network (" +
                         token_layout_json(expected).dump() + ")",
                     f.path);
  const int64_t D = feature_dim(f.layout);
  h5::Array<float> feat;
  if (f.config.kind == "shape") {
    feat = r.read_f32("features", {-1, D});
    f.num_frames = 1;
  } else {
    feat = r.read_f32("features", {-1, -1, D});
    f.num_frames = feat.dim(1);
  }
  f.num_instances = feat.dim(0);
  f.features = std::move(feat.data);
  for (float v : f.features)
    if (!std::isfinite(v)) throw InputError("non-finite feature values", f.path + ": features");
  f.names = r.read_strings("names", f.num_instances);
  if (f.config.kind == "motion")
    f.shape_codes = r.read_f32("shape_codes", {f.num_instances, f.config.code_dims[0]}).data;
  return f;
}

void write_dictionary_file(h5::Writer& w, DictionaryNetwork& net, const DictionaryOutput& out) {
  json network = net->config().to_json();
  network["k"] = net->k();
  network["r"] = net->r();
  network["ranks"] = net->ranks();
  w.set_attr("", "network", network.dump());
  w.set_attr("", "token_layout", token_layout_json(net->token_layout()).dump());
  net->write(w);
  write_f32(w, "features", out.features);
  write_f32(w, "codes", out.codes);
  if (net->config().kind == "motion") write_f32(w, "shape_codes", out.shape_codes);
  w.write_strings("names", out.names);
  w.write("energy", out.energy);
  w.write("loss", std::vector<float>(out.loss.begin(), out.loss.end()));
  write_f32(w, "quality/field", out.error_field);
  write_f32(w, "quality/before", out.error_before);
  write_f32(w, "quality/after", out.error_after);
  w.set_attr("", "quality", out.quality.dump());
}

}  // namespace dnf::dictionary
