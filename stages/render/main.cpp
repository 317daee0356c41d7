// render: pictures of meshes, mesh sequences and level sets: a contact sheet (one row per
// input, one column per selected frame) as PNG, optionally OpenEXR with depth and normals.
#include <cstdio>

#include "common/cli/program.hpp"
#include "common/io/atomic_file.hpp"
#include "common/render/load.hpp"
#include "common/render/sheet.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog("render", "Render meshes, mesh sequences and level sets into a contact sheet.",
                         "SEQ...: .anime, mesh-sequence .h5, .obj/.ply/.off or .vdb level sets (one row each)",
                         "a PNG (-o) and optionally an OpenEXR with layers beauty (R,G,B,A), depth.Z, normal.XYZ",
                         "render data/synth/animal00_walk.anime data/synth/animal01_walk.anime -o sheet.png --frames 0:16:4");
  std::vector<std::string> inputs;
  std::string frames = "auto", exr, view = "3q", size = "256x256", up = "y";
  int supersample = 2;
  bool no_ground = false, shared_camera = false;
  int columns = 0;
  auto& app = prog.app();
  app.add_option("inputs", inputs, "Sequences or meshes to draw, one row each")->required();
  prog.add_output("Output PNG");
  app.add_option("--frames", frames, "Frames per row: START:STOP:STEP, a list 0,5,9, auto (up to 8) or all")
      ->capture_default_str();
  app.add_option("--exr", exr, "Also write an OpenEXR of the sheet (beauty, depth, normal)");
  app.add_option("--view", view, "Camera: front, side, top or 3q")->capture_default_str()->check(
      CLI::IsMember({"front", "side", "top", "3q"}));
  app.add_option("--size", size, "Size of each cell, WxH")->capture_default_str();
  app.add_option("--up", up, "Which axis of the data points up: x, y or z")->capture_default_str()->check(
      CLI::IsMember({"x", "y", "z"}));
  app.add_option("--supersample", supersample, "Anti-aliasing factor (1 = off)")->capture_default_str()->check(
      CLI::Range(1, 4));
  app.add_flag("--no-ground", no_ground, "Do not draw the ground shadow");
  app.add_flag("--shared-camera", shared_camera, "Frame every row with the same camera (sizes compare across rows)");
  app.add_option("--columns", columns, "Flow all cells into a grid this many cells wide (a gallery of meshes)")
      ->check(CLI::Range(1, 256));
  prog.add_force();
  return prog.run(argc, argv, [&] {
    dnf::render::SheetOptions opt;
    opt.view = dnf::render::parse_view(view);
    opt.up_axis = up == "x" ? 0 : up == "z" ? 2 : 1;
    opt.supersample = supersample;
    opt.ground = !no_ground;
    opt.shared_camera = shared_camera;
    opt.columns = columns;
    int w = 0, h = 0;
    char extra = 0;
    if (std::sscanf(size.c_str(), "%dx%d%c", &w, &h, &extra) != 2 || w < 16 || h < 16 || w > 4096 || h > 4096)
      throw dnf::UsageError("bad --size '" + size + "'", "use WxH with 16 <= W, H <= 4096, e.g. 256x256");
    opt.cell_width = w, opt.cell_height = h;
    const std::string& out = prog.common().output;
    const bool force = prog.common().force;
    dnf::io::check_output_path(out, force);
    if (!exr.empty()) dnf::io::check_output_path(exr, force);
    std::vector<dnf::MeshSequence> seqs;
    for (const auto& in : inputs) seqs.push_back(dnf::render::load_renderable(in));
    std::vector<dnf::render::SheetRow> rows;
    for (size_t i = 0; i < seqs.size(); ++i) {
      dnf::render::SheetRow r;
      r.sequence = &seqs[i];
      r.frames = dnf::render::parse_frames(frames, seqs[i].num_frames, inputs[i]);
      // Rows of a sheet get their own colours; a gallery of single meshes stays one colour.
      r.shading.color = dnf::render::palette_color(seqs.size() > 1 && columns == 0 ? i : 0);
      rows.push_back(std::move(r));
    }
    const dnf::render::Image img = dnf::render::render_sheet(rows, opt);
    dnf::render::write_png(out, img, force);
    if (!exr.empty())
      dnf::render::write_exr(exr, img, force,
                             {{"producer", "render (dnf4d 0.1.0)"}, {"command", prog.command_line()}, {"view", view}});
    size_t cells = 0;
    for (const auto& r : rows) cells += r.frames.size();
    dnf::cli::info("rendered " + std::to_string(cells) + " cell(s) of " + std::to_string(rows.size()) + " input(s) into " +
                   std::to_string(img.width) + "x" +
                   std::to_string(img.height) + " " + out);
  });
}
