// The `evaluate` program's work (see evaluate.hpp).
#include "common/metrics/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>

#include "common/cli/program.hpp"
#include "common/geometry/topology.hpp"
#include "common/io/error.hpp"
#include "common/io/mesh_io.hpp"
#include "common/io/random.hpp"
#include "common/io/tsv.hpp"
#include "common/metrics/bootstrap.hpp"
#include "common/metrics/emd.hpp"
#include "common/metrics/set_metrics.hpp"

namespace dnf::metrics {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<SequenceEntry> list_sequences(const std::string& where, const std::string& split) {
  std::vector<SequenceEntry> out;
  std::error_code ec;
  if (fs::is_directory(where, ec)) {
    for (const auto& e : fs::directory_iterator(where, ec)) {
      if (!e.is_regular_file()) continue;
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (ext == ".anime") out.push_back({e.path().stem().string(), e.path().string()});
    }
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.path < b.path; });
    if (out.empty()) throw InputError("no .anime files in folder", where);
    return out;
  }
  std::ifstream in(where);
  if (!in) throw InputError("no such folder or manifest", where);
  std::string line;
  if (!std::getline(in, line)) throw InputError("empty manifest", where);
  const auto header = io::split_tabs(line);
  int file_col = -1, split_col = -1, name_col = -1;
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "file") file_col = static_cast<int>(i);
    if (header[i] == "split") split_col = static_cast<int>(i);
    if (header[i] == "name") name_col = static_cast<int>(i);
  }
  if (file_col < 0)
    throw InputError("manifest has no 'file' column in its tab-separated header", where,
                     "the first line must name the columns, e.g. 'name<TAB>file<TAB>split'");
  const fs::path base = fs::path(where).parent_path();
  int64_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    const auto cols = io::split_tabs(line);
    if (static_cast<int>(cols.size()) <= std::max({file_col, split_col, name_col}))
      throw InputError("manifest line " + std::to_string(lineno) + " has too few columns", where);
    if (!split.empty() && split_col >= 0 && cols[split_col] != split) continue;
    fs::path p = cols[file_col];
    if (p.is_relative()) p = base / p;
    out.push_back({name_col >= 0 ? cols[name_col] : p.stem().string(), p.string()});
  }
  if (out.empty())
    throw InputError(split.empty() ? "manifest lists no files" : "manifest lists no files of split '" + split + "'",
                     where);
  return out;
}

MotionStats motion_stats(const MeshSequence& s, int64_t frames) {
  MotionStats m;
  geometry::face_components(s.faces, s.num_vertices, &m.components);
  const int64_t V = s.num_vertices, F = std::min<int64_t>(frames > 0 ? frames : s.num_frames, s.num_frames);
  if (V == 0 || F < 2) return m;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (int64_t v = 0; v < V; ++v)
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], double(s.positions[3 * v + c]));
      hi[c] = std::max(hi[c], double(s.positions[3 * v + c]));
    }
  const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                (hi[2] - lo[2]) * (hi[2] - lo[2]));
  if (!(diag > 0)) return m;
  auto dist = [&](int64_t fa, int64_t fb, int64_t v) {
    const float* a = &s.positions[3 * (fa * V + v)];
    const float* b = &s.positions[3 * (fb * V + v)];
    const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return std::sqrt(dx * dx + dy * dy + dz * dz);
  };
  double amp = 0, steps = 0;
  for (int64_t f = 1; f < F; ++f)
    for (int64_t v = 0; v < V; ++v) {
      amp = std::max(amp, dist(f, 0, v));
      steps += dist(f, f - 1, v);
    }
  m.amplitude = amp / diag;
  m.step = steps / double(V * (F - 1)) / diag;
  return m;
}

