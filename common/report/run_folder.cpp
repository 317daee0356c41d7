// Reading a pipeline run folder for the report (see run_folder.hpp).
#include "common/report/run_folder.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/formats/metrics_file.hpp"
#include "common/io/tsv.hpp"
#include "common/report/stage_files.hpp"

namespace dnf::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
std::vector<std::string> lines_of(const std::string& path) {
  const std::vector<char> bytes = io::read_all(path);
  std::vector<std::string> lines;
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// The manifest's absolute path, else the same file name in the run's data/ or in `data_dir`.
std::string locate_sequence(const std::string& file, const fs::path& run, const std::string& data_dir) {
  if (is_file(file)) return file;
  const fs::path name = fs::path(file).filename();
  for (const fs::path& dir : {run / "data", fs::path(data_dir)})
    if (!dir.empty() && is_file(dir / name)) return (dir / name).string();
  return "";
}

int64_t to_int(const std::string& s) {
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  return end && *end == '\0' && !s.empty() ? v : 0;
}
}  // namespace

std::vector<StageTime> read_stage_times(const std::string& path, int* skipped) {
  std::vector<StageTime> times;
  int bad = 0;
  for (const std::string& line : lines_of(path)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = io::split_tabs(line);
    char* end = nullptr;
    const double s = f.size() == 3 ? std::strtod(f[2].c_str(), &end) : 0;
    if (f.size() != 3 || f[0].empty() || f[1].empty() || !end || *end != '\0' || !(s >= 0)) {
      ++bad;
      continue;
    }
    bool found = false;
    for (auto& t : times)
      if (t.target == f[1]) t = {f[0], f[1], s}, found = true;
    if (!found) times.push_back({f[0], f[1], s});
  }
  if (skipped) *skipped = bad;
  return times;
}

RunFolder read_run_folder(const std::string& dir, const std::string& data_dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw InputError("no such run folder", dir);
  if (!fs::is_directory(dir, ec)) throw InputError("not a folder", dir, "pass the OUT folder of a pipeline run");
  const fs::path run(dir);
  RunFolder r;
  r.dir = dir;
  bool any = false;
  for (const char* p : {"manifest.tsv", "generated/manifest.tsv", "metrics.json", "fields", "dict", "priors"})
    any = any || fs::exists(run / p, ec);
  if (!any)
    throw InputError("not a pipeline run folder (no manifest.tsv, generated/, metrics.json, fields/, dict/ or priors/)",
                     dir, "pass the OUT folder of make pipeline");

  if (is_file(run / "metrics.json")) {
    r.metrics = formats::read_metrics_file((run / "metrics.json").string());
  } else {
    r.notes.push_back("No metrics.json yet: evaluate has not run (make metrics).");
  }

  const fs::path gen_manifest = run / "generated" / "manifest.tsv";
  int64_t generated_frames = 0;
  if (is_file(gen_manifest)) {
    const io::Table t = io::read_tsv(gen_manifest.string());
    for (const auto& row : t.rows) {
      auto file = row.find("file");
      if (file == row.end()) throw InputError("no file column", gen_manifest.string());
      Animal a;
      const fs::path anime = run / "generated" / file->second;
      a.name = row.count("name") ? row.at("name") : anime.stem().string();
      a.frames = row.count("frames") ? to_int(row.at("frames")) : 0;
      generated_frames = std::max(generated_frames, a.frames);
      const fs::path glb = fs::path(anime).replace_extension(".glb");
      if (is_file(glb)) {
        a.glb = glb.string();
      } else if (is_file(anime)) {
        a.sequence = anime.string();
        r.notes.push_back("No " + glb.filename().string() + " (extract --no-glb?): shown from its .anime.");
      } else {
        throw InputError("listed in the manifest, but neither " + glb.filename().string() + " nor the sequence exists",
                         gen_manifest.string());
      }
      r.generated.push_back(a);
    }
  } else {
    r.notes.push_back("No generated/manifest.tsv yet: extract has not finished (make generate).");
  }

  const fs::path manifest = run / "manifest.tsv";
  if (is_file(manifest)) {
    const io::Table t = io::read_tsv(manifest.string());
    int missing = 0;
    for (const auto& row : t.rows) {
      if (row.count("split") && row.at("split") != "train") continue;
      if (!row.count("file")) throw InputError("no file column", manifest.string());
      Animal a;
      a.name = row.count("name") ? row.at("name") : fs::path(row.at("file")).stem().string();
      a.sequence = locate_sequence(row.at("file"), run, data_dir);
      a.frames = generated_frames;
      if (a.sequence.empty()) {
        ++missing;
        continue;
      }
      r.training.push_back(a);
    }
    if (missing)
      r.notes.push_back(std::to_string(missing) + " training sequence(s) of manifest.tsv not found (a run folder from "
                        "another machine? pass --data with the folder of the sequences).");
  } else {
    r.notes.push_back("No manifest.tsv: the training animals are unknown.");
  }

  const fs::path times = run / "logs" / "stage-times.tsv";
  if (is_file(times)) {
    r.stage_times = read_stage_times(times.string(), &r.skipped_time_lines);
    if (r.skipped_time_lines)
      r.notes.push_back(std::to_string(r.skipped_time_lines) + " unreadable line(s) of logs/stage-times.tsv skipped.");
  } else {
    r.notes.push_back("No logs/stage-times.tsv: the stage times were not recorded (a run made before they were, "
                      "or by hand).");
  }
  return r;
}

}  // namespace dnf::report
