// Linear beta schedule, forward noising, strided step subsets.
#include "common/diffusion/schedule.hpp"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <stdexcept>

namespace dnf::diffusion {

Schedule Schedule::linear(int64_t steps, double beta_start, double beta_end) {
  if (steps < 1) throw std::invalid_argument("diffusion needs at least one step");
  if (!(beta_start > 0 && beta_end < 1 && beta_start <= beta_end))
    throw std::invalid_argument("betas must satisfy 0 < beta_start <= beta_end < 1");
  Schedule s;
  s.steps = steps;
  s.beta.resize(steps);
  s.alpha.resize(steps);
  s.alpha_bar.resize(steps);
  double prod = 1.0;
  for (int64_t t = 0; t < steps; ++t) {
    // Same spacing as numpy/torch linspace.
    s.beta[t] = steps == 1 ? beta_start : beta_start + (beta_end - beta_start) * double(t) / double(steps - 1);
    s.alpha[t] = 1.0 - s.beta[t];
    prod *= s.alpha[t];
    s.alpha_bar[t] = prod;
  }
  return s;
}

torch::Tensor Schedule::q_sample(const torch::Tensor& x0, const torch::Tensor& t, const torch::Tensor& noise) const {
  const int64_t b = x0.size(0);
  auto tc = t.to(torch::kCPU, torch::kLong).contiguous();
  std::vector<float> a(b), s(b);
  for (int64_t i = 0; i < b; ++i) {
    const double ab = abar(tc.data_ptr<int64_t>()[i]);
    a[i] = float(std::sqrt(ab));
    s[i] = float(std::sqrt(1.0 - ab));
  }
  std::vector<int64_t> shape(x0.dim(), 1);
  shape[0] = b;
  auto ta = torch::from_blob(a.data(), {b}, torch::kFloat).clone().to(x0.device(), x0.scalar_type()).view(shape);
  auto ts = torch::from_blob(s.data(), {b}, torch::kFloat).clone().to(x0.device(), x0.scalar_type()).view(shape);
  return ta * x0 + ts * noise;
}

torch::Tensor Schedule::q_sample(const torch::Tensor& x0, int64_t t, const torch::Tensor& noise) const {
  const double ab = abar(t);
  return std::sqrt(ab) * x0 + std::sqrt(1.0 - ab) * noise;
}

std::vector<int64_t> Schedule::strided(int64_t count) const {
  if (count < 1) throw std::invalid_argument("at least one sampling step is needed");
  std::vector<int64_t> out;
  if (count >= steps) {
    for (int64_t t = steps - 1; t >= 0; --t) out.push_back(t);
    return out;
  }
  for (int64_t i = count - 1; i >= 0; --i) {
    const int64_t t = count == 1 ? steps - 1 : int64_t(std::llround(double(i) * double(steps - 1) / double(count - 1)));
    if (out.empty() || t < out.back()) out.push_back(t);
  }
  return out;
}

torch::Tensor x0_loss(const torch::Tensor& predicted_x0, const torch::Tensor& x0) {
  return torch::mse_loss(predicted_x0, x0);
}

torch::Generator make_generator(uint64_t seed) { return at::detail::createCPUGenerator(seed); }

}  // namespace dnf::diffusion
