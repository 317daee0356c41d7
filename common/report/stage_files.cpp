// The HDF5 outputs of a run for the report (see stage_files.hpp).
#include "common/report/stage_files.hpp"

#include <algorithm>
#include <filesystem>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/io/h5.hpp"

namespace dnf::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
std::vector<std::string> matching(const fs::path& run, const std::string& folder, const std::string& suffix) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(run / folder, ec)) return out;
  for (const auto& e : fs::directory_iterator(run / folder, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file(ec) && name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      out.push_back(folder + "/" + name);
  }
  // The pipeline's own files in the order it makes them (shape before motion), then any others.
  static const std::vector<std::string> order = {"shape-field.h5", "motion-field.h5", "shape-dict.h5",
                                                 "motion-dict.h5", "shape-prior.h5", "motion-prior.h5"};
  auto rank = [&](const std::string& p) {
    const auto it = std::find(order.begin(), order.end(), fs::path(p).filename().string());
    return it - order.begin();
  };
  std::sort(out.begin(), out.end(), [&](const std::string& a, const std::string& b) {
    return rank(a) != rank(b) ? rank(a) < rank(b) : a < b;
  });
  return out;
}

std::string string_attr(const h5::Reader& r, const std::string& key) {
  const json v = r.attr_or("", key, "");
  return v.is_string() ? v.get<std::string>() : v.dump();
}

StageFile json_stage_file(const std::string& path, const std::string& relative) {
  const json j = read_json_object(path);
  auto text = [&](const char* k) { return j.contains(k) && j[k].is_string() ? j[k].get<std::string>() : ""; };
  StageFile f;
  f.path = relative;
  f.format = text("format");
  f.producer = text("producer");
  f.command = text("command");
  if (j.contains("config")) f.config = j["config"];
  if (j.contains("seed") && j["seed"].is_number_unsigned()) f.seed = j["seed"].get<uint64_t>();
  return f;
}
}  // namespace

json read_json_object(const std::string& path) {
  const std::vector<char> bytes = io::read_all(path);
  json j;
  try {
    j = json::parse(bytes.begin(), bytes.end());
  } catch (const std::exception&) {
    throw InputError("not valid JSON", path);
  }
  if (!j.is_object()) throw InputError("not a JSON object", path);
  return j;
}

std::string program_of(const std::string& producer) {
  const auto space = producer.find(' ');
  return space == std::string::npos ? producer : producer.substr(0, space);
}

StageFile read_stage_file(const std::string& run_dir, const std::string& relative) {
  const std::string path = (fs::path(run_dir) / relative).string();
  if (fs::path(relative).extension() == ".json") return json_stage_file(path, relative);
  const h5::Reader r(path);
  StageFile f;
  f.path = relative;
  f.format = r.format();
  f.producer = string_attr(r, "producer");
  f.command = string_attr(r, "command");
  f.config = r.config();
  f.seed = r.seed();
  if (r.has("loss")) {
    if (r.dtype("loss") == "float64") {
      for (double v : r.read_f64("loss", {-1}).data) f.loss.push_back(v);
    } else {
      for (float v : r.read_f32("loss", {-1}).data) f.loss.push_back(v);
    }
  }
  const json q = r.attr_or("", "quality", nullptr);
  if (q.is_string()) {
    try {
      f.quality = json::parse(q.get<std::string>());
    } catch (const std::exception&) {
      throw InputError("attribute quality is not valid JSON", r.path());
    }
  } else if (!q.is_null()) {
    f.quality = q;
  }
  return f;
}

std::vector<StageFile> read_stage_files(const std::string& run_dir) {
  const fs::path run(run_dir);
  std::vector<StageFile> files;
  for (const char* kind : {".sdf.h5", ".motion.h5"}) {
    const std::vector<std::string> samples = matching(run, "samples", kind);
    if (samples.empty()) continue;
    files.push_back(read_stage_file(run_dir, samples.front()));
    files.back().similar = static_cast<int>(samples.size()) - 1;
  }
  for (const char* folder : {"fields", "dict", "priors"})
    for (const std::string& p : matching(run, folder, ".h5")) files.push_back(read_stage_file(run_dir, p));
  std::error_code ec;
  for (const char* p : {"generated.h5", "generated/extract.json", "metrics.json"})
    if (fs::is_regular_file(run / p, ec)) files.push_back(read_stage_file(run_dir, p));
  return files;
}

}  // namespace dnf::report
