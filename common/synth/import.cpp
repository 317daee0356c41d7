// assimp import (see import.hpp).
#include "common/synth/import.hpp"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/io/mesh_io.hpp"
#include "common/synth/cleanup.hpp"

namespace dnf::synth {
namespace {

const aiScene* read_scene(Assimp::Importer& imp, const std::string& path, unsigned flags) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError("a folder, not a file", path);  // as io::read_all
  const aiScene* s = imp.ReadFile(path, flags);
  if (!s || !s->mRootNode) throw InputError(std::string("assimp cannot read it: ") + imp.GetErrorString(), path);
  if (s->mNumMeshes == 0) throw InputError("the file has no meshes", path);
  return s;
}

constexpr unsigned kFlags = aiProcess_Triangulate | aiProcess_SortByPType;

bool is_md2(const std::string& path) { return io::lowercase_extension(path) == ".md2"; }

// Node of each mesh instance, with the path from the root (nodes in depth-first order).
void collect_instances(const aiNode* n, std::vector<std::pair<const aiNode*, unsigned>>& out) {
  for (unsigned i = 0; i < n->mNumMeshes; ++i) out.push_back({n, n->mMeshes[i]});
  for (unsigned c = 0; c < n->mNumChildren; ++c) collect_instances(n->mChildren[c], out);
}

// Interpolated local transform of a node at `ticks` (channel keys: lerp / slerp / lerp).
aiMatrix4x4 channel_transform(const aiNodeAnim* ch, double ticks) {
  auto find = [&](auto* keys, unsigned n) -> std::pair<unsigned, double> {
    if (n <= 1 || ticks <= keys[0].mTime) return {0, 0.0};
    for (unsigned i = 0; i + 1 < n; ++i)
      if (ticks < keys[i + 1].mTime) {
        const double span = keys[i + 1].mTime - keys[i].mTime;
        return {i, span > 0 ? (ticks - keys[i].mTime) / span : 0.0};
      }
    return {n - 1, 0.0};
  };
  aiVector3D T(0, 0, 0), S(1, 1, 1);
  aiQuaternion R;
  if (ch->mNumPositionKeys) {
    auto [i, a] = find(ch->mPositionKeys, ch->mNumPositionKeys);
    T = ch->mPositionKeys[i].mValue;
    if (a > 0) T = T + (ch->mPositionKeys[i + 1].mValue - T) * static_cast<float>(a);
  }
  if (ch->mNumRotationKeys) {
    auto [i, a] = find(ch->mRotationKeys, ch->mNumRotationKeys);
    R = ch->mRotationKeys[i].mValue;
    if (a > 0) aiQuaternion::Interpolate(R, ch->mRotationKeys[i].mValue, ch->mRotationKeys[i + 1].mValue, static_cast<float>(a));
    R.Normalize();
  }
  if (ch->mNumScalingKeys) {
    auto [i, a] = find(ch->mScalingKeys, ch->mNumScalingKeys);
    S = ch->mScalingKeys[i].mValue;
    if (a > 0) S = S + (ch->mScalingKeys[i + 1].mValue - S) * static_cast<float>(a);
  }
  return aiMatrix4x4(S, R, T);
}

// Morph-target weights of a channel at `ticks` (linear between keys), by target index.
std::map<unsigned, double> morph_weights(const aiMeshMorphAnim* ch, double ticks) {
  std::map<unsigned, double> w;
  if (!ch || ch->mNumKeys == 0) return w;
  unsigned i = 0;
  while (i + 1 < ch->mNumKeys && ch->mKeys[i + 1].mTime <= ticks) ++i;
  const aiMeshMorphKey& k0 = ch->mKeys[i];
  double a = 0;
  if (i + 1 < ch->mNumKeys && ticks > k0.mTime) {
    const double span = ch->mKeys[i + 1].mTime - k0.mTime;
    a = span > 0 ? std::min(1.0, (ticks - k0.mTime) / span) : 0.0;
  }
  for (unsigned j = 0; j < k0.mNumValuesAndWeights; ++j) w[k0.mValues[j]] += (1 - a) * k0.mWeights[j];
  if (a > 0) {
    const aiMeshMorphKey& k1 = ch->mKeys[i + 1];
    for (unsigned j = 0; j < k1.mNumValuesAndWeights; ++j) w[k1.mValues[j]] += a * k1.mWeights[j];
  }
  return w;
}

// Global transform of every node at `ticks` (anim may be null: the rest pose).
void node_globals(const aiNode* n, const aiMatrix4x4& parent, const std::map<std::string, const aiNodeAnim*>& ch,
                  double ticks, std::map<const aiNode*, aiMatrix4x4>& out) {
  auto it = ch.find(n->mName.C_Str());
  const aiMatrix4x4 local = it != ch.end() ? channel_transform(it->second, ticks) : n->mTransformation;
  const aiMatrix4x4 g = parent * local;
  out[n] = g;
  for (unsigned c = 0; c < n->mNumChildren; ++c) node_globals(n->mChildren[c], g, ch, ticks, out);
}

// All triangle-mesh instances of the scene posed at `ticks`, concatenated: positions (V*3)
// and, when faces != null, the triangles.
void pose_scene(const aiScene* s, const std::map<std::string, const aiNodeAnim*>& ch, double ticks,
                std::vector<float>& pos, std::vector<Tri>* faces,
                const std::map<std::string, const aiMeshMorphAnim*>& morph = {}) {
  std::map<const aiNode*, aiMatrix4x4> G;
  node_globals(s->mRootNode, aiMatrix4x4(), ch, ticks, G);
  std::map<std::string, const aiNode*> by_name;
  for (const auto& [n, m] : G) by_name[n->mName.C_Str()] = n;
  std::vector<std::pair<const aiNode*, unsigned>> inst;
  collect_instances(s->mRootNode, inst);
  pos.clear();
  for (const auto& [node, mi] : inst) {
    const aiMesh* m = s->mMeshes[mi];
    if (!(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const int32_t base = static_cast<int32_t>(pos.size() / 3);
    // Morph targets first (glTF-style: base + sum_i w_i (target_i - base)), then skinning.
    std::vector<aiVector3D> rest(m->mVertices, m->mVertices + m->mNumVertices);
    if (m->mNumAnimMeshes > 0 && !morph.empty()) {
      auto it = morph.find(node->mName.C_Str());
      if (it == morph.end()) it = morph.find(m->mName.C_Str());
      if (it != morph.end())
        for (const auto& [target, w] : morph_weights(it->second, ticks)) {
          if (target >= m->mNumAnimMeshes || w == 0) continue;
          const aiAnimMesh* am = m->mAnimMeshes[target];
          if (!am->mVertices || am->mNumVertices != m->mNumVertices) continue;
          for (unsigned v = 0; v < m->mNumVertices; ++v)
            rest[v] += (am->mVertices[v] - m->mVertices[v]) * static_cast<float>(w);
        }
    }
    std::vector<aiVector3D> out(m->mNumVertices, aiVector3D(0, 0, 0));
    std::vector<float> wsum(m->mNumVertices, 0.f);
    for (unsigned b = 0; b < m->mNumBones; ++b) {
      const aiBone* bone = m->mBones[b];
      auto it = by_name.find(bone->mName.C_Str());
      if (it == by_name.end()) continue;
      const aiMatrix4x4 M = G[it->second] * bone->mOffsetMatrix;
      for (unsigned k = 0; k < bone->mNumWeights; ++k) {
        const aiVertexWeight& w = bone->mWeights[k];
        if (w.mVertexId >= m->mNumVertices) continue;
        out[w.mVertexId] += (M * rest[w.mVertexId]) * w.mWeight;
        wsum[w.mVertexId] += w.mWeight;
      }
    }
    const aiMatrix4x4& Gm = G[node];
    for (unsigned v = 0; v < m->mNumVertices; ++v) {
      aiVector3D p;
      if (wsum[v] > 1e-6f) p = out[v] / wsum[v];
      else p = Gm * rest[v];
      pos.push_back(p.x), pos.push_back(p.y), pos.push_back(p.z);
    }
    if (faces)
      for (unsigned f = 0; f < m->mNumFaces; ++f)
        if (m->mFaces[f].mNumIndices == 3)
          faces->push_back({base + int32_t(m->mFaces[f].mIndices[0]), base + int32_t(m->mFaces[f].mIndices[1]),
                            base + int32_t(m->mFaces[f].mIndices[2])});
  }
}

const aiAnimation* pick_animation(const aiScene* s, const std::string& want, const std::string& path) {
  if (s->mNumAnimations == 0) {
    if (!want.empty()) throw InputError("the file has no animations (asked for '" + want + "')", path);
    return nullptr;
  }
  if (want.empty()) return s->mAnimations[0];
  for (unsigned i = 0; i < s->mNumAnimations; ++i)
    if (want == s->mAnimations[i]->mName.C_Str()) return s->mAnimations[i];
  char* endp = nullptr;
  const long idx = std::strtol(want.c_str(), &endp, 10);
  if (endp && *endp == 0 && idx >= 0 && idx < static_cast<long>(s->mNumAnimations)) return s->mAnimations[idx];
  std::string names;
  for (unsigned i = 0; i < s->mNumAnimations; ++i) names += (i ? ", " : "") + std::string(s->mAnimations[i]->mName.C_Str());
  throw InputError("no animation '" + want + "' (the file has: " + names + ")", path);
}

std::vector<int64_t> frame_range(int64_t total, const ImportOptions& opt, const std::string& path) {
  if (opt.stride < 1) throw UsageError("--stride must be at least 1");
  const int64_t end = opt.end < 0 ? total : std::min(opt.end, total);
  std::vector<int64_t> f;
  for (int64_t k = std::max<int64_t>(0, opt.start); k < end; k += opt.stride) f.push_back(k);
  if (f.empty())
    throw InputError("frame range " + std::to_string(opt.start) + ".." + std::to_string(opt.end) +
                         " is empty for an animation of " + std::to_string(total) + " frames",
                     path);
  return f;
}

double diag0(const MeshSequence& s) {
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  for (int64_t v = 0; v < s.num_vertices; ++v)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], s.frame(0)[3 * v + k]), hi[k] = std::max(hi[k], s.frame(0)[3 * v + k]);
  double d = 0;
  for (int k = 0; k < 3; ++k) d += double(hi[k] - lo[k]) * (hi[k] - lo[k]);
  return std::sqrt(d);
}

void finish(MeshSequence& seq, const ImportOptions& opt, ImportReport* rep, const std::string& where) {
  ImportReport r = rep ? *rep : ImportReport{};
  r.source_vertices = seq.num_vertices;
  if (opt.weld) {
    const WeldStats w = weld_sequence(seq, opt.weld_tolerance * std::max(diag0(seq), 1e-12));
    r.merged_vertices = w.merged_vertices;
    r.dropped_faces = w.dropped_faces;
  }
  if (seq.faces.empty()) throw InputError("no triangles left after welding", where);
  r.flipped_faces = orient_outward(seq);
  validate(seq, where);
  if (rep) *rep = r;
}

}  // namespace

