// The `evaluate` program's work: read sets of mesh sequences (a folder of .anime files or a
// manifest.tsv), sample and normalise them (docs/stages.md, evaluate), and compute MMD / COV / 1-NNA with the
// Chamfer distance (and EMD on request), plus a nearest-training-sequence report.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/cli/settings.hpp"
#include "common/io/mesh.hpp"
#include "common/metrics/chamfer.hpp"

namespace dnf::metrics {

struct SequenceEntry {
  std::string name;  // file stem (or the manifest's `name` column)
  std::string path;
};
// A folder: every *.anime in it (sorted by name). A file: a tab-separated manifest whose header
// names a `file` column (paths relative to the manifest's folder) and optionally `split` and
// `name`; rows whose split differs from `split` are skipped (when split is non-empty and the
// manifest has the column). Throws InputError for a missing folder, bad manifest or empty set.
std::vector<SequenceEntry> list_sequences(const std::string& dir_or_manifest, const std::string& split);

// How much a sequence moves, relative to the diagonal of its first frame's bounding box:
// amplitude = the largest displacement of any vertex from its frame-0 position; step = the mean
// over vertices and frames of the distance a vertex moves from one frame to the next. Jitter
// shows as a step that is large for the amplitude.
struct MotionStats {
  double amplitude = 0, step = 0;
  int64_t components = 0;  // connected components of the faces (the mesh's, shared by every frame)
};
MotionStats motion_stats(const MeshSequence& s, int64_t frames);

// A set ready for the metrics: sampled, normalised and packed.
struct PreparedSet {
  std::vector<std::string> names, paths;
  std::vector<SequenceCloud> clouds;   // normalised points (F, N, 3) per sequence
  std::vector<PackedSequence> packed;  // the same, laid out for the Chamfer kernel
  std::vector<double> scales;          // per-sequence normalisation scale
  std::vector<MotionStats> motion;     // per sequence, from the meshes' own vertices
  int64_t frames = 0;
  size_t size() const { return names.size(); }
};

// The keys of the `evaluate` preset section.
cli::KeyTable evaluate_keys();

struct EvaluateOptions {
  int64_t points = 2048;
  int64_t frames = 0;  // 0: all frames (every sequence must have the same count)
  uint64_t seed = 1;
  bool emd = false;
  double emd_epsilon = 1e-5;
  int64_t bootstrap = 1000;  // resamples for the confidence intervals (0: none)
  double confidence = 0.95;
  // With a training set: also score this many random draws of as many training sequences as
  // there are samples, against the same references (0: none). What a generator that draws the
  // training data itself would score at this set size (`train_draws` in the report).
  int64_t train_draws = 0;
};

// Samples every sequence with seed mix(seed, content hash): identical meshes get identical points
// in any set. `frames` > 0 uses the first `frames` frames (a sequence with fewer is rejected).
PreparedSet prepare_set(const std::vector<MeshSequence>& seqs, const std::vector<std::string>& names,
                        const std::vector<std::string>& paths, const EvaluateOptions& opt);
// Reads the files (InputError naming the file when one is bad), then prepare_set.
PreparedSet load_set(const std::vector<SequenceEntry>& entries, const EvaluateOptions& opt, const std::string& label);

// Everything `evaluate` writes except provenance: metrics, counts, settings, per-sample report.
// `train` may be empty (no copy report).
nlohmann::json evaluate_sets(const PreparedSet& generated, const PreparedSet& reference, const PreparedSet& train,
                             const EvaluateOptions& opt);

}  // namespace dnf::metrics
