// extract's work (see extract.hpp).
#include "common/dictionary/extract.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include "common/cli/program.hpp"
#include "common/dictionary/evaluate.hpp"
#include "common/geometry/level_set.hpp"
#include "common/formats/generated_file.hpp"
#include "common/formats/normalization.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/io/mesh_io.hpp"
#include "common/io/vdb.hpp"
#include "common/meshing/compare.hpp"
#include "common/meshing/extract.hpp"

namespace dnf::dictionary {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
// How far above the grid's decision bound values are computed again in float32 with bf16
// products: 3x the largest bf16 error measured (see extract()).
constexpr double kBf16Margin = 0.03;

struct Sample {
  std::string name;
  std::vector<float> shape;                // shape feature (Ds)
  std::vector<float> motion_shape;         // what the motion network gets as z_s (code or feature)
  std::vector<std::vector<float>> motion;  // per frame (Dm)
};

std::string file_stem(const std::string& name) {
  std::string s = name.empty() ? "sample" : name;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return s;
}

std::vector<Sample> generated_samples(const ExtractJob& job, const Dictionary& sd,
                                      const Dictionary* md) {
  const formats::GeneratedFile g = formats::read_generated_file(job.input);
  if (!formats::same_layout(g.shape_layout, sd.token_layout()))
    throw InputError("shape features have the layout " + formats::layout_text(g.shape_layout) + ", the shape dictionary " +
                         formats::layout_text(sd.token_layout()),
                     job.input, "extract with the dictionaries the priors were trained on");
  if (md && !g.has_motion()) throw InputError("no motion_features to apply the motion dictionary to", job.input);
  if (md && !formats::same_layout(g.motion_layout, md->token_layout()))
    throw InputError("motion features have the layout " + formats::layout_text(g.motion_layout) +
                         ", the motion dictionary " + formats::layout_text(md->token_layout()),
                     job.input, "extract with the dictionaries the priors were trained on");
  if (!md && g.has_motion()) cli::info("no --motion-dict: writing shapes only (one frame each)");
  const int64_t N = g.count(), Ds = sd.feature_dim();
  std::vector<Sample> out(N);
  for (int64_t i = 0; i < N; ++i) {
    out[i].name = g.names[i];
    out[i].shape.assign(g.shape_features.data.begin() + i * Ds, g.shape_features.data.begin() + (i + 1) * Ds);
    out[i].motion_shape = out[i].shape;  // the motion network reads its first Ls values (z_s)
    if (md) {
      const int64_t T = g.motion_features.dim(1), Dm = g.motion_features.dim(2);
      for (int64_t t = 0; t < T; ++t) {
        const float* p = g.motion_features.data.data() + (i * T + t) * Dm;
        out[i].motion.emplace_back(p, p + Dm);
      }
    }
  }
  return out;
}

std::vector<Sample> instance_samples(const Dictionary& sd, const Dictionary* md) {
  std::map<std::string, int64_t> motion_index;
  if (md)
    for (int64_t j = 0; j < md->num_instances(); ++j) motion_index[md->names()[j]] = j;
  std::vector<Sample> out;
  for (int64_t i = 0; i < sd.num_instances(); ++i) {
    Sample s;
    s.name = sd.names()[i];
    s.shape = sd.feature(i);
    if (md) {
      const auto it = motion_index.find(s.name);
      if (it == motion_index.end()) {
        cli::warn("" + s.name + " has no motion instance in " + md->path() + ": skipped");
        continue;
      }
      s.motion_shape = md->shape_code(it->second);  // the frozen z_s the motion field was fitted with
      for (int64_t f = 0; f < md->num_frames(); ++f) s.motion.push_back(md->feature(it->second, f));
    }
    out.push_back(std::move(s));
  }
  if (out.empty()) throw InputError("no instance has both a shape and a motion feature", sd.path());
  return out;
}

std::vector<Sample> select(std::vector<Sample> all, const std::string& only, int64_t limit) {
  if (!only.empty()) {
    std::vector<Sample> keep;
    size_t start = 0;
    while (start <= only.size()) {
      const size_t end = std::min(only.find(',', start), only.size());
      const std::string key = only.substr(start, end - start);
      start = end + 1;
      if (key.empty()) continue;
      auto it = std::find_if(all.begin(), all.end(), [&](const Sample& s) { return s.name == key; });
      if (it == all.end() && std::all_of(key.begin(), key.end(), ::isdigit) && std::stoll(key) < (int64_t)all.size())
        it = all.begin() + std::stoll(key);
      if (it == all.end()) throw UsageError("--only: no sample named or numbered '" + key + "'");
      keep.push_back(*it);
    }
    all = std::move(keep);
  }
  if (limit > 0 && (int64_t)all.size() > limit) all.resize(limit);
  return all;
}

double max_vertex_difference(const Mesh& a, const Mesh& b) {
  if (a.num_vertices() != b.num_vertices() || a.num_faces() != b.num_faces()) return -1;
  double d = 0;
  for (int64_t v = 0; v < a.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) d = std::max<double>(d, std::abs(a.vertices[v][k] - b.vertices[v][k]));
  return d;
}

}  // namespace

