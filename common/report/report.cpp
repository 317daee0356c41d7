// Writes the report folder of a run (see report.hpp): index.html, viewer.js, the models and
// copies of preview.png and metrics.json, all by relative path.
#include "common/report/report.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/io/mesh_io.hpp"
#include "common/report/assets.hpp"
#include "common/report/html.hpp"
#include "common/report/models.hpp"
#include "common/report/page.hpp"

namespace dnf::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
// --force may replace only what this program makes: an empty folder or one with a report.
void check_replaceable(const fs::path& out) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(out, ec))) return;
  if (!fs::is_directory(fs::symlink_status(out, ec)))
    throw Failure("refusing to replace a file with the report folder (" + out.string() + ")",
                  "choose another -o, or remove it yourself");
  if (fs::is_empty(out, ec) || (fs::exists(out / "index.html") && fs::exists(out / "viewer.js"))) return;
  throw Failure("refusing to replace a folder that is not a report (no index.html and viewer.js) (" + out.string() + ")",
                "choose another -o, or remove it yourself");
}

void check_paths(const ReportOptions& opt) {
  if (opt.output == "-") throw UsageError("the report is a folder: -o DIR, not -o -");
  std::error_code ec;
  const fs::path run = fs::weakly_canonical(opt.run_dir, ec), out = fs::weakly_canonical(opt.output, ec);
  // Replacing the run folder, or a folder holding it, would delete the run.
  for (fs::path p = run; !p.empty(); p = p.parent_path()) {
    if (p == out) throw UsageError("-o must not be the run folder or a folder around it (" + opt.output + ")",
                                   "the default is RUN_DIR/report");
    if (p == p.parent_path()) break;
  }
  if (opt.train_animals < 0) throw UsageError("--train-animals must be >= 0");
  if (!(opt.fps > 0)) throw UsageError("--fps must be positive");
}

void write_text(const fs::path& path, const std::string& text) {
  io::write_all(path.string(), std::vector<char>(text.begin(), text.end()), false);
}

struct Nearest {
  std::string train;
  double cd = 0;
  bool has_cd = false, likely_copy = false;
};

std::map<std::string, Nearest> nearest_training(const RunFolder& run) {
  std::map<std::string, Nearest> out;
  if (!run.metrics || !run.metrics->contains("per_sample") || !(*run.metrics)["per_sample"].is_array()) return out;
  for (const json& s : (*run.metrics)["per_sample"]) {
    if (!s.is_object() || !s.contains("name") || !s.contains("nearest_train") || !s["name"].is_string() ||
        !s["nearest_train"].is_string())
      continue;
    Nearest n;
    n.train = s["nearest_train"].get<std::string>();
    n.has_cd = s.contains("nearest_train_cd") && s["nearest_train_cd"].is_number();
    if (n.has_cd) n.cd = s["nearest_train_cd"].get<double>();
    n.likely_copy = s.value("likely_copy", false);
    out[s["name"].get<std::string>()] = n;
  }
  return out;
}

std::string frames_text(int64_t frames) { return frames > 0 ? " &middot; " + std::to_string(frames) + " frames" : ""; }
}  // namespace

