// Real assets to mesh sequences through assimp: vertex-animated MD2 (one keyframe per
// import), skinned formats (X, FBX, glTF, Collada: the chosen animation's channels are
// evaluated at a frame rate and the meshes skinned with linear blend skinning here, since
// assimp gives bones and channels, not poses; glTF morph-target weights are applied before
// skinning), static meshes, and lists of per-frame OBJ/PLY/OFF files with one topology.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/io/mesh.hpp"

namespace dnf::synth {

struct ImportOptions {
  std::string animation;   // name or index; empty = the first
  int64_t start = 0;       // first frame (after sampling at fps)
  int64_t end = -1;        // one past the last frame; -1 = to the end
  int64_t stride = 1;
  double fps = 0;          // skinned: sampling rate (0 = 30); MD2: recorded only (0 = 10)
  double weld_tolerance = 1e-6;  // relative to frame 0's bounding-box diagonal
  bool weld = true;
};

struct ImportReport {
  int64_t source_vertices = 0;
  int64_t merged_vertices = 0;
  int64_t dropped_faces = 0;
  int64_t flipped_faces = 0;
  std::string kind;  // "md2", "animated" (bones, nodes, morph targets), "static", "mesh-list"
  std::vector<std::string> warnings;  // for the program to print
};

// What the file holds (meshes, vertex counts, bones, animations with durations and channel
// counts, MD2 keyframes), for --list.
nlohmann::json describe_asset(const std::string& path);

// Imports an asset; attrs get source, fps, animation (and frame range). InputError (exit 3) for
// unreadable files, unknown animations and empty frame ranges.
MeshSequence import_asset(const std::string& path, const ImportOptions& opt, ImportReport* report = nullptr);

// One OBJ/PLY/OFF file per frame, all with the same vertex count and triangles.
MeshSequence import_mesh_list(const std::vector<std::string>& paths, const ImportOptions& opt,
                              ImportReport* report = nullptr);

// Number of keyframes in an MD2 file's header (InputError when it is not an MD2 file).
int64_t md2_frame_count(const std::string& path);

}  // namespace dnf::synth
