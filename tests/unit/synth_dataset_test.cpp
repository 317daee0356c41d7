// The synthetic data set: splits, manifest, determinism across thread counts.
#include <gtest/gtest.h>

#include "common/io/error.hpp"

#include <tbb/global_control.h>

#include <map>

#include "common/io/mesh_io.hpp"
#include "common/synth/dataset.hpp"

using namespace dnf::synth;

TEST(SynthDataset, SplitsHoldOutWholeSequencesAndKeepEveryIdentityInTraining) {
  const auto s = assign_splits(10, 3, 0.2, 0, 5);
  ASSERT_EQ(s.size(), 30u);
  int test = 0;
  for (int i = 0; i < 10; ++i) {
    int train = 0;
    for (int m = 0; m < 3; ++m) train += s[i * 3 + m] == "train", test += s[i * 3 + m] == "test";
    EXPECT_GE(train, 1) << "identity " << i;
  }
  EXPECT_EQ(test, 6);
  // Held-out identities: all their sequences are test.
  const auto h = assign_splits(6, 2, 0.0, 2, 9);
  int whole = 0;
  for (int i = 0; i < 6; ++i) whole += h[2 * i] == "test" && h[2 * i + 1] == "test";
  EXPECT_EQ(whole, 2);
  EXPECT_EQ(std::count(h.begin(), h.end(), "test"), 4);
  // One motion per identity: nothing can be held out by sequence.
  const auto one = assign_splits(4, 1, 0.5, 0, 1);
  EXPECT_EQ(std::count(one.begin(), one.end(), "test"), 0);
}

TEST(SynthDataset, ManifestAndAttributes) {
  DatasetOptions o;
  o.identities = 2, o.motions = 2, o.frames = 4, o.target_vertices = 800, o.seed = 3;
  const auto items = make_dataset(o);
  ASSERT_EQ(items.size(), 4u);
  const std::string tsv = manifest_tsv(items);
  EXPECT_EQ(tsv.substr(0, tsv.find('\n')), "file\tidentity\tbody_plan\tmotion\tsplit");
  EXPECT_EQ(items[0].file, "animal00_walk.anime");
  EXPECT_EQ(items[1].motion, "idle");
  EXPECT_EQ(items[2].body_plan, "horse");
  EXPECT_EQ(items[0].sequence.attrs["identity"], "animal00");
  // The two motions of an identity share its mesh topology.
  EXPECT_EQ(items[0].sequence.faces, items[1].sequence.faces);
  EXPECT_NE(items[0].sequence.faces, items[2].sequence.faces);
  o.motions = 9;
  EXPECT_THROW(make_dataset(o), dnf::UsageError);
}

TEST(SynthDataset, SameBytesWhateverTheThreadCount) {
  DatasetOptions o;
  o.identities = 3, o.motions = 2, o.frames = 5, o.target_vertices = 900, o.seed = 42;
  std::vector<std::vector<char>> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    for (const auto& it : make_dataset(o)) one.push_back(dnf::io::encode_anime(it.sequence));
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    for (const auto& it : make_dataset(o)) two.push_back(dnf::io::encode_anime(it.sequence));
  }
  EXPECT_EQ(one, two);
  o.seed = 43;
  std::vector<std::vector<char>> other;
  for (const auto& it : make_dataset(o)) other.push_back(dnf::io::encode_anime(it.sequence));
  EXPECT_NE(one, other);
}
