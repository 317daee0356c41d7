// The c10d process group (see distributed.hpp).
#include "common/nn/distributed.hpp"

#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#if defined(USE_C10D_NCCL)
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#endif

#include <chrono>

#include "common/cli/program.hpp"
#include "common/io/error.hpp"

namespace dnf::nn {

struct Distributed::Group {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroup> pg;
  torch::Device device{torch::kCPU};
};

namespace {
[[noreturn]] void lost(const RankInfo& r, const std::exception& e) {
  std::string what = e.what();
  if (const auto nl = what.find('\n'); nl != std::string::npos) what = what.substr(0, nl);
  throw Failure("rank " + std::to_string(r.rank) + " of " + std::to_string(r.world) +
                    ": lost contact with the other ranks (" + what + ")",
                "a rank died or is stuck; see the other ranks' messages");
}
}  // namespace

Distributed& Distributed::get(torch::Device device, double timeout_s) {
  static std::unique_ptr<Distributed> instance;
  if (!instance) instance.reset(new Distributed(rank_info_from_environment(), device, timeout_s));
  return *instance;
}

Distributed::Distributed(RankInfo info, torch::Device device, double timeout_s) : info_(std::move(info)) {
  if (!active()) return;
  group_ = std::make_unique<Group>();
  group_->device = device;
  const auto timeout = std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<uint16_t>(info_.master_port);
    so.isServer = info_.rank == 0;
    so.numWorkers = info_.world;
    so.waitWorkers = true;
    so.timeout = timeout;
    group_->store = c10::make_intrusive<c10d::TCPStore>(info_.master_addr, so);
  } catch (const std::exception& e) {
    throw Failure("rank " + std::to_string(info_.rank) + ": cannot reach the master at " + info_.master_addr + ":" +
                      std::to_string(info_.master_port) + " within " + std::to_string(int(timeout_s)) + " s",
                  "check MASTER_ADDR/MASTER_PORT (or the Slurm allocation) and that every rank was started");
  }
  try {
#if defined(USE_C10D_NCCL)
    if (device.is_cuda()) {
      auto opts = c10d::ProcessGroupNCCL::Options::create();
      opts->timeout = timeout;
      group_->pg = c10::make_intrusive<c10d::ProcessGroupNCCL>(group_->store, info_.rank, info_.world, opts);
      return;
    }
#endif
    auto opts = c10d::ProcessGroupGloo::Options::create(timeout);
    // Ranks on one machine talk over loopback; across nodes over the interface of this host's name.
    const bool local = info_.master_addr == "127.0.0.1" || info_.master_addr == "localhost";
    opts->devices.push_back(local ? c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1")
                                  : c10d::ProcessGroupGloo::createDefaultDevice());
    group_->pg = c10::make_intrusive<c10d::ProcessGroupGloo>(group_->store, info_.rank, info_.world, opts);
  } catch (const std::exception& e) {
    lost(info_, e);
  }
}

Distributed::~Distributed() = default;

void Distributed::sum(std::vector<torch::Tensor>& tensors) {
  if (!active() || tensors.empty()) return;
  try {
    // Gloo reduces CPU tensors and NCCL device tensors; everything goes through one flat buffer
    // per call, so each step is one collective.
    std::vector<torch::Tensor> flat{torch::cat([&] {
      std::vector<torch::Tensor> v;
      for (auto& t : tensors) v.push_back(t.reshape({-1}).to(torch::kFloat32));
      return v;
    }())};
    if (!group_->device.is_cuda()) flat[0] = flat[0].cpu();
    group_->pg->allreduce(flat)->wait();
    int64_t at = 0;
    for (auto& t : tensors) {
      const int64_t n = t.numel();
      t.copy_(flat[0].narrow(0, at, n).view(t.sizes()).to(t.device(), t.scalar_type()));
      at += n;
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    lost(info_, e);
  }
}

void Distributed::sum_gradients(const std::vector<torch::Tensor>& params) {
  if (!active()) return;
  std::vector<torch::Tensor> grads;
  for (const auto& p : params) {
    if (!p.requires_grad()) continue;
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    grads.push_back(p.mutable_grad());
  }
  sum(grads);
}

void Distributed::sum_gradient_rows(const torch::Tensor& param, const torch::Tensor& rows) {
  if (!active()) return;
  torch::Tensor p = param;
  if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
  const torch::Tensor idx = rows.to(p.device());
  std::vector<torch::Tensor> part{p.grad().index_select(0, idx)};
  sum(part);
  p.mutable_grad().index_copy_(0, idx, part[0]);
}

std::vector<double> Distributed::sum(std::vector<double> values) {
  if (!active()) return values;
  std::vector<torch::Tensor> t{torch::tensor(values, torch::kFloat64)};
  try {
    group_->pg->allreduce(t)->wait();
  } catch (const std::exception& e) {
    lost(info_, e);
  }
  for (size_t i = 0; i < values.size(); ++i) values[i] = t[0][i].item<double>();
  return values;
}

void Distributed::barrier() {
  if (!active()) return;
  sum(std::vector<double>{0.0});
}

}  // namespace dnf::nn
