// Prior files: model weights under model/, config in attributes.
#include "common/diffusion/prior.hpp"

#include "common/io/error.hpp"
#include "common/nn/tensor_io.hpp"

namespace dnf::diffusion {

Standardizer Standardizer::fit(const torch::Tensor& x) {
  auto flat = x.reshape({-1, x.size(-1)}).to(torch::kDouble);
  Standardizer s;
  s.mean = flat.mean(0).to(torch::kFloat);
  s.std = (flat.size(0) > 1 ? flat.std(0, /*unbiased=*/false) : torch::ones({flat.size(1)}, torch::kDouble))
              .clamp_min(1e-5)
              .to(torch::kFloat);
  return s;
}

torch::Tensor Standardizer::apply(const torch::Tensor& x) const { return on() ? (x - mean) / std : x; }
torch::Tensor Standardizer::invert(const torch::Tensor& z) const { return on() ? z * std + mean : z; }
Standardizer Standardizer::to(const torch::Device& d) const {
  Standardizer s;
  if (on()) s.mean = mean.to(d), s.std = std.to(d);
  return s;
}

nlohmann::json DiffusionConfig::to_json() const {
  return {{"timesteps", timesteps}, {"beta_start", beta_start}, {"beta_end", beta_end},
          {"schedule", "linear"}, {"prediction", "x0"}};
}

DiffusionConfig DiffusionConfig::from_json(const nlohmann::json& j) {
  DiffusionConfig d;
  d.timesteps = j.at("timesteps").get<int64_t>();
  d.beta_start = j.at("beta_start").get<double>();
  d.beta_end = j.at("beta_end").get<double>();
  d.schedule();  // validates
  return d;
}

namespace {
void write_stats(h5::Writer& w, const std::string& prefix, const Standardizer& s) {
  if (!s.on()) return;
  nn::write_tensor(w, prefix + "_mean", s.mean);
  nn::write_tensor(w, prefix + "_std", s.std);
}

Standardizer read_stats(const h5::Reader& r, const std::string& prefix, int64_t dim) {
  Standardizer s;
  if (!r.has(prefix + "_mean")) return s;
  s.mean = nn::read_tensor(r, prefix + "_mean", {dim});
  s.std = nn::read_tensor(r, prefix + "_std", {dim});
  if (!(s.std > 0).all().item<bool>()) throw InputError("dataset " + prefix + "_std has a value <= 0", r.path());
  return s;
}

void write_common(h5::Writer& w, const nlohmann::json& model, const DiffusionConfig& d, const std::vector<float>& loss,
                  const torch::nn::Module& net) {
  w.set_attr("", "model", model.dump());
  w.set_attr("", "diffusion", d.to_json().dump());
  w.set_attr("", "token_layout", model.at("token_layout").dump());
  nn::write_module(w, "model", net);
  w.write("loss", loss.data(), h5::Shape{int64_t(loss.size())});
}

template <class F>
auto parse_attr(const h5::Reader& r, const std::string& key, F f) {
  if (!r.has_attr("", key)) throw InputError("no '" + key + "' attribute", r.path());
  try {
    auto j = r.attr("", key);
    return f(j.is_string() ? nlohmann::json::parse(j.get<std::string>()) : j);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError("bad '" + key + "' attribute: " + e.what(), r.path());
  }
}
}  // namespace

void write_prior(h5::Writer& w, const ShapePrior& p) {
  write_common(w, p.config.to_json(), p.diffusion, p.loss, *p.net);
  write_stats(w, "feature", p.stats);
}

void write_prior(h5::Writer& w, const MotionPrior& p) {
  write_common(w, p.config.to_json(), p.diffusion, p.loss, *p.net);
  w.set_attr("", "shape_token_layout", layout_to_json(p.config.shape_layout).dump());
  write_stats(w, "feature", p.stats);
  write_stats(w, "condition", p.condition_stats);
}

ShapePrior read_shape_prior(const std::string& path) {
  h5::Reader r(path);
  r.expect_format("dnf.shape-prior", 1);
  ShapePrior p;
  p.config = parse_attr(r, "model", [](const nlohmann::json& j) { return ShapeModelConfig::from_json(j); });
  p.diffusion = parse_attr(r, "diffusion", [](const nlohmann::json& j) { return DiffusionConfig::from_json(j); });
  p.net = ShapeTransformer(p.config);
  nn::read_module(r, "model", *p.net);
  p.stats = read_stats(r, "feature", layout_size(p.config.layout));
  if (r.has("loss")) p.loss = r.read_f32("loss", {-1}).data;
  return p;
}

MotionPrior read_motion_prior(const std::string& path) {
  h5::Reader r(path);
  r.expect_format("dnf.motion-prior", 1);
  MotionPrior p;
  p.config = parse_attr(r, "model", [](const nlohmann::json& j) { return MotionModelConfig::from_json(j); });
  p.diffusion = parse_attr(r, "diffusion", [](const nlohmann::json& j) { return DiffusionConfig::from_json(j); });
  p.net = MotionTransformer(p.config);
  nn::read_module(r, "model", *p.net);
  p.stats = read_stats(r, "feature", layout_size(p.config.layout));
  p.condition_stats = read_stats(r, "condition", p.config.condition_dim());
  if (r.has("loss")) p.loss = r.read_f32("loss", {-1}).data;
  return p;
}

}  // namespace dnf::diffusion
