// Motions of a rigged body plan: periodic gaits (walk, trot, gallop) with a random phase and
// speed, an idle pose with a head turn, a tail wag and a jump. Each plan interprets a motion
// with the bones it has (a snake slithers for "walk", strikes for "jump"; a biped runs for
// "trot" and hops for "gallop").
#pragma once
#include <string>
#include <vector>

#include "common/io/mesh.hpp"
#include "common/synth/body_plan.hpp"
#include "common/io/random.hpp"
#include "common/synth/skin.hpp"

namespace dnf::synth {

// In the order synth-animals takes them with --motions N.
const std::vector<std::string>& motion_kinds();

struct MotionParams {
  std::string kind;
  double cycles = 1;     // gait cycles over the sequence
  double phase = 0;      // [0, 1)
  double amplitude = 1;  // scale of the joint angles
  double side = 1;       // which way the head turns, ...
  double height = 0;     // jump height (world units)
  double travel = 0;     // jump distance
  double delay = 0;      // timing offset of one-shot motions
};

// Throws UsageError for an unknown kind.
MotionParams draw_motion(const std::string& kind, const BodyPlan& plan, Rng& rng);

// The pose at frame f of `frames`, and how high above the ground the lowest point should be.
Pose motion_pose(const BodyPlan& plan, const MotionParams& m, int64_t frame, int64_t frames, double* lift);

// Skins every frame and keeps the animal on the ground: each frame is shifted vertically so
// its lowest vertex is at the rest pose's lowest height plus the motion's lift.
MeshSequence animate(const BodyPlan& plan, const Mesh& rest, const SkinWeights& weights, const MotionParams& m,
                     int64_t frames);

}  // namespace dnf::synth
