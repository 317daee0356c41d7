// A synthetic, DeformingThings4D-like data set: identities (body plan + proportions, one
// rigged mesh each) times motions, with a train/test split by sequence (and optionally by
// identity). Everything is derived from one seed; the work runs in parallel but each item
// depends only on its own derived seed, so the bytes do not depend on the thread count.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/io/mesh.hpp"
#include "common/synth/body_plan.hpp"
#include "common/synth/mesher.hpp"
#include "common/synth/motion.hpp"
#include "common/synth/skin.hpp"

namespace dnf::synth {

struct DatasetOptions {
  int identities = 8;
  int motions = 3;
  int64_t frames = 16;
  uint64_t seed = 1;
  std::vector<std::string> body_plans;   // empty = all of body_plan_kinds(), identity i gets plans[i % n]
  std::vector<std::string> motion_list;  // empty = the first `motions` of motion_kinds()
  int64_t target_vertices = 3500;
  double test_fraction = 0.2;            // share of sequences held out (whole sequences)
  int holdout_identities = 0;            // identities whose every sequence is test
  std::string extension = ".anime";      // or ".h5"
};

struct Identity {
  std::string name;  // animal00, ...
  BodyPlan plan;
  Mesh rest;
  SkinWeights weights;
  MeshingStats stats;
};

struct SequenceItem {
  std::string file;       // relative to the output folder
  std::string identity;
  std::string body_plan;
  std::string motion;
  std::string split;      // train | test
  MotionParams params;
  MeshSequence sequence;  // attrs: name, identity, body_plan, motion, fps, source
};

Identity make_identity(int index, const std::string& plan_kind, uint64_t seed, int64_t target_vertices);
// Validates the options (UsageError), then builds every identity and sequence.
std::vector<SequenceItem> make_dataset(const DatasetOptions& opt, std::vector<Identity>* identities = nullptr);
// Splits by sequence: each identity keeps at least one training sequence; held-out
// identities go entirely to test. Returns "train"/"test" per item (items identity-major).
std::vector<std::string> assign_splits(int identities, int motions, double test_fraction, int holdout_identities,
                                       uint64_t seed);

inline constexpr const char* kManifestHeader = "file\tidentity\tbody_plan\tmotion\tsplit";
std::string manifest_tsv(const std::vector<SequenceItem>& items);

}  // namespace dnf::synth
