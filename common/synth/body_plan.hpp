// Animal body plans: a skeleton (bones with rest-pose joints and roles) and the soft body
// around it (tapered capsules and ellipsoids, each carried by one bone), with the proportions
// of each identity drawn from the plan's ranges. World frame: x forward, y up, z to the
// animal's right; the feet stand on y = 0.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/io/random.hpp"

namespace dnf::synth {

inline constexpr double kPi = 3.14159265358979323846;

enum class Role { Root, Chest, Neck, Head, Tail, LegUpper, LegLower, LegFoot, Arm, Spine };

struct Bone {
  std::string name;
  int parent = -1;          // -1 for the root (bone 0)
  Eigen::Vector3d joint = Eigen::Vector3d::Zero();  // rest-pose pivot
  Role role = Role::Root;
  int chain = 0;            // position in its chain (tail: 0 at the base; snake spine: 0 at the head)
  int chain_length = 1;
  bool front = false;       // legs: front (true) or hind
  int side = 0;             // legs/arms: -1 left, +1 right
};

struct Primitive {
  enum Kind { Capsule, Ellipsoid } kind = Capsule;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // capsule: ends (radius ra at a, rb at b)
  double ra = 0, rb = 0;
  Eigen::Vector3d center = Eigen::Vector3d::Zero(), radii = Eigen::Vector3d::Zero();  // ellipsoid (axis aligned)
  int bone = 0;
};

struct BodyPlan {
  std::string kind;            // dog, horse, dachshund, bear, biped, snake
  std::vector<Bone> bones;
  std::vector<Primitive> parts;
  double blend = 0.04;         // smooth-union radius
  double scale = 1.0;          // body length, for sizes relative to the animal
  double leg_length = 0.0;     // hip height above the ground (0 for the snake)
  int find(const std::string& name) const;  // bone index or -1
};

const std::vector<std::string>& body_plan_kinds();
// Throws UsageError for an unknown kind.
BodyPlan make_body_plan(const std::string& kind, Rng& rng);

// Signed distance of one part (approximate for tapered capsules and ellipsoids, exact at the
// surface), and of the smooth union of all parts. `min_radius` thickens thin parts so the
// mesher can resolve them.
double part_distance(const Primitive& p, const Eigen::Vector3d& x, double min_radius = 0);
double body_distance(const BodyPlan& plan, const Eigen::Vector3d& x, double min_radius = 0);

}  // namespace dnf::synth
