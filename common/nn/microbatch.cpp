// Micro-batch plans and memory figures (see microbatch.hpp).
#include "common/nn/microbatch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace dnf::nn {

std::vector<Chunk> plan_chunks(int64_t items, int64_t frames, int64_t points, int64_t max_rows, int64_t min_chunks) {
  std::vector<Chunk> out;
  const int64_t total = items * frames * points;
  if (total <= 0) return out;
  int64_t rows = max_rows > 0 ? std::min(max_rows, total) : total;
  if (min_chunks > 1) rows = std::min(rows, (total + min_chunks - 1) / min_chunks);
  rows = std::max<int64_t>(rows, 1);
  const int64_t per_item = frames * points;
  if (rows >= per_item) {
    const int64_t k = rows / per_item;
    for (int64_t i = 0; i < items; i += k) out.push_back({i, std::min(items, i + k), 0, frames, 0, points});
  } else if (rows >= points) {
    const int64_t f = rows / points;
    for (int64_t i = 0; i < items; ++i)
      for (int64_t t = 0; t < frames; t += f) out.push_back({i, i + 1, t, std::min(frames, t + f), 0, points});
  } else {
    for (int64_t i = 0; i < items; ++i)
      for (int64_t t = 0; t < frames; ++t)
        for (int64_t p = 0; p < points; p += rows) out.push_back({i, i + 1, t, t + 1, p, std::min(points, p + rows)});
  }
  return out;
}

namespace {
double meminfo_kb(const std::string& key) {
  std::ifstream in("/proc/meminfo");
  std::string name;
  double kb = 0;
  std::string unit;
  while (in >> name >> kb >> unit)
    if (name == key + ":") return kb;
  return 0;
}
}  // namespace

double memory_budget_bytes(double gb, double device_bytes) {
  if (gb > 0) return gb * 1e9;
  if (device_bytes > 0) return device_bytes;
  const double available = meminfo_kb("MemAvailable") * 1024.0;
  return available > 0 ? 0.8 * available : 8e9;
}

int64_t rows_for_budget(double budget_bytes, double fixed_bytes, double bytes_per_row) {
  if (!(bytes_per_row > 0)) return 0;
  const double free = budget_bytes - fixed_bytes;
  return std::max<int64_t>(1, static_cast<int64_t>(std::floor(free / bytes_per_row)));
}

double peak_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream s(line.substr(6));
      double kb = 0;
      s >> kb;
      return kb * 1024.0;
    }
  return 0;
}

std::string format_bytes(double b) {
  char buf[32];
  if (b >= 1e9) std::snprintf(buf, sizeof buf, "%.1f GB", b / 1e9);
  else std::snprintf(buf, sizeof buf, "%.0f MB", b / 1e6);
  return buf;
}

std::string describe_plan(const std::vector<Chunk>& plan, int64_t total_rows, double budget, double bytes_per_row,
                          const std::string& row_name) {
  int64_t largest = 0;
  for (const auto& c : plan) largest = std::max(largest, c.rows());
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "each step: %lld %s in %zu micro-batch%s of at most %lld (about %s each; budget %s)",
                static_cast<long long>(total_rows), row_name.c_str(), plan.size(), plan.size() == 1 ? "" : "es",
                static_cast<long long>(largest), format_bytes(double(largest) * bytes_per_row).c_str(),
                format_bytes(budget).c_str());
  return buf;
}

}  // namespace dnf::nn
