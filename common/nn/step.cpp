// Micro-batched, data-parallel steps (see step.hpp).
#include "common/nn/step.hpp"

#include "common/cli/program.hpp"
#include "common/nn/device.hpp"

namespace dnf::nn {

StepRunner::StepRunner(const ScaleOptions& opts, torch::Device device, std::string row_name)
    : opts_(opts), device_(device), row_name_(std::move(row_name)), dist_(Distributed::get(device, opts.dist_timeout)) {
  // One rank speaks: progress and summaries come from rank 0 (errors from every rank).
  if (!dist_.is_root()) cli::set_quiet(true);
}

const std::vector<Chunk>& StepRunner::plan(int64_t items, int64_t frames, int64_t points, double bytes_per_row,
                                           double fixed_bytes) {
  if (shape_ == std::array<int64_t, 3>{items, frames, points}) return plan_;
  shape_ = {items, frames, points};
  // A GPU's budget is its memory with a margin; a CPU's what the system has available.
  const double budget = memory_budget_bytes(opts_.memory_gb, 0.85 * device_total_memory(device_));
  const int64_t max_rows = opts_.chunk_rows > 0 ? opts_.chunk_rows : rows_for_budget(budget, fixed_bytes, bytes_per_row);
  plan_ = plan_chunks(items, frames, points, max_rows, dist_.world());
  if (!announced_ && dist_.is_root()) {
    announced_ = true;
    std::string line = describe_plan(plan_, items * frames * points, budget, bytes_per_row, row_name_);
    if (dist_.active()) line += "; " + std::to_string(dist_.world()) + " ranks (" + dist_.info().source + ")";
    cli::info(line);
  }
  return plan_;
}

double StepRunner::backward(const std::vector<Chunk>& chunks, const std::function<torch::Tensor(const Chunk&)>& loss_of) {
  double sum = 0;
  for (size_t c = 0; c < chunks.size(); ++c) {
    if (static_cast<int>(c % dist_.world()) != dist_.rank()) continue;
    torch::Tensor loss = loss_of(chunks[c]);
    loss.backward();
    sum += loss.item<double>();
  }
  return sum;
}

StepRunner::Reduced StepRunner::reduce(double local_loss, const std::vector<torch::Tensor>& dense,
                                       const std::vector<std::pair<torch::Tensor, torch::Tensor>>& sparse) {
  Reduced r;
  if (!dist_.active()) {
    r.loss = local_loss;
    r.interrupted = cli::interrupted();
    return r;
  }
  dist_.sum_gradients(dense);
  for (const auto& [param, rows] : sparse) dist_.sum_gradient_rows(param, rows);
  const auto v = dist_.sum(std::vector<double>{local_loss, cli::interrupted() ? 1.0 : 0.0});
  r.loss = v[0];
  r.interrupted = v[1] > 0;
  return r;
}

std::string StepRunner::peak_memory() const {
  return "peak memory " + format_bytes(device_peak_memory(device_)) + (device_.is_cuda() ? " (GPU)" : " (resident)");
}

}  // namespace dnf::nn
