// index.html of the report: the viewer grid, the metrics, the training curves, the stage times
// and the provenance, as one static page (inline CSS and SVG; scripts by relative path only).
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/report/run_folder.hpp"
#include "common/report/stage_files.hpp"

namespace dnf::report {

// Model ids are the animal's name behind one of these prefixes.
inline constexpr const char* kGeneratedPrefix = "g-";
inline constexpr const char* kTrainingPrefix = "t-";

// One viewer cell: the model models/<id>.glb.js and its caption (HTML).
struct ViewCell {
  std::string id;
  std::string kind;  // "generated" or "training"
  std::string caption;
};
// A generated animal next to a training one (its nearest, when the metrics say).
struct ViewPair {
  std::optional<ViewCell> generated, training;
};

struct PageInput {
  std::string title;  // the run folder's name
  const RunFolder* run = nullptr;
  std::vector<StageFile> files;  // provenance and curves, in pipeline order
  std::vector<ViewPair> pairs;
  bool nearest_pairs = false;    // training cells are the generated ones' nearest
  std::vector<std::string> model_ids;  // each once, in page order
  std::vector<std::pair<std::string, std::string>> preset_sections;  // OUT/.preset/NAME.json
  bool preview = false;          // preview.png copied next to the page
  std::string command;           // the report's own command line
};

std::string page_html(const PageInput& in);

// The value of --preset in the first command line that has one ("" when none does).
std::string preset_name(const std::vector<StageFile>& files);

}  // namespace dnf::report
