// The report of a run folder end to end on a hand-made run (two animals, a manifest, a
// stage-times log): what it writes, what it says about missing inputs, and the house rules
// (no overwrite without --force, nothing left behind on failure, never replacing the run).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/io/mesh_io.hpp"
#include "common/io/tsv.hpp"
#include "common/meshing/gltf.hpp"
#include "common/report/report.hpp"
#include "common/report/run_folder.hpp"
#include "tests/unit/test_util.hpp"

namespace fs = std::filesystem;
using namespace dnf::report;

namespace {
void write(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << text;
}
std::string read(const std::string& path) {
  const auto b = dnf::io::read_all(path);
  return {b.begin(), b.end()};
}
dnf::MeshSequence walking_box(int frames, float scale) {
  std::vector<dnf::Mesh> f;
  for (int i = 0; i < frames; ++i) {
    dnf::Mesh m = dnf::test::make_box(0.5f * scale, 0.4f * scale, 0.3f * scale);
    for (auto& v : m.vertices) v[0] += 0.05f * i * scale;
    f.push_back(m);
  }
  return dnf::MeshSequence::from_meshes(f);
}

// A run folder as the pipeline leaves it, without metrics and HDF5 outputs.
struct FakeRun {
  dnf::test::TempDir tmp;
  std::string dir = tmp.file("run");
  FakeRun() {
    write(dir + "/generated/manifest.tsv", "file\tname\tframes\nsample_0000.anime\tsample_0000\t4\n");
    dnf::meshing::write_glb(dir + "/generated/sample_0000.glb", walking_box(4, 1), {}, false);
    fs::create_directories(dir + "/data");
    dnf::io::write_all(dir + "/data/box_walk.anime", dnf::io::encode_anime(walking_box(6, 10)), false);
    write(dir + "/manifest.tsv", "file\tname\tidentity\tbody_plan\tmotion\tsplit\n/nowhere/box_walk.anime\tbox_walk\tbox\t-\twalk\ttrain\n"
                                 "/nowhere/box_run.anime\tbox_run\tbox\t-\trun\ttest\n");
    write(dir + "/generated/extract.json", R"j({"format": "dnf.level-set", "producer": "extract (dnf4d 0.1.0)",
                                              "command": "extract generated.h5 -o generated", "config": {}})j");
    write(dir + "/logs/stage-times.tsv", "extract\t" + dir + "/generated/manifest.tsv\t2.5\n");
  }
  ReportOptions options(const std::string& out) const {
    ReportOptions o;
    o.run_dir = dir;
    o.output = out;
    o.command = "report run";
    return o;
  }
};
}  // namespace

TEST(ReportFolder, StageTimesKeepTheLastRunOfEachTargetAndSkipBrokenLines) {
  dnf::test::TempDir tmp;
  write(tmp.file("t.tsv"), "fit-shape\ta.h5\t10\nsample\tg.h5\t1.5\nfit-shape\ta.h5\t12.25\nhalf a li\nx\ty\tz\n");
  int skipped = 0;
  const auto times = read_stage_times(tmp.file("t.tsv"), &skipped);
  ASSERT_EQ(times.size(), 2u);
  EXPECT_EQ(times[0].target, "a.h5");
  EXPECT_EQ(times[0].seconds, 12.25);
  EXPECT_EQ(times[1].stage, "sample");
  EXPECT_EQ(skipped, 2);
}

TEST(ReportFolder, TsvRowsMustMatchTheHeader) {
  dnf::test::TempDir tmp;
  write(tmp.file("m.tsv"), "file\tname\na.anime\ta\nb.anime\n");
  EXPECT_THROW(dnf::io::read_tsv(tmp.file("m.tsv")), dnf::InputError);
}

TEST(ReportFolder, FindsTrainingSequencesMovedWithTheRun) {
  FakeRun run;
  const RunFolder r = read_run_folder(run.dir, "");
  ASSERT_EQ(r.generated.size(), 1u);
  EXPECT_EQ(r.generated[0].frames, 4);
  ASSERT_EQ(r.training.size(), 1u);  // the test split is not training
  EXPECT_EQ(r.training[0].sequence, run.dir + "/data/box_walk.anime");
  EXPECT_EQ(r.training[0].frames, 4);  // shown as long as the generated ones
  EXPECT_FALSE(r.metrics);
}

