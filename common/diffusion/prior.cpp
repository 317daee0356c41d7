// Prior files: model weights under model/, config in attributes.
#include "common/diffusion/prior.hpp"

#include "common/formats/prior_file.hpp"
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
void to_file(const Standardizer& s, h5::Array<float>& mean, h5::Array<float>& std) {
  if (!s.on()) return;
  mean = nn::to_array(s.mean);
  std = nn::to_array(s.std);
}

Standardizer from_file(const h5::Array<float>& mean, const h5::Array<float>& std, int64_t dim, const std::string& what,
                       const std::string& where) {
  Standardizer s;
  if (mean.data.empty()) return s;
  if (mean.dim(0) != dim)
    throw InputError(what + " statistics have " + std::to_string(mean.dim(0)) + " values, the model expects " +
                         std::to_string(dim),
                     where);
  s.mean = nn::to_tensor(mean);
  s.std = nn::to_tensor(std);
  return s;
}

formats::PriorFile common_file(const std::string& kind, const nlohmann::json& model, const DiffusionConfig& d,
                               const std::vector<float>& loss, const torch::nn::Module& net) {
  formats::PriorFile f;
  f.kind = kind;
  f.model = model;
  f.diffusion = d.to_json();
  f.parameters = nn::module_arrays(net);
  f.loss = loss;
  return f;
}

DiffusionConfig diffusion_of(const formats::PriorFile& f, const std::string& where) {
  try {
    return DiffusionConfig::from_json(f.diffusion);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string("bad diffusion attribute: ") + e.what(), where);
  }
}
}  // namespace

void write_prior(h5::Writer& w, const ShapePrior& p) {
  formats::PriorFile f = common_file("shape", p.config.to_json(), p.diffusion, p.loss, *p.net);
  to_file(p.stats, f.feature_mean, f.feature_std);
  formats::write_prior_file(w, f);
}

void write_prior(h5::Writer& w, const MotionPrior& p) {
  formats::PriorFile f = common_file("motion", p.config.to_json(), p.diffusion, p.loss, *p.net);
  to_file(p.stats, f.feature_mean, f.feature_std);
  to_file(p.condition_stats, f.condition_mean, f.condition_std);
  formats::write_prior_file(w, f);
}

ShapePrior read_shape_prior(const std::string& path) {
  const formats::PriorFile f = formats::read_prior_file(path, "shape");
  ShapePrior p;
  p.config = ShapeModelConfig::from_json(f.model, path + ": model");
  p.diffusion = diffusion_of(f, path);
  p.net = ShapeTransformer(p.config);
  nn::load_module(*p.net, f.parameters, path + ": model");
  p.stats = from_file(f.feature_mean, f.feature_std, layout_size(p.config.layout), "feature", path);
  p.loss = f.loss;
  return p;
}

MotionPrior read_motion_prior(const std::string& path) {
  const formats::PriorFile f = formats::read_prior_file(path, "motion");
  MotionPrior p;
  p.config = MotionModelConfig::from_json(f.model, path + ": model");
  p.diffusion = diffusion_of(f, path);
  p.net = MotionTransformer(p.config);
  nn::load_module(*p.net, f.parameters, path + ": model");
  p.stats = from_file(f.feature_mean, f.feature_std, layout_size(p.config.layout), "feature", path);
  p.condition_stats = from_file(f.condition_mean, f.condition_std, p.config.condition_dim(), "condition", path);
  p.loss = f.loss;
  return p;
}

}  // namespace dnf::diffusion
