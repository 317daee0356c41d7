// Body plans and their meshes: closed, 2-manifold, one component, outward, the asked-for size.
#include <gtest/gtest.h>

#include "common/io/error.hpp"

#include <cmath>

#include "common/geometry/topology.hpp"
#include "common/synth/body_plan.hpp"
#include "common/synth/mesher.hpp"

using namespace dnf::synth;
using dnf::Rng;

TEST(SynthBodyPlan, CapsuleAndEllipsoidDistancesMatchClosedForms) {
  Primitive c;
  c.kind = Primitive::Capsule;
  c.a = {0, 0, 0}, c.b = {1, 0, 0}, c.ra = c.rb = 0.25;
  EXPECT_NEAR(part_distance(c, {0.5, 1.0, 0}), 0.75, 1e-12);   // beside the segment
  EXPECT_NEAR(part_distance(c, {2.0, 0, 0}), 0.75, 1e-12);     // beyond the end cap
  EXPECT_NEAR(part_distance(c, {0.5, 0, 0}), -0.25, 1e-12);    // on the axis
  Primitive e;
  e.kind = Primitive::Ellipsoid;
  e.center = {1, 2, 3}, e.radii = {0.5, 0.5, 0.5};
  EXPECT_NEAR(part_distance(e, {1, 2, 4}), 0.5, 1e-12);  // a sphere: exact
  e.radii = {1.0, 0.5, 0.25};
  EXPECT_NEAR(part_distance(e, {2, 2, 3}), 0.0, 1e-12);  // on the surface along each axis
  EXPECT_NEAR(part_distance(e, {1, 2.5, 3}), 0.0, 1e-12);
  EXPECT_LT(part_distance(e, {1, 2, 3}), 0);
  // min_radius thickens thin parts.
  c.ra = c.rb = 0.01;
  EXPECT_NEAR(part_distance(c, {0.5, 1.0, 0}, 0.1), 0.9, 1e-12);
}

TEST(SynthBodyPlan, EveryPlanHasLegsHeadTailWhereItShould) {
  for (const auto& kind : body_plan_kinds()) {
    Rng rng(7);
    const BodyPlan p = make_body_plan(kind, rng);
    int legs = 0, tails = 0, heads = 0;
    for (const auto& b : p.bones) {
      legs += b.role == Role::LegUpper;
      tails += b.role == Role::Tail;
      heads += b.role == Role::Head;
      if (&b != &p.bones[0]) {
        EXPECT_GE(b.parent, 0) << kind << " " << b.name;
      }
      EXPECT_LT(b.parent, static_cast<int>(&b - &p.bones[0])) << "parents come first: " << b.name;
    }
    if (kind == "snake") {
      EXPECT_EQ(legs, 0);
    } else {
      EXPECT_EQ(legs, kind == "biped" ? 2 : 4) << kind;
      EXPECT_EQ(heads, 1) << kind;
      EXPECT_EQ(tails, 4) << kind;
    }
    // Every bone carries at least one part (it gets skinning weight).
    for (size_t b = 0; b < p.bones.size(); ++b) {
      bool has = false;
      for (const auto& part : p.parts) has |= part.bone == static_cast<int>(b);
      EXPECT_TRUE(has) << kind << " bone " << p.bones[b].name;
    }
  }
  Rng rng(1);
  EXPECT_THROW(make_body_plan("unicorn", rng), dnf::UsageError);
}

TEST(SynthMesher, EveryPlanMeshesToOneClosedOutwardManifold) {
  for (const auto& kind : body_plan_kinds())
    for (uint64_t seed : {1u, 2u}) {
      Rng rng(seed);
      const BodyPlan p = make_body_plan(kind, rng);
      MeshingStats st;
      const dnf::Mesh m = mesh_body(p, 2500, &st);
      const auto t = dnf::geometry::analyze(m);
      EXPECT_TRUE(t.closed()) << kind;
      EXPECT_TRUE(t.manifold()) << kind;
      EXPECT_TRUE(t.oriented()) << kind;
      EXPECT_EQ(t.components, 1) << kind;
      EXPECT_EQ(t.unreferenced_vertices, 0) << kind;
      EXPECT_GT(signed_volume(m), 0) << kind;
      EXPECT_GT(m.num_vertices(), 1500) << kind;
      EXPECT_LT(m.num_vertices(), 4000) << kind;
      // Feet (or belly) on the ground: the lowest point is near y = 0.
      float lo = 1e9f;
      for (const auto& v : m.vertices) lo = std::min(lo, v[1]);
      EXPECT_NEAR(lo, 0.0, 2.5 * st.voxel_size) << kind;
    }
}

TEST(SynthMesher, CanonicalOrderIsIndependentOfInputOrder) {
  dnf::Mesh a;
  a.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  a.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  dnf::Mesh b;  // the same tetrahedron, vertices and faces permuted
  b.vertices = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, {0, 0, 0}};
  b.faces = {{2, 1, 0}, {3, 0, 1}, {3, 2, 0}, {3, 1, 2}};
  canonicalize(a);
  canonicalize(b);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_GT(signed_volume(a), 0);
  EXPECT_NEAR(signed_volume(a), 1.0 / 6.0, 1e-9);
}

TEST(SynthMesher, KeepLargestComponentDropsTheSmallOnes) {
  dnf::Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {5, 5, 5}, {6, 5, 5}, {5, 6, 5}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {4, 5, 6}};
  EXPECT_EQ(keep_largest_component(m), 1);
  EXPECT_EQ(m.num_faces(), 4);
  EXPECT_EQ(m.num_vertices(), 4);
}