TEST(ReportFolder, WritesThePageTheModelsAndTheViewer) {
  FakeRun run;
  const std::string out = run.tmp.file("report");
  const ReportSummary s = write_report(run.options(out));
  EXPECT_EQ(s.generated, 1);
  EXPECT_EQ(s.training, 1);
  for (const char* f : {"index.html", "viewer.js", "models/g-sample_0000.glb", "models/g-sample_0000.glb.js",
                        "models/t-box_walk.glb", "models/t-box_walk.glb.js"})
    EXPECT_TRUE(fs::is_regular_file(out + "/" + f)) << f;
  const std::string page = read(out + "/index.html");
  EXPECT_NE(page.find("No metrics.json"), std::string::npos);
  EXPECT_NE(page.find("data-model=\"g-sample_0000\""), std::string::npos);
  EXPECT_NE(page.find("<script src=\"models/t-box_walk.glb.js\"></script>"), std::string::npos);
  EXPECT_NE(page.find("<code>generated/manifest.tsv</code>"), std::string::npos);  // stage target, relative
  EXPECT_NE(page.find("<pre>extract generated.h5 -o generated</pre>"), std::string::npos);  // provenance
  EXPECT_EQ(page.find(run.dir + "/data"), std::string::npos);                      // no absolute paths
  EXPECT_NE(read(out + "/viewer.js").find("dnfReport"), std::string::npos);
  // The generated .glb is shipped byte for byte; the training one is cut to 4 frames.
  EXPECT_EQ(dnf::io::read_all(out + "/models/g-sample_0000.glb"), dnf::io::read_all(run.dir + "/generated/sample_0000.glb"));
  const std::string js = read(out + "/models/t-box_walk.glb.js");
  EXPECT_NE(js.find("[\"t-box_walk\"] = \"Z2xURg"), std::string::npos);  // base64 of "glTF"
  const std::string t = read(out + "/models/t-box_walk.glb");
  EXPECT_NE(t.find("\"frame3\""), std::string::npos);
  EXPECT_EQ(t.find("\"frame4\""), std::string::npos);
}

TEST(ReportFolder, ReplacesOnlyWithForceAndOnlyAReport) {
  FakeRun run;
  const std::string out = run.tmp.file("report");
  write_report(run.options(out));
  EXPECT_THROW(write_report(run.options(out)), dnf::Failure);
  ReportOptions o = run.options(out);
  o.force = true;
  write_report(o);
  EXPECT_TRUE(fs::is_regular_file(out + "/index.html"));

  write(run.tmp.file("notes/todo.txt"), "mine");
  o.output = run.tmp.file("notes");
  EXPECT_THROW(write_report(o), dnf::Failure);
  EXPECT_EQ(read(run.tmp.file("notes/todo.txt")), "mine");
  o.output = run.dir;
  EXPECT_THROW(write_report(o), dnf::UsageError);
  o.output = run.tmp.path();
  EXPECT_THROW(write_report(o), dnf::UsageError);
}

TEST(ReportFolder, ABrokenInputLeavesNothingBehind) {
  FakeRun run;
  write(run.dir + "/generated/sample_0000.glb", "glTF but not really");
  const std::string out = run.tmp.file("report");
  EXPECT_THROW(write_report(run.options(out)), dnf::InputError);
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(run.tmp.path()))
    EXPECT_EQ(e.path().filename().string().find("report."), std::string::npos) << e.path();
}

TEST(ReportFolder, RefusesAFolderThatIsNoRun) {
  dnf::test::TempDir tmp;
  ReportOptions o;
  o.run_dir = tmp.path();
  o.output = tmp.file("report");
  EXPECT_THROW(write_report(o), dnf::InputError);
  o.run_dir = tmp.file("missing");
  EXPECT_THROW(write_report(o), dnf::InputError);
}