PreparedSet prepare_set(const std::vector<MeshSequence>& seqs, const std::vector<std::string>& names,
                        const std::vector<std::string>& paths, const EvaluateOptions& opt) {
  PreparedSet s;
  s.names = names;
  s.paths = paths;
  if (seqs.empty()) return s;
  int64_t frames = opt.frames;
  if (frames <= 0) {
    frames = seqs[0].num_frames;
    for (size_t i = 0; i < seqs.size(); ++i)
      if (seqs[i].num_frames != frames)
        throw InputError("has " + std::to_string(seqs[i].num_frames) + " frames but " + paths[0] + " has " +
                             std::to_string(frames),
                         paths[i], "pass --frames N to compare the first N frames");
  }
  for (size_t i = 0; i < seqs.size(); ++i)
    if (seqs[i].num_frames < frames)
      throw InputError("has " + std::to_string(seqs[i].num_frames) + " frames, fewer than the " +
                           std::to_string(frames) + " compared",
                       paths[i]);
  s.frames = frames;
  s.clouds.resize(seqs.size());
  s.packed.resize(seqs.size());
  s.scales.resize(seqs.size());
  s.motion.resize(seqs.size());
  for (size_t i = 0; i < seqs.size(); ++i) {
    s.motion[i] = motion_stats(seqs[i], frames);
    try {
      s.clouds[i] = sample_sequence(seqs[i], opt.points, mix_seed(opt.seed, content_hash(seqs[i])), frames);
    } catch (const InputError&) {
      throw InputError("a frame has no surface area to sample", paths[i]);
    }
    s.scales[i] = normalize_sequence(s.clouds[i]).scale;
    s.packed[i] = pack(s.clouds[i]);
  }
  return s;
}

PreparedSet load_set(const std::vector<SequenceEntry>& entries, const EvaluateOptions& opt, const std::string& label) {
  std::vector<MeshSequence> seqs;
  std::vector<std::string> names, paths;
  for (const auto& e : entries) {
    MeshSequence s = io::read_sequence(e.path);
    validate(s, e.path);
    if (s.faces.empty()) throw InputError("sequence has no triangles", e.path);
    seqs.push_back(std::move(s));
    names.push_back(e.name);
    paths.push_back(e.path);
  }
  cli::info("" + label + ": " + std::to_string(seqs.size()) + " sequences");
  return prepare_set(seqs, names, paths, opt);
}

