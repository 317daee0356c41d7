// The renderer: PNG and EXR round trips, frame selections, and a rasterized sphere checked
// against its closed form (coverage area, depth and normal at the centre).
#include <gtest/gtest.h>

#include <cmath>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/render/image.hpp"
#include "common/render/raster.hpp"
#include "common/render/sheet.hpp"
#include "tests/unit/test_util.hpp"

using namespace dnf::render;

TEST(RenderPng, EncodeDecodeRoundTrip) {
  const int w = 37, h = 11;
  std::vector<uint8_t> rgb(w * h * 3);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>((i * 37 + i / 5) & 0xff);
  const std::vector<char> png = encode_png(rgb.data(), w, h);
  const DecodedPng d = decode_png(png, "mem");
  EXPECT_EQ(d.width, w);
  EXPECT_EQ(d.height, h);
  EXPECT_EQ(d.channels, 3);
  EXPECT_EQ(d.pixels, rgb);
  std::vector<char> bad = png;
  bad[40] ^= 0x55;  // inside the IDAT: CRC mismatch
  EXPECT_THROW(decode_png(bad, "mem"), dnf::InputError);
}

TEST(RenderParseFrames, SlicesListsAndAuto) {
  EXPECT_EQ(parse_frames("0:16:4", 16, "x"), (std::vector<int64_t>{0, 4, 8, 12}));
  EXPECT_EQ(parse_frames("::5", 12, "x"), (std::vector<int64_t>{0, 5, 10}));
  EXPECT_EQ(parse_frames("2:", 4, "x"), (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(parse_frames("-1:", 4, "x"), (std::vector<int64_t>{3}));
  EXPECT_EQ(parse_frames("1,3,99", 4, "x"), (std::vector<int64_t>{1, 3}));
  EXPECT_EQ(parse_frames("auto", 3, "x"), (std::vector<int64_t>{0, 1, 2}));
  const auto a = parse_frames("auto", 16, "x");
  EXPECT_EQ(a.size(), 8u);
  EXPECT_EQ(a.front(), 0);
  EXPECT_EQ(a.back(), 15);
  EXPECT_EQ(parse_frames("0:16:4", 1, "x"), (std::vector<int64_t>{0}));  // a single mesh
  EXPECT_THROW(parse_frames("5:9", 3, "x"), dnf::InputError);
  EXPECT_THROW(parse_frames("a:b", 3, "x"), dnf::UsageError);
  EXPECT_THROW(parse_frames("0:4:0", 3, "x"), dnf::UsageError);
}

TEST(RenderRaster, SphereCoverageDepthAndNormalMatchTheClosedForm) {
  const dnf::Mesh s = dnf::test::make_sphere(1.0f, 4);
  Box box;
  for (const auto& v : s.vertices) box.add(v.data());
  const int W = 200;
  const Camera cam = frame_camera(box, View::Side, W, W, 1, 0.1);
  EXPECT_NEAR(cam.pixels_per_unit, 0.8 * W / 2, 1.0);
  const float bg[3] = {1, 1, 1};
  Image img(W, W, bg);
  std::vector<float> flat;
  for (const auto& v : s.vertices) flat.insert(flat.end(), v.begin(), v.end());
  rasterize(flat.data(), s.num_vertices(), s.faces, cam, Shading{}, img);
  int covered = 0;
  for (int i = 0; i < W * W; ++i) covered += img.rgba[4 * i + 3] > 0;
  const double expected = M_PI * cam.pixels_per_unit * cam.pixels_per_unit;
  EXPECT_NEAR(covered / expected, 1.0, 0.02);
  // Centre pixel: the nearest point is the sphere's front pole, 1 unit before the centre.
  const size_t c = static_cast<size_t>(W / 2) * W + W / 2;
  EXPECT_NEAR(img.depth[c], cam.depth_offset - 1.0, 0.01);
  EXPECT_NEAR(img.normal[3 * c + 2], 1.0, 0.01);  // facing the camera (+z for the side view)
  EXPECT_TRUE(std::isinf(img.depth[0]));           // background corner
  EXPECT_EQ(img.rgba[3], 0.f);
}

TEST(RenderExr, WriteAndReadBackLayers) {
  dnf::test::TempDir dir;
  const float bg[3] = {0.5f, 0.25f, 0.125f};
  Image img(8, 4, bg);
  img.depth[5] = 2.5f;
  img.normal[3 * 5 + 1] = 1.f;
  img.rgba[4 * 5 + 3] = 1.f;
  const std::string path = dir.file("x.exr");
  write_exr(path, img, false, {{"producer", "test"}});
  const Image back = read_exr(path);
  ASSERT_EQ(back.width, 8);
  ASSERT_EQ(back.height, 4);
  EXPECT_EQ(back.rgba, img.rgba);
  EXPECT_EQ(back.depth[5], 2.5f);
  EXPECT_TRUE(std::isinf(back.depth[0]));
  EXPECT_EQ(back.normal[3 * 5 + 1], 1.f);
  EXPECT_THROW(write_exr(path, img, false), dnf::Error);  // exists, no force
}

TEST(RenderSheet, RowsAndColumns) {
  const dnf::Mesh box = dnf::test::make_box(1, 0.5, 0.5);
  dnf::Mesh moved = box;
  for (auto& v : moved.vertices) v[0] += 1;
  const dnf::MeshSequence a = dnf::MeshSequence::from_meshes({box, moved, box});
  const dnf::MeshSequence b = dnf::MeshSequence::from_meshes({box});
  SheetOptions opt;
  opt.cell_width = 40, opt.cell_height = 30, opt.gap = 2, opt.supersample = 1;
  std::vector<SheetRow> rows(2);
  rows[0].sequence = &a, rows[0].frames = {0, 1, 2};
  rows[1].sequence = &b, rows[1].frames = {0};
  const Image img = render_sheet(rows, opt);
  EXPECT_EQ(img.width, 3 * 40 + 4 * 2);
  EXPECT_EQ(img.height, 2 * 30 + 3 * 2);
  // Row 2 has one frame: its last cells are empty background.
  int covered_last = 0;
  for (int y = 2 + 30 + 2; y < 2 + 30 + 2 + 30; ++y)
    for (int x = 2 + 2 * 42; x < 2 + 2 * 42 + 40; ++x) covered_last += img.pixel(x, y)[3] > 0;
  EXPECT_EQ(covered_last, 0);
  int covered_first = 0;
  for (int y = 2; y < 32; ++y)
    for (int x = 2; x < 42; ++x) covered_first += img.pixel(x, y)[3] > 0;
  EXPECT_GT(covered_first, 50);
  // A gallery: the 4 cells flow into 2 columns, 2 rows.
  opt.columns = 2;
  opt.shared_camera = true;
  const Image g = render_sheet(rows, opt);
  EXPECT_EQ(g.width, 2 * 40 + 3 * 2);
  EXPECT_EQ(g.height, 2 * 30 + 3 * 2);
}
