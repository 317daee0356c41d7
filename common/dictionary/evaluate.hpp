// Evaluating a dictionary file's networks with plain float arrays (torch-free header), for
// programs such as extract: the shape SDF of one feature vector at many points, and the motion
// of frame-0 points to one frame given the shape code and that frame's motion feature.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/formats/field_config.hpp"
#include "common/formats/token_layout.hpp"

namespace dnf::dictionary {

// How a layer is applied: per point through the factors, or with each instance's weight
// composed first (W_i = U diag(e^sigma) V^T + R^u diag(e^rho) R^v). Auto picks the cheaper one
// from the number of points per instance.
enum class EvalPath { kAuto, kFactorised, kComposed };

class Dictionary {
 public:
  // Reads a dnf.shape-dict or dnf.motion-dict file ("-" = stdin). Throws dnf::InputError
  // (exit 3) naming the file and dataset when it is not a readable dictionary. The networks run
  // on `device` ("cpu", "cuda", "auto": CUDA when there is one).
  explicit Dictionary(const std::string& path, const std::string& device = "cpu");
  ~Dictionary();
  Dictionary(Dictionary&&) noexcept;
  Dictionary& operator=(Dictionary&&) noexcept;

  const std::string& path() const;
  const std::string& kind() const;  // "shape" or "motion"
  const formats::FieldConfig& network() const;
  int64_t k() const;
  int64_t r() const;
  const formats::TokenLayout& token_layout() const;
  int64_t feature_dim() const;     // D, the length of one feature vector
  int64_t code_dim() const;        // length of the feature's "code" piece (Ls or Lm)
  int64_t shape_code_dim() const;  // Ls

  // The training instances stored in the file (`features`, `names`, `shape_codes`).
  int64_t num_instances() const;  // I
  int64_t num_frames() const;     // F for motion, 1 for shape
  const std::vector<std::string>& names() const;
  std::vector<float> feature(int64_t instance, int64_t frame = 0) const;  // D values
  std::vector<float> shape_code(int64_t instance) const;  // motion files: the stored z_s (Ls)

  // Shape dictionary: signed distance (negative inside, normalised space) at n points
  // (xyz interleaved, 3n floats) for one shape feature (D values). Returns n values.
  std::vector<float> shape_sdf(const std::vector<float>& feature, const float* points, int64_t n) const;

  // Motion dictionary: positions in one frame of n frame-0 points (xyz interleaved). `shape` is
  // the shape code z_s (Ls values) or a whole shape feature (its first Ls values are the code);
  // `motion_feature` is that frame's motion feature (D values). Returns 3n floats.
  std::vector<float> motion_positions(const std::vector<float>& shape, const std::vector<float>& motion_feature,
                                      const float* points, int64_t n) const;

  // Precision of the networks' hidden products: "fp32" (the default), "bf16" or "auto" (bf16
  // where the device has native bf16, nn::compute_type_for); also arranges the process's threads
  // for it (nn::use_threads_for). With bf16, shape values whose bf16 magnitude is below
  // `exact_band` are computed again in float32: with the band above the largest value the caller
  // decides anything from (extract: the level set's band, the sparse refinement bound) plus
  // bf16's error, every value a mesh is made from is the float32 one, while the rest of the grid
  // (most of it) costs half. Returns the precision in use, "fp32" or "bf16".
  std::string set_precision(const std::string& precision, float exact_band = 0);
  // Values computed again in float32 (bf16 with an exact band), over all calls.
  int64_t points_recomputed() const;

  // Options. Points are evaluated in chunks (default 65536) so memory stays bounded; the
  // composed weights of the last feature are cached, so calling repeatedly with the same
  // feature and few points is cheap. Not safe to call from several threads at once.
  void set_path(EvalPath p);
  void set_chunk(int64_t points);
  int64_t points_evaluated() const;  // total over all calls

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Threads for the evaluation (libtorch + BLAS), 0 = all cores; as nn::configure_threads.
void configure_evaluation_threads(int threads);

}  // namespace dnf::dictionary
