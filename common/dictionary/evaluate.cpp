// Dictionary files evaluated through plain float arrays (see evaluate.hpp).
#include "common/dictionary/evaluate.hpp"

#include <algorithm>
#include <cmath>

#include "common/dictionary/dictionary_file.hpp"
#include "common/dictionary/network.hpp"
#include "common/io/error.hpp"
#include "common/nn/device.hpp"
#include "common/nn/field.hpp"

namespace dnf::dictionary {

struct Dictionary::Impl {
  std::string source;  // the file, for messages
  formats::DictionaryFile file;
  DictionaryNetwork net{nullptr};
  EvalPath path = EvalPath::kAuto;
  int64_t chunk = 65536;
  int64_t evaluated = 0, recomputed = 0;
  float exact_band = 0;
  // Composed weights of the last (codes, coefficients) seen.
  std::vector<float> cached_key;
  std::vector<torch::Tensor> cached_w;
  torch::Device device{torch::kCPU};

  // A feature's per-layer coefficients: after its code, or the file's shared ones when the
  // features hold only the code.
  const float* coefficients(const std::vector<float>& feature) const {
    if (!file.shared_coefficients.data.empty()) return file.shared_coefficients.data.data();
    return feature.data() + file.config.feature_code_dim();
  }

  torch::Tensor run(const std::vector<float>& codes, const float* coeffs, const float* points, int64_t n) {
    torch::NoGradGuard no_grad;
    DictionaryNetwork& net = this->net;
    const torch::Tensor c = torch::from_blob(const_cast<float*>(codes.data()), {1, (int64_t)codes.size()}).to(device, false, true);
    const torch::Tensor q = torch::from_blob(const_cast<float*>(coeffs), {1, net->coeff_dim()}).to(device, false, true);
    const torch::Tensor x = torch::from_blob(const_cast<float*>(points), {1, n, 3});
    const int64_t out_dim = net->config().output_dim;
    torch::Tensor out = torch::empty({n, out_dim});
    EvalPath p = path;
    if (p == EvalPath::kAuto)
      p = choose_path(net->config().layer_shapes(), net->ranks(), net->r(), n);
    if (p == EvalPath::kComposed) {
      std::vector<float> key(codes);
      key.insert(key.end(), coeffs, coeffs + net->coeff_dim());
      if (key != cached_key || cached_w.empty()) {
        cached_w = net->compose_all(q);
        cached_key = std::move(key);
      }
    }
    for (int64_t s = 0; s < n; s += chunk) {
      const int64_t m = std::min(chunk, n - s);
      const torch::Tensor xs = x.narrow(1, s, m).to(device);
      const torch::Tensor y = p == EvalPath::kComposed ? net->forward_composed(c, cached_w, xs)
                                                       : net->forward(c, q, xs, EvalPath::kFactorised);
      out.narrow(0, s, m).copy_(y[0].cpu());
    }
    evaluated += n;
    return out;
  }
};

Dictionary::Dictionary(const std::string& path, const std::string& device) : impl_(std::make_unique<Impl>()) {
  LoadedDictionary d = load_dictionary(path);
  impl_->source = path == "-" ? "<stdin>" : path;
  impl_->file = std::move(d.file);
  impl_->device = nn::select_device(device);
  impl_->net = d.net;
  impl_->net->to(impl_->device);
}
Dictionary::~Dictionary() = default;
Dictionary::Dictionary(Dictionary&&) noexcept = default;
Dictionary& Dictionary::operator=(Dictionary&&) noexcept = default;

const std::string& Dictionary::path() const { return impl_->source; }
const std::string& Dictionary::kind() const { return impl_->file.config.kind; }
const formats::FieldConfig& Dictionary::network() const { return impl_->file.config; }
int64_t Dictionary::k() const { return impl_->file.k; }
int64_t Dictionary::r() const { return impl_->file.r; }
const formats::TokenLayout& Dictionary::token_layout() const { return impl_->file.layout; }
int64_t Dictionary::feature_dim() const { return impl_->file.feature_dim(); }
int64_t Dictionary::code_dim() const { return impl_->file.config.feature_code_dim(); }
int64_t Dictionary::shape_code_dim() const { return impl_->file.config.code_dims.front(); }
int64_t Dictionary::num_instances() const { return impl_->file.num_instances(); }
int64_t Dictionary::num_frames() const { return impl_->file.num_frames(); }
const std::vector<std::string>& Dictionary::names() const { return impl_->file.names; }

std::vector<float> Dictionary::feature(int64_t instance, int64_t frame) const {
  const auto& f = impl_->file;
  if (instance < 0 || instance >= f.num_instances() || frame < 0 || frame >= f.num_frames())
    throw UsageError("instance " + std::to_string(instance) + " frame " + std::to_string(frame) +
                     " is outside the dictionary's " + std::to_string(f.num_instances()) + " x " +
                     std::to_string(f.num_frames()));
  const int64_t D = feature_dim();
  const float* p = f.features.data.data() + (instance * f.num_frames() + frame) * D;
  return std::vector<float>(p, p + D);
}

std::vector<float> Dictionary::shape_code(int64_t instance) const {
  const auto& f = impl_->file;
  if (f.config.kind != "motion") {
    std::vector<float> feat = feature(instance);
    return std::vector<float>(feat.begin(), feat.begin() + code_dim());
  }
  if (instance < 0 || instance >= f.num_instances()) throw UsageError("instance out of range");
  const int64_t Ls = shape_code_dim();
  const auto& sc = f.shape_codes.data;
  return std::vector<float>(sc.begin() + instance * Ls, sc.begin() + (instance + 1) * Ls);
}

std::vector<float> Dictionary::shape_sdf(const std::vector<float>& feature, const float* points, int64_t n) const {
  if (kind() != "shape") throw UsageError("shape_sdf needs a shape dictionary (" + path() + " is " + kind() + ")");
  if ((int64_t)feature.size() != feature_dim())
    throw UsageError("shape feature has " + std::to_string(feature.size()) + " values, the dictionary expects " +
                     std::to_string(feature_dim()));
  if (n <= 0) return {};
  const std::vector<float> codes(feature.begin(), feature.begin() + code_dim());
  const float* coeffs = impl_->coefficients(feature);
  const torch::Tensor y = impl_->run(codes, coeffs, points, n);
  std::vector<float> sdf(y.data_ptr<float>(), y.data_ptr<float>() + n);
  DictionaryNetwork& net = impl_->net;
  if (net->compute_type() == torch::kFloat32 || impl_->exact_band <= 0) return sdf;
  // The values near the surface again in float32.
  std::vector<int64_t> near;
  std::vector<float> xyz;
  for (int64_t i = 0; i < n; ++i)
    if (std::abs(sdf[i]) < impl_->exact_band) {
      near.push_back(i);
      xyz.insert(xyz.end(), points + 3 * i, points + 3 * i + 3);
    }
  if (near.empty()) return sdf;
  net->set_compute_type(torch::kFloat32);
  torch::Tensor exact;
  try {
    exact = impl_->run(codes, coeffs, xyz.data(), int64_t(near.size()));
  } catch (...) {
    net->set_compute_type(torch::kBFloat16);
    throw;
  }
  net->set_compute_type(torch::kBFloat16);
  const float* e = exact.data_ptr<float>();
  for (size_t j = 0; j < near.size(); ++j) sdf[near[j]] = e[j];
  impl_->evaluated -= int64_t(near.size());  // counted once, as points of the grid
  impl_->recomputed += int64_t(near.size());
  return sdf;
}

std::vector<float> Dictionary::motion_positions(const std::vector<float>& shape, const std::vector<float>& motion_feature,
                                                const float* points, int64_t n) const {
  if (kind() != "motion")
    throw UsageError("motion_positions needs a motion dictionary (" + path() + " is " + kind() + ")");
  const int64_t Ls = shape_code_dim();
  if ((int64_t)shape.size() < Ls)
    throw UsageError("shape code has " + std::to_string(shape.size()) + " values, the motion network needs " +
                     std::to_string(Ls));
  if ((int64_t)motion_feature.size() != feature_dim())
    throw UsageError("motion feature has " + std::to_string(motion_feature.size()) +
                     " values, the dictionary expects " + std::to_string(feature_dim()));
  if (n <= 0) return {};
  std::vector<float> codes(shape.begin(), shape.begin() + Ls);
  codes.insert(codes.end(), motion_feature.begin(), motion_feature.begin() + code_dim());
  const torch::Tensor y = impl_->run(codes, impl_->coefficients(motion_feature), points, n);
  return std::vector<float>(y.data_ptr<float>(), y.data_ptr<float>() + 3 * n);
}

std::string Dictionary::set_precision(const std::string& precision, float exact_band) {
  const torch::ScalarType t = nn::compute_type_for(precision, impl_->device);
  impl_->net->set_compute_type(t);
  impl_->exact_band = exact_band;
  nn::use_threads_for(t, impl_->device);
  return t == torch::kBFloat16 ? "bf16" : "fp32";
}
int64_t Dictionary::points_recomputed() const { return impl_->recomputed; }

void Dictionary::set_path(EvalPath p) { impl_->path = p; }
void Dictionary::set_chunk(int64_t points) { impl_->chunk = std::max<int64_t>(1, points); }
int64_t Dictionary::points_evaluated() const { return impl_->evaluated; }

void configure_evaluation_threads(int threads) { nn::configure_threads(threads); }

}  // namespace dnf::dictionary
