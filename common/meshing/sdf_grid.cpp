// Sparse and dense evaluation of a field into an OpenVDB level set, and its mesh (see sdf_grid.hpp).
#include "common/meshing/sdf_grid.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>

#include "common/cli/program.hpp"
#include "common/io/error.hpp"

namespace dnf::meshing {

namespace {

void init_openvdb() {
  static const bool once = [] {
    openvdb::initialize();
    return true;
  }();
  (void)once;
}

// Collects nodes, calls the field in batches and stores the values as active voxels.
class BatchEvaluator {
 public:
  BatchEvaluator(const SdfFunction& f, int64_t batch, double h, openvdb::FloatGrid& g)
      : f_(f), batch_(std::max<int64_t>(batch, 1)), h_(h), acc_(g.getAccessor()) {
    xyz_.reserve(3 * batch_);
    ijk_.reserve(batch_);
  }
  void add(int i, int j, int k) {
    ijk_.emplace_back(i, j, k);
    xyz_.push_back(static_cast<float>(-1.0 + i * h_));
    xyz_.push_back(static_cast<float>(-1.0 + j * h_));
    xyz_.push_back(static_cast<float>(-1.0 + k * h_));
    if (static_cast<int64_t>(ijk_.size()) >= batch_) flush();
  }
  void flush() {
    if (ijk_.empty()) return;
    const int64_t n = static_cast<int64_t>(ijk_.size());
    values_.assign(n, 0.0f);
    f_(xyz_.data(), n, values_.data());
    for (int64_t p = 0; p < n; ++p) {
      const float v = values_[p];
      if (!std::isfinite(v)) throw Failure("the field returned a non-finite value at grid node (" +
                                           std::to_string(ijk_[p].x()) + ", " + std::to_string(ijk_[p].y()) +
                                           ", " + std::to_string(ijk_[p].z()) + ")");
      acc_.setValue(ijk_[p], v);
      (v < 0 ? negative_ : positive_) = true;
    }
    count_ += n;
    ijk_.clear();
    xyz_.clear();
  }
  int64_t count() const { return count_; }
  bool has_crossing() const { return negative_ && positive_; }

 private:
  const SdfFunction& f_;
  int64_t batch_;
  double h_;
  openvdb::FloatGrid::Accessor acc_;
  std::vector<float> xyz_, values_;
  std::vector<openvdb::Coord> ijk_;
  int64_t count_ = 0;
  bool negative_ = false, positive_ = false;
};

double refine_bound(double h, int stride, double safety) {
  return safety * (0.5 * std::sqrt(3.0) * stride * h + 3.0 * h);
}

}  // namespace

int effective_stride(const GridOptions& opt) {
  if (!opt.sparse) return 1;
  if (opt.coarse_stride > 0) return opt.coarse_stride;
  const double h = 2.0 / std::max(opt.resolution - 1, 1);
  for (int s : {8, 4, 2})
    if (opt.resolution > 2 * s && refine_bound(h, s, opt.safety) <= opt.max_threshold) return s;
  return 1;
}

SdfGrid evaluate_sdf(const SdfFunction& field, const GridOptions& opt) {
  init_openvdb();
  const double t0 = cli::now_seconds();
  const int N = opt.resolution;
  if (N < 2) throw UsageError("grid resolution must be at least 2 (got " + std::to_string(N) + ")");
  const double h = 2.0 / (N - 1);
  SdfGrid out;
  out.voxel_size = h;
  out.stats.dense_evaluations = static_cast<int64_t>(N) * N * N;

  // Every evaluated node, active, in index space.
  openvdb::FloatGrid::Ptr all = openvdb::FloatGrid::create(std::numeric_limits<float>::max());
  BatchEvaluator eval(field, opt.batch, h, *all);
  const int s = effective_stride(opt);
  out.stats.stride = s;
  if (s == 1 || N <= s + 1) {
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j)
        for (int k = 0; k < N; ++k) eval.add(i, j, k);
    eval.flush();
    out.stats.fine_evaluations = eval.count();
  } else {
    std::vector<int> cidx;
    for (int i = 0; i < N - 1; i += s) cidx.push_back(i);
    cidx.push_back(N - 1);
    const int nc = static_cast<int>(cidx.size());
    for (int a = 0; a < nc; ++a)
      for (int b = 0; b < nc; ++b)
        for (int c = 0; c < nc; ++c) eval.add(cidx[a], cidx[b], cidx[c]);
    eval.flush();
    out.stats.coarse_evaluations = eval.count();
    // Which fine nodes to evaluate: every node of a refined cell that is not a coarse node.
    std::vector<uint64_t> todo((static_cast<size_t>(N) * N * N + 63) / 64, 0);
    auto bit = [&](int i, int j, int k) { return (static_cast<size_t>(i) * N + j) * N + k; };
    auto acc = all->getConstAccessor();
    for (int a = 0; a + 1 < nc; ++a)
      for (int b = 0; b + 1 < nc; ++b)
        for (int c = 0; c + 1 < nc; ++c) {
          ++out.stats.coarse_cells;
          bool neg = false, pos = false;
          float mn = std::numeric_limits<float>::max();
          for (int corner = 0; corner < 8; ++corner) {
            const float v = acc.getValue(openvdb::Coord(cidx[a + (corner & 1)], cidx[b + ((corner >> 1) & 1)],
                                                        cidx[c + ((corner >> 2) & 1)]));
            (v < 0 ? neg : pos) = true;
            mn = std::min(mn, std::abs(v));
          }
          const double dx = (cidx[a + 1] - cidx[a]) * h, dy = (cidx[b + 1] - cidx[b]) * h,
                       dz = (cidx[c + 1] - cidx[c]) * h;
          const double threshold = opt.safety * (0.5 * std::sqrt(dx * dx + dy * dy + dz * dz) + 3.0 * h);
          if (!(neg && pos) && mn > threshold) continue;
          ++out.stats.refined_cells;
          for (int i = cidx[a]; i <= cidx[a + 1]; ++i)
            for (int j = cidx[b]; j <= cidx[b + 1]; ++j)
              for (int k = cidx[c]; k <= cidx[c + 1]; ++k) {
                const size_t q = bit(i, j, k);
                todo[q >> 6] |= uint64_t(1) << (q & 63);
              }
        }
    for (int a = 0; a < nc; ++a)
      for (int b = 0; b < nc; ++b)
        for (int c = 0; c < nc; ++c) {
          const size_t q = bit(cidx[a], cidx[b], cidx[c]);
          todo[q >> 6] &= ~(uint64_t(1) << (q & 63));
        }
    for (size_t w = 0; w < todo.size(); ++w)
      for (uint64_t m = todo[w]; m; m &= m - 1) {
        const size_t q = w * 64 + __builtin_ctzll(m);
        eval.add(static_cast<int>(q / (static_cast<size_t>(N) * N)), static_cast<int>((q / N) % N),
                 static_cast<int>(q % N));
      }
    eval.flush();
    out.stats.fine_evaluations = eval.count() - out.stats.coarse_evaluations;
  }
  out.stats.evaluations = eval.count();
  if (!eval.has_crossing())
    throw InputError("no surface: the field has no zero crossing on the grid", opt.where,
                     "the features may be far from anything the dictionary was trained on");