namespace {
DistanceMatrix chamfer_matrix(const PreparedSet& a, const PreparedSet& b, bool symmetric, const std::string& what) {
  const double t0 = cli::now_seconds();
  auto m = pairwise(
      static_cast<int64_t>(a.size()), static_cast<int64_t>(b.size()),
      [&](int64_t i, int64_t j) { return sequence_chamfer(a.packed[i], b.packed[j]); }, symmetric);
  cli::info("chamfer " + what + ": " + std::to_string(m.rows) + " x " + std::to_string(m.cols) + " in " +
            std::to_string(cli::now_seconds() - t0) + " s");
  return m;
}

DistanceMatrix emd_matrix(const PreparedSet& a, const PreparedSet& b, bool symmetric, double eps) {
  return pairwise(
      static_cast<int64_t>(a.size()), static_cast<int64_t>(b.size()),
      [&](int64_t i, int64_t j) { return sequence_emd(a.clouds[i], b.clouds[j], eps); }, symmetric);
}

void add_metrics(json& out, const std::string& suffix, const DistanceMatrix& sr, const DistanceMatrix& rr,
                 const DistanceMatrix& ss, MmdCov* keep, const EvaluateOptions& opt) {
  const MmdCov mc = mmd_cov(sr);
  const OneNna nna = one_nna(rr, ss, sr);
  out["MMD-" + suffix] = mc.mmd;
  out["COV-" + suffix] = mc.cov;
  out["1-NNA-" + suffix] = nna.accuracy;
  out["details"][suffix] = {{"covered_references", mc.covered},
                            {"1-NNA_accuracy_reference", nna.accuracy_reference},
                            {"1-NNA_accuracy_sample", nna.accuracy_sample},
                            {"1-NNA_tied_items", nna.tied_items}};
  out["reported"]["MMD-" + suffix + " x 1e3"] = mc.mmd * 1e3;
  out["reported"]["COV-" + suffix + " %"] = mc.cov * 100;
  out["reported"]["1-NNA-" + suffix + " %"] = nna.accuracy * 100;
  if (opt.bootstrap > 0) {
    BootstrapOptions b;
    b.resamples = opt.bootstrap;
    b.level = opt.confidence;
    b.seed = derive_seed(opt.seed, stream_id("bootstrap " + suffix));
    const SetIntervals ci = bootstrap_intervals(sr, rr, ss, b);
    out["intervals"]["MMD-" + suffix] = {ci.mmd.lo, ci.mmd.hi};
    out["intervals"]["COV-" + suffix] = {ci.cov.lo, ci.cov.hi};
    out["intervals"]["1-NNA-" + suffix] = {ci.nna.lo, ci.nna.hi};
  }
  if (keep) *keep = mc;
}

// Mean amplitude and step and the one-component fraction of a set's sequences.
json motion_summary(const std::vector<MotionStats>& motion) {
  double a = 0, st = 0;
  int64_t one = 0;
  for (const auto& m : motion) {
    a += m.amplitude;
    st += m.step;
    one += m.components == 1;
  }
  const double n = std::max<double>(1, double(motion.size()));
  return json{{"amplitude", a / n}, {"step", st / n}, {"one_component", double(one) / n}};
}

// generated / reference, 0 when the reference is 0.
double motion_ratio(const json& generated, const json& reference, const char* key) {
  const double r = reference[key].get<double>();
  return r > 0 ? generated[key].get<double>() / r : 0.0;
}

// The training-data baseline: `draws` random subsets (without replacement) of `n` training
// sequences each, scored against every reference as if they were the samples. tr: train x
// reference, tt: train x train, rr: reference x reference; ref_motion: the references'
// motion_summary.
json train_draw_baseline(const DistanceMatrix& tr, const DistanceMatrix& tt, const DistanceMatrix& rr,
                         const PreparedSet& train, const json& ref_motion, int64_t n, const EvaluateOptions& opt) {
  const int64_t draws = opt.train_draws, nt = tr.rows;
  std::vector<double> mmd(draws), cov(draws), nna(draws), amp(draws), step(draws), one(draws);
  std::vector<int64_t> refs(static_cast<size_t>(rr.rows));
  std::iota(refs.begin(), refs.end(), 0);
  for (int64_t d = 0; d < draws; ++d) {
    Rng rng(derive_seed(opt.seed, stream_id("train draws"), static_cast<uint64_t>(d)));
    std::vector<int64_t> pick = permutation(nt, rng);
    pick.resize(static_cast<size_t>(n));
    std::sort(pick.begin(), pick.end());
    const ResampledMetrics m = resampled_metrics(tr, rr, tt, pick, refs);
    mmd[d] = m.mmd;
    cov[d] = m.cov;
    nna[d] = m.nna;
    std::vector<MotionStats> drawn;
    for (int64_t i : pick) drawn.push_back(train.motion[static_cast<size_t>(i)]);
    const json g = motion_summary(drawn);
    amp[d] = motion_ratio(g, ref_motion, "amplitude");
    step[d] = motion_ratio(g, ref_motion, "step");
    one[d] = g["one_component"].get<double>();
  }
  const double lo = (1 - opt.confidence) / 2;
  auto summary = [&](std::vector<double> v) {
    double mean = 0, var = 0;
    for (double x : v) mean += x;
    mean /= double(v.size());
    for (double x : v) var += (x - mean) * (x - mean) / double(std::max<size_t>(1, v.size() - 1));
    return json{{"mean", mean}, {"sd", std::sqrt(var)}, {"range", {quantile(v, lo), quantile(v, 1 - lo)}}};
  };
  return {{"definition", "random draws (without replacement) of as many training sequences as there are samples, "
                         "each scored against the same references as if it were the generated set: what a "
                         "generator that reproduces the training data scores at this set size; range = the "
                         "central " + std::to_string(int(std::lround(opt.confidence * 100))) + "% of the draws"},
          {"draws", draws},
          {"level", opt.confidence},
          {"size", n},
          {"training_sequences", nt},
          {"seed", "derive_seed(seed, stream_id(\"train draws\"), draw)"},
          {"MMD-CD", summary(mmd)},
          {"COV-CD", summary(cov)},
          {"1-NNA-CD", summary(nna)},
          {"amplitude_ratio", summary(amp)},
          {"step_ratio", summary(step)},
          {"one_component", summary(one)}};
}
}  // namespace