int64_t md2_frame_count(const std::string& path) {
  const std::vector<char> b = io::read_all(path);
  if (b.size() < 68 || std::memcmp(b.data(), "IDP2", 4) != 0) throw InputError("not an MD2 file", path);
  int32_t n = 0;
  std::memcpy(&n, b.data() + 40, 4);
  if (n <= 0) throw InputError("MD2 header has no frames", path);
  return n;
}

nlohmann::json describe_asset(const std::string& path) {
  Assimp::Importer imp;
  const aiScene* s = read_scene(imp, path, kFlags);
  nlohmann::json j = {{"file", path}};
  j["meshes"] = nlohmann::json::array();
  for (unsigned i = 0; i < s->mNumMeshes; ++i) {
    const aiMesh* m = s->mMeshes[i];
    j["meshes"].push_back({{"name", m->mName.C_Str()}, {"vertices", m->mNumVertices}, {"faces", m->mNumFaces},
                           {"bones", m->mNumBones}, {"triangles", bool(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)}});
  }
  j["animations"] = nlohmann::json::array();
  for (unsigned i = 0; i < s->mNumAnimations; ++i) {
    const aiAnimation* a = s->mAnimations[i];
    const double tps = a->mTicksPerSecond > 0 ? a->mTicksPerSecond : 25.0;
    j["animations"].push_back({{"index", i}, {"name", a->mName.C_Str()}, {"duration_ticks", a->mDuration},
                               {"ticks_per_second", tps}, {"seconds", a->mDuration / tps},
                               {"channels", a->mNumChannels}, {"mesh_channels", a->mNumMeshChannels},
                               {"morph_channels", a->mNumMorphMeshChannels}});
  }
  if (is_md2(path)) j["keyframes"] = md2_frame_count(path);
  return j;
}

