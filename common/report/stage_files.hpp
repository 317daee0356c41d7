// The HDF5 outputs of a run as the report shows them: provenance (producer, command, config,
// seed), the loss per epoch that the training stages store and the dictionaries' quality.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dnf::report {

struct StageFile {
  std::string path;  // relative to the run folder
  std::string format, producer, command;
  nlohmann::json config = nlohmann::json::object();
  uint64_t seed = 0;
  std::vector<double> loss;                  // the `loss` dataset; empty when there is none
  nlohmann::json quality;                    // the `quality` root attribute (null when absent)
  int similar = 0;                           // further files of the same kind not listed
};

// Reads one HDF5 file, or a JSON one (by extension) whose root object has the same provenance
// fields (extract.json, metrics.json). InputError when it cannot be read as such.
StageFile read_stage_file(const std::string& run_dir, const std::string& relative);

// In pipeline order: one sample file of each kind (samples/*.sdf.h5, *.motion.h5), fields/,
// dict/, priors/ (*.h5 each), generated.h5, generated/extract.json and metrics.json; whatever
// exists.
std::vector<StageFile> read_stage_files(const std::string& run_dir);

// A JSON file whose root is an object (InputError naming the file otherwise).
nlohmann::json read_json_object(const std::string& path);

// The program name of a `producer` ("fit-shape (dnf4d 0.1.0)" -> "fit-shape").
std::string program_of(const std::string& producer);

}  // namespace dnf::report
