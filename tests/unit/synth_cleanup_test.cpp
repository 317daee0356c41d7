// Welding and orientation of imported sequences, and the assimp import of the test models.
#include <gtest/gtest.h>

#include <filesystem>

#include "common/geometry/topology.hpp"
#include "common/io/error.hpp"
#include "common/io/mesh_io.hpp"
#include "common/synth/cleanup.hpp"
#include "common/synth/import.hpp"
#include "common/synth/mesher.hpp"
#include "tests/unit/test_util.hpp"

using namespace dnf::synth;

namespace {
// A box whose 12 triangles each have their own 3 vertices (like an MD2 or a UV-split file).
dnf::MeshSequence split_box(int frames) {
  const dnf::Mesh box = dnf::test::make_box(1, 0.5, 0.25);
  dnf::Mesh s;
  for (const auto& t : box.faces) {
    const int32_t b = static_cast<int32_t>(s.vertices.size());
    for (int k = 0; k < 3; ++k) s.vertices.push_back(box.vertices[t[k]]);
    s.faces.push_back({b, b + 1, b + 2});
  }
  std::vector<dnf::Mesh> f(frames, s);
  for (int i = 1; i < frames; ++i)
    for (auto& v : f[i].vertices) v[0] += 0.1f * i;
  return dnf::MeshSequence::from_meshes(f);
}
}  // namespace

TEST(SynthCleanup, WeldingSeamsGivesOneClosedMesh) {
  dnf::MeshSequence s = split_box(3);
  EXPECT_EQ(dnf::geometry::analyze(s.faces, s.num_vertices).components, 12);
  const WeldStats w = weld_sequence(s, 1e-6);
  EXPECT_EQ(w.merged_vertices, 36 - 8);
  EXPECT_EQ(s.num_vertices, 8);
  const auto t = dnf::geometry::analyze(s.faces, s.num_vertices);
  EXPECT_TRUE(t.closed());
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(s.num_frames, 3);
  // Frames kept their motion.
  EXPECT_NEAR(s.frame(2)[0] - s.frame(0)[0], 0.2f, 1e-6f);
}

TEST(SynthCleanup, VerticesThatPartInALaterFrameStayApart) {
  dnf::MeshSequence s = split_box(2);
  // Move one corner copy in frame 1 only: it must not be welded to the others.
  s.frame(1)[0] += 0.5f;
  weld_sequence(s, 1e-6);
  EXPECT_EQ(s.num_vertices, 9);
}

TEST(SynthCleanup, OrientationIsMadeConsistentAndOutward) {
  dnf::Mesh sphere = dnf::test::make_sphere(1.0f, 2);
  for (size_t i = 0; i < sphere.faces.size(); i += 3) std::swap(sphere.faces[i][1], sphere.faces[i][2]);
  dnf::MeshSequence s = dnf::MeshSequence::from_meshes({sphere});
  EXPECT_FALSE(dnf::geometry::analyze(s.faces, s.num_vertices).oriented());
  const int64_t flipped = orient_outward(s);
  EXPECT_EQ(flipped, static_cast<int64_t>((sphere.faces.size() + 2) / 3));
  EXPECT_TRUE(dnf::geometry::analyze(s.faces, s.num_vertices).oriented());
  EXPECT_GT(signed_volume(s.mesh(0)), 0);
  // All inward: everything flips.
  for (auto& t : s.faces) std::swap(t[1], t[2]);
  EXPECT_EQ(orient_outward(s), s.num_faces());
  EXPECT_GT(signed_volume(s.mesh(0)), 0);
}

TEST(SynthImport, TestModelsAreDescribedAndImported) {
  const std::string md2 = "/usr/share/assimp/models/MD2/faerie.md2";
  const std::string x = "/usr/share/assimp/models/X/Testwuson.X";
  if (!std::filesystem::exists(md2) || !std::filesystem::exists(x)) GTEST_SKIP() << "assimp-testmodels not installed";
  EXPECT_EQ(md2_frame_count(md2), 198);
  const auto j = describe_asset(x);
  ASSERT_EQ(j["animations"].size(), 3u);
  EXPECT_EQ(j["animations"][1]["name"], "Wuson_Walk");
  ImportOptions o;
  o.start = 10, o.end = 20, o.stride = 5;
  const dnf::MeshSequence m = import_asset(md2, o);
  EXPECT_EQ(m.num_frames, 2);
  EXPECT_EQ(m.attrs["first_frame"], 10);
  o = ImportOptions{};
  o.animation = "Wuson_Walk", o.end = 4;
  const dnf::MeshSequence w = import_asset(x, o);
  EXPECT_EQ(w.num_frames, 4);
  EXPECT_EQ(w.attrs["animation"], "Wuson_Walk");
  o.animation = "Wuson_Fly";
  EXPECT_THROW(import_asset(x, o), dnf::InputError);
}

TEST(SynthImport, MeshListNeedsOneTopology) {
  dnf::test::TempDir dir;
  const dnf::Mesh a = dnf::test::make_box(1, 1, 1);
  dnf::Mesh b = a;
  for (auto& v : b.vertices) v[1] += 0.5f;
  dnf::io::write_mesh(dir.file("f0.obj"), a, false);
  dnf::io::write_mesh(dir.file("f1.obj"), b, false);
  dnf::io::write_mesh(dir.file("bad.obj"), dnf::test::make_sphere(1, 1), false);
  const dnf::MeshSequence s = import_mesh_list({dir.file("f0.obj"), dir.file("f1.obj")}, ImportOptions{});
  EXPECT_EQ(s.num_frames, 2);
  EXPECT_NEAR(s.frame(1)[1] - s.frame(0)[1], 0.5f, 1e-6f);
  try {
    import_mesh_list({dir.file("f0.obj"), dir.file("f1.obj"), dir.file("bad.obj")}, ImportOptions{});
    FAIL() << "expected InputError";
  } catch (const dnf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.obj"), std::string::npos) << e.what();
  }
}
