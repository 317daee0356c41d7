// Small-component removal keeps the big piece intact and renumbers vertices consistently.
#include <gtest/gtest.h>

#include "common/geometry/topology.hpp"
#include "common/meshing/components.hpp"
#include "tests/unit/test_util.hpp"

namespace dnf::meshing {
namespace {

Mesh with_floaters() {
  Mesh m = test::make_sphere(0.5f, 3);  // 1280 faces
  for (int k = 0; k < 2; ++k) {
    const Mesh b = test::make_box(0.02f, 0.02f, 0.02f);  // 12 faces each
    const int32_t base = static_cast<int32_t>(m.vertices.size());
    for (auto v : b.vertices) m.vertices.push_back({v[0] + 0.8f + k * 0.1f, v[1], v[2]});
    for (auto f : b.faces) m.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
  }
  return m;
}

TEST(Components, DropsOnlyPiecesBelowTheFraction) {
  Mesh m = with_floaters();
  const Mesh sphere = test::make_sphere(0.5f, 3);
  EXPECT_EQ(geometry::analyze(m).components, 3);
  EXPECT_EQ(drop_small_components(m, 0.02), 24);
  const auto t = geometry::analyze(m);
  EXPECT_EQ(t.components, 1);
  EXPECT_TRUE(t.closed());
  EXPECT_EQ(t.unreferenced_vertices, 0);
  EXPECT_EQ(m.faces, sphere.faces);
  EXPECT_EQ(m.vertices, sphere.vertices);

  Mesh keep = with_floaters();
  EXPECT_EQ(drop_small_components(keep, 0.0), 0);
  EXPECT_EQ(drop_small_components(keep, 0.005), 0);  // 12 faces >= 0.005 x 1280
  EXPECT_EQ(geometry::analyze(keep).components, 3);
}

}  // namespace
}  // namespace dnf::meshing
