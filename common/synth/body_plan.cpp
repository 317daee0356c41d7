// Body plans (see body_plan.hpp). Every identity is drawn from its plan's ranges of
// proportions; the numbers are in "body lengths" so the animals come out of similar size.
#include "common/synth/body_plan.hpp"

#include <algorithm>
#include <cmath>

#include "common/io/error.hpp"

namespace dnf::synth {
namespace {

using V3 = Eigen::Vector3d;
double deg(double d) { return d * kPi / 180.0; }

class Builder {
 public:
  explicit Builder(std::string kind) { plan_.kind = std::move(kind); }
  int bone(const std::string& name, int parent, const V3& joint, Role role, int chain = 0, int chain_length = 1,
           bool front = false, int side = 0) {
    Bone b;
    b.name = name, b.parent = parent, b.joint = joint, b.role = role, b.chain = chain, b.chain_length = chain_length;
    b.front = front, b.side = side;
    plan_.bones.push_back(b);
    return static_cast<int>(plan_.bones.size()) - 1;
  }
  void capsule(int bone, const V3& a, const V3& b, double ra, double rb) {
    Primitive p;
    p.kind = Primitive::Capsule, p.a = a, p.b = b, p.ra = ra, p.rb = rb, p.bone = bone;
    plan_.parts.push_back(p);
  }
  void ellipsoid(int bone, const V3& c, const V3& r) {
    Primitive p;
    p.kind = Primitive::Ellipsoid, p.center = c, p.radii = r, p.bone = bone;
    p.a = p.b = c;
    plan_.parts.push_back(p);
  }
  BodyPlan& plan() { return plan_; }

