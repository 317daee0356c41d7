// Tables comparing runs (see compare.hpp).
#include "common/metrics/compare.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/formats/dictionary_file.hpp"
#include "common/formats/metrics_file.hpp"
#include "common/io/error.hpp"

namespace dnf::metrics {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Metric name, the factor it is shown with, the unit text.
struct Column {
  const char* key;
  double scale;
  const char* label;
};
const Column kColumns[] = {{"MMD-CD", 1e3, "MMD-CD x1e3"}, {"COV-CD", 100, "COV-CD %"}, {"1-NNA-CD", 100, "1-NNA-CD %"},
                           {"MMD-EMD", 1e2, "MMD-EMD x1e2"}, {"COV-EMD", 100, "COV-EMD %"},
                           {"1-NNA-EMD", 100, "1-NNA-EMD %"}};

json dictionary_quality(const std::string& path, const std::string& kind) {
  if (!fs::exists(path)) return nullptr;
  const formats::DictionaryFile d = formats::read_dictionary_file(path, kind, /*with_network=*/false);
  json q = d.quality;
  q["variant"] = d.variant;
  return q;
}

std::string fmt(double v, int decimals) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

}  // namespace

json compare_runs(const std::vector<RunRow>& runs) {
  if (runs.empty()) throw UsageError("no runs to compare");
  json rows = json::array(), baseline = nullptr;
  std::vector<std::string> present;
  for (const auto& run : runs) {
    const std::string mpath = (fs::path(run.dir) / "metrics.json").string();
    if (!fs::exists(mpath)) throw InputError("no metrics.json in the run folder (run its pipeline first)", run.dir);
    const json m = formats::read_metrics_file(mpath);
    json row = {{"name", run.name}, {"dir", run.dir}};
    for (const auto& c : kColumns) {
      if (!m.contains(c.key)) continue;
      row["metrics"][c.key] = m[c.key];
      if (m.contains("intervals") && m["intervals"].contains(c.key)) row["intervals"][c.key] = m["intervals"][c.key];
    }
    row["counts"] = m.value("counts", json::object());
    if (m.contains("spread")) row["spread"] = m["spread"];
    if (m.contains("motion")) {
      row["amplitude_ratio"] = m["motion"].value("amplitude_ratio", 0.0);
      row["step_ratio"] = m["motion"].value("step_ratio", 0.0);
      const json g = m["motion"].value("generated", json::object());
      if (g.contains("one_component")) row["one_component"] = g["one_component"];
    }
    const std::string dict = (fs::path(run.dir) / "dict").string();
    const json qs = dictionary_quality(dict + "/shape-dict.h5", "shape");
    const json qm = dictionary_quality(dict + "/motion-dict.h5", "motion");
    if (!qs.is_null()) row["reconstruction"]["shape"] = qs;
    if (!qm.is_null()) row["reconstruction"]["motion"] = qm;
    rows.push_back(row);
    if (baseline.is_null() && m.contains("train_draws") && m["train_draws"].contains("draws")) baseline = m["train_draws"];
  }
  // A metric is shown when every run's row has it.
  for (const auto& c : kColumns) {
    bool all = true;
    for (const auto& r : rows) all = all && r.contains("metrics") && r["metrics"].contains(c.key);
    if (all) present.push_back(c.key);
  }
  // The training-data yardstick (evaluate --train-draws): its mean and the central range of its
  // draws, as a last row that is no run (no reconstruction, not in the separation pairs).
  json yardstick = nullptr;
  if (!baseline.is_null()) {
    const int64_t draws = baseline["draws"].get<int64_t>();
    yardstick = {{"name", "training data (" + std::to_string(draws) + " draws)"}, {"baseline", true},
                 {"draws", draws}, {"size", baseline.value("size", int64_t(0))}, {"level", baseline.value("level", 0.95)}};
    for (const auto& c : kColumns)
      if (baseline.contains(c.key)) {
        yardstick["metrics"][c.key] = baseline[c.key]["mean"];
        yardstick["intervals"][c.key] = baseline[c.key]["range"];
      }
    for (const char* k : {"amplitude_ratio", "step_ratio", "one_component"})
      if (baseline.contains(k)) yardstick[k] = baseline[k]["mean"];
  }
  // Which pairs of rows a metric separates: their intervals do not overlap.
  json separated = json::object();
  for (const auto& key : present) {
    json pairs = json::array();
    for (size_t a = 0; a < rows.size(); ++a)
      for (size_t b = a + 1; b < rows.size(); ++b) {
        if (!rows[a].contains("intervals") || !rows[b].contains("intervals") || !rows[a]["intervals"].contains(key) ||
            !rows[b]["intervals"].contains(key))
          continue;
        const json ia = rows[a]["intervals"][key], ib = rows[b]["intervals"][key];
        const bool apart = ia[1].get<double>() < ib[0].get<double>() || ib[1].get<double>() < ia[0].get<double>();
        pairs.push_back({{"rows", {rows[a]["name"], rows[b]["name"]}}, {"separated", apart}});
      }
    separated[key] = pairs;
  }
  if (!yardstick.is_null()) rows.push_back(yardstick);
  return {{"rows", rows}, {"metrics", present}, {"separated", separated}};
}

