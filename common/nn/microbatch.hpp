// Bounded-memory training steps: a global batch of items (sequences, instances, examples), each
// with frames x points rows of point evaluations, split into micro-batches whose gradients are
// accumulated before the one optimiser step; the split follows a memory budget. Torch-free.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace dnf::nn {

// Items [item_lo, item_hi) x frames [frame_lo, frame_hi) x points [point_lo, point_hi).
struct Chunk {
  int64_t item_lo = 0, item_hi = 0, frame_lo = 0, frame_hi = 1, point_lo = 0, point_hi = 0;
  int64_t items() const { return item_hi - item_lo; }
  int64_t frames() const { return frame_hi - frame_lo; }
  int64_t points() const { return point_hi - point_lo; }
  int64_t rows() const { return items() * frames() * points(); }
  bool first_of_item_frame() const { return point_lo == 0; }  // carries the per-(item, frame) terms
};

// Splits items x frames x points into chunks of at most `max_rows` rows (0 = no limit) and at least
// `min_chunks` chunks (so every rank gets work): whole items first, then frame ranges, then point
// ranges. Every row is in exactly one chunk; the plan depends only on its arguments.
std::vector<Chunk> plan_chunks(int64_t items, int64_t frames, int64_t points, int64_t max_rows, int64_t min_chunks = 1);

// How much memory one step may use, in bytes: `gb` when given, else what the device has (CPU:
// MemAvailable x 0.8; GPU: the caller passes its free memory x 0.85 as `device_bytes`).
double memory_budget_bytes(double gb, double device_bytes = 0);
// Rows per micro-batch that fit: (budget - fixed) / bytes_per_row, at least 1.
int64_t rows_for_budget(double budget_bytes, double fixed_bytes, double bytes_per_row);
// The peak resident memory of this process so far (VmHWM), in bytes.
double peak_rss_bytes();
std::string format_bytes(double bytes);  // "8.3 GB"

// The line the trainers print about the chunking.
std::string describe_plan(const std::vector<Chunk>& plan, int64_t total_rows, double budget_bytes,
                          double bytes_per_row, const std::string& row_name);

}  // namespace dnf::nn
