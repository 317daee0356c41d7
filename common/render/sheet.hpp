// Contact sheets: frames of one or several mesh sequences in a label-free grid, one row per
// sequence, every cell of a row seen by the same camera (framed on that row's frames).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/io/mesh.hpp"
#include "common/render/image.hpp"
#include "common/render/raster.hpp"

namespace dnf::render {

// "a:b:c" (Python slice, b exclusive, parts optional), "a,b,c" (a list), "auto" (up to 8
// evenly spaced frames) or "all". Frames beyond the sequence are dropped; none left -> error.
std::vector<int64_t> parse_frames(const std::string& spec, int64_t num_frames, const std::string& where);

struct SheetOptions {
  View view = View::ThreeQuarter;
  int cell_width = 256, cell_height = 256;
  int supersample = 2;
  int up_axis = 1;
  int gap = 4;  // pixels between cells
  std::array<float, 3> background{0.97f, 0.97f, 0.96f};
  std::array<float, 3> gap_color{0.82f, 0.82f, 0.80f};
  bool ground = true;  // a soft shadow under the row's lowest point (along the up axis)
  bool shared_camera = false;  // one camera (and ground) for all rows, framed on all of them
  int columns = 0;  // > 0: flow the cells of all rows into a grid this wide (a gallery)
};

struct SheetRow {
  const MeshSequence* sequence = nullptr;
  std::vector<int64_t> frames;
  Shading shading;
};

// One picture: rows x max(columns); a row with fewer frames leaves its last cells empty.
Image render_sheet(const std::vector<SheetRow>& rows, const SheetOptions& opt);

// A cell: one frame of one sequence through `cam` (supersampled, then filtered).
Image render_frame(const MeshSequence& seq, int64_t frame, const Camera& cam, const Shading& sh,
                   const SheetOptions& opt, double ground_level);

// Row colours that stay apart in a grid (clay, slate blue, sage, rose, ...).
std::array<float, 3> palette_color(size_t i);

}  // namespace dnf::render
