// Motions (see motion.hpp). Angles are in radians; conventions of body_plan.hpp: pitch about
// z lifts the +x end (a leg hanging down swings forward), yaw about y turns left/right.
#include "common/synth/motion.hpp"

#include <algorithm>
#include <cmath>

#include "common/io/error.hpp"

namespace dnf::synth {
namespace {

constexpr double kTau = 2 * kPi;

// sin^2 bump on [a, b], 0 outside.
double bump(double u, double a, double b) {
  if (u <= a || u >= b) return 0;
  const double s = std::sin(kPi * (u - a) / (b - a));
  return s * s;
}
double arc(double u, double a, double b) { return (u <= a || u >= b) ? 0 : std::sin(kPi * (u - a) / (b - a)); }
double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// Phase offsets of the legs (fraction of a cycle) for the gaits.
double leg_offset(const std::string& gait, bool biped, bool front, int side) {
  const bool right = side > 0;
  if (biped) return gait == "gallop" ? (right ? 0.04 : 0.0) : (right ? 0.5 : 0.0);
  if (gait == "walk") return front ? (right ? 0.75 : 0.25) : (right ? 0.5 : 0.0);
  if (gait == "trot") return (front == right) ? 0.5 : 0.0;  // diagonal pairs together
  return front ? (right ? 0.12 : 0.0) : (right ? 0.67 : 0.55);  // rotary gallop
}

void gait_pose(const BodyPlan& plan, const MotionParams& m, double s, Pose& p) {
  const bool biped = plan.kind == "biped";
  const double k = m.amplitude;
  double au, al;
  if (m.kind == "walk") au = biped ? 0.42 : 0.32, al = biped ? 0.7 : 0.55;
  else if (m.kind == "trot") au = biped ? 0.6 : 0.45, al = biped ? 0.95 : 0.8;
  else au = biped ? 0.35 : 0.55, al = biped ? 0.8 : 0.9;
  const double th0 = kTau * (m.cycles * s + m.phase);
  for (size_t b = 0; b < plan.bones.size(); ++b) {
    const Bone& bone = plan.bones[b];
    Eigen::Vector3d& a = p.angles[b];
    switch (bone.role) {
      case Role::LegUpper:
      case Role::LegLower:
      case Role::LegFoot: {
        const double th = kTau * (m.cycles * s + m.phase + leg_offset(m.kind, biped, bone.front, bone.side));
        const double swing = std::max(0.0, std::cos(th));
        if (bone.role == Role::LegUpper) a.y() = k * au * std::sin(th);
        else if (bone.role == Role::LegLower) a.y() = -k * al * swing;
        else a.y() = 0.6 * k * al * swing;
        break;
      }
      case Role::Root:
        if (m.kind == "gallop") a.y() = -0.1 * k * std::sin(th0);
        else a.z() = 0.035 * k * std::sin(th0);
        break;
      case Role::Chest:
        if (m.kind == "gallop") a.y() = 0.14 * k * std::sin(th0 + 0.6);
        else a.x() = 0.04 * k * std::sin(th0);
        break;
      case Role::Neck:
        a.y() = (m.kind == "gallop" ? 0.12 : biped ? 0.14 : 0.07) * k * std::sin(2 * th0 + 0.8);
        break;
      case Role::Head:
        a.y() = -0.05 * k * std::sin(2 * th0 + 0.8);
        break;
      case Role::Tail:
        a.x() = 0.14 * k * std::sin(th0 - 0.6 * bone.chain);
        if (m.kind == "gallop") a.y() = -0.1 * k * std::sin(th0 + 1.0);
        break;
      case Role::Arm:
        a.y() = -0.6 * k * au * std::sin(th0 + (bone.side > 0 ? kPi : 0));
        break;
      case Role::Spine: break;
    }
  }
}

void idle_pose(const BodyPlan& plan, const MotionParams& m, double s, double u, Pose& p) {
  const double turn = m.side * m.amplitude * 0.75 * bump(u, 0.0 - m.delay, 1.0 + m.delay);
  for (size_t b = 0; b < plan.bones.size(); ++b) {
    const Bone& bone = plan.bones[b];
    Eigen::Vector3d& a = p.angles[b];
    switch (bone.role) {
      case Role::Neck: a.x() = turn, a.y() = 0.12 * std::sin(kPi * u); break;
      case Role::Head: a.x() = 0.45 * turn, a.z() = 0.15 * turn, a.y() = -0.15 * std::sin(kPi * u); break;
      case Role::Tail: a.x() = 0.1 * std::sin(kTau * (m.cycles * s + m.phase) - 0.5 * bone.chain); break;
      case Role::Chest: a.z() = 0.03 * std::sin(kTau * (s + m.phase)); a.x() = 0.12 * turn; break;
      case Role::Arm: a.y() = 0.2 * std::sin(kPi * u); break;
      default: break;
    }
  }
}

// The length of the tail from its base joint to its last joint, relative to the body length.
double tail_length(const BodyPlan& plan) {
  Eigen::Vector3d base = Eigen::Vector3d::Zero(), tip = Eigen::Vector3d::Zero();
  int lo = 1 << 30, hi = -1;
  for (const Bone& b : plan.bones) {
    if (b.role != Role::Tail) continue;
    if (b.chain < lo) lo = b.chain, base = b.joint;
    if (b.chain > hi) hi = b.chain, tip = b.joint;
  }
  return hi < 0 ? 0.0 : (tip - base).norm() / plan.scale;
}

void tailwag_pose(const BodyPlan& plan, const MotionParams& m, double s, double u, Pose& p) {
  const double th0 = kTau * (m.cycles * s + m.phase);
  // A long balancing tail (the biped's) swings through a smaller angle, so its tip travels no
  // farther than a dog's does.
  const double reach = std::min(1.0, 0.3 / std::max(tail_length(plan), 1e-6));
  for (size_t b = 0; b < plan.bones.size(); ++b) {
    const Bone& bone = plan.bones[b];
    Eigen::Vector3d& a = p.angles[b];
    switch (bone.role) {
      case Role::Tail:
        a.x() = m.amplitude * 0.42 * reach * std::sin(th0 - 0.7 * bone.chain);
        if (bone.chain == 0) a.y() = -0.3;  // tail up while wagging
        break;
      case Role::Root: a.x() = -0.05 * std::sin(th0); break;
      case Role::Head: a.z() = 0.18 * m.side * std::sin(kPi * u); break;
      case Role::Neck: a.y() = 0.08 * std::sin(kPi * u); break;
      default: break;
    }
  }
}

void jump_pose(const BodyPlan& plan, const MotionParams& m, double u, Pose& p, double* lift) {
  const double t = std::clamp(u - m.delay, 0.0, 1.0);
  const double crouch = bump(t, 0.0, 0.4) + 0.8 * bump(t, 0.7, 1.0);
  const double extend = bump(t, 0.28, 0.5), tuck = bump(t, 0.42, 0.76);
  const double k = 0.8 * m.amplitude;
  *lift = m.height * arc(t, 0.38, 0.78);
  p.root_translation.x() = m.travel * smoothstep((t - 0.3) / 0.5);
  const bool biped = plan.kind == "biped";
  for (size_t b = 0; b < plan.bones.size(); ++b) {
    const Bone& bone = plan.bones[b];
    Eigen::Vector3d& a = p.angles[b];
    switch (bone.role) {
      case Role::LegUpper:
        a.y() = k * (bone.front ? 0.5 * crouch - 0.35 * extend + 0.6 * tuck : 0.55 * crouch - 0.5 * extend + 0.5 * tuck);
        break;
      case Role::LegLower:
        a.y() = k * (bone.front ? -1.0 * crouch - 0.1 * extend - 1.2 * tuck : -0.9 * crouch + 0.3 * extend - 0.9 * tuck);
        break;
      case Role::LegFoot:
        a.y() = k * (bone.front ? 0.55 * crouch + 0.6 * tuck : 0.5 * crouch - 0.3 * extend + 0.5 * tuck);
        break;
      case Role::Root: a.y() = (biped ? 0.5 : 1.0) * (0.22 * bump(t, 0.25, 0.5) - 0.18 * bump(t, 0.5, 0.8)); break;
      case Role::Neck: a.y() = -0.15 * crouch + 0.15 * extend; break;
      case Role::Tail: a.y() = -0.2 * extend + 0.1 * tuck; break;
      case Role::Arm: a.y() = 0.6 * extend - 0.3 * tuck; break;
      default: break;
    }
  }
}

// The snake's versions: a travelling wave of yaw along the spine (0 = head), raising the
// head for idle, rattling the tail, and a strike for jump.
void snake_pose(const BodyPlan& plan, const MotionParams& m, double s, double u, Pose& p) {
  const double th0 = kTau * (m.cycles * s + m.phase);
  for (size_t b = 0; b < plan.bones.size(); ++b) {
    const Bone& bone = plan.bones[b];
    const int i = bone.chain, n = bone.chain_length;
    const bool toward_head = i < n / 2;
    Eigen::Vector3d& a = p.angles[b];
    const double wave = std::sin(th0 - kTau * 1.3 * i / n);
    if (m.kind == "walk" || m.kind == "trot") {
      a.x() = m.amplitude * (m.kind == "trot" ? 0.3 : 0.25) * wave;
    } else if (m.kind == "gallop") {  // sidewinding: yaw wave plus a lifting wave
      a.x() = m.amplitude * 0.2 * wave;
      a.y() = (toward_head ? 1 : -1) * 0.08 * std::max(0.0, std::cos(th0 - kTau * 1.3 * i / n));
    } else if (m.kind == "idle") {
      const double raise = smoothstep(u / 0.35) * (1 - 0.3 * smoothstep((u - 0.7) / 0.3));
      if (i <= 2) a.y() = 0.38 * raise * m.amplitude;
      if (i == 0) a.y() -= 0.5 * raise * m.amplitude;  // head level again
      if (i <= 1) a.x() = m.side * 0.5 * bump(u, 0.15 - m.delay, 1.0) * m.amplitude;
      a.x() += 0.04 * wave;
    } else if (m.kind == "tailwag") {
      if (i >= n - 3) {
        a.y() = -0.22;
        a.x() = 0.3 * m.amplitude * std::sin(kTau * 2.5 * m.cycles * s + i);
      } else {
        a.x() = 0.05 * wave;
      }
    } else {  // jump: coil, strike, recover
      const double coil = bump(u - m.delay, 0.0, 0.55), strike = bump(u - m.delay, 0.4, 0.75);
      if (toward_head) {
        a.x() = coil * 0.45 * (i % 2 ? 1 : -1) * m.amplitude;
        a.y() = 0.25 * coil - (i == 0 ? 0.3 * coil : 0.0) + 0.1 * strike;
      }
      p.root_translation.x() = m.travel * strike;
    }
  }
}

}  // namespace

const std::vector<std::string>& motion_kinds() {
  static const std::vector<std::string> kinds = {"walk", "idle", "jump", "trot", "tailwag", "gallop"};
  return kinds;
}

MotionParams draw_motion(const std::string& kind, const BodyPlan& plan, Rng& g) {
  const auto& kinds = motion_kinds();
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
    throw UsageError("unknown motion '" + kind + "'", "use walk, idle, jump, trot, tailwag or gallop");
  MotionParams m;
  m.kind = kind;
  m.phase = g.uniform();
  m.amplitude = g.uniform(0.85, 1.15);
  m.side = g.uniform() < 0.5 ? -1.0 : 1.0;
  m.delay = g.uniform(-0.05, 0.05);
  if (kind == "walk") m.cycles = g.uniform(0.9, 1.4);
  else if (kind == "trot" || kind == "gallop") m.cycles = g.uniform(1.4, 2.1);
  else if (kind == "tailwag") m.cycles = g.uniform(2.0, 3.0);
  else m.cycles = g.uniform(0.5, 0.9);
  m.height = g.uniform(0.35, 0.6) * (plan.leg_length + 0.15 * plan.scale);
  m.travel = g.uniform(0.15, 0.3) * plan.scale;
  return m;
}

Pose motion_pose(const BodyPlan& plan, const MotionParams& m, int64_t frame, int64_t frames, double* lift) {
  Pose p(plan.bones.size());
  *lift = 0;
  const double s = static_cast<double>(frame) / std::max<int64_t>(frames, 1);      // periodic time
  const double u = frames > 1 ? static_cast<double>(frame) / (frames - 1) : 0.0;  // 0..1 over the clip
  if (plan.kind == "snake") snake_pose(plan, m, s, u, p);
  else if (m.kind == "walk" || m.kind == "trot" || m.kind == "gallop") gait_pose(plan, m, s, p);
  else if (m.kind == "idle") idle_pose(plan, m, s, u, p);
  else if (m.kind == "tailwag") tailwag_pose(plan, m, s, u, p);
  else jump_pose(plan, m, u, p, lift);
  if (plan.kind == "biped" && m.kind == "gallop") *lift = 0.12 * m.height * std::max(0.0, std::sin(kTau * (m.cycles * s + m.phase)));
  return p;
}

MeshSequence animate(const BodyPlan& plan, const Mesh& rest, const SkinWeights& weights, const MotionParams& m,
                     int64_t frames) {
  MeshSequence seq;
  seq.num_frames = frames;
  seq.num_vertices = rest.num_vertices();
  seq.faces = rest.faces;
  seq.positions.resize(static_cast<size_t>(frames * seq.num_vertices * 3));
  float rest_min = 1e30f;
  for (const auto& v : rest.vertices) rest_min = std::min(rest_min, v[1]);
  for (int64_t f = 0; f < frames; ++f) {
    double lift = 0;
    const Pose pose = motion_pose(plan, m, f, frames, &lift);
    std::vector<float> x = skin(rest, weights, forward_kinematics(plan, pose));
    float lo = 1e30f;
    for (size_t v = 0; v < x.size() / 3; ++v) lo = std::min(lo, x[3 * v + 1]);
    const float dy = rest_min - lo + static_cast<float>(lift);
    for (size_t v = 0; v < x.size() / 3; ++v) x[3 * v + 1] += dy;
    std::copy(x.begin(), x.end(), seq.frame(f));
  }
  return seq;
}

}  // namespace dnf::synth