 private:
  BodyPlan plan_;
};

struct QuadrupedParams {
  double L, r_hind, r_chest, leg_h, leg_r, neck_len, neck_angle, neck_r, head_r, snout_len, snout_angle,
      snout_r, ear_len, ear_r, tail_len, tail_angle, tail_curve, tail_r0, tail_r1;
  bool floppy_ears;
};

// A chain of `n` capsules starting at `start`, heading in the x-y plane at `angle` from the -x
// axis (positive = up), bending by `curve` per segment; bones named prefix0.. with joints at
// each segment's start, the first attached to `parent`.
void tail_chain(Builder& B, int parent, const V3& start, double length, double angle, double curve, double r0,
                double r1, int n, const std::string& prefix = "tail") {
  V3 p = start;
  int prev = parent;
  for (int i = 0; i < n; ++i) {
    const double a = angle + curve * i;
    const V3 q = p + (length / n) * V3(-std::cos(a), std::sin(a), 0);
    const int b = B.bone(prefix + std::to_string(i), prev, p, Role::Tail, i, n);
    B.capsule(b, p, q, r0 + (r1 - r0) * i / n, r0 + (r1 - r0) * (i + 1) / n);
    p = q, prev = b;
  }
}

void head_parts(Builder& B, int head, const V3& c, double head_r, double snout_len, double snout_angle,
                double snout_r, double ear_len, double ear_r, bool floppy) {
  B.ellipsoid(head, c, V3(1.15, 1.0, 0.9) * head_r);
  const V3 sdir(std::cos(snout_angle), -std::sin(snout_angle), 0);
  B.capsule(head, c + 0.2 * head_r * sdir, c + (0.55 * head_r + snout_len) * sdir, 0.68 * head_r * snout_r,
            0.45 * head_r * snout_r);
  for (int side : {-1, 1}) {
    const V3 e0 = c + V3(-0.3 * head_r, 0.62 * head_r, side * 0.5 * head_r);
    const V3 dir = floppy ? V3(-0.25, -0.75, 0.62 * side).normalized() : V3(-0.2, 1.0, 0.32 * side).normalized();
    const V3 e1 = floppy ? V3(e0 + V3(0, 0, 0.35 * side * head_r) + ear_len * dir) : V3(e0 + ear_len * dir);
    B.capsule(head, e0, e1, ear_r, ear_r * (floppy ? 0.8 : 0.45));
  }
}

BodyPlan build_quadruped(const std::string& kind, const QuadrupedParams& q) {
  Builder B(kind);
  const double yb = q.leg_h, xs = q.L / 2, xh = -q.L / 2;
  const double r_mid = 0.48 * (q.r_hind + q.r_chest);
  const int pelvis = B.bone("pelvis", -1, V3(0, yb, 0), Role::Root);
  const int chest = B.bone("chest", pelvis, V3(0.05 * q.L, yb, 0), Role::Chest);
  B.capsule(pelvis, V3(xh - 0.25 * q.r_hind, yb + 0.06 * q.r_hind, 0), V3(0.05 * q.L, yb, 0), q.r_hind, r_mid);
  B.capsule(chest, V3(0.05 * q.L, yb, 0), V3(xs + 0.2 * q.r_chest, yb + 0.1 * q.r_chest, 0), r_mid, q.r_chest);
  // Legs: front legs hang from the shoulders, hind legs from the hips with the knee forward
  // and the hock back, like a dog's.
  for (bool front : {true, false})
    for (int side : {-1, 1}) {
      const double r = front ? q.r_chest : q.r_hind;
      const double x = front ? xs - 0.1 * q.r_chest : xh + 0.2 * q.r_hind;
      const double foot_r = 0.8 * q.leg_r;
      const V3 top(x, yb - 0.3 * r, side * 0.52 * r);
      const double D = top.y() - foot_r;
      V3 mid, low, toe;
      if (front) {
        mid = V3(x - 0.06 * D, top.y() - 0.45 * D, top.z());
        low = V3(x - 0.01 * D, foot_r + 0.13 * D, top.z());
        toe = V3(low.x() + 0.10 * D + foot_r, foot_r, top.z());
      } else {
        mid = V3(x + 0.12 * D, top.y() - 0.40 * D, top.z());
        low = V3(x - 0.10 * D, foot_r + 0.22 * D, top.z());
        toe = V3(low.x() + 0.08 * D + foot_r, foot_r, top.z());
      }
      const std::string n = std::string(front ? "f" : "h") + (side < 0 ? "l" : "r");
      const int up = B.bone(n + "_upper", front ? chest : pelvis, top, Role::LegUpper, 0, 3, front, side);
      const int lo = B.bone(n + "_lower", up, mid, Role::LegLower, 1, 3, front, side);
      const int ft = B.bone(n + "_foot", lo, low, Role::LegFoot, 2, 3, front, side);
      B.capsule(up, top, mid, std::max(q.leg_r * (front ? 1.35 : 1.6), 0.45 * r), q.leg_r * 0.95);
      B.capsule(lo, mid, low, q.leg_r * 0.95, q.leg_r * 0.7);
      B.capsule(ft, low, toe, q.leg_r * 0.7, foot_r);
    }
  // Neck and head.
  const V3 n0(xs + 0.05 * q.r_chest, yb + 0.35 * q.r_chest, 0);
  const V3 ndir(std::cos(q.neck_angle), std::sin(q.neck_angle), 0);
  const V3 n1 = n0 + q.neck_len * ndir;
  const int neck = B.bone("neck", chest, n0, Role::Neck);
  B.capsule(neck, n0, n1, q.neck_r, std::min(q.neck_r, 0.85 * q.head_r));
  const int head = B.bone("head", neck, n1, Role::Head);
  const V3 hc = n1 + q.head_r * V3(0.35, 0.2, 0);
  head_parts(B, head, hc, q.head_r, q.snout_len, q.snout_angle, q.snout_r, q.ear_len, q.ear_r, q.floppy_ears);
  // Tail.
  tail_chain(B, pelvis, V3(xh - 0.5 * q.r_hind, yb + 0.35 * q.r_hind, 0), q.tail_len, q.tail_angle, q.tail_curve,
             q.tail_r0, q.tail_r1, 4);
  BodyPlan plan = std::move(B.plan());
  plan.scale = q.L + q.r_hind + q.r_chest;
  plan.leg_length = q.leg_h;
  plan.blend = 0.35 * std::min(q.r_hind, q.r_chest);
  return plan;
}

QuadrupedParams draw_quadruped(const std::string& kind, Rng& g) {
  QuadrupedParams q{};
  if (kind == "dog") {
    q.L = g.uniform(0.72, 0.92), q.r_hind = g.uniform(0.12, 0.15), q.r_chest = g.uniform(0.15, 0.19);
    q.leg_h = g.uniform(0.42, 0.56), q.leg_r = g.uniform(0.042, 0.056);
    q.neck_len = g.uniform(0.2, 0.3), q.neck_angle = deg(g.uniform(40, 58)), q.neck_r = g.uniform(0.085, 0.105);
    q.head_r = g.uniform(0.1, 0.125), q.snout_len = g.uniform(0.09, 0.16), q.snout_angle = deg(g.uniform(5, 22));
    q.snout_r = g.uniform(0.85, 1.05), q.floppy_ears = g.uniform() < 0.4, q.ear_len = g.uniform(0.08, 0.13);
    q.ear_r = g.uniform(0.03, 0.04);
    q.tail_len = g.uniform(0.32, 0.5), q.tail_angle = deg(g.uniform(10, 40)), q.tail_curve = deg(g.uniform(-5, 15));
    q.tail_r0 = g.uniform(0.035, 0.045), q.tail_r1 = 0.022;
  } else if (kind == "horse") {
    q.L = g.uniform(0.95, 1.15), q.r_hind = g.uniform(0.17, 0.2), q.r_chest = g.uniform(0.19, 0.23);
    q.leg_h = g.uniform(0.78, 0.95), q.leg_r = g.uniform(0.048, 0.06);
    q.neck_len = g.uniform(0.42, 0.55), q.neck_angle = deg(g.uniform(52, 64)), q.neck_r = g.uniform(0.11, 0.13);
    q.head_r = g.uniform(0.085, 0.1), q.snout_len = g.uniform(0.22, 0.3), q.snout_angle = deg(g.uniform(40, 55));
    q.snout_r = g.uniform(1.15, 1.3), q.floppy_ears = false, q.ear_len = g.uniform(0.07, 0.09);
    q.ear_r = g.uniform(0.028, 0.034);
    q.tail_len = g.uniform(0.38, 0.5), q.tail_angle = deg(g.uniform(-40, -20)), q.tail_curve = deg(g.uniform(-15, -8));
    q.tail_r0 = g.uniform(0.045, 0.055), q.tail_r1 = 0.035;
  } else if (kind == "dachshund") {
    q.L = g.uniform(0.95, 1.15), q.r_hind = g.uniform(0.11, 0.13), q.r_chest = g.uniform(0.13, 0.15);
    q.leg_h = g.uniform(0.2, 0.26), q.leg_r = g.uniform(0.042, 0.052);
    q.neck_len = g.uniform(0.14, 0.2), q.neck_angle = deg(g.uniform(32, 45)), q.neck_r = g.uniform(0.08, 0.095);
    q.head_r = g.uniform(0.095, 0.11), q.snout_len = g.uniform(0.14, 0.19), q.snout_angle = deg(g.uniform(5, 15));
    q.snout_r = g.uniform(0.8, 0.95), q.floppy_ears = true, q.ear_len = g.uniform(0.1, 0.13);
    q.ear_r = g.uniform(0.032, 0.04);
    q.tail_len = g.uniform(0.28, 0.4), q.tail_angle = deg(g.uniform(0, 20)), q.tail_curve = deg(g.uniform(-5, 8));
    q.tail_r0 = g.uniform(0.032, 0.04), q.tail_r1 = 0.02;
  } else {  // bear
    q.L = g.uniform(0.66, 0.8), q.r_hind = g.uniform(0.19, 0.22), q.r_chest = g.uniform(0.21, 0.25);
    q.leg_h = g.uniform(0.46, 0.56), q.leg_r = g.uniform(0.075, 0.09);
    q.neck_len = g.uniform(0.2, 0.26), q.neck_angle = deg(g.uniform(2, 16)), q.neck_r = g.uniform(0.12, 0.14);
    q.head_r = g.uniform(0.13, 0.15), q.snout_len = g.uniform(0.1, 0.14), q.snout_angle = deg(g.uniform(12, 24));
    q.snout_r = g.uniform(1.0, 1.15), q.floppy_ears = false, q.ear_len = g.uniform(0.035, 0.05);
    q.ear_r = g.uniform(0.04, 0.05);
    q.tail_len = g.uniform(0.08, 0.12), q.tail_angle = deg(g.uniform(5, 25)), q.tail_curve = 0;
    q.tail_r0 = g.uniform(0.05, 0.06), q.tail_r1 = 0.04;
  }
  return q;
}

// A two-legged, bird- or raptor-like animal: tilted body, long tail for balance, long neck,
// beaked head, short arms.
BodyPlan build_biped(Rng& g) {
  Builder B("biped");
  const double H = g.uniform(0.5, 0.66), len = g.uniform(0.45, 0.6), r = g.uniform(0.13, 0.17);
  const double tilt = deg(g.uniform(8, 25)), leg_r = g.uniform(0.045, 0.06);
  const V3 hip(0, H, 0);
  const V3 u(std::cos(tilt), std::sin(tilt), 0);
  const int pelvis = B.bone("pelvis", -1, hip, Role::Root);
  const int chest = B.bone("chest", pelvis, hip + 0.15 * len * u, Role::Chest);
  B.capsule(pelvis, hip - 0.3 * len * u, hip + 0.15 * len * u, 0.92 * r, r);
  B.capsule(chest, hip + 0.15 * len * u, hip + 0.7 * len * u, r, 0.8 * r);
  for (int side : {-1, 1}) {
    const double foot_r = 0.7 * leg_r;
    const V3 top(0.02, H - 0.25 * r, side * 0.55 * r);
    const double D = top.y() - foot_r;
    const V3 knee(top.x() + 0.16 * D, top.y() - 0.36 * D, top.z());
    const V3 ankle(top.x() - 0.1 * D, foot_r + 0.3 * D, top.z());
    const V3 heel(top.x() - 0.02 * D, foot_r, top.z());
    const V3 toe(heel.x() + 0.28 * D, foot_r, top.z());
    const std::string n = std::string("h") + (side < 0 ? "l" : "r");
    const int up = B.bone(n + "_upper", pelvis, top, Role::LegUpper, 0, 3, false, side);
    const int lo = B.bone(n + "_lower", up, knee, Role::LegLower, 1, 3, false, side);
    const int ft = B.bone(n + "_foot", lo, ankle, Role::LegFoot, 2, 3, false, side);
    B.capsule(up, top, knee, 1.9 * leg_r, 1.0 * leg_r);
    B.capsule(lo, knee, ankle, 1.0 * leg_r, 0.7 * leg_r);
    B.capsule(ft, ankle, heel, 0.7 * leg_r, foot_r);
    B.capsule(ft, heel, toe, foot_r, 0.75 * foot_r);
    // Short arms (or folded wings) from the chest.
    const V3 sh = hip + 0.55 * len * u + V3(0, -0.2 * r, side * 0.7 * r);
    const double arm = g.uniform(0.12, 0.2);
    const int a = B.bone(std::string("arm_") + (side < 0 ? "l" : "r"), chest, sh, Role::Arm, 0, 1, true, side);
    B.capsule(a, sh, sh + arm * V3(0.35, -0.8, 0.25 * side).normalized(), 0.032, 0.024);
  }
  const V3 n0 = hip + 0.62 * len * u + V3(0, 0.3 * r, 0);
  const double na = deg(g.uniform(58, 80)), nl = g.uniform(0.22, 0.36);
  const V3 n1 = n0 + nl * V3(std::cos(na), std::sin(na), 0);
  const int neck = B.bone("neck", chest, n0, Role::Neck);
  const double head_r = g.uniform(0.075, 0.095);
  B.capsule(neck, n0, n1, 0.6 * r, 0.75 * head_r);
  const int head = B.bone("head", neck, n1, Role::Head);
  const V3 hc = n1 + head_r * V3(0.4, 0.3, 0);
  head_parts(B, head, hc, head_r, g.uniform(0.08, 0.16), deg(g.uniform(-5, 15)), g.uniform(0.6, 0.8), 0.0,
             0.0, false);
  tail_chain(B, pelvis, hip - 0.28 * len * u, g.uniform(0.5, 0.75), deg(g.uniform(-5, 12)), deg(g.uniform(-6, 4)),
             0.8 * r, 0.022, 4);
  BodyPlan plan = std::move(B.plan());
  // Drop the zero-length ears head_parts made (a beaked head has none).
  plan.parts.erase(std::remove_if(plan.parts.begin(), plan.parts.end(),
                                  [](const Primitive& p) { return p.kind == Primitive::Capsule && p.ra <= 0; }),
                   plan.parts.end());
  plan.scale = 1.2;
  plan.leg_length = H;
  plan.blend = 0.35 * r;
  return plan;
}

// A snake: a tapering chain of segments lying on the ground in a gentle S, head at +x.
BodyPlan build_snake(Rng& g) {
  Builder B("snake");
  const int n = 10;
  const double Ls = g.uniform(1.3, 1.7), rmax = g.uniform(0.075, 0.095), bend = g.uniform(0.06, 0.15);
  const double phase = g.uniform(0, 2 * kPi), head_r = rmax * g.uniform(1.15, 1.35);
  std::vector<V3> P(n + 1);
  std::vector<double> R(n + 1);
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;  // 0 head .. 1 tail tip
    const double prof = t < 0.08 ? 0.8 + 2.5 * t : t < 0.55 ? 1.0 : 1.0 - 0.78 * (t - 0.55) / 0.45;
    R[i] = rmax * prof;
    P[i] = V3(Ls * (0.5 - t), R[i], bend * std::sin(phase + 2.2 * kPi * t) * std::min(1.0, 3 * t));
  }
  const int mid = n / 2;
  std::vector<int> id(n, -1);
  id[mid] = B.bone("spine" + std::to_string(mid), -1, 0.5 * (P[mid] + P[mid + 1]), Role::Root, mid, n);
  for (int i = mid - 1; i >= 0; --i) id[i] = B.bone("spine" + std::to_string(i), id[i + 1], P[i + 1], Role::Spine, i, n);
  for (int i = mid + 1; i < n; ++i) id[i] = B.bone("spine" + std::to_string(i), id[i - 1], P[i], Role::Spine, i, n);
  for (int i = 0; i < n; ++i) B.capsule(id[i], P[i], P[i + 1], R[i], R[i + 1]);
  const V3 fwd = (P[0] - P[1]).normalized();
  B.ellipsoid(id[0], P[0] + 0.6 * head_r * fwd + V3(0, 0.1 * head_r, 0), V3(1.6, 0.75, 1.05) * head_r);
  BodyPlan plan = std::move(B.plan());
  plan.bones[id[mid]].role = Role::Root;
  plan.scale = Ls;
  plan.leg_length = 0;
  plan.blend = 0.5 * rmax;
  return plan;
}

}  // namespace

