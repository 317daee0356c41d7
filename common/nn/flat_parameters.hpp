// Parameters kept in one contiguous buffer per group, each parameter a view of its group's
// buffer and each gradient a view of the group's gradient buffer. An optimiser given the buffers
// updates a whole group with a handful of operations instead of a handful per parameter: a
// diffusion transformer has about 120 parameter tensors, and libtorch's AdamW runs about 9
// small operations on each, 3.5 ms of a 34 ms demo train-motion step on 2 cores. The update of
// every element is the same arithmetic as per parameter.
#pragma once
#include <cstdint>
#include <vector>

#include <torch/torch.h>

namespace dnf::nn {

class FlatParameters {
 public:
  // Each group: parameters of one dtype and device (a group may be empty). Their values are
  // copied into the buffers and the parameters pointed at them; gradients start at zero. A
  // group's parameters are packed in order into buffers of about `buffer_elements` (one larger
  // parameter gets a buffer of its own): the optimiser's few passes over a buffer then stay in
  // the cache, and its temporaries are reused memory (one 11M-parameter buffer was slower than
  // one tensor per parameter).
  explicit FlatParameters(const std::vector<std::vector<torch::Tensor>>& groups, int64_t buffer_elements = 1 << 18);

  // Group g's buffers: leaf tensors whose grad() is the matching gradient buffer; what the
  // optimiser (and the gradient sum over ranks) is given instead of the parameters.
  const std::vector<torch::Tensor>& buffers(size_t g) const { return groups_.at(g); }
  // Every group's buffers.
  std::vector<torch::Tensor> all_buffers() const;

  // Points every parameter (and its gradient) back into the buffers, copying its value first
  // where it has its own storage. Needed after anything replaced a parameter's storage: loading
  // a module from an archive (libtorch's read calls set_), moving it to another device.
  void gather();

  // Whether every parameter and gradient is still a view of the buffers.
  bool gathered() const;

 private:
  struct Slot {
    torch::Tensor param, buffer;
    int64_t offset;
  };
  std::vector<std::vector<torch::Tensor>> groups_;
  std::vector<Slot> slots_;
};

}  // namespace dnf::nn
