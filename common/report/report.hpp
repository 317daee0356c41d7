// The report of a pipeline run: OUT/report/index.html with a 3D viewer of the generated and
// training animals, the metrics, the training curves, the stage times and the provenance.
// Written to a temporary folder that replaces the output only when complete.
#pragma once
#include <string>

namespace dnf::report {

struct ReportOptions {
  std::string run_dir;
  std::string output;        // the report folder
  bool force = false;        // replace an existing report folder
  int train_animals = 4;     // training animals shown when the metrics name no nearest ones
  double fps = 12;           // frame rate of the training animals' .glb (extract's default)
  std::string data_dir;      // where to find training sequences whose manifest path is gone
  std::string command;       // the report's command line, for the page
};

struct ReportSummary {
  int generated = 0, training = 0;  // animals in the viewer
  int notes = 0;                    // missing pieces the page mentions
};

ReportSummary write_report(const ReportOptions& opt);

}  // namespace dnf::report