int BodyPlan::find(const std::string& name) const {
  for (size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == name) return static_cast<int>(i);
  return -1;
}

const std::vector<std::string>& body_plan_kinds() {
  static const std::vector<std::string> kinds = {"dog", "horse", "biped", "dachshund", "snake", "bear"};
  return kinds;
}

BodyPlan make_body_plan(const std::string& kind, Rng& rng) {
  if (kind == "dog" || kind == "horse" || kind == "dachshund" || kind == "bear")
    return build_quadruped(kind, draw_quadruped(kind, rng));
  if (kind == "biped") return build_biped(rng);
  if (kind == "snake") return build_snake(rng);
  throw UsageError("unknown body plan '" + kind + "'", "use dog, horse, biped, dachshund, snake or bear");
}

double part_distance(const Primitive& p, const Eigen::Vector3d& x, double min_radius) {
  if (p.kind == Primitive::Ellipsoid) {
    const V3 r = p.radii.cwiseMax(min_radius);
    const V3 q = x - p.center;
    const double k0 = q.cwiseQuotient(r).norm();
    const double k1 = q.cwiseQuotient(r.cwiseProduct(r)).norm();
    if (k1 < 1e-12) return -r.minCoeff();
    return k0 * (k0 - 1.0) / k1;
  }
  const V3 ba = p.b - p.a;
  const double len2 = ba.squaredNorm();
  const double h = len2 > 0 ? std::clamp((x - p.a).dot(ba) / len2, 0.0, 1.0) : 0.0;
  const double r = std::max(min_radius, p.ra + (p.rb - p.ra) * h);
  return (x - p.a - h * ba).norm() - r;
}

double body_distance(const BodyPlan& plan, const Eigen::Vector3d& x, double min_radius) {
  // Polynomial smooth minimum (Quilez); k = blend radius.
  const double k = plan.blend;
  double d = 1e30;
  for (const Primitive& p : plan.parts) {
    const double b = part_distance(p, x, min_radius);
    if (d > 1e29) {
      d = b;
      continue;
    }
    const double h = std::max(k - std::abs(d - b), 0.0) / k;
    d = std::min(d, b) - h * h * k * 0.25;
  }
  return d;
}

}  // namespace dnf::synth