namespace {
const Column& column(const std::string& key) {
  for (const auto& c : kColumns)
    if (key == c.key) return c;
  throw std::logic_error("unknown metric column " + key);
}

std::string cell(const json& row, const std::string& key, bool with_interval) {
  const Column& c = column(key);
  const int dec = c.scale == 100 ? 1 : 3;
  if (!row.contains("metrics") || !row["metrics"].contains(key)) return "";
  std::string t = fmt(row["metrics"][key].get<double>() * c.scale, dec);
  if (with_interval && row.contains("intervals") && row["intervals"].contains(key))
    t += " [" + fmt(row["intervals"][key][0].get<double>() * c.scale, dec) + ", " +
         fmt(row["intervals"][key][1].get<double>() * c.scale, dec) + "]";
  return t;
}

std::string recon(const json& row, const std::string& kind) {
  if (!row.contains("reconstruction") || !row["reconstruction"].contains(kind)) return "";
  const json& q = row["reconstruction"][kind];
  return q.contains("after") ? fmt(q["after"].get<double>(), 5) : "";
}

std::string ratio(const json& row, const char* key) { return row.contains(key) ? fmt(row[key].get<double>(), 2) : ""; }
// "15 (20.1)": distinct nearest training sequences, and the mean for draws from the training set.
std::string spread(const json& row) {
  if (!row.contains("spread")) return "";
  return std::to_string(row["spread"].value("distinct_nearest_train", int64_t(0))) + " (" +
         fmt(row["spread"].value("expected_for_training_draws", 0.0), 1) + ")";
}
std::string percent(const json& row, const char* key) {
  return row.contains(key) ? fmt(row[key].get<double>() * 100, 0) + "%" : "";
}
}  // namespace

std::string comparison_markdown(const json& t) {
  std::string s = "| method |";
  for (const auto& k : t["metrics"]) s += " " + std::string(column(k).label) + " |";
  s += " shape recon. | motion recon. | amplitude / ref | step / ref | one component | nearest training seqs. |\n|---|";
  for (size_t i = 0; i < t["metrics"].size() + 6; ++i) s += "---|";
  s += "\n";
  for (const auto& r : t["rows"]) {
    s += "| " + r["name"].get<std::string>() + " |";
    for (const auto& k : t["metrics"]) s += " " + cell(r, k, true) + " |";
    s += " " + recon(r, "shape") + " | " + recon(r, "motion") + " | " + ratio(r, "amplitude_ratio") + " | " +
         ratio(r, "step_ratio") + " | " + percent(r, "one_component") + " | " + spread(r) + " |\n";
  }
  const json& first = t["rows"][0];
  for (const auto& r : t["rows"])
    if (r.value("baseline", false))
      s += "\n" + r["name"].get<std::string>() + ": random draws of " + std::to_string(r.value("size", int64_t(0))) +
           " training sequences, each scored against the references as if it were the generated set (what "
           "reproducing the training data scores at this set size); mean [central " +
           fmt(r.value("level", 0.95) * 100, 0) + "% of the draws]; not a run, so no reconstruction.\n";
  if (first.contains("counts"))
    s += "\n" + std::to_string(first["counts"].value("generated", 0)) + " generated vs " +
         std::to_string(first["counts"].value("reference", 0)) +
         " reference sequences; [lo, hi] = 95% bootstrap interval; reconstruction = the dictionary's mean error "
         "on its training instances (shape: clamped SDF L1 / clamp; motion: position L1); one component = the "
         "generated meshes that are one connected component; nearest training seqs. = distinct training "
         "sequences that are some sample's nearest (in brackets: the mean for as many draws from the training "
         "set; far fewer = the samples bunch).\n";
  std::string apart;
  for (auto it = t["separated"].begin(); it != t["separated"].end(); ++it)
    for (const auto& p : it.value())
      if (p["separated"].get<bool>())
        apart += (apart.empty() ? "" : "; ") + it.key() + ": " + p["rows"][0].get<std::string>() + " vs " +
                 p["rows"][1].get<std::string>();
  s += apart.empty() ? "No two rows are separated by any metric at this set size (their intervals overlap).\n"
                     : "Separated (intervals apart): " + apart + ".\n";
  return s;
}

std::string comparison_csv(const json& t) {
  std::string s = "method";
  for (const auto& k : t["metrics"]) {
    const std::string key = k;
    s += "," + key + "," + key + "_lo," + key + "_hi";
  }
  s += ",shape_reconstruction,motion_reconstruction,amplitude_ratio,step_ratio,one_component,distinct_nearest_train,"
       "expected_for_training_draws\n";
  auto num = [](const json& v) { return fmt(v.get<double>(), 8); };
  for (const auto& r : t["rows"]) {
    s += r["name"].get<std::string>();
    for (const auto& k : t["metrics"]) {
      const bool has = r.contains("metrics") && r["metrics"].contains(k);
      s += "," + (has ? num(r["metrics"][k]) : std::string());
      const bool ci = r.contains("intervals") && r["intervals"].contains(k);
      s += "," + (ci ? num(r["intervals"][k][0]) : std::string()) + "," + (ci ? num(r["intervals"][k][1]) : std::string());
    }
    auto q = [&](const std::string& kind) {
      return r.contains("reconstruction") && r["reconstruction"].contains(kind) && r["reconstruction"][kind].contains("after")
                 ? num(r["reconstruction"][kind]["after"])
                 : std::string();
    };
    auto value = [&](const char* key) { return r.contains(key) ? num(r[key]) : std::string(); };
    s += "," + q("shape") + "," + q("motion") + "," + value("amplitude_ratio") + "," + value("step_ratio") + "," +
         value("one_component") + ",";
    if (r.contains("spread"))
      s += std::to_string(r["spread"].value("distinct_nearest_train", int64_t(0))) + "," +
           num(r["spread"].value("expected_for_training_draws", json(0.0)));
    else
      s += ",";
    s += "\n";
  }
  return s;
}

}  // namespace dnf::metrics
