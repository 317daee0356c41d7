// What a finished (or half-finished) pipeline run folder holds, as the report reads it: the
// manifests, the generated and training animals, the metrics and the stage times. Missing
// optional pieces are recorded as notes for the page; malformed ones are input errors.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dnf::report {

struct StageTime {
  std::string stage, target;
  double seconds = 0;
};
// OUT/logs/stage-times.tsv: "stage<TAB>target<TAB>seconds" lines appended by
// pipelines/stage-time.sh. The last line of each target wins (a rerun appends); lines that are
// not three fields with a number are counted in `skipped`, not fatal (appends from several
// cluster nodes may interleave).
std::vector<StageTime> read_stage_times(const std::string& path, int* skipped);

struct Animal {
  std::string name;
  std::string glb;       // existing .glb to show as it is ("" = convert `sequence`)
  std::string sequence;  // .anime / .h5 to convert when there is no .glb
  int64_t frames = 0;    // frames to show: generated from their manifest, training cut to
                         // the generated count (0 = all)
};

struct RunFolder {
  std::string dir;
  std::optional<nlohmann::json> metrics;  // metrics.json (format dnf.metrics)
  std::vector<Animal> generated;          // generated/manifest.tsv order
  std::vector<Animal> training;           // train split of manifest.tsv, manifest order
  std::vector<StageTime> stage_times;
  int skipped_time_lines = 0;
  std::vector<std::string> notes;         // what is missing, for the page
};

// `data_dir`: where to look for training sequences (by file name) whose manifest path does not
// exist, e.g. a run folder copied from a cluster. InputError when `dir` holds no run at all.
RunFolder read_run_folder(const std::string& dir, const std::string& data_dir);

}  // namespace dnf::report
