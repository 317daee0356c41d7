// Topology reports on closed, open, non-manifold and multi-component meshes.
#include <gtest/gtest.h>

#include "common/geometry/topology.hpp"
#include "tests/unit/test_util.hpp"

namespace dnf::geometry {
namespace {

TEST(Topology, ClosedFixturesAreClosedManifoldOrientedSingleComponents) {
  for (const Mesh& m : {test::make_sphere(1, 2), test::make_box(1, 2, 3), test::make_torus(1, 0.3f, 16, 8),
                        test::make_capsule(0.3f, 0.5f, 12)}) {
    const Topology t = analyze(m);
    EXPECT_TRUE(t.closed());
    EXPECT_TRUE(t.manifold());
    EXPECT_TRUE(t.oriented());
    EXPECT_EQ(t.components, 1);
  }
  EXPECT_EQ(analyze(test::make_sphere(1, 2)).euler(), 2);
  EXPECT_EQ(analyze(test::make_torus(1, 0.3f, 16, 8)).euler(), 0);
}

TEST(Topology, DetectsHolesFlipsExtraComponentsAndNonManifoldVertices) {
  Mesh m = test::make_sphere(1, 1);
  Mesh holed = m;
  holed.faces.pop_back();
  Topology t = analyze(holed);
  EXPECT_FALSE(t.closed());
  EXPECT_EQ(t.boundary_edges, 3);

  Mesh flipped = m;
  std::swap(flipped.faces[0][1], flipped.faces[0][2]);
  t = analyze(flipped);
  EXPECT_TRUE(t.closed());
  EXPECT_FALSE(t.oriented());
  EXPECT_EQ(t.misoriented_edges, 3);

  // Two boxes sharing only one vertex: closed edges, but a pinched (non-manifold) vertex.
  Mesh two = test::make_box(1, 1, 1);
  const Mesh b = test::make_box(1, 1, 1);
  const int32_t base = static_cast<int32_t>(two.vertices.size());
  for (auto v : b.vertices) two.vertices.push_back({v[0] + 2, v[1] + 2, v[2] + 2});
  for (auto f : b.faces) {
    Tri g = {f[0] + base, f[1] + base, f[2] + base};
    for (auto& k : g)
      if (k == base) k = 7;  // vertex 0 of the second box is vertex 7 (+1,+1,+1) of the first
    two.faces.push_back(g);
  }
  t = analyze(two);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.nonmanifold_vertices, 1);
  EXPECT_FALSE(t.manifold());
  EXPECT_EQ(t.unreferenced_vertices, 1);

  Mesh apart = test::make_box(1, 1, 1);
  for (auto v : b.vertices) apart.vertices.push_back({v[0] + 5, v[1], v[2]});
  for (auto f : b.faces) apart.faces.push_back({f[0] + 8, f[1] + 8, f[2] + 8});
  EXPECT_EQ(analyze(apart).components, 2);
}

}  // namespace
}  // namespace dnf::geometry
