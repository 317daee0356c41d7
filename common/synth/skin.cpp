// Rigging and skinning (see skin.hpp).
#include "common/synth/skin.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace dnf::synth {

SkinWeights compute_weights(const BodyPlan& plan, const Mesh& rest, double falloff) {
  if (falloff <= 0) falloff = 0.4 * plan.blend;
  const size_t nb = plan.bones.size();
  SkinWeights out;
  out.bone.resize(rest.vertices.size());
  out.weight.resize(rest.vertices.size());
  std::vector<double> dist(nb);
  std::vector<int> order(nb);
  for (size_t v = 0; v < rest.vertices.size(); ++v) {
    const Eigen::Vector3d x(rest.vertices[v][0], rest.vertices[v][1], rest.vertices[v][2]);
    std::fill(dist.begin(), dist.end(), 1e30);
    for (const Primitive& p : plan.parts) dist[p.bone] = std::min(dist[p.bone], part_distance(p, x));
    const double dmin = *std::min_element(dist.begin(), dist.end());
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + std::min<size_t>(kMaxInfluences, nb), order.end(),
                      [&](int a, int b) { return dist[a] != dist[b] ? dist[a] < dist[b] : a < b; });
    double sum = 0;
    std::array<double, kMaxInfluences> w{};
    for (int k = 0; k < kMaxInfluences; ++k) {
      if (k >= static_cast<int>(nb)) {
        out.bone[v][k] = 0, w[k] = 0;
        continue;
      }
      out.bone[v][k] = order[k];
      w[k] = std::exp(-(dist[order[k]] - dmin) / falloff);
      if (w[k] < 1e-3) w[k] = 0;
      sum += w[k];
    }
    for (int k = 0; k < kMaxInfluences; ++k) out.weight[v][k] = static_cast<float>(w[k] / sum);
  }
  return out;
}

std::vector<Eigen::Affine3d> forward_kinematics(const BodyPlan& plan, const Pose& pose) {
  std::vector<Eigen::Affine3d> g(plan.bones.size());
  for (size_t b = 0; b < plan.bones.size(); ++b) {
    const Bone& bone = plan.bones[b];
    const Eigen::Vector3d& a = pose.angles[b];
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    Eigen::Affine3d local = Eigen::Translation3d(bone.joint) * R * Eigen::Translation3d(-bone.joint);
    // Bones are listed parents first.
    g[b] = bone.parent < 0 ? Eigen::Translation3d(pose.root_translation) * local : g[bone.parent] * local;
  }
  return g;
}

std::vector<float> skin(const Mesh& rest, const SkinWeights& w, const std::vector<Eigen::Affine3d>& bones) {
  std::vector<float> out(rest.vertices.size() * 3);
  for (size_t v = 0; v < rest.vertices.size(); ++v) {
    const Eigen::Vector3d x(rest.vertices[v][0], rest.vertices[v][1], rest.vertices[v][2]);
    Eigen::Vector3d y = Eigen::Vector3d::Zero();
    for (int k = 0; k < kMaxInfluences; ++k)
      if (w.weight[v][k] > 0) y += static_cast<double>(w.weight[v][k]) * (bones[w.bone[v][k]] * x);
    for (int k = 0; k < 3; ++k) out[3 * v + k] = static_cast<float>(y[k]);
  }
  return out;
}

}  // namespace dnf::synth