  // The narrow band: |value| < 3 voxels, or a sign change to an evaluated 6-neighbour.
  const float background = static_cast<float>(3.0 * h);
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(background);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(h));
  grid->transform().postTranslate(openvdb::Vec3d(-1.0, -1.0, -1.0));
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  grid->setName("sdf");
  {
    auto src = all->getConstAccessor();
    auto dst = grid->getAccessor();
    static const openvdb::Coord kSteps[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (auto it = all->cbeginValueOn(); it; ++it) {
      const openvdb::Coord ijk = it.getCoord();
      const float v = *it;
      bool keep = std::abs(v) < background;
      for (int d = 0; d < 6 && !keep; ++d) {
        float w;
        if (src.probeValue(ijk + kSteps[d], w) && ((w < 0) != (v < 0))) keep = true;
      }
      if (keep) dst.setValue(ijk, v);
    }
  }
  openvdb::tools::signedFloodFill(grid->tree());
  out.stats.active_voxels = static_cast<int64_t>(grid->activeVoxelCount());
  out.grid = grid;
  out.stats.seconds = cli::now_seconds() - t0;
  return out;
}

Mesh mesh_level_set(const openvdb::FloatGrid& grid, double iso, const std::string& where) {
  init_openvdb();
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(grid, points, triangles, quads, iso, 0.0, true);
  Mesh m;
  m.vertices.reserve(points.size());
  for (const auto& p : points) m.vertices.push_back({p.x(), p.y(), p.z()});
  m.faces.reserve(triangles.size() + 2 * quads.size());
  // volumeToMesh winds faces clockwise seen from outside for a negative-inside level set;
  // reversed here so normals point outward.
  for (const auto& t : triangles)
    m.faces.push_back({static_cast<int32_t>(t[0]), static_cast<int32_t>(t[2]), static_cast<int32_t>(t[1])});
  for (const auto& q : quads) {
    m.faces.push_back({static_cast<int32_t>(q[0]), static_cast<int32_t>(q[2]), static_cast<int32_t>(q[1])});
    m.faces.push_back({static_cast<int32_t>(q[0]), static_cast<int32_t>(q[3]), static_cast<int32_t>(q[2])});
  }
  if (m.faces.empty()) throw InputError("no surface: the level set has no zero crossing to mesh", where);
  return m;
}

}  // namespace dnf::meshing