void apply_extract_settings(ExtractJob& job, const json& c) {
  job.grid.resolution = c.at("resolution").get<int>();
  job.grid.min_component = c.at("min_component").get<double>();
  job.precision = c.at("precision").get<std::string>();
}

json extract(const ExtractJob& job) {
  configure_evaluation_threads(job.threads);
  Dictionary sd(job.shape_dict, job.device);
  if (sd.kind() != "shape") throw InputError("is a " + sd.kind() + " dictionary, --shape-dict needs a shape one", job.shape_dict);
  std::unique_ptr<Dictionary> md;
  if (!job.motion_dict.empty()) {
    md = std::make_unique<Dictionary>(job.motion_dict, job.device);
    if (md->kind() != "motion")
      throw InputError("is a " + md->kind() + " dictionary, --motion-dict needs a motion one", job.motion_dict);
  }
  // bf16 shape products with every value the mesh is made from in float32: those below the
  // grid's decision bound plus a margin above bf16's error on the shape network (at most 0.0096
  // over the dense N = 96 grids of two demo runs' generated shapes; the tests check it).
  // Sparse grids stay in float32: their decision bound plus the margin reaches the shape field's
  // clamp (0.1), so every value they evaluate would be computed twice (N = 128, stride 2: 25.3 s
  // in bf16 against 13.1 s in fp32 in the bench).
  const bool dense = meshing::effective_stride(job.grid) == 1;
  const std::string precision =
      sd.set_precision(dense ? job.precision : "fp32", float(meshing::decision_bound(job.grid) + kBf16Margin));
  std::vector<Sample> samples = select(job.instances ? instance_samples(sd, md.get()) : generated_samples(job, sd, md.get()),
                                       job.only, job.limit);

  formats::Normalization norm;
  if (!job.denormalize.empty()) norm = formats::read_normalization(h5::Reader(job.denormalize));
  Mesh own;  // --mesh: the user's mesh in the normalised space
  if (!job.mesh.empty()) {
    if (job.denormalize.empty())
      throw UsageError("--mesh needs --denormalize: the samples file of that mesh (its normalisation)");
    if (!md) throw UsageError("--mesh needs --motion-dict (it animates the mesh)");
    own = io::read_sequence(job.mesh).mesh(0);  // a mesh file, or frame 0 of a sequence
    validate(own, job.mesh);
    for (auto& v : own.vertices) v = norm.apply(v);
  }

  // Everything goes into a temporary folder (refused before any heavy work when the output
  // folder exists without --force), put in place when complete.
  io::OutputFolder folder(job.outdir, job.force);
  auto out_path = [&](const std::string& stem, const std::string& ext) { return folder.file(stem + ext); };
  std::vector<std::string> stems;
  for (const auto& s : samples) {
    std::string stem = file_stem(s.name);
    while (std::count(stems.begin(), stems.end(), stem)) stem += "_";
    stems.push_back(stem);
  }

  json per = json::array();
  std::string manifest = "file\tname\tframes\tvertices\tfaces\tevaluations\tdense_evaluations\n";
  int64_t total_evals = 0, total_dense = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    const double t0 = cli::now_seconds();
    meshing::GridOptions grid = job.grid;
    grid.where = job.instances ? job.shape_dict + ": " + s.name : job.input + ": " + s.name;
    meshing::SdfFunction shape = [&](const float* xyz, int64_t n, float* sdf) {
      const std::vector<float> v = sd.shape_sdf(s.shape, xyz, n);
      std::copy(v.begin(), v.end(), sdf);
    };
    std::vector<meshing::PointMap> frames;
    for (size_t t = 0; t < s.motion.size(); ++t)
      frames.push_back([&, t](const float* xyz, int64_t n, float* out) {
        const std::vector<float> p = md->motion_positions(s.motion_shape, s.motion[t], xyz, n);
        std::copy(p.begin(), p.end(), out);
      });
    meshing::Extracted e;
    if (job.mesh.empty()) {
      e = meshing::extract_sequence(shape, frames, grid);
    } else {
      const double tm = cli::now_seconds();
      e.mesh = own;
      e.sequence = meshing::animate_mesh(own, frames, grid.where);
      e.motion_seconds = cli::now_seconds() - tm;
    }
    const auto& st = e.level_set.stats;
    json entry = {{"name", s.name},
                  {"file", stems[i] + ".anime"},
                  {"frames", e.sequence.num_frames},
                  {"vertices", e.sequence.num_vertices},
                  {"faces", e.sequence.num_faces()},
                  {"dropped_faces", e.dropped_faces},
                  {"resolution", grid.resolution},
                  {"sparse", grid.sparse},
                  {"coarse_stride", st.stride},
                  {"evaluations", st.evaluations},
                  {"coarse_evaluations", st.coarse_evaluations},
                  {"fine_evaluations", st.fine_evaluations},
                  {"dense_evaluations", st.dense_evaluations},
                  {"evaluated_fraction", st.dense_evaluations > 0 ? double(st.evaluations) / double(st.dense_evaluations) : 0.0},
                  {"mesh", job.mesh.empty() ? "level set" : job.mesh},
                  {"refined_cells", st.refined_cells},
                  {"coarse_cells", st.coarse_cells},
                  {"active_voxels", st.active_voxels},
                  {"motion_evaluations", e.sequence.num_vertices * (int64_t)frames.size()},
                  {"shape_seconds", st.seconds},
                  {"motion_seconds", e.motion_seconds}};
    total_evals += st.evaluations;
    total_dense += st.dense_evaluations;
    if (job.compare_dense && grid.sparse && job.mesh.empty()) {
      meshing::GridOptions dense = grid;
      dense.sparse = false;
      const meshing::SdfGrid g = meshing::evaluate_sdf(shape, dense);
      const Mesh m = geometry::mesh_level_set(*g.grid, 0.0, grid.where);
      const double diff = max_vertex_difference(e.mesh, m);
      const double hausdorff = meshing::vertex_hausdorff(e.mesh, m) / e.level_set.voxel_size;
      entry["dense_check"] = {{"evaluations", g.stats.evaluations},
                              {"seconds", g.stats.seconds},
                              {"same_topology", diff >= 0},
                              {"max_vertex_difference", diff},
                              {"hausdorff_voxels", hausdorff}};
      if ((diff < 0 || diff > 1e-4) && hausdorff >= 0.5)
        cli::warn("" + s.name + ": the sparse mesh differs from the dense one (vertex Hausdorff " +
                  std::to_string(hausdorff) + " voxels); try --safety 1.5");
    }
    MeshSequence& seq = e.sequence;
    seq.attrs = {{"name", s.name}, {"source", "extract"}, {"normalized", job.denormalize.empty()}};
    if (!job.denormalize.empty()) meshing::denormalize(seq, norm.translation, norm.scale);
    io::write_sequence(out_path(stems[i], ".anime"), seq, job.prov, true, io::SequenceFormat::Anime);
    if (job.frames_format != "none") {
      for (int64_t f = 0; f < seq.num_frames; ++f) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "/frame%03lld.", static_cast<long long>(f));
        io::write_mesh(folder.file(stems[i] + buf + job.frames_format), seq.mesh(f), true);
      }
    }
    if (job.write_glb) {
      meshing::GlbOptions glb = job.glb;
      glb.name = s.name;
      meshing::write_glb(out_path(stems[i], ".glb"), seq, glb, true);
    }
    if (job.write_vdb && e.level_set.grid) {
      io::write_level_set(out_path(stems[i], ".vdb"), e.level_set.grid, job.prov, true,
                          {{"name", s.name},
                           {"resolution", grid.resolution},
                           {"voxel_size", e.level_set.voxel_size},
                           {"evaluations", st.evaluations},
                           {"space", "normalised [-1, 1]^3"}});
    }
    entry["seconds"] = cli::now_seconds() - t0;
    cli::info("" + s.name + ": " + std::to_string(seq.num_vertices) + " vertices, " +
              std::to_string(seq.num_frames) + " frames, " + std::to_string(st.evaluations) + " of " +
              std::to_string(st.dense_evaluations) + " grid points evaluated");
    manifest += stems[i] + ".anime\t" + s.name + "\t" + std::to_string(seq.num_frames) + "\t" +
                std::to_string(seq.num_vertices) + "\t" + std::to_string(seq.num_faces()) + "\t" +
                std::to_string(st.evaluations) + "\t" + std::to_string(st.dense_evaluations) + "\n";
    per.push_back(entry);
  }
  json summary = {{"format", "dnf.extract-report"},
                  {"producer", job.prov.producer},
                  {"command", job.prov.command},
                  {"config", job.prov.config},
                  {"samples", per},
                  {"evaluations", total_evals},
                  {"dense_evaluations", total_dense},
                  {"precision", precision},
                  {"recomputed_fp32", sd.points_recomputed()}};
  const std::string text = summary.dump(2) + "\n";
  io::write_all(out_path("extract", ".json"), std::vector<char>(text.begin(), text.end()), true);
  io::write_all(out_path("manifest", ".tsv"), std::vector<char>(manifest.begin(), manifest.end()), true);
  folder.commit();
  return summary;
}

}  // namespace dnf::dictionary
