// Sparse and dense evaluation of a field into an OpenVDB level set, and its mesh (see sdf_grid.hpp).
#include "common/meshing/sdf_grid.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <openvdb/tools/SignedFloodFill.h>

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

double decision_bound(const GridOptions& opt) {
  const double h = 2.0 / std::max(opt.resolution - 1, 1);
  const int s = effective_stride(opt);
  return std::max(3.0 * h, s > 1 ? refine_bound(h, s, opt.safety) : 0.0);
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
    // Evaluated nodes, so no node is evaluated twice.
    std::vector<uint64_t> done((static_cast<size_t>(N) * N * N + 63) / 64, 0);
    auto visit = [&](int i, int j, int k) {
      const size_t q = (static_cast<size_t>(i) * N + j) * N + k;
      const uint64_t bit = uint64_t(1) << (q & 63);
      if (done[q >> 6] & bit) return;
      done[q >> 6] |= bit;
      eval.add(i, j, k);
    };
    struct Box {
      int lo[3], hi[3];
    };
    std::vector<Box> cells;
    for (int a = 0; a < nc; ++a)
      for (int b = 0; b < nc; ++b)
        for (int c = 0; c < nc; ++c) {
          visit(cidx[a], cidx[b], cidx[c]);
          if (a + 1 < nc && b + 1 < nc && c + 1 < nc)
            cells.push_back({{cidx[a], cidx[b], cidx[c]}, {cidx[a + 1], cidx[b + 1], cidx[c + 1]}});
        }
    eval.flush();
    out.stats.coarse_evaluations = eval.count();
    out.stats.coarse_cells = static_cast<int64_t>(cells.size());
    // Octree refinement: keep the cells the bound says may hold band nodes, split each in
    // halves per axis, evaluate the new corners; a node within the band of the surface stays
    // inside a kept cell at every level (its nearest corner is within half that cell's
    // diagonal), down to cells of one voxel whose corners are all evaluated.
    auto acc = all->getConstAccessor();
    bool top = true;
    while (!cells.empty()) {
      std::vector<Box> next;
      for (const Box& box : cells) {
        bool neg = false, pos = false;
        float mn = std::numeric_limits<float>::max();
        for (int corner = 0; corner < 8; ++corner) {
          const float v = acc.getValue(openvdb::Coord(corner & 1 ? box.hi[0] : box.lo[0],
                                                      corner & 2 ? box.hi[1] : box.lo[1],
                                                      corner & 4 ? box.hi[2] : box.lo[2]));
          (v < 0 ? neg : pos) = true;
          mn = std::min(mn, std::abs(v));
        }
        const double dx = (box.hi[0] - box.lo[0]) * h, dy = (box.hi[1] - box.lo[1]) * h,
                     dz = (box.hi[2] - box.lo[2]) * h;
        const double threshold = opt.safety * (0.5 * std::sqrt(dx * dx + dy * dy + dz * dz) + 3.0 * h);
        if (!(neg && pos) && mn > threshold) continue;
        if (top) ++out.stats.refined_cells;
        int cut[3][3], parts[3];
        for (int ax = 0; ax < 3; ++ax) {
          const int e = box.hi[ax] - box.lo[ax];
          parts[ax] = e > 1 ? 2 : 1;
          cut[ax][0] = box.lo[ax];
          cut[ax][1] = e > 1 ? box.lo[ax] + (e + 1) / 2 : box.hi[ax];
          cut[ax][2] = box.hi[ax];
        }
        for (int a = 0; a < parts[0]; ++a)
          for (int b = 0; b < parts[1]; ++b)
            for (int c = 0; c < parts[2]; ++c) {
              const Box sub{{cut[0][a], cut[1][b], cut[2][c]}, {cut[0][a + 1], cut[1][b + 1], cut[2][c + 1]}};
              for (int corner = 0; corner < 8; ++corner)
                visit(corner & 1 ? sub.hi[0] : sub.lo[0], corner & 2 ? sub.hi[1] : sub.lo[1],
                      corner & 4 ? sub.hi[2] : sub.lo[2]);
              if (sub.hi[0] - sub.lo[0] > 1 || sub.hi[1] - sub.lo[1] > 1 || sub.hi[2] - sub.lo[2] > 1)
                next.push_back(sub);
            }
      }
      eval.flush();
      cells.swap(next);
      top = false;
    }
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

}  // namespace dnf::meshing