json evaluate_sets(const PreparedSet& gen, const PreparedSet& ref, const PreparedSet& train, const EvaluateOptions& opt) {
  if (gen.size() == 0 || ref.size() == 0) throw InputError("nothing to compare", gen.size() ? "reference" : "generated");
  if (gen.frames != ref.frames)
    throw InputError("generated sequences have " + std::to_string(gen.frames) + " frames, references " +
                         std::to_string(ref.frames),
                     gen.paths[0], "pass --frames N to compare the first N frames");
  const double t0 = cli::now_seconds();
  json out;
  out["points"] = opt.points;
  out["frames"] = gen.frames;
  out["seed"] = opt.seed;
  out["counts"] = {{"generated", gen.size()}, {"reference", ref.size()}, {"train", train.size()}};
  out["distance"] = "frame-averaged squared-L2 Chamfer: mean_a min_b |a-b|^2 + mean_b min_a |a-b|^2";
  out["normalization"] = {{"center", "each frame at the mean of its sampled points"},
                          {"scale", "one factor per sequence: the largest |coordinate| over all frames becomes 0.95"},
                          {"target", 0.95},
                          {"sampling", "area-weighted, per frame; seed = mix(seed, content hash of the sequence)"}};
  out["ties"] = "COV: lowest-index reference; 1-NNA: tied nearest neighbours count as the fraction sharing the "
                "item's label";

  const DistanceMatrix sr = chamfer_matrix(gen, ref, false, "generated x reference");
  const DistanceMatrix rr = chamfer_matrix(ref, ref, true, "reference x reference");
  const DistanceMatrix ss = chamfer_matrix(gen, gen, true, "generated x generated");
  MmdCov cd;
  add_metrics(out, "CD", sr, rr, ss, &cd, opt);
  if (opt.emd) {
    if (gen.clouds[0].points != ref.clouds[0].points) throw InputError("EMD needs equal point counts", "--points");
    cli::info("EMD (auction, epsilon " + std::to_string(opt.emd_epsilon) + ")");
    const DistanceMatrix esr = emd_matrix(gen, ref, false, opt.emd_epsilon);
    const DistanceMatrix err = emd_matrix(ref, ref, true, opt.emd_epsilon);
    const DistanceMatrix ess = emd_matrix(gen, gen, true, opt.emd_epsilon);
    add_metrics(out, "EMD", esr, err, ess, nullptr, opt);
    out["emd"] = {{"definition", "mean Euclidean distance of the best one-to-one matching, frame-averaged"},
                  {"solver", "auction with epsilon scaling"},
                  {"epsilon", opt.emd_epsilon}};
  }

  if (opt.bootstrap > 0) {
    const double nr = double(ref.size()), ng = double(gen.size());
    // A rough half-width for a proportion near 50% at these sizes: intervals wider than the
    // difference between two results mean this set cannot separate them.
    const double cov_half = 1.96 * std::sqrt(0.25 / nr), nna_half = 1.96 * std::sqrt(0.25 / (nr + ng));
    out["bootstrap"] = {{"resamples", opt.bootstrap},
                        {"confidence", opt.confidence},
                        {"method", "percentile; generated and reference sets resampled independently with "
                                   "replacement; 1-NNA skips an item's own copies"},
                        {"cov_step", 1.0 / nr},
                        {"nna_step", 1.0 / (nr + ng)}};
    std::string note = "with " + std::to_string(ref.size()) + " references and " + std::to_string(gen.size()) +
                       " samples, COV moves in steps of " + std::to_string(100.0 / nr).substr(0, 4) +
                       " points and its interval spans about +-" + std::to_string(100 * cov_half).substr(0, 4) +
                       " points (1-NNA +-" + std::to_string(100 * nna_half).substr(0, 4) +
                       "); two results whose intervals overlap are not separated by a set this size";
    out["bootstrap"]["separation"] = note;
  }

  // Motion: how far and how smoothly the sequences move (relative to their size).
  out["motion"] = {{"definition", "amplitude: largest vertex displacement from frame 0; step: mean vertex move "
                                  "between consecutive frames; both over the diagonal of frame 0's bounding box, "
                                  "averaged over sequences; one_component: the fraction of sequences whose mesh is "
                                  "one connected component"},
                   {"generated", motion_summary(gen.motion)},
                   {"reference", motion_summary(ref.motion)}};
  out["motion"]["amplitude_ratio"] = motion_ratio(out["motion"]["generated"], out["motion"]["reference"], "amplitude");
  out["motion"]["step_ratio"] = motion_ratio(out["motion"]["generated"], out["motion"]["reference"], "step");

  // Copy report: each sample's nearest training sequence, judged against how near held-out
  // references come to the training set.
  DistanceMatrix st, rt;
  double threshold = 0;
  int64_t copies = 0, nearer_train = 0;
  if (train.size() > 0) {
    if (train.frames != gen.frames)
      throw InputError("training sequences have " + std::to_string(train.frames) + " frames, generated " +
                           std::to_string(gen.frames),
                       train.paths[0], "pass --frames N");
    st = chamfer_matrix(gen, train, false, "generated x train");
    rt = chamfer_matrix(ref, train, false, "reference x train");
    threshold = std::numeric_limits<double>::infinity();
    for (int64_t r = 0; r < rt.rows; ++r)
      for (int64_t t = 0; t < rt.cols; ++t) threshold = std::min(threshold, rt(r, t));
    if (opt.train_draws > 0 && train.size() < gen.size()) {
      const std::string why = "fewer training sequences (" + std::to_string(train.size()) + ") than samples (" +
                              std::to_string(gen.size()) + "): no draw of that size";
      cli::info("train draws skipped: " + why);
      out["train_draws"] = {{"skipped", why}};
    } else if (opt.train_draws > 0) {
      DistanceMatrix tr{rt.cols, rt.rows, std::vector<double>(rt.d.size())};
      for (int64_t r = 0; r < rt.rows; ++r)
        for (int64_t t = 0; t < rt.cols; ++t) tr.d[t * tr.cols + r] = rt(r, t);
      const DistanceMatrix tt = chamfer_matrix(train, train, true, "train x train");
      out["train_draws"] =
          train_draw_baseline(tr, tt, rr, train, out["motion"]["reference"], static_cast<int64_t>(gen.size()), opt);
    }
  }
  json per = json::array();
  std::set<int64_t> nearest_train;  // distinct training sequences that are some sample's nearest
  for (size_t i = 0; i < gen.size(); ++i) {
    json e = {{"name", gen.names[i]},
              {"file", gen.paths[i]},
              {"scale", gen.scales[i]},
              {"amplitude", gen.motion[i].amplitude},
              {"step", gen.motion[i].step},
              {"components", gen.motion[i].components},
              {"nearest_reference", ref.names[cd.nearest_reference[i]]},
              {"nearest_reference_cd", cd.nearest_reference_distance[i]}};
    if (train.size() > 0) {
      int64_t best = 0;
      for (int64_t t = 1; t < st.cols; ++t)
        if (st(i, t) < st(i, best)) best = t;
      nearest_train.insert(best);
      const bool copy = st(i, best) < threshold;
      copies += copy;
      nearer_train += st(i, best) < cd.nearest_reference_distance[i];
      e["nearest_train"] = train.names[best];
      e["nearest_train_cd"] = st(i, best);
      e["likely_copy"] = copy;
    }
    per.push_back(e);
  }
  out["per_sample"] = per;
  json refs = json::array();
  for (size_t j = 0; j < ref.size(); ++j) refs.push_back({{"name", ref.names[j]},
                    {"scale", ref.scales[j]},
                    {"amplitude", ref.motion[j].amplitude},
                    {"step", ref.motion[j].step},
                    {"components", ref.motion[j].components}});
  out["references"] = refs;
  if (train.size() > 0) {
    // How many training sequences the samples spread over: distinct nearest ones, against what
    // n draws from the T training sequences with replacement give on average, T (1 - (1 - 1/T)^n).
    const double nt = double(train.size()), ng = double(gen.size());
    out["spread"] = {{"distinct_nearest_train", nearest_train.size()},
                     {"expected_for_training_draws", nt * (1.0 - std::pow(1.0 - 1.0 / nt, ng))},
                     {"definition", "distinct training sequences that are some sample's nearest, and the mean of "
                                    "that count for as many draws from the training set with replacement: far "
                                    "fewer means the samples bunch on a few training sequences"}};
    out["copy_report"] = {{"threshold_cd", threshold},
                          {"threshold", "smallest Chamfer distance from any reference to any training sequence"},
                          {"likely_copies", copies},
                          {"samples_nearer_to_train_than_to_reference", nearer_train}};
  }
  out["seconds"] = cli::now_seconds() - t0;
  return out;
}

}  // namespace dnf::metrics