ReportSummary write_report(const ReportOptions& opt) {
  check_paths(opt);
  io::check_output_path(opt.output, opt.force);
  check_replaceable(opt.output);
  const RunFolder run = read_run_folder(opt.run_dir, opt.data_dir);
  PageInput page;
  page.run = &run;
  page.files = read_stage_files(opt.run_dir);
  page.command = opt.command;
  {
    std::string dir = opt.run_dir;
    while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
    page.title = fs::path(dir).filename().string();
    if (page.title.empty() || page.title == ".") page.title = fs::absolute(dir).filename().string();
  }

  io::OutputFolder out(opt.output, opt.force);
  const fs::path tmp(out.temp_path());
  std::set<std::string> written;
  ReportSummary summary;

  auto add_generated = [&](const Animal& a) {
    ViewCell c{model_id(kGeneratedPrefix, a.name), "generated", ""};
    std::vector<char> bytes;
    if (!a.glb.empty()) {
      bytes = io::read_all(a.glb);
      check_glb(bytes, a.glb);
    } else {
      bytes = sequence_glb(io::read_sequence(a.sequence), opt.fps, 0, a.name);
    }
    write_model(tmp.string(), c.id, bytes);
    page.model_ids.push_back(c.id);
    c.caption = "<b>" + escape(a.name) + "</b> <span class=\"kind\">generated</span>" + frames_text(a.frames);
    ++summary.generated;
    return c;
  };
  std::map<std::string, int64_t> training_frames;
  auto add_training = [&](const Animal& a) {
    const std::string id = model_id(kTrainingPrefix, a.name);
    if (!written.count(id)) {
      const MeshSequence seq = io::read_sequence(a.sequence);
      write_model(tmp.string(), id, sequence_glb(seq, opt.fps, a.frames, a.name));
      training_frames[id] = a.frames > 0 ? std::min(a.frames, seq.num_frames) : seq.num_frames;
      written.insert(id);
      page.model_ids.push_back(id);
      ++summary.training;
    }
    return ViewCell{id, "training", "<b>" + escape(a.name) + "</b> <span class=\"kind\">training</span>" +
                                        frames_text(training_frames[id])};
  };

  std::map<std::string, const Animal*> by_name;
  for (const Animal& a : run.training) by_name[a.name] = &a;
  const std::map<std::string, Nearest> nearest = nearest_training(run);
  for (const Animal& g : run.generated)
    if (nearest.count(g.name) && by_name.count(nearest.at(g.name).train)) page.nearest_pairs = true;
  if (page.nearest_pairs) {
    for (const Animal& g : run.generated) {
      ViewPair p;
      p.generated = add_generated(g);
      auto n = nearest.find(g.name);
      if (n != nearest.end() && by_name.count(n->second.train)) {
        p.training = add_training(*by_name.at(n->second.train));
        if (n->second.has_cd) p.training->caption += " &middot; CD " + format_number(n->second.cd);
        if (n->second.likely_copy) p.training->caption += " <span class=\"badge\">likely copy</span>";
      }
      page.pairs.push_back(p);
    }
  } else {
    const size_t shown = std::min<size_t>(opt.train_animals, run.training.size());
    for (size_t i = 0; i < std::max(run.generated.size(), shown); ++i) {
      ViewPair p;
      if (i < run.generated.size()) p.generated = add_generated(run.generated[i]);
      if (i < shown) p.training = add_training(run.training[i]);
      page.pairs.push_back(p);
    }
  }

  const fs::path run_dir(opt.run_dir);
  std::error_code ec;
  if (fs::is_regular_file(run_dir / "preview.png", ec)) {
    io::write_all((tmp / "preview.png").string(), io::read_all((run_dir / "preview.png").string()), false);
    page.preview = true;
  }
  if (run.metrics) io::write_all((tmp / "metrics.json").string(), io::read_all((run_dir / "metrics.json").string()), false);
  if (fs::is_directory(run_dir / ".preset", ec)) {
    std::vector<fs::path> stamps;
    for (const auto& e : fs::directory_iterator(run_dir / ".preset", ec))
      if (e.path().extension() == ".json") stamps.push_back(e.path());
    std::sort(stamps.begin(), stamps.end());
    for (const auto& p : stamps) {
      const std::vector<char> text = io::read_all(p.string());
      page.preset_sections.push_back({p.stem().string(), std::string(text.begin(), text.end())});
    }
  }
  const std::string_view script = viewer_script();
  io::write_all((tmp / "viewer.js").string(), std::vector<char>(script.begin(), script.end()), false);
  write_text(tmp / "index.html", page_html(page));
  out.commit();
  summary.notes = static_cast<int>(run.notes.size());
  return summary;
}

}  // namespace dnf::report
