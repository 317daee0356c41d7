// Skinning and motions: rest pose is the identity, rigid bones move rigidly, weights are
// normalised, motions stay on the ground and move by plausible amounts.
#include <gtest/gtest.h>

#include "common/io/error.hpp"

#include <cmath>

#include "common/synth/body_plan.hpp"
#include "common/synth/mesher.hpp"
#include "common/synth/motion.hpp"
#include "common/synth/skin.hpp"

using namespace dnf::synth;
using dnf::Rng;

namespace {
struct Rig {
  BodyPlan plan;
  dnf::Mesh rest;
  SkinWeights w;
};
Rig make_rig(const std::string& kind) {
  Rng rng(3);
  Rig r;
  r.plan = make_body_plan(kind, rng);
  r.rest = mesh_body(r.plan, 1500);
  r.w = compute_weights(r.plan, r.rest);
  return r;
}
}  // namespace

TEST(SynthSkin, WeightsAreNormalisedAndRestPoseIsIdentity) {
  const Rig r = make_rig("dog");
  for (size_t v = 0; v < r.rest.vertices.size(); ++v) {
    float s = 0;
    for (int k = 0; k < kMaxInfluences; ++k) {
      EXPECT_GE(r.w.weight[v][k], 0.f);
      s += r.w.weight[v][k];
    }
    EXPECT_NEAR(s, 1.f, 1e-5f);
  }
  const Pose rest(r.plan.bones.size());
  const std::vector<float> x = skin(r.rest, r.w, forward_kinematics(r.plan, rest));
  for (size_t v = 0; v < r.rest.vertices.size(); ++v)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(x[3 * v + k], r.rest.vertices[v][k], 1e-6);
}

TEST(SynthSkin, ForwardKinematicsRotatesChildrenAboutTheParentJoint) {
  BodyPlan p;
  Bone root;
  root.name = "root", root.joint = {0, 0, 0};
  Bone child;
  child.name = "child", child.parent = 0, child.joint = {1, 0, 0};
  p.bones = {root, child};
  Pose pose(2);
  pose.angles[0].y() = M_PI / 2;  // pitch root by 90 degrees about z: +x -> +y
  pose.angles[1].y() = M_PI / 2;  // and the child by another 90 about its joint
  const auto G = forward_kinematics(p, pose);
  // The child's joint (1,0,0) goes to (0,1,0); a point at (2,0,0) goes to (0,1,0) + R(180) (1,0,0) = (-1,1,0).
  const Eigen::Vector3d j = G[1] * Eigen::Vector3d(1, 0, 0);
  const Eigen::Vector3d q = G[1] * Eigen::Vector3d(2, 0, 0);
  EXPECT_NEAR((j - Eigen::Vector3d(0, 1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((q - Eigen::Vector3d(-1, 1, 0)).norm(), 0, 1e-12);
  // Root translation moves everything.
  pose.root_translation = {0, 0, 5};
  EXPECT_NEAR((forward_kinematics(p, pose)[1] * Eigen::Vector3d(2, 0, 0) - Eigen::Vector3d(-1, 1, 5)).norm(), 0, 1e-12);
}

TEST(SynthMotion, EveryMotionOfEveryPlanMovesPlausiblyWithoutTearing) {
  for (const auto& kind : body_plan_kinds()) {
    const Rig r = make_rig(kind);
    double diag = 0;
    {
      float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
      for (const auto& v : r.rest.vertices)
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
      for (int k = 0; k < 3; ++k) diag += double(hi[k] - lo[k]) * (hi[k] - lo[k]);
      diag = std::sqrt(diag);
    }
    for (const auto& motion : motion_kinds()) {
      Rng rng(11);
      const MotionParams m = draw_motion(motion, r.plan, rng);
      const dnf::MeshSequence s = animate(r.plan, r.rest, r.w, m, 12);
      ASSERT_EQ(s.num_frames, 12);
      double max_disp = 0, worst_edge = 0;
      for (int64_t f = 1; f < s.num_frames; ++f) {
        for (int64_t v = 0; v < s.num_vertices; ++v) {
          double d = 0;
          for (int k = 0; k < 3; ++k) d += std::pow(s.frame(f)[3 * v + k] - s.frame(0)[3 * v + k], 2);
          max_disp = std::max(max_disp, std::sqrt(d));
        }
        // Median relative change of edge lengths between consecutive frames.
        std::vector<double> rel;
        for (const auto& t : s.faces) {
          const auto len = [&](int64_t fr, int a, int b) {
            double d = 0;
            for (int k = 0; k < 3; ++k) d += std::pow(s.frame(fr)[3 * a + k] - s.frame(fr)[3 * b + k], 2);
            return std::sqrt(d);
          };
          rel.push_back(std::abs(len(f, t[0], t[1]) / len(f - 1, t[0], t[1]) - 1));
        }
        std::nth_element(rel.begin(), rel.begin() + rel.size() / 2, rel.end());
        worst_edge = std::max(worst_edge, rel[rel.size() / 2]);
      }
      EXPECT_GT(max_disp, 0.02 * diag) << kind << " " << motion;
      EXPECT_LT(max_disp, 0.5 * diag) << kind << " " << motion;
      EXPECT_LT(worst_edge, 0.05) << kind << " " << motion;
      // Stays on the ground (the jump leaves it, but never sinks below).
      for (int64_t f = 0; f < s.num_frames; ++f) {
        float lo = 1e9f;
        for (int64_t v = 0; v < s.num_vertices; ++v) lo = std::min(lo, s.frame(f)[3 * v + 1]);
        float rest_lo = 1e9f;
        for (const auto& v : r.rest.vertices) rest_lo = std::min(rest_lo, v[1]);
        EXPECT_GE(lo, rest_lo - 1e-4f) << kind << " " << motion << " frame " << f;
      }
    }
  }
  Rng rng(1);
  const Rig r = make_rig("dog");
  EXPECT_THROW(draw_motion("moonwalk", r.plan, rng), dnf::UsageError);
}