MeshSequence import_asset(const std::string& path, const ImportOptions& opt, ImportReport* report) {
  ImportReport rep;
  MeshSequence seq;
  std::vector<Mesh> frames;
  const std::map<std::string, const aiNodeAnim*> none;
  if (is_md2(path)) {
    // Vertex animation: assimp reads one keyframe per import.
    const int64_t total = md2_frame_count(path);
    if (!opt.animation.empty()) throw UsageError("MD2 files have one keyframe list; drop --animation");
    const std::vector<int64_t> range = frame_range(total, opt, path);
    for (int64_t k : range) {
      Assimp::Importer imp;
      imp.SetPropertyInteger(AI_CONFIG_IMPORT_MD2_KEYFRAME, static_cast<int>(k));
      const aiScene* s = read_scene(imp, path, kFlags);
      Mesh m;
      std::vector<float> pos;
      pose_scene(s, none, 0.0, pos, &m.faces);
      m.vertices.resize(pos.size() / 3);
      std::memcpy(m.vertices.data(), pos.data(), pos.size() * sizeof(float));
      if (!frames.empty() && (m.vertices.size() != frames[0].vertices.size() || m.faces != frames[0].faces))
        throw InputError("keyframe " + std::to_string(k) + " has a different topology", path);
      frames.push_back(std::move(m));
    }
    seq = MeshSequence::from_meshes(frames);
    const double fps = opt.fps > 0 ? opt.fps : 10.0;
    seq.attrs = {{"source", path}, {"fps", fps}, {"animation", "keyframes"}, {"first_frame", range.front()},
                 {"frame_stride", opt.stride}, {"source_frames", total}};
    rep.kind = "md2";
  } else {
    Assimp::Importer imp;
    const aiScene* s = read_scene(imp, path, kFlags | aiProcess_JoinIdenticalVertices | aiProcess_LimitBoneWeights);
    const aiAnimation* anim = pick_animation(s, opt.animation, path);
    std::map<std::string, const aiNodeAnim*> ch;
    std::map<std::string, const aiMeshMorphAnim*> morph;
    double tps = 25, duration = 0;
    if (anim) {
      for (unsigned i = 0; i < anim->mNumChannels; ++i) ch[anim->mChannels[i]->mNodeName.C_Str()] = anim->mChannels[i];
      for (unsigned i = 0; i < anim->mNumMorphMeshChannels; ++i) {
        // Named after the node (glTF: "node*mesh" in some versions) or the mesh.
        std::string name = anim->mMorphMeshChannels[i]->mName.C_Str();
        morph[name] = anim->mMorphMeshChannels[i];
        if (name.find('*') != std::string::npos) morph[name.substr(0, name.find('*'))] = anim->mMorphMeshChannels[i];
      }
      tps = anim->mTicksPerSecond > 0 ? anim->mTicksPerSecond : 25.0;
      duration = anim->mDuration;
    }
    const double fps = opt.fps > 0 ? opt.fps : 30.0;
    const int64_t total = anim ? static_cast<int64_t>(std::floor(duration / tps * fps + 1e-9)) + 1 : 1;
    const std::vector<int64_t> range = frame_range(total, opt, path);
    std::vector<Tri> faces;
    std::vector<float> pos;
    seq.num_frames = static_cast<int64_t>(range.size());
    for (size_t i = 0; i < range.size(); ++i) {
      const double ticks = std::min(duration, range[i] / fps * tps);
      pose_scene(s, ch, ticks, pos, i == 0 ? &faces : nullptr, morph);
      if (i == 0) {
        seq.num_vertices = static_cast<int64_t>(pos.size() / 3);
        seq.positions.reserve(pos.size() * range.size());
      }
      seq.positions.insert(seq.positions.end(), pos.begin(), pos.end());
    }
    seq.faces = std::move(faces);
    seq.attrs = {{"source", path}, {"fps", fps},
                 {"animation", anim ? std::string(anim->mName.C_Str()) : std::string()},
                 {"first_frame", range.front()}, {"frame_stride", opt.stride}, {"source_frames", total}};
    rep.kind = anim ? "animated" : "static";
    if (anim && anim->mNumMeshChannels > 0)
      rep.warnings.push_back("animation '" + std::string(anim->mName.C_Str()) +
                             "' has vertex-animation mesh channels, which are not evaluated (bones, nodes and morph "
                             "targets are)");
    if (anim && anim->mNumChannels == 0 && anim->mNumMorphMeshChannels == 0)
      rep.warnings.push_back("the animation moves no node: every frame is the same");
  }
  finish(seq, opt, &rep, path);
  if (report) *report = rep;
  return seq;
}

