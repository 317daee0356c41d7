// Contact sheets (see sheet.hpp).
#include "common/render/sheet.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/io/error.hpp"

namespace dnf::render {

std::vector<int64_t> parse_frames(const std::string& spec_in, int64_t n, const std::string& where) {
  std::vector<int64_t> out;
  const std::string spec = spec_in.empty() ? "auto" : spec_in;
  auto to_int = [&](const std::string& s, int64_t fallback) -> int64_t {
    if (s.empty()) return fallback;
    try {
      size_t used = 0;
      const long long v = std::stoll(s, &used);
      if (used != s.size()) throw std::invalid_argument(s);
      return v;
    } catch (const std::exception&) {
      throw UsageError("bad frame selection '" + spec + "'", "use START:STOP:STEP, a list 0,4,8, auto or all");
    }
  };
  if (spec == "all") {
    for (int64_t f = 0; f < n; ++f) out.push_back(f);
  } else if (spec == "auto") {
    const int64_t k = std::min<int64_t>(n, 8);
    for (int64_t i = 0; i < k; ++i) out.push_back(k == 1 ? 0 : (i * (n - 1) + (k - 1) / 2) / (k - 1));
  } else if (spec.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(spec);
    std::string part;
    while (std::getline(ss, part, ':')) parts.push_back(part);
    if (spec.back() == ':') parts.push_back("");
    if (parts.size() < 2 || parts.size() > 3)
      throw UsageError("bad frame selection '" + spec + "'", "use START:STOP:STEP, e.g. 0:16:4");
    const int64_t step = parts.size() == 3 ? to_int(parts[2], 1) : 1;
    if (step <= 0) throw UsageError("frame step must be positive ('" + spec + "')");
    int64_t start = to_int(parts[0], 0), stop = to_int(parts[1], n);
    if (start < 0) start += n;
    if (stop < 0) stop += n;
    for (int64_t f = std::max<int64_t>(start, 0); f < std::min(stop, n); f += step) out.push_back(f);
  } else {
    std::stringstream ss(spec);
    std::string part;
    while (std::getline(ss, part, ',')) {
      int64_t f = to_int(part, 0);
      if (f < 0) f += n;
      if (f >= 0 && f < n) out.push_back(f);
    }
  }
  if (out.empty())
    throw InputError("frame selection '" + spec + "' picks no frame of a sequence with " + std::to_string(n) +
                         " frames",
                     where);
  return out;
}

std::array<float, 3> palette_color(size_t i) {
  static const std::array<float, 3> colors[] = {
      {0.80f, 0.60f, 0.42f}, {0.47f, 0.60f, 0.78f}, {0.58f, 0.72f, 0.52f}, {0.82f, 0.55f, 0.60f},
      {0.72f, 0.64f, 0.82f}, {0.85f, 0.74f, 0.45f}, {0.50f, 0.72f, 0.72f}, {0.70f, 0.70f, 0.68f}};
  return colors[i % (sizeof colors / sizeof colors[0])];
}

Image render_frame(const MeshSequence& seq, int64_t frame, const Camera& cam_in, const Shading& sh,
                   const SheetOptions& opt, double ground_level) {
  const int ss = std::max(1, opt.supersample);
  Camera cam = cam_in;
  cam.width *= ss, cam.height *= ss, cam.pixels_per_unit *= ss;
  const float bg[3] = {opt.background[0], opt.background[1], opt.background[2]};
  Image big(cam.width, cam.height, bg);
  if (opt.ground && std::isfinite(ground_level)) {
    // A soft elliptical shadow on the ground below the mesh's footprint in this frame.
    const float* p = seq.frame(frame);
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (int64_t v = 0; v < seq.num_vertices; ++v)
      for (int k = 0; k < 3; ++k) lo[k] = std::min<double>(lo[k], p[3 * v + k]), hi[k] = std::max<double>(hi[k], p[3 * v + k]);
    const int u = opt.up_axis;
    double c[3], r[3];
    for (int k = 0; k < 3; ++k) c[k] = (lo[k] + hi[k]) / 2, r[k] = std::max(1e-6, (hi[k] - lo[k]) / 2 * 0.9);
    const double lift = lo[u] - ground_level, height = std::max(1e-6, hi[u] - lo[u]);
    const float strength = static_cast<float>(0.22 * std::max(0.0, 1.0 - 1.5 * lift / height));
    c[u] = ground_level;
    // Darken the colour where the pixel's ray meets the ground inside the footprint ellipse.
    for (int y = 0; y < big.height && strength > 0; ++y)
      for (int x = 0; x < big.width; ++x) {
        // Unproject the pixel onto the ground plane along the view direction.
        const double sx = (x + 0.5 - big.width / 2.0) / cam.pixels_per_unit;
        const double sy = -(y + 0.5 - big.height / 2.0) / cam.pixels_per_unit;
        double o[3];
        for (int k = 0; k < 3; ++k) o[k] = cam.center[k] + sx * cam.right[k] + sy * cam.up[k];
        if (std::abs(cam.forward[u]) < 1e-6) continue;
        const double t = (ground_level - o[u]) / cam.forward[u];
        double g[3];
        for (int k = 0; k < 3; ++k) g[k] = o[k] + t * cam.forward[k];
        double d2 = 0;
        for (int k = 0; k < 3; ++k)
          if (k != u) d2 += (g[k] - c[k]) * (g[k] - c[k]) / (r[k] * r[k]);
        if (d2 >= 1) continue;
        const float s = strength * static_cast<float>(1 - d2) * static_cast<float>(1 - d2);
        float* px = big.pixel(x, y);
        for (int k = 0; k < 3; ++k) px[k] *= 1 - s;
      }
  }
  rasterize(seq.frame(frame), seq.num_vertices, seq.faces, cam, sh, big);
  return downsample(big, ss);
}

Image render_sheet(const std::vector<SheetRow>& rows, const SheetOptions& opt) {
  if (rows.empty()) throw UsageError("nothing to render");
  auto row_box = [&](const SheetRow& r) {
    Box box;
    for (int64_t f : r.frames)
      for (int64_t v = 0; v < r.sequence->num_vertices; ++v) box.add(r.sequence->frame(f) + 3 * v);
    return box;
  };
  std::vector<Box> boxes;
  Box all;
  for (const auto& r : rows) {
    boxes.push_back(row_box(r));
    for (int k = 0; k < 3; ++k)
      all.lo[k] = std::min(all.lo[k], boxes.back().lo[k]), all.hi[k] = std::max(all.hi[k], boxes.back().hi[k]);
  }
  // Cells in reading order: (row index, frame) pairs and where they go.
  struct Cell {
    size_t row;
    int64_t frame;
    int gx, gy;
  };
  std::vector<Cell> cells;
  int grid_cols = 0, grid_rows = 0;
  if (opt.columns > 0) {
    size_t k = 0;
    for (size_t r = 0; r < rows.size(); ++r)
      for (int64_t f : rows[r].frames) {
        cells.push_back({r, f, static_cast<int>(k % opt.columns), static_cast<int>(k / opt.columns)});
        ++k;
      }
    grid_cols = static_cast<int>(std::min<size_t>(opt.columns, k));
    grid_rows = static_cast<int>((k + opt.columns - 1) / opt.columns);
  } else {
    for (size_t r = 0; r < rows.size(); ++r) {
      for (size_t c = 0; c < rows[r].frames.size(); ++c)
        cells.push_back({r, rows[r].frames[c], static_cast<int>(c), static_cast<int>(r)});
      grid_cols = std::max(grid_cols, static_cast<int>(rows[r].frames.size()));
    }
    grid_rows = static_cast<int>(rows.size());
  }
  const int W = grid_cols * opt.cell_width + (grid_cols + 1) * opt.gap;
  const int H = grid_rows * opt.cell_height + (grid_rows + 1) * opt.gap;
  const float gapc[3] = {opt.gap_color[0], opt.gap_color[1], opt.gap_color[2]};
  Image sheet(W, H, gapc);
  const float bg[3] = {opt.background[0], opt.background[1], opt.background[2]};
  for (int gy = 0; gy < grid_rows; ++gy)
    for (int gx = 0; gx < grid_cols; ++gx)
      sheet.paste(Image(opt.cell_width, opt.cell_height, bg), opt.gap + gx * (opt.cell_width + opt.gap),
                  opt.gap + gy * (opt.cell_height + opt.gap));
  std::vector<Camera> cams(rows.size());
  std::vector<double> ground(rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    const Box& box = opt.shared_camera ? all : boxes[r];
    // The ground is the lowest point of what the camera frames.
    ground[r] = box.lo[opt.up_axis];
    cams[r] = frame_camera(box, opt.view, opt.cell_width, opt.cell_height, opt.up_axis);
  }
  for (const Cell& c : cells)
    sheet.paste(render_frame(*rows[c.row].sequence, c.frame, cams[c.row], rows[c.row].shading, opt, ground[c.row]),
                opt.gap + c.gx * (opt.cell_width + opt.gap), opt.gap + c.gy * (opt.cell_height + opt.gap));
  return sheet;
}

}  // namespace dnf::render
