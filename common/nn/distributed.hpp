// The process group of a data-parallel run (torch.distributed's c10d): Gloo between CPU ranks,
// NCCL between GPUs when libtorch has it. Each rank computes its share of every global batch;
// gradients are summed across ranks before the one optimiser step that every rank takes, so all
// ranks hold the same parameters. A single process is a world of one (every call a no-op).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "common/nn/ranks.hpp"

namespace dnf::nn {

class Distributed {
 public:
  // The process's group, made on first use from the environment (rank_info_from_environment),
  // with `timeout_s` for rendezvous and every collective. Failure when the master cannot be
  // reached in time.
  static Distributed& get(torch::Device device, double timeout_s = 120);

  const RankInfo& info() const { return info_; }
  int rank() const { return info_.rank; }
  int world() const { return info_.world; }
  bool active() const { return info_.world > 1; }
  bool is_root() const { return info_.rank == 0; }

  // Sums each tensor over the ranks, in place (all ranks get the same values). Failure naming
  // this rank when another rank is gone or the timeout passes.
  void sum(std::vector<torch::Tensor>& tensors);
  // The gradients of `params` summed over the ranks (undefined gradients count as zero); for
  // `rows` (an index tensor), only those rows of `sparse_param`'s gradient travel.
  void sum_gradients(const std::vector<torch::Tensor>& params);
  void sum_gradient_rows(const torch::Tensor& param, const torch::Tensor& rows);
  // Sums small values (losses, flags) over the ranks.
  std::vector<double> sum(std::vector<double> values);
  void barrier();

  ~Distributed();

 private:
  Distributed(RankInfo info, torch::Device device, double timeout_s);
  struct Group;
  RankInfo info_;
  std::unique_ptr<Group> group_;
};

}  // namespace dnf::nn
