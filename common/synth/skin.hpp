// Rigging and linear blend skinning: per-vertex bone weights from the distance to each bone's
// parts, forward kinematics of a pose (local rotations about the rest joints), and skinning.
#pragma once
#include <array>
#include <vector>

#include <Eigen/Geometry>

#include "common/io/mesh.hpp"
#include "common/synth/body_plan.hpp"

namespace dnf::synth {

inline constexpr int kMaxInfluences = 4;

struct SkinWeights {
  std::vector<std::array<int, kMaxInfluences>> bone;      // per vertex
  std::vector<std::array<float, kMaxInfluences>> weight;  // per vertex, sums to 1
};

// Weight of bone b ~ exp(-(d_b - d_min) / falloff), d_b the distance to b's nearest part; the
// 4 largest are kept and normalised. falloff <= 0 picks one from the plan's blend radius.
SkinWeights compute_weights(const BodyPlan& plan, const Mesh& rest, double falloff = 0);

// Local rotation of each bone about its rest joint (yaw about y, pitch about z, roll about
// x, applied as Ry * Rz * Rx) and a translation of the root.
struct Pose {
  std::vector<Eigen::Vector3d> angles;  // (yaw, pitch, roll) per bone, radians
  Eigen::Vector3d root_translation = Eigen::Vector3d::Zero();
  explicit Pose(size_t bones = 0) : angles(bones, Eigen::Vector3d::Zero()) {}
};

// World transform of every bone (rest space -> posed space).
std::vector<Eigen::Affine3d> forward_kinematics(const BodyPlan& plan, const Pose& pose);

// Posed vertices (V, 3) of the rest mesh.
std::vector<float> skin(const Mesh& rest, const SkinWeights& w, const std::vector<Eigen::Affine3d>& bones);

}  // namespace dnf::synth
