// Body meshing (see mesher.hpp).
#include "common/synth/mesher.hpp"

#include "common/geometry/level_set.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include <openvdb/openvdb.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <tbb/parallel_for.h>

#include "common/geometry/topology.hpp"
#include "common/io/error.hpp"

namespace dnf::synth {

namespace {
void init_vdb() {
  static const bool once = [] {
    openvdb::initialize();
    return true;
  }();
  (void)once;
}
}  // namespace

double signed_volume(const Mesh& m) {
  double v = 0;
  for (const Tri& t : m.faces) {
    const auto &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    v += (double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) - double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
          double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0]));
  }
  return v / 6.0;
}

int64_t keep_largest_component(Mesh& m) {
  int64_t count = 0;
  const std::vector<int32_t> label = geometry::face_components(m.faces, m.num_vertices(), &count);
  if (count <= 1) return 0;
  std::vector<int64_t> size(count, 0);
  for (int32_t l : label) ++size[l];
  const int32_t best = static_cast<int32_t>(std::max_element(size.begin(), size.end()) - size.begin());
  std::vector<Tri> faces;
  for (size_t i = 0; i < m.faces.size(); ++i)
    if (label[i] == best) faces.push_back(m.faces[i]);
  std::vector<int32_t> remap(m.vertices.size(), -1);
  std::vector<Vec3f> verts;
  for (Tri& t : faces)
    for (int32_t& v : t) {
      if (remap[v] < 0) remap[v] = static_cast<int32_t>(verts.size()), verts.push_back(m.vertices[v]);
      v = remap[v];
    }
  m.vertices = std::move(verts);
  m.faces = std::move(faces);
  return count - 1;
}

void canonicalize(Mesh& m) {
  std::vector<int32_t> order(m.vertices.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
    const auto &p = m.vertices[a], &q = m.vertices[b];
    if (p != q) return p < q;
    return a < b;
  });
  std::vector<int32_t> rank(order.size());
  std::vector<Vec3f> verts(order.size());
  for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<int32_t>(i), verts[i] = m.vertices[order[i]];
  for (Tri& t : m.faces) {
    for (int32_t& v : t) v = rank[v];
    // Rotate so the smallest index comes first (winding unchanged).
    while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
  }
  std::sort(m.faces.begin(), m.faces.end());
  m.vertices = std::move(verts);
}

Mesh mesh_at_voxel_size(const BodyPlan& plan, double h) {
  init_vdb();
  // Bounding box of the parts, padded by the narrow band.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = Eigen::Vector3d::Constant(-1e30);
  const double min_r = 1.3 * h;
  for (const Primitive& p : plan.parts) {
    Eigen::Vector3d r;
    if (p.kind == Primitive::Ellipsoid) {
      r = p.radii.cwiseMax(min_r);
      lo = lo.cwiseMin(p.center - r), hi = hi.cwiseMax(p.center + r);
    } else {
      const double rr = std::max({p.ra, p.rb, min_r});
      lo = lo.cwiseMin(p.a.cwiseMin(p.b) - Eigen::Vector3d::Constant(rr));
      hi = hi.cwiseMax(p.a.cwiseMax(p.b) + Eigen::Vector3d::Constant(rr));
    }
  }
  const double band = 3.0 * h;
  const openvdb::Coord c0(static_cast<int>(std::floor((lo.x() - band) / h)), static_cast<int>(std::floor((lo.y() - band) / h)),
                          static_cast<int>(std::floor((lo.z() - band) / h)));
  const openvdb::Coord c1(static_cast<int>(std::ceil((hi.x() + band) / h)), static_cast<int>(std::ceil((hi.y() + band) / h)),
                          static_cast<int>(std::ceil((hi.z() + band) / h)));
  const int nx = c1.x() - c0.x() + 1, ny = c1.y() - c0.y() + 1, nz = c1.z() - c0.z() + 1;
  std::vector<float> dense(static_cast<size_t>(nx) * ny * nz);
  tbb::parallel_for(0, nx, [&](int i) {
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const Eigen::Vector3d x((c0.x() + i) * h, (c0.y() + j) * h, (c0.z() + k) * h);
        dense[(static_cast<size_t>(i) * ny + j) * nz + k] = static_cast<float>(body_distance(plan, x, min_r));
      }
  });
  auto grid = openvdb::FloatGrid::create(static_cast<float>(band));
  grid->setTransform(openvdb::math::Transform::createLinearTransform(h));
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  {
    auto acc = grid->getAccessor();
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j)
        for (int k = 0; k < nz; ++k) {
          const float d = dense[(static_cast<size_t>(i) * ny + j) * nz + k];
          if (std::abs(d) < band) acc.setValue(openvdb::Coord(c0.x() + i, c0.y() + j, c0.z() + k), d);
        }
  }
  openvdb::tools::signedFloodFill(grid->tree());
  // An empty level set (a plan outside the grid) is not a surface to keep: an empty mesh.
  try {
    return geometry::mesh_level_set(*grid);
  } catch (const InputError&) {
    return Mesh();
  }
}

Mesh mesh_body(const BodyPlan& plan, int64_t target, MeshingStats* stats) {
  // Calibrate the voxel size on a coarse pass: the vertex count scales like 1 / h^2.
  const double h0 = plan.scale / 48.0;
  const Mesh coarse = mesh_at_voxel_size(plan, h0);
  double h = h0 * std::sqrt(static_cast<double>(std::max<size_t>(coarse.vertices.size(), 1)) / std::max<int64_t>(target, 100));
  for (int attempt = 1; attempt <= 4; ++attempt, h *= 0.9) {
    Mesh m = mesh_at_voxel_size(plan, h);
    const int64_t dropped = keep_largest_component(m);
    // Drop vertices the quads never used (volumeToMesh can leave a few).
    {
      std::vector<int32_t> remap(m.vertices.size(), -1);
      std::vector<Vec3f> verts;
      for (Tri& t : m.faces)
        for (int32_t& v : t) {
          if (remap[v] < 0) remap[v] = static_cast<int32_t>(verts.size()), verts.push_back(m.vertices[v]);
          v = remap[v];
        }
      m.vertices = std::move(verts);
    }
    const auto topo = geometry::analyze(m);
    if (topo.closed() && topo.manifold() && topo.oriented() && topo.components == 1) {
      canonicalize(m);
      if (stats) stats->voxel_size = h, stats->attempts = attempt, stats->dropped_components = dropped;
      return m;
    }
  }
  throw Failure("could not mesh body plan '" + plan.kind + "' into a closed 2-manifold (last voxel size " +
                std::to_string(h) + ")");
}

}  // namespace dnf::synth
