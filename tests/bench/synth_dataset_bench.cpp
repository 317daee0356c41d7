// Benchmark: the demo's synthetic data set (8 identities x 3 motions x 16 frames) and a
// contact sheet of it. Prints one JSON object.
#include <tbb/info.h>

#include <cstdio>

#include "common/cli/program.hpp"
#include "common/render/sheet.hpp"
#include "common/synth/dataset.hpp"

int main() {
  dnf::synth::DatasetOptions o;  // defaults = the demo's: 8 x 3 x 16, 3500 vertices
  double t0 = dnf::cli::now_seconds();
  std::vector<dnf::synth::Identity> ids;
  const auto items = dnf::synth::make_dataset(o, &ids);
  const double t_data = dnf::cli::now_seconds() - t0;
  int64_t vertices = 0, vertex_frames = 0;
  for (const auto& id : ids) vertices += id.rest.num_vertices();
  for (const auto& it : items) vertex_frames += it.sequence.num_vertices * it.sequence.num_frames;
  // Identities alone (SDF + OpenVDB meshing + weights), serially.
  t0 = dnf::cli::now_seconds();
  for (int i = 0; i < 4; ++i) dnf::synth::make_identity(i, dnf::synth::body_plan_kinds()[i], 1, o.target_vertices);
  const double t_identity = (dnf::cli::now_seconds() - t0) / 4;
  // An 8 x 8 sheet of 160x160 cells (2x supersampled).
  std::vector<dnf::render::SheetRow> rows;
  for (size_t i = 0; i < items.size(); i += 3) {
    dnf::render::SheetRow r;
    r.sequence = &items[i].sequence;
    r.frames = {0, 2, 4, 6, 8, 10, 12, 14};
    rows.push_back(r);
  }
  dnf::render::SheetOptions so;
  so.cell_width = so.cell_height = 160;
  t0 = dnf::cli::now_seconds();
  const dnf::render::Image img = dnf::render::render_sheet(rows, so);
  const double t_render = dnf::cli::now_seconds() - t0;
  const double cells = static_cast<double>(rows.size() * 8);
  std::printf(
      "{\"bench\": \"synth_dataset\", \"threads\": %d, \"identities\": %d, \"sequences\": %zu, \"frames\": %lld, "
      "\"mean_vertices\": %.0f, \"dataset_seconds\": %.3f, \"skinned_vertex_frames_per_second\": %.0f, "
      "\"identity_seconds_serial\": %.3f, \"sheet_cells\": %.0f, \"sheet_pixels\": %d, \"render_seconds\": %.3f, "
      "\"cells_per_second\": %.1f}\n",
      tbb::info::default_concurrency(), o.identities, items.size(), static_cast<long long>(o.frames),
      static_cast<double>(vertices) / ids.size(), t_data, vertex_frames / t_data, t_identity, cells,
      img.width * img.height, t_render, cells / t_render);
}
