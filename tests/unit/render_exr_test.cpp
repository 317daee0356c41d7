// End to end: a VDB level set and a mesh sequence through the renderer into OpenEXR, read
// back with OpenEXR: depth is finite exactly where the mesh covers the picture.
#include <gtest/gtest.h>

#include <openvdb/tools/LevelSetSphere.h>

#include <cmath>
#include <cstdlib>

#include "common/cli/program.hpp"
#include "common/io/mesh_io.hpp"
#include "common/io/vdb.hpp"
#include "common/render/image.hpp"
#include "common/render/load.hpp"
#include "common/render/sheet.hpp"
#include "tests/unit/test_util.hpp"

using namespace dnf::render;

namespace {
void expect_depth_where_covered(const Image& img, int min_covered) {
  int covered = 0;
  for (int i = 0; i < img.width * img.height; ++i) {
    const bool hit = std::isfinite(img.depth[i]);
    // Anti-aliased edges have partial alpha; any coverage means a sample hit the surface.
    EXPECT_EQ(hit, img.rgba[4 * i + 3] > 0) << "pixel " << i;
    if (hit) {
      ++covered;
      const float* n = &img.normal[3 * i];
      EXPECT_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0, 1e-3);
    }
  }
  EXPECT_GT(covered, min_covered);
}

void write_sphere_vdb(const std::string& path) {
  openvdb::initialize();
  auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.5f, openvdb::Vec3f(0, 0, 0), 0.02f);
  dnf::h5::Provenance prov;
  prov.format = dnf::io::kLevelSetFormat;
  dnf::io::write_level_set(path, grid, prov, false);
}
}  // namespace

TEST(RenderExr, LevelSetIsMeshedAtItsZeroCrossing) {
  dnf::test::TempDir dir;
  write_sphere_vdb(dir.file("s.vdb"));
  const dnf::MeshSequence s = load_renderable(dir.file("s.vdb"));
  ASSERT_EQ(s.num_frames, 1);
  ASSERT_GT(s.num_vertices, 100);
  for (int64_t v = 0; v < s.num_vertices; ++v) {
    const float* p = s.frame(0) + 3 * v;
    EXPECT_NEAR(std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]), 0.5, 0.02);
  }
  std::vector<SheetRow> rows(1);
  rows[0].sequence = &s;
  rows[0].frames = {0};
  SheetOptions opt;
  opt.cell_width = opt.cell_height = 64;
  const Image img = render_sheet(rows, opt);
  write_exr(dir.file("s.exr"), img, false);
  expect_depth_where_covered(read_exr(dir.file("s.exr")), 1000);
}

TEST(RenderExr, TheRenderProgramWritesAReadableExr) {
  const char* bin = std::getenv("DNF_BIN");
  if (!bin) GTEST_SKIP() << "DNF_BIN not set (ctest sets it)";
  dnf::test::TempDir dir;
  write_sphere_vdb(dir.file("s.vdb"));
  dnf::io::write_mesh(dir.file("box.obj"), dnf::test::make_box(1, 0.5, 0.25), false);
  const std::string cmd = std::string(bin) + "/render " + dir.file("s.vdb") + " " + dir.file("box.obj") + " -o " +
                          dir.file("out.png") + " --exr " + dir.file("out.exr") + " --size 48x40 --quiet";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Image img = read_exr(dir.file("out.exr"));
  EXPECT_EQ(img.width, 48 + 2 * 4);
  EXPECT_EQ(img.height, 2 * 40 + 3 * 4);
  expect_depth_where_covered(img, 500);
  EXPECT_TRUE(dnf::test::file_exists(dir.file("out.png")));
}
