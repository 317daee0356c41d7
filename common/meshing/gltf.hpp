// glTF 2.0 binary (.glb) of a mesh sequence: frame 0 is the base mesh, every later frame a morph
// target (POSITION deltas), and one animation drives the morph weights over time (one-hot per
// frame; LINEAR blends neighbouring frames, STEP holds each). Blender imports the targets as
// shape keys and three.js as morphTargetInfluences; both play the animation.
#pragma once
#include <string>
#include <vector>

#include "common/io/mesh.hpp"

namespace dnf::meshing {

struct GlbOptions {
  double fps = 12.0;
  bool linear = true;              // sampler interpolation LINEAR (else STEP)
  std::string name = "dnf4d";      // node and mesh name
  std::string generator = "dnf4d extract";
};

std::vector<char> encode_glb(const MeshSequence& seq, const GlbOptions& opt);
// Atomic write; refuses an existing file unless force.
void write_glb(const std::string& path, const MeshSequence& seq, const GlbOptions& opt, bool force);

}  // namespace dnf::meshing
