// anim-import: real assets (MD2, X, FBX, glTF, Collada through assimp, or per-frame
// OBJ/PLY/OFF files) to a fixed-topology mesh sequence (.anime or our .h5).
#include <iostream>

#include "common/cli/program.hpp"
#include "common/geometry/topology.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/mesh_io.hpp"
#include "common/synth/import.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "anim-import", "Import an animated asset (assimp) or a list of per-frame meshes as a mesh sequence.",
      "ASSET: .md2, .x, .fbx, .gltf/.glb, .dae (anything assimp reads), or several .obj/.ply/.off files, one per frame",
      "a mesh sequence: .anime, or dnf.mesh-sequence .h5 ('-' = HDF5 on stdout) with attributes source, fps, "
      "animation",
      "anim-import /usr/share/assimp/models/MD2/faerie.md2 -o faerie.anime");
  std::vector<std::string> inputs;
  dnf::synth::ImportOptions opt;
  bool list = false, no_weld = false, as_json = false;
  auto& app = prog.app();
  app.add_option("inputs", inputs, "The asset, or the per-frame mesh files in frame order")->required();
  prog.add_output("Output sequence (.anime or .h5; '-' = HDF5 on stdout)", false);
  app.add_option("--animation", opt.animation, "Animation to take, by name or index (default: the first)");
  app.add_option("--start", opt.start, "First frame")->capture_default_str();
  app.add_option("--end", opt.end, "One past the last frame (-1 = to the end)")->capture_default_str();
  app.add_option("--stride", opt.stride, "Take every n-th frame")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--fps", opt.fps, "Sampling rate of skinned animations (default 30; MD2 records 10)")
      ->check(CLI::Range(0.001, 100000.0));
  app.add_option("--weld-tolerance", opt.weld_tolerance,
                 "Weld vertices closer than this (times the bounding-box diagonal) in every frame")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_flag("--no-weld", no_weld, "Keep coincident vertices apart");
  app.add_flag("--list", list, "Show what the file contains (meshes, bones, animations) and exit");
  app.add_flag("--json", as_json, "With --list: print JSON");
  prog.add_force();
  return prog.run(argc, argv, [&] {
    opt.weld = !no_weld;
    if (list) {
      for (const auto& in : inputs) {
        const nlohmann::json j = dnf::synth::describe_asset(in);
        if (as_json) {
          std::cout << j.dump(2) << "\n";
          continue;
        }
        std::cout << "file: " << in << "\n";
        for (const auto& m : j["meshes"])
          std::cout << "  mesh '" << m["name"].get<std::string>() << "': " << m["vertices"] << " vertices, "
                    << m["faces"] << " faces, " << m["bones"] << " bones\n";
        if (j.contains("keyframes")) std::cout << "  keyframes: " << j["keyframes"] << " (vertex animation)\n";
        for (const auto& a : j["animations"])
          std::cout << "  animation " << a["index"] << " '" << a["name"].get<std::string>() << "': " << a["seconds"]
                    << " s (" << a["duration_ticks"] << " ticks at " << a["ticks_per_second"] << "/s), "
                    << a["channels"] << " channels" << (a["morph_channels"].get<int>() ? ", " + a["morph_channels"].dump() + " morph-target channels" : "") << "\n";
        if (j["animations"].empty() && !j.contains("keyframes")) std::cout << "  no animations (imports as one frame)\n";
      }
      return;
    }
    const std::string& out = prog.common().output;
    if (out.empty()) throw dnf::UsageError("no output given", "pass -o OUT.anime (or --list to look inside)");
    const bool force = prog.common().force;
    dnf::io::check_output_path(out, force);
    bool mesh_list = inputs.size() > 1;
    for (const auto& in : inputs) {
      const std::string ext = dnf::io::lowercase_extension(in);
      if (ext == ".obj" || ext == ".ply" || ext == ".off") mesh_list = true;
    }
    dnf::synth::ImportReport rep;
    dnf::MeshSequence seq = mesh_list ? dnf::synth::import_mesh_list(inputs, opt, &rep)
                                      : dnf::synth::import_asset(inputs[0], opt, &rep);
    const auto t = dnf::geometry::analyze(seq.faces, seq.num_vertices);
    seq.attrs["name"] = seq.attrs.value("name", std::string());
    seq.attrs["closed"] = t.closed();
    seq.attrs["manifold"] = t.manifold();
    seq.attrs["components"] = t.components;
    const nlohmann::json config = {{"inputs", inputs}, {"animation", opt.animation}, {"start", opt.start},
                                   {"end", opt.end}, {"stride", opt.stride}, {"fps", opt.fps},
                                   {"weld", opt.weld}, {"weld_tolerance", opt.weld_tolerance}};
    dnf::io::write_sequence(out, seq, prog.provenance(dnf::io::kMeshSequenceFormat, config), force);
    dnf::cli::info(rep.kind + ": " + std::to_string(seq.num_frames) + " frames, " + std::to_string(seq.num_vertices) +
                   " vertices (" + std::to_string(rep.merged_vertices) + " welded), " +
                   std::to_string(seq.num_faces()) + " triangles; " + (t.closed() ? "closed" : "open") + ", " +
                   (t.manifold() ? "manifold" : "non-manifold") + ", " + std::to_string(t.components) +
                   " component(s)" + (rep.flipped_faces ? ", " + std::to_string(rep.flipped_faces) + " faces flipped" : ""));
    for (const auto& w : rep.warnings) dnf::cli::warn(w);
    if (!t.closed())
      dnf::cli::warn("the mesh is not closed (" + std::to_string(t.boundary_edges) + " boundary edges, " +
                     std::to_string(t.nonmanifold_edges) + " non-manifold edges); sdf-bake copes with small holes");
  });
}
