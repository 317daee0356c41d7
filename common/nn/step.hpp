// One optimiser step of any trainer in bounded memory and across ranks: the global batch is
// split into micro-batches (microbatch.hpp) by the memory budget; each rank runs forward and
// backward on its share, gradients accumulate, are summed over the ranks (dense weights whole,
// per-instance rows such as auto-decoder codes only for the batch's rows), and every rank then
// takes the same optimiser step. Chunk losses are scaled by the caller so that their sum is the
// whole batch's loss: the step equals the unsplit one up to float summation order.
#pragma once
#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "common/nn/distributed.hpp"
#include "common/nn/microbatch.hpp"
#include "common/nn/options.hpp"

namespace dnf::nn {

class StepRunner {
 public:
  // `row_name` names a row in messages ("point evaluations", "examples").
  StepRunner(const ScaleOptions& opts, torch::Device device, std::string row_name);

  Distributed& dist() { return dist_; }
  bool is_root() const { return dist_.is_root(); }

  // The micro-batches of a batch of items x frames x points rows, for an estimate of the bytes a
  // row keeps alive during backward and the fixed bytes of the step (parameters, gradients,
  // optimiser state, data). Printed once (root). At least one chunk per rank.
  const std::vector<Chunk>& plan(int64_t items, int64_t frames, int64_t points, double bytes_per_row, double fixed_bytes);

  // Forward and backward of this rank's chunks of `chunks`; returns the sum of their losses.
  double backward(const std::vector<Chunk>& chunks, const std::function<torch::Tensor(const Chunk&)>& loss_of);

  // After backward: gradients of `dense` summed over the ranks; for each (param, rows) in
  // `sparse`, only those rows. Returns the step's loss (summed over ranks) and whether any rank
  // was interrupted (so that all stop at the same step).
  struct Reduced {
    double loss = 0;
    bool interrupted = false;
  };
  Reduced reduce(double local_loss, const std::vector<torch::Tensor>& dense,
                 const std::vector<std::pair<torch::Tensor, torch::Tensor>>& sparse = {});

  // "peak memory 9.1 GB (resident)" for the summary line.
  std::string peak_memory() const;

 private:
  ScaleOptions opts_;
  torch::Device device_;
  std::string row_name_;
  Distributed& dist_;
  std::vector<Chunk> plan_;
  std::array<int64_t, 3> shape_{-1, -1, -1};
  bool announced_ = false;
};

}  // namespace dnf::nn
