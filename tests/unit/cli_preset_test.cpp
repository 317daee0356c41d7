// Presets: built-in ones parse and share one structure; command-line overrides keep types.
#include <gtest/gtest.h>

#include "common/cli/preset.hpp"
#include "common/io/error.hpp"

namespace dnf::cli {
namespace {

// Every key of `a` exists in `b` with the same JSON type, recursively.
void expect_same_structure(const nlohmann::json& a, const nlohmann::json& b, const std::string& path) {
  for (const auto& [k, v] : a.items()) {
    if (k == "name" || k == "description") continue;
    ASSERT_TRUE(b.contains(k)) << path << "." << k;
    EXPECT_EQ(v.type_name(), std::string(b[k].type_name())) << path << "." << k;
    if (v.is_object()) expect_same_structure(v, b[k], path + "." + k);
  }
}

TEST(Presets, BuiltInPresetsHaveTheSameStructure) {
  const auto paper = load_preset("paper"), demo = load_preset("demo"), tiny = load_preset("tiny");
  expect_same_structure(paper, demo, "demo");
  expect_same_structure(demo, paper, "paper");
  expect_same_structure(paper, tiny, "tiny");
  expect_same_structure(tiny, paper, "paper");
  // SPEC numbers in the paper preset.
  EXPECT_EQ(paper["shape_field"]["code_dim"], 384);
  EXPECT_EQ(paper["shape_field"]["width"], 512);
  EXPECT_EQ(paper["motion_field"]["width"], 1024);
  EXPECT_EQ(paper["shape_dict"]["k"], 384);
  EXPECT_EQ(paper["motion_dict"]["r"], 512);
  EXPECT_EQ(paper["shape_diffusion"]["blocks"], 32);
  EXPECT_EQ(paper["sdf_bake"]["resolution"], 256);
}

TEST(Presets, OverridesKeepTypesAndUnknownPresetIsAUsageError) {
  CLI::App app;
  PresetOptions opts(app, "shape_field");
  opts.add("epochs", "epochs");
  opts.add("lr_decoder", "decoder learning rate");
  opts.add_from("", "frames", "frames");
  std::vector<std::string> args = {"--preset", "tiny", "--epochs", "7", "--lr-decoder", "0.01", "--frames", "5"};
  std::reverse(args.begin(), args.end());
  app.parse(args);
  const auto sec = opts.resolve();
  EXPECT_EQ(sec["epochs"], 7);
  EXPECT_TRUE(sec["epochs"].is_number_integer());
  EXPECT_DOUBLE_EQ(sec["lr_decoder"].get<double>(), 0.01);
  EXPECT_EQ(sec["frames"], 5);
  EXPECT_EQ(sec["preset"], "tiny");
  EXPECT_EQ(sec["width"], load_preset("tiny")["shape_field"]["width"]);

  CLI::App bad;
  PresetOptions o2(bad, "shape_field");
  o2.add("epochs", "epochs");
  std::vector<std::string> a2 = {"abc", "--epochs"};
  bad.parse(a2);
  try {
    o2.resolve();
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), kExitUsage);
  }
  try {
    load_preset("no-such-preset");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), kExitUsage);
  }
}

}  // namespace
}  // namespace dnf::cli
