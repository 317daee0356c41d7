// Generated-feature files (see generated_file.hpp).
#include "common/formats/generated_file.hpp"

#include "common/formats/check.hpp"
#include "common/io/error.hpp"

namespace dnf::formats {

namespace {
constexpr const char* kGeneratedFormat = "dnf.generated";
constexpr int kGeneratedMajor = 1;

int64_t int_attr(const h5::Reader& r, const char* key) {
  const auto v = r.attr_or("", key, 0);
  return v.is_number_integer() ? v.get<int64_t>() : 0;
}
}  // namespace

void write_generated_file(h5::Writer& w, const GeneratedFile& g) {
  w.set_format(kGeneratedFormat, "1.0");
  w.write("shape_features", g.shape_features);
  if (g.has_motion()) w.write("motion_features", g.motion_features);
  w.write_strings("names", g.names);
  w.set_attr("shape_token_layout", layout_text(g.shape_layout));
  w.set_attr("motion_token_layout", layout_text(g.motion_layout));
  w.set_attr("frames", g.frames);
  w.set_attr("steps", g.steps);
  w.set_attr("context", g.context);
  w.set_attr("context_mode", g.context_mode);
  w.set_attr("window", g.window);
  w.set_attr("shapes_given", g.shapes_given);
}

GeneratedFile read_generated_file(const h5::Reader& r) {
  r.expect_format(kGeneratedFormat, kGeneratedMajor);
  GeneratedFile g;
  g.shape_layout = layout_from_json(r.attr("", "shape_token_layout"), r.path() + ": shape_token_layout");
  g.shape_features = r.read_f32("shape_features", {-1, layout_size(g.shape_layout)});
  const int64_t N = g.shape_features.dim(0);
  if (N < 1) throw InputError("no samples", r.path() + ": shape_features");
  check_finite(g.shape_features.data, r.path() + ": shape_features");
  if (r.has("motion_features")) {
    g.motion_layout = layout_from_json(r.attr("", "motion_token_layout"), r.path() + ": motion_token_layout");
    g.motion_features = r.read_f32("motion_features", {N, -1, layout_size(g.motion_layout)});
    if (g.motion_features.dim(1) < 1) throw InputError("no frames", r.path() + ": motion_features");
    check_finite(g.motion_features.data, r.path() + ": motion_features");
  }
  if (r.has("names")) {
    g.names = r.read_strings("names", N);
  } else {
    for (int64_t i = 0; i < N; ++i) g.names.push_back("sample" + std::to_string(i));
  }
  g.frames = g.has_motion() ? g.motion_features.dim(1) : 1;
  g.steps = int_attr(r, "steps");
  g.context = int_attr(r, "context");
  g.window = int_attr(r, "window");
  const auto mode = r.attr_or("", "context_mode", "");
  g.context_mode = mode.is_string() ? mode.get<std::string>() : "";
  const auto given = r.attr_or("", "shapes_given", false);
  g.shapes_given = given.is_boolean() ? given.get<bool>() : given.is_number() && given.get<int64_t>() != 0;
  return g;
}

GeneratedFile read_generated_file(const std::string& path) { return read_generated_file(h5::Reader(path)); }

}  // namespace dnf::formats
