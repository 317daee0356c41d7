// The metrics report (dnf.metrics, JSON; evaluate): provenance keys first, then the metrics
// (docs/formats.md "Metrics report"). Written by evaluate, read by report and ablation tables.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "common/io/h5.hpp"

namespace dnf::formats {

// The document: the provenance keys (format, format_version, producer, command, config, seed)
// followed by `body`'s entries.
nlohmann::json metrics_document(const nlohmann::json& body, const h5::Provenance& prov);
// Checks that the file is JSON with format dnf.metrics of a known major version.
nlohmann::json read_metrics_file(const std::string& path);

}  // namespace dnf::formats
