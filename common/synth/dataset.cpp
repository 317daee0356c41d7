// Synthetic data set (see dataset.hpp).
#include "common/synth/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <tbb/parallel_for.h>

#include "common/io/error.hpp"

namespace dnf::synth {

Identity make_identity(int index, const std::string& plan_kind, uint64_t seed, int64_t target_vertices) {
  Identity id;
  char name[32];
  std::snprintf(name, sizeof name, "animal%02d", index);
  id.name = name;
  Rng rng(derive_seed(seed, stream_id("identity"), static_cast<uint64_t>(index)));
  id.plan = make_body_plan(plan_kind, rng);
  id.rest = mesh_body(id.plan, target_vertices, &id.stats);
  id.weights = compute_weights(id.plan, id.rest);
  return id;
}

std::vector<std::string> assign_splits(int identities, int motions, double test_fraction, int holdout, uint64_t seed) {
  std::vector<std::string> split(static_cast<size_t>(identities) * motions, "train");
  Rng rng(derive_seed(seed, stream_id("split")));
  std::vector<int> order(identities);
  std::iota(order.begin(), order.end(), 0);
  for (int i = identities - 1; i > 0; --i) std::swap(order[i], order[rng.below(i + 1)]);
  std::vector<bool> held(identities, false);
  for (int i = 0; i < std::min(holdout, identities); ++i) {
    held[order[i]] = true;
    for (int m = 0; m < motions; ++m) split[order[i] * motions + m] = "test";
  }
  // Whole sequences of the remaining identities, spread over identities, each identity
  // keeping at least one training sequence.
  const int remaining = identities - std::min(holdout, identities);
  int want = static_cast<int>(std::lround(test_fraction * remaining * motions));
  std::vector<int> tested(identities, 0);
  for (int round = 0; round < motions - 1 && want > 0; ++round)
    for (int k = 0; k < identities && want > 0; ++k) {
      const int i = order[(k + holdout) % identities];
      if (held[i] || tested[i] != round) continue;
      // A motion of this identity not yet in test.
      std::vector<int> free;
      for (int m = 0; m < motions; ++m)
        if (split[i * motions + m] == "train") free.push_back(m);
      const int m = free[rng.below(free.size())];
      split[i * motions + m] = "test";
      ++tested[i], --want;
    }
  return split;
}

std::vector<SequenceItem> make_dataset(const DatasetOptions& opt, std::vector<Identity>* identities_out) {
  if (opt.identities < 1) throw UsageError("--identities must be at least 1");
  if (opt.frames < 2) throw UsageError("--frames must be at least 2");
  if (opt.target_vertices < 200) throw UsageError("--vertices must be at least 200");
  if (opt.test_fraction < 0 || opt.test_fraction >= 1) throw UsageError("--test-fraction must be in [0, 1)");
  if (opt.holdout_identities < 0 || opt.holdout_identities >= opt.identities)
    throw UsageError("--holdout-identities must be in [0, identities)",
                     "leave at least one identity for training");
  std::vector<std::string> plans = opt.body_plans.empty() ? body_plan_kinds() : opt.body_plans;
  for (const auto& p : plans) {
    const auto& k = body_plan_kinds();
    if (std::find(k.begin(), k.end(), p) == k.end())
      throw UsageError("unknown body plan '" + p + "'", "use some of dog, horse, biped, dachshund, snake, bear");
  }
  std::vector<std::string> motions = opt.motion_list;
  if (motions.empty()) {
    const auto& k = motion_kinds();
    if (opt.motions < 1 || opt.motions > static_cast<int>(k.size()))
      throw UsageError("--motions must be between 1 and " + std::to_string(k.size()));
    motions.assign(k.begin(), k.begin() + opt.motions);
  }
  for (const auto& m : motions) {
    const auto& k = motion_kinds();
    if (std::find(k.begin(), k.end(), m) == k.end())
      throw UsageError("unknown motion '" + m + "'", "use some of walk, idle, jump, trot, tailwag, gallop");
  }
  const int M = static_cast<int>(motions.size());
  std::vector<Identity> ids(opt.identities);
  tbb::parallel_for(0, opt.identities, [&](int i) {
    ids[i] = make_identity(i, plans[i % plans.size()], opt.seed, opt.target_vertices);
  });
  const std::vector<std::string> split = assign_splits(opt.identities, M, opt.test_fraction, opt.holdout_identities, opt.seed);
  std::vector<SequenceItem> items(static_cast<size_t>(opt.identities) * M);
  tbb::parallel_for(0, static_cast<int>(items.size()), [&](int k) {
    const Identity& id = ids[k / M];
    SequenceItem& it = items[k];
    it.identity = id.name;
    it.body_plan = id.plan.kind;
    it.motion = motions[k % M];
    it.split = split[k];
    it.file = id.name + "_" + it.motion + opt.extension;
    Rng rng(derive_seed(opt.seed, stream_id(id.name + "/" + it.motion)));
    it.params = draw_motion(it.motion, id.plan, rng);
    it.sequence = animate(id.plan, id.rest, id.weights, it.params, opt.frames);
    it.sequence.attrs = {{"name", id.name + "_" + it.motion}, {"identity", id.name}, {"body_plan", id.plan.kind},
                         {"motion", it.motion}, {"split", it.split}, {"fps", 30}, {"source", "synth-animals"}};
  });
  if (identities_out) *identities_out = std::move(ids);
  return items;
}

std::string manifest_tsv(const std::vector<SequenceItem>& items) {
  std::string out = std::string(kManifestHeader) + "\n";
  for (const auto& it : items)
    out += it.file + "\t" + it.identity + "\t" + it.body_plan + "\t" + it.motion + "\t" + it.split + "\n";
  return out;
}

}  // namespace dnf::synth
