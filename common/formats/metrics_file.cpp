// Metrics reports (see metrics_file.hpp).
#include "common/formats/metrics_file.hpp"

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"

namespace dnf::formats {

namespace {
constexpr const char* kMetricsFormat = "dnf.metrics";
constexpr int kMetricsMajor = 1;
}  // namespace

nlohmann::json metrics_document(const nlohmann::json& body, const h5::Provenance& prov) {
  nlohmann::json doc = {{"format", kMetricsFormat}, {"format_version", "1.2"}, {"producer", prov.producer},
                        {"command", prov.command}, {"config", prov.config},   {"seed", prov.seed}};
  doc.update(body);
  return doc;
}

nlohmann::json read_metrics_file(const std::string& path) {
  const std::vector<char> bytes = io::read_all(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(bytes.begin(), bytes.end());
  } catch (const nlohmann::json::exception&) {
    throw InputError("not valid JSON", path);
  }
  if (!j.is_object() || j.value("format", "") != kMetricsFormat)
    throw InputError("not a dnf.metrics report", path, "give the output of evaluate");
  const std::string v = j.value("format_version", "");
  int major = -1;
  try {
    major = std::stoi(v);
  } catch (...) {
  }
  if (major < 0 || major > kMetricsMajor) throw InputError("format_version '" + v + "' is not one this program reads", path);
  return j;
}

}  // namespace dnf::formats
