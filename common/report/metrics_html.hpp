// The metrics section of the report page from a dnf.metrics document (evaluate's metrics.json):
// MMD / COV / 1-NNA for every distance present, with intervals where the file has them, the
// counts, the copy report, and every other field as generic tables (so new fields show too).
#pragma once
#include <optional>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

namespace dnf::report {

struct Interval {
  double lo = 0, hi = 0;
  double level = 0;  // e.g. 0.95; 0 when the file does not say
};

// An interval in any of the shapes a metrics file may use: [lo, hi], {lo|low|lower, hi|high|upper},
// or an object holding one under ci / ci95 / interval / bootstrap.
std::optional<Interval> as_interval(const nlohmann::json& v);
// The interval of metric `key` ("MMD-CD"): inside its value, under KEY_ci, or under a top-level
// ci / ci95 / intervals / bootstrap object keyed by the metric.
std::optional<Interval> metric_interval(const nlohmann::json& metrics, const std::string& key);
// The point value of a metric: the number itself, or value / mean / estimate of an object.
std::optional<double> metric_value(const nlohmann::json& v);

std::string metrics_html(const nlohmann::json& metrics);

}  // namespace dnf::report
