// Prior files (see prior_file.hpp).
#include "common/formats/prior_file.hpp"

#include "common/formats/check.hpp"
#include "common/formats/json_attr.hpp"
#include "common/io/error.hpp"

namespace dnf::formats {

namespace {
constexpr int kPriorMajor = 1;
constexpr const char* kModel = "model/";

void write_stats(h5::Writer& w, const std::string& prefix, const h5::Array<float>& mean, const h5::Array<float>& std) {
  if (mean.data.empty()) return;
  w.write(prefix + "_mean", mean);
  w.write(prefix + "_std", std);
}

void read_stats(const h5::Reader& r, const std::string& prefix, h5::Array<float>& mean, h5::Array<float>& std) {
  if (!r.has(prefix + "_mean")) return;
  mean = r.read_f32(prefix + "_mean", {-1});
  std = r.read_f32(prefix + "_std", {mean.dim(0)});
  check_finite(mean.data, r.path() + ": " + prefix + "_mean");
  for (float v : std.data)
    if (!(v > 0) || !std::isfinite(v)) throw InputError("a standard deviation <= 0", r.path() + ": " + prefix + "_std");
}
}  // namespace

std::string prior_format(const std::string& kind) { return "dnf." + kind + "-prior"; }

void write_prior_file(h5::Writer& w, const PriorFile& p) {
  w.set_format(prior_format(p.kind), "1.0");
  w.set_attr("model", p.model.dump());
  w.set_attr("diffusion", p.diffusion.dump());
  if (p.model.contains("token_layout")) w.set_attr("token_layout", p.model["token_layout"].dump());
  if (p.model.contains("shape_token_layout")) w.set_attr("shape_token_layout", p.model["shape_token_layout"].dump());
  for (const auto& [name, a] : p.parameters) w.write(kModel + name, a);
  write_stats(w, "feature", p.feature_mean, p.feature_std);
  write_stats(w, "condition", p.condition_mean, p.condition_std);
  w.write("loss", p.loss);
}

PriorFile read_prior_file(const h5::Reader& r, const std::string& kind) {
  r.expect_format(prior_format(kind), kPriorMajor);
  PriorFile p;
  p.kind = kind;
  p.model = json_object(r.attr("", "model"), "model", r.path());
  p.diffusion = json_object(r.attr("", "diffusion"), "diffusion", r.path());
  const std::string prefix = kModel;
  for (const auto& name : r.datasets()) {
    if (name.rfind(prefix, 0) != 0) continue;
    h5::Array<float> a = r.read_f32(name);
    check_finite(a.data, r.path() + ": " + name);
    p.parameters.emplace(name.substr(prefix.size()), std::move(a));
  }
  if (p.parameters.empty()) throw InputError("no model parameters", r.path() + ": model");
  read_stats(r, "feature", p.feature_mean, p.feature_std);
  read_stats(r, "condition", p.condition_mean, p.condition_std);
  if (r.has("loss")) p.loss = r.read_f32("loss", {-1}).data;
  return p;
}

PriorFile read_prior_file(const std::string& path, const std::string& kind) {
  return read_prior_file(h5::Reader(path), kind);
}

}  // namespace dnf::formats
