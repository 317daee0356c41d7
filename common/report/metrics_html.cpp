// The metrics section of the report page (see metrics_html.hpp).
#include "common/report/metrics_html.hpp"

#include <algorithm>
#include <regex>
#include <set>
#include <vector>

#include "common/report/html.hpp"

namespace dnf::report {
using nlohmann::json;

namespace {
const char* kIntervalKeys[] = {"ci", "ci95", "ci_95", "interval", "bootstrap", "confidence_interval"};
const char* kIntervalTables[] = {"ci", "ci95", "intervals", "interval", "bootstrap", "confidence_intervals"};

std::optional<double> number_of(const json& v, std::initializer_list<const char*> keys) {
  for (const char* k : keys)
    if (v.contains(k) && v[k].is_number()) return v[k].get<double>();
  return std::nullopt;
}

// Fields shown elsewhere on the page, or descriptions of the method kept for the full listing.
const std::set<std::string> kShown = {"format", "format_version", "producer", "command", "config", "seed",
                                      "reported", "counts", "points", "frames", "seconds", "per_sample",
                                      "copy_report", "train_draws"};
const std::set<std::string> kDescriptive = {"details", "distance", "normalization", "ties", "emd", "references"};

std::string interval_text(const Interval& ci) {
  return "[" + format_number(ci.lo) + ", " + format_number(ci.hi) + "]";
}
}  // namespace

std::optional<Interval> as_interval(const json& v) {
  if (v.is_array() && v.size() == 2 && v[0].is_number() && v[1].is_number())
    return Interval{v[0].get<double>(), v[1].get<double>(), 0};
  if (!v.is_object()) return std::nullopt;
  const auto lo = number_of(v, {"lo", "low", "lower"});
  const auto hi = number_of(v, {"hi", "high", "upper"});
  const double level = number_of(v, {"level", "confidence"}).value_or(0);
  if (lo && hi) return Interval{*lo, *hi, level};
  for (const char* k : kIntervalKeys)
    if (v.contains(k))
      if (auto ci = as_interval(v[k])) {
        if (ci->level == 0) ci->level = level;
        return ci;
      }
  return std::nullopt;
}

std::optional<Interval> metric_interval(const json& m, const std::string& key) {
  if (m.contains(key) && m[key].is_object())
    if (auto ci = as_interval(m[key])) return ci;
  for (const char* sep : {"_", "-", " "})
    for (const char* k : kIntervalKeys)
      if (m.contains(key + sep + k))
        if (auto ci = as_interval(m[key + sep + k])) return ci;
  for (const char* t : kIntervalTables)
    if (m.contains(t) && m[t].is_object() && m[t].contains(key))
      if (auto ci = as_interval(m[t][key])) return ci;
  return std::nullopt;
}

std::optional<double> metric_value(const json& v) {
  if (v.is_number()) return v.get<double>();
  if (v.is_object()) return number_of(v, {"value", "mean", "estimate", "point"});
  return std::nullopt;
}

std::string metrics_html(const json& m) {
  static const std::regex metric_key("^(MMD|COV|1-NNA)-(.+)$");
  std::vector<std::string> distances;
  std::set<std::string> metric_keys;
  for (auto it = m.begin(); it != m.end(); ++it) {
    std::smatch match;
    if (!std::regex_match(it.key(), match, metric_key) || !metric_value(*it)) continue;
    metric_keys.insert(it.key());
    if (std::find(distances.begin(), distances.end(), match[2].str()) == distances.end())
      distances.push_back(match[2].str());
  }
  // Chamfer first, then EMD, then whatever else the file has.
  std::stable_sort(distances.begin(), distances.end(), [](const std::string& a, const std::string& b) {
    auto rank = [](const std::string& d) { return d == "CD" ? 0 : d == "EMD" ? 1 : 2; };
    return rank(a) < rank(b);
  });

  std::string out;
  if (distances.empty()) {
    out += "<p class=\"note\">metrics.json has no MMD / COV / 1-NNA values.</p>";
  } else {
    const json reported = m.value("reported", json::object());
    // The training-data yardstick (evaluate --train-draws), a column when the file has it.
    const json draws = m.contains("train_draws") && m["train_draws"].is_object() ? m["train_draws"] : json::object();
    const bool yardstick = draws.contains("draws");
    std::vector<std::vector<std::string>> rows;
    bool any_interval = false;
    for (const auto& d : distances)
      for (const char* name : {"MMD", "COV", "1-NNA"}) {
        const std::string key = std::string(name) + "-" + d;
        if (!metric_keys.count(key)) continue;
        std::string shown;
        for (auto it = reported.begin(); it != reported.end(); ++it)
          if (it.key().rfind(key + " ", 0) == 0 && metric_value(*it))
            shown += (shown.empty() ? "" : "; ") + format_number(*metric_value(*it)) + " (" +
                     escape(it.key().substr(key.size() + 1)) + ")";
        const auto ci = metric_interval(m, key);
        any_interval = any_interval || ci.has_value();
        std::string ci_text = ci ? interval_text(*ci) : "&ndash;";
        if (ci && ci->level > 0) ci_text += " <span class=\"level\">" + format_number(ci->level * 100) + "%</span>";
        rows.push_back({"<b>" + escape(key) + "</b>", format_number(*metric_value(m[key])), ci_text,
                        shown.empty() ? "&ndash;" : shown});
        if (yardstick) {
          const json& y = draws.contains(key) && draws[key].is_object() ? draws[key] : json::object();
          const auto mean = metric_value(y);
          const auto range = y.contains("range") ? as_interval(y["range"]) : std::nullopt;
          rows.back().push_back(mean ? format_number(*mean) + (range ? " " + interval_text(*range) : "") : "&ndash;");
        }
      }
    std::vector<std::string> head{"metric", "value", any_interval ? "interval" : "interval (none in the file)",
                                  "as reported"};
    if (yardstick) head.push_back("training data: mean [range] of " + format_number(draws["draws"].get<double>()) + " draws");
    out += table_html(head, rows, "metrics");
    if (yardstick)
      out += "<p class=\"hint\">Training data: random draws of as many training sequences as there are samples, "
             "scored against the same references: what reproducing the training data scores at this set size.</p>";
    out += "<p class=\"hint\">MMD: lower is better (distance units of the normalised space). COV: share of "
           "reference sequences that are some sample's nearest, higher is better. 1-NNA: leave-one-out 1-NN "
           "accuracy of samples against references, 50% is ideal.</p>";
  }

  json counts = json::object();
  for (const char* k : {"points", "frames", "seconds"})
    if (m.contains(k)) counts[k] = m[k];
  if (m.contains("counts") && m["counts"].is_object()) counts.update(m["counts"]);
  if (!counts.empty()) out += "<h3>Counts</h3>" + json_html(counts);

  if (m.contains("copy_report")) out += "<h3>Copy report</h3>" + json_html(m["copy_report"]);
  if (m.contains("per_sample"))
    out += "<h3>Per sample: nearest reference and nearest training sequence</h3>" + json_html(m["per_sample"]);

  std::string other, descriptive;
  for (auto it = m.begin(); it != m.end(); ++it) {
    if (metric_keys.count(it.key()) || kShown.count(it.key())) continue;
    const std::string block = "<h4>" + escape(it.key()) + "</h4>" + json_html(*it);
    (kDescriptive.count(it.key()) ? descriptive : other) += block;
  }
  if (!other.empty()) out += "<h3>More results</h3>" + other;
  if (!descriptive.empty())
    out += "<details><summary>How they were computed (details, normalisation, references)</summary>" + descriptive +
           "</details>";
  return out;
}

}  // namespace dnf::report
