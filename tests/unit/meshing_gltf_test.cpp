// The .glb writer: structure per the glTF 2.0 spec (header, chunks, views inside the buffer,
// accessor sizes), and an independent reader (assimp) importing the morph targets.
#include <gtest/gtest.h>

#include <cstring>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <nlohmann/json.hpp>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/meshing/gltf.hpp"
#include "tests/unit/test_util.hpp"

using namespace dnf::meshing;

namespace {
dnf::MeshSequence moving_box(int frames) {
  std::vector<dnf::Mesh> f;
  for (int i = 0; i < frames; ++i) {
    dnf::Mesh m = dnf::test::make_box(0.5f, 0.4f, 0.3f);
    for (auto& v : m.vertices) v[1] += 0.1f * i;
    f.push_back(m);
  }
  return dnf::MeshSequence::from_meshes(f);
}
uint32_t u32(const std::vector<char>& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}
}  // namespace

TEST(Glb, StructureFollowsTheSpec) {
  const auto seq = moving_box(4);
  GlbOptions opt;
  opt.fps = 10;
  const std::vector<char> b = encode_glb(seq, opt);
  ASSERT_GE(b.size(), 28u);
  EXPECT_EQ(u32(b, 0), 0x46546C67u);
  EXPECT_EQ(u32(b, 4), 2u);
  EXPECT_EQ(u32(b, 8), b.size());
  const uint32_t jlen = u32(b, 12);
  EXPECT_EQ(jlen % 4, 0u);
  EXPECT_EQ(u32(b, 16), 0x4E4F534Au);
  const auto j = nlohmann::json::parse(std::string(b.data() + 20, jlen));
  const uint32_t blen = u32(b, 20 + jlen);
  EXPECT_EQ(u32(b, 24 + jlen), 0x004E4942u);
  EXPECT_EQ(28 + jlen + blen, b.size());
  EXPECT_EQ(j["buffers"][0]["byteLength"], blen);
  for (const auto& v : j["bufferViews"]) {
    EXPECT_EQ(v["byteOffset"].get<size_t>() % 4, 0u);
    EXPECT_LE(v["byteOffset"].get<size_t>() + v["byteLength"].get<size_t>(), blen);
  }
  for (const auto& a : j["accessors"]) {
    const size_t comps = a["type"] == "VEC3" ? 3 : 1;
    EXPECT_EQ(a["count"].get<size_t>() * comps * 4, j["bufferViews"][a["bufferView"].get<int>()]["byteLength"].get<size_t>());
  }
  const auto& prim = j["meshes"][0]["primitives"][0];
  EXPECT_EQ(prim["targets"].size(), 3u);
  EXPECT_EQ(j["accessors"][prim["attributes"]["POSITION"].get<int>()]["count"], seq.num_vertices);
  EXPECT_EQ(j["accessors"][prim["indices"].get<int>()]["count"], 3 * seq.num_faces());
  // Target 2 (frame 3) moves every vertex by 0.3 in y: its accessor bounds say so.
  const auto& t2 = j["accessors"][prim["targets"][2]["POSITION"].get<int>()];
  EXPECT_NEAR(t2["min"][1].get<double>(), 0.3, 1e-6);
  EXPECT_NEAR(t2["max"][1].get<double>(), 0.3, 1e-6);
  const auto& anim = j["animations"][0];
  EXPECT_EQ(anim["channels"][0]["target"]["path"], "weights");
  EXPECT_EQ(anim["samplers"][0]["interpolation"], "LINEAR");
  const auto& in = j["accessors"][anim["samplers"][0]["input"].get<int>()];
  EXPECT_EQ(in["count"], 4);
  EXPECT_NEAR(in["max"][0].get<double>(), 0.3, 1e-6);
  EXPECT_EQ(j["accessors"][anim["samplers"][0]["output"].get<int>()]["count"], 4 * 3);
}

TEST(Glb, AssimpImportsMeshAndMorphTargets) {
  dnf::test::TempDir dir;
  const auto seq = moving_box(5);
  GlbOptions opt;
  opt.linear = false;
  write_glb(dir.file("box.glb"), seq, opt, false);
  Assimp::Importer imp;
  const aiScene* s = imp.ReadFile(dir.file("box.glb"), 0);
  ASSERT_NE(s, nullptr) << imp.GetErrorString();
  ASSERT_EQ(s->mNumMeshes, 1u);
  EXPECT_EQ(s->mMeshes[0]->mNumVertices, seq.num_vertices);
  EXPECT_EQ(s->mMeshes[0]->mNumFaces, seq.num_faces());
  EXPECT_EQ(s->mMeshes[0]->mNumAnimMeshes, 4u);
  EXPECT_THROW(write_glb(dir.file("box.glb"), seq, opt, false), dnf::Error);  // no --force
}
