// Normalisation (SPEC.md section 1) and frame selection.
#include <gtest/gtest.h>

#include <cmath>

#include "common/geometry/normalize.hpp"
#include "common/io/error.hpp"
#include "tests/unit/test_util.hpp"

namespace geo = dnf::geometry;

namespace {

dnf::MeshSequence moving_box(int frames) {
  // A 2 x 1 x 0.5 box centred at (10, -3, 5), moving +1 in x per frame.
  auto box = dnf::test::make_box(1.0f, 0.5f, 0.25f);
  std::vector<dnf::Mesh> ms;
  for (int f = 0; f < frames; ++f) {
    auto m = box;
    for (auto& v : m.vertices) v = {v[0] + 10 + f, v[1] - 3, v[2] + 5};
    ms.push_back(m);
  }
  return dnf::MeshSequence::from_meshes(ms);
}

}  // namespace

TEST(GeometryNormalize, FrameZeroFitsTheBoxWithLongestSide1p8) {
  auto seq = moving_box(3);
  const auto n = geo::compute_normalization(seq, "test");
  EXPECT_NEAR(n.translation[0], 10, 1e-9);
  EXPECT_NEAR(n.translation[1], -3, 1e-9);
  EXPECT_NEAR(n.translation[2], 5, 1e-9);
  EXPECT_NEAR(n.scale, 0.9, 1e-9);
  const auto original = seq;
  geo::apply_normalization(seq, n);
  float lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
  for (int64_t v = 0; v < seq.num_vertices; ++v)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], seq.frame(0)[3 * v + k]);
      hi[k] = std::max(hi[k], seq.frame(0)[3 * v + k]);
    }
  EXPECT_NEAR(lo[0], -0.9, 1e-6);
  EXPECT_NEAR(hi[0], 0.9, 1e-6);
  EXPECT_NEAR(hi[1] - lo[1], 0.9, 1e-6);
  EXPECT_NEAR(lo[1] + hi[1], 0.0, 1e-6);
  // Later frames keep moving (the same transform for every frame) and invert() maps back.
  EXPECT_NEAR(seq.frame(2)[0] - seq.frame(0)[0], 2 * 0.9, 1e-5);
  for (int64_t i = 0; i < seq.num_vertices; ++i) {
    const auto back = n.invert(seq.vertex(2, i));
    const auto orig = original.vertex(2, i);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], orig[k], 1e-5);
    const auto fwd = n.apply(orig);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(fwd[k], seq.vertex(2, i)[k], 1e-6);
  }
  EXPECT_EQ(seq.faces, original.faces);
}

TEST(GeometryNormalize, DegenerateFrameZeroIsAnInputError) {
  dnf::Mesh m;
  m.vertices = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}};
  m.faces = {{0, 1, 2}};
  const auto seq = dnf::MeshSequence::from_meshes({m});
  EXPECT_THROW(geo::compute_normalization(seq, "x"), dnf::InputError);
}

TEST(GeometryFrames, SelectionStrideAndPad) {
  geo::FrameSelection sel;
  sel.count = 4;
  sel.stride = 2;
  EXPECT_EQ(geo::select_frame_indices(10, sel, "x"), (std::vector<int64_t>{0, 2, 4, 6}));
  sel.count = 0;
  EXPECT_EQ(geo::select_frame_indices(7, sel, "x"), (std::vector<int64_t>{0, 2, 4, 6}));
  sel.count = 16;
  sel.stride = 1;
  try {
    geo::select_frame_indices(12, sel, "short.anime");
    FAIL() << "expected an InputError";
  } catch (const dnf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sequence has 12 frames"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("short.anime"), std::string::npos);
    EXPECT_EQ(e.code(), dnf::kExitInvalidInput);
  }
  sel.pad = true;
  const auto idx = geo::select_frame_indices(12, sel, "x");
  ASSERT_EQ(idx.size(), 16u);
  EXPECT_EQ(idx[11], 11);
  EXPECT_EQ(idx[15], 11);
  sel.stride = 0;
  EXPECT_THROW(geo::select_frame_indices(12, sel, "x"), dnf::UsageError);
}

TEST(GeometryFrames, PrepareSequenceSelectsThenNormalisesAndNames) {
  auto seq = moving_box(5);
  seq.attrs["name"] = "boxy";
  geo::FrameSelection sel;
  sel.count = 2;
  sel.stride = 3;
  const auto p = geo::prepare_sequence(seq, "in.anime", sel);
  EXPECT_EQ(p.name, "boxy");
  EXPECT_EQ(p.source_frames, (std::vector<int64_t>{0, 3}));
  EXPECT_EQ(p.sequence.num_frames, 2);
  EXPECT_NEAR(p.sequence.frame(1)[0] - p.sequence.frame(0)[0], 3 * 0.9, 1e-5);
  EXPECT_EQ(p.sequence.attrs["normalization_scale"].get<double>(), p.normalization.scale);
  seq.attrs.erase("name");
  EXPECT_EQ(geo::prepare_sequence(seq, "some/dir/horse_run.anime", sel).name, "horse_run");
  EXPECT_EQ(geo::prepare_sequence(seq, "-", sel).name, "stdin");
}
