// Tables that compare pipeline runs (or ablation variants) on the same split: one row per run,
// the metrics of its metrics.json with their confidence intervals, the reconstruction error of
// its dictionaries and how much its generated sequences move (docs/stages.md, compare-runs).
// Torch-free.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dnf::metrics {

struct RunRow {
  std::string name;  // the row's label, e.g. "latent"
  std::string dir;   // a run folder (metrics.json, dict/shape-dict.h5, dict/motion-dict.h5)
};

// Reads each run (InputError naming the file when one is missing or malformed) and returns
// {"rows": [...], "metrics": [...], "separated": {...}}: per row the metric values, intervals,
// reconstruction errors (shape and motion dictionaries' quality "after") and motion ratios.
nlohmann::json compare_runs(const std::vector<RunRow>& runs);
std::string comparison_markdown(const nlohmann::json& table);
std::string comparison_csv(const nlohmann::json& table);

}  // namespace dnf::metrics
