// Presets: built-in ones parse and share one structure; command-line overrides keep types.
#include <gtest/gtest.h>

#include <fstream>

#include "common/cli/preset.hpp"
#include "tests/unit/test_util.hpp"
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

KeyTable test_keys() {
  return {integer_key("epochs", 1, 1000, "epochs"), real_key("lr_decoder", 0, 1, "decoder learning rate"),
          text_key("precision", {"fp32", "bf16", "auto"}, "precision"), frames_key(1, "frames")};
}

// Parses `args` (without the program name) for a program with the test keys on shape_field.
nlohmann::json resolve_with(const std::vector<std::string>& args) {
  Program prog("t", "t", "r", "w", "e");
  PresetOptions opts(prog, "shape_field", test_keys());
  std::vector<std::string> rev(args.rbegin(), args.rend());
  prog.app().parse(rev);
  return opts.resolve();
}

int error_code(const std::vector<std::string>& args, std::string* what = nullptr) {
  try {
    resolve_with(args);
  } catch (const Error& e) {
    if (what) *what = e.what();
    return e.code();
  }
  return 0;
}

TEST(Presets, OverridesKeepTypesAndUnknownPresetIsAUsageError) {
  const auto sec = resolve_with({"--preset", "tiny", "--epochs", "7", "--lr-decoder", "0.01", "--frames", "5"});
  EXPECT_EQ(sec["epochs"], 7);
  EXPECT_TRUE(sec["epochs"].is_number_integer());
  EXPECT_DOUBLE_EQ(sec["lr_decoder"].get<double>(), 0.01);
  EXPECT_EQ(sec["frames"], 5);
  EXPECT_EQ(sec["preset"], "tiny");
  EXPECT_EQ(sec["width"], load_preset("tiny")["shape_field"]["width"]);
  EXPECT_EQ(error_code({"--epochs", "abc"}), kExitUsage);
  EXPECT_EQ(error_code({"--preset", "no-such-preset"}), kExitUsage);
}

TEST(Presets, OutOfRangeValuesNameTheOptionAndTheRange) {
  std::string what;
  EXPECT_EQ(error_code({"--epochs", "0"}, &what), kExitUsage);
  EXPECT_NE(what.find("--epochs"), std::string::npos) << what;
  EXPECT_NE(what.find("[1, 1000]"), std::string::npos) << what;
  // A value that only a wide integer holds is out of range, never truncated.
  EXPECT_EQ(error_code({"--epochs", "4294967312"}, &what), kExitUsage);
  EXPECT_EQ(error_code({"--epochs", "1e3"}), kExitUsage);  // not an integer
  EXPECT_EQ(error_code({"--lr-decoder", "-0.5"}), kExitUsage);
  EXPECT_EQ(error_code({"--precision", "fp16"}, &what), kExitUsage);
  EXPECT_NE(what.find("fp32 | bf16 | auto"), std::string::npos) << what;
  EXPECT_EQ(error_code({"--frames", "0"}), kExitUsage);
  EXPECT_EQ(error_code({"--epochs", "1000", "--frames", "1"}), 0);
}

TEST(Presets, BadPresetFileValuesAreInputErrorsNamingThePreset) {
  test::TempDir dir;
  nlohmann::json p = load_preset("tiny");
  p["shape_field"]["epochs"] = -3;
  const std::string path = dir.file("bad.json");
  std::ofstream(path) << p.dump();
  std::string what;
  EXPECT_EQ(error_code({"--preset", path}, &what), kExitInvalidInput);
  EXPECT_NE(what.find("shape_field.epochs"), std::string::npos) << what;
  p["shape_field"].erase("epochs");
  std::ofstream(path) << p.dump();
  EXPECT_EQ(error_code({"--preset", path}, &what), kExitInvalidInput);
  EXPECT_NE(what.find("no value for shape_field.epochs"), std::string::npos) << what;
}

TEST(Presets, HelpShowsTheChosenPresetsValues) {
  for (const std::string preset : {"paper", "tiny"}) {
    Program prog("t", "t", "r", "w", "e");
    PresetOptions opts(prog, "shape_field", test_keys());
    std::vector<std::string> args = {"t", "--help", "--preset", preset};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    testing::internal::CaptureStdout();
    EXPECT_EQ(prog.run(int(argv.size()), argv.data(), [] { FAIL() << "ran the body"; }), kExitOk);
    const std::string help = testing::internal::GetCapturedStdout();
    const std::string epochs = load_preset(preset)["shape_field"]["epochs"].dump();
    EXPECT_NE(help.find("preset " + preset + ": " + epochs + ")"), std::string::npos) << help;
    EXPECT_NE(help.find("[1, 1000]"), std::string::npos) << help;
  }
}

TEST(Presets, ParseRefusesDeepNestingNonObjectsAndNonStringNames) {
  std::string deep = "{\"a\": ";
  for (int i = 0; i < 100; ++i) deep += "[";
  for (int i = 0; i < 100; ++i) deep += "]";
  deep += "}";
  for (const std::string& text : {deep, std::string("[1, 2]"), std::string("{\"name\": 5}"), std::string("{\"a\": ")}) {
    try {
      parse_preset(text, "bad.json", "bad");
      FAIL() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(parse_preset("{}", "ok.json", "ok")["name"], "ok");
}

TEST(Presets, SectionChecksNameTheKeyAndTheCommandLineOption) {
  const KeyTable keys = {integer_key("epochs", 1, 10, "Epochs")};
  const nlohmann::json all = {{"name", "p"}, {"sec", {{"epochs", 50}}}};
  try {
    check_preset_section(all, "sec", keys, "preset p");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sec.epochs 50"), std::string::npos) << e.what();
  }
  const std::string typed = "50";
  try {
    check_preset_section(all, "sec", keys, "preset p", [&](const Key&) { return &typed; });
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--epochs 50"), std::string::npos) << e.what();
  }
  EXPECT_THROW(check_preset_section({{"sec", 3}}, "sec", keys, "preset p"), InputError);
  EXPECT_EQ(check_preset_section({{"sec", {{"epochs", 4}}}}, "sec", keys, "preset p")["epochs"], 4);
}

}  // namespace
}  // namespace dnf::cli