MeshSequence import_mesh_list(const std::vector<std::string>& paths, const ImportOptions& opt, ImportReport* report) {
  if (paths.empty()) throw UsageError("no frame files given");
  std::vector<Mesh> all;
  std::vector<int64_t> picked;
  const int64_t end = opt.end < 0 ? static_cast<int64_t>(paths.size()) : std::min<int64_t>(opt.end, paths.size());
  for (int64_t k = std::max<int64_t>(0, opt.start); k < end; k += std::max<int64_t>(1, opt.stride)) picked.push_back(k);
  if (picked.empty()) throw InputError("frame range selects none of the " + std::to_string(paths.size()) + " files", paths[0]);
  for (int64_t k : picked) {
    Mesh m = io::read_mesh(paths[k]);
    if (!all.empty()) {
      if (m.vertices.size() != all[0].vertices.size())
        throw InputError("frame " + std::to_string(k) + " has " + std::to_string(m.vertices.size()) +
                             " vertices, frame " + std::to_string(picked[0]) + " has " +
                             std::to_string(all[0].vertices.size()) + " (every frame needs one topology)",
                         paths[k]);
      if (m.faces != all[0].faces)
        throw InputError("frame " + std::to_string(k) + " has different triangles from frame " +
                             std::to_string(picked[0]) + " (every frame needs one topology)",
                         paths[k]);
    }
    all.push_back(std::move(m));
  }
  MeshSequence seq = MeshSequence::from_meshes(all);
  seq.attrs = {{"source", paths[picked[0]]}, {"fps", opt.fps > 0 ? opt.fps : 30.0}, {"animation", "frames"},
               {"first_frame", picked.front()}, {"frame_stride", opt.stride},
               {"source_frames", static_cast<int64_t>(paths.size())}};
  ImportReport rep;
  rep.kind = "mesh-list";
  finish(seq, opt, &rep, paths[picked[0]]);
  if (report) *report = rep;
  return seq;
}

}  // namespace dnf::synth
