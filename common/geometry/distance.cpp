// CGAL AABB-tree distance queries (see distance.hpp). CGAL stays inside this file: its headers
// are heavy to compile.
#include "common/geometry/distance.hpp"

#include <cmath>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include "common/io/error.hpp"

namespace dnf::geometry {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Iterator>;
using Traits = CGAL::AABB_traits<Kernel, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

}  // namespace

struct MeshDistance::Impl {
  std::vector<Triangle> triangles;
  std::vector<int32_t> ids;     // original triangle id of each kept triangle
  std::vector<int32_t> kept;    // index among the kept triangles of each input triangle (-1: degenerate)
  Tree tree;
};

MeshDistance::MeshDistance(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces)
    : impl_(std::make_unique<Impl>()) {
  auto& im = *impl_;
  im.triangles.reserve(faces.size());
  im.ids.reserve(faces.size());
  im.kept.assign(faces.size(), -1);
  auto point = [&](int32_t i) { return Point(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]); };
  for (size_t i = 0; i < faces.size(); ++i) {
    Triangle t(point(faces[i][0]), point(faces[i][1]), point(faces[i][2]));
    if (t.is_degenerate()) continue;
    im.kept[i] = static_cast<int32_t>(im.triangles.size());
    im.triangles.push_back(t);
    im.ids.push_back(static_cast<int32_t>(i));
  }
  if (im.triangles.empty()) throw InputError("mesh has no non-degenerate triangles", "");
  im.tree.insert(im.triangles.cbegin(), im.triangles.cend());
  im.tree.build();
  im.tree.accelerate_distance_queries();
  // The search structure behind accelerated queries may be built lazily: force it now, before
  // any parallel use.
  (void)im.tree.closest_point(Point(0, 0, 0));
}

MeshDistance::~MeshDistance() = default;

ClosestPoint MeshDistance::closest(const std::array<double, 3>& p) const { return closest(p, -1); }

ClosestPoint MeshDistance::closest(const std::array<double, 3>& p, int32_t hint_triangle) const {
  const Point q(p[0], p[1], p[2]);
  const auto& im = *impl_;
  const int32_t k = hint_triangle >= 0 && hint_triangle < static_cast<int32_t>(im.kept.size()) ? im.kept[hint_triangle] : -1;
  const auto hit = k >= 0 ? im.tree.closest_point_and_primitive(q, {im.triangles[k].vertex(0), im.triangles.cbegin() + k})
                          : im.tree.closest_point_and_primitive(q);
  ClosestPoint c;
  c.point = {hit.first.x(), hit.first.y(), hit.first.z()};
  c.distance = std::sqrt(CGAL::squared_distance(q, hit.first));
  c.triangle = impl_->ids[static_cast<size_t>(hit.second - impl_->triangles.cbegin())];
  return c;
}

}  // namespace dnf::geometry
