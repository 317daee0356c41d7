// Round trips and rejection of corrupted inputs for every format in common/io.
#include <dlfcn.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <blosc.h>
#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <zlib.h>

#include "common/io/atomic_file.hpp"
#include "common/io/checksum.hpp"
#include "common/io/error.hpp"
#include "common/io/h5.hpp"
#include "common/io/mesh_io.hpp"
#include "common/io/vdb.hpp"
#include "tests/unit/test_util.hpp"

namespace dnf {
namespace {

h5::Provenance prov(const std::string& format = "dnf.test") {
  h5::Provenance p;
  p.format = format;
  p.producer = "io_formats_test";
  p.command = "io_formats_test --seed 7";
  p.config = {{"answer", 42}, {"nested", {{"a", 1.5}}}};
  p.seed = 7;
  return p;
}

std::vector<char> bytes_of(const std::string& path) { return io::read_all(path); }

void write_bytes(const std::string& path, const std::vector<char>& b) {
  std::ofstream(path, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
}

// Runs f and expects an InputError (exit 3) with a one-line message containing `needle`.
template <class F>
void expect_invalid(F&& f, const std::string& needle) {
  try {
    f();
    FAIL() << "no error; expected one mentioning " << needle;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), kExitInvalidInput) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

MeshSequence random_sequence(int frames, uint32_t seed) {
  // Coordinates on a 1/1024 grid keep frame0 + (frame - frame0) exact in float32.
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> q(-1024, 1024);
  Mesh m = test::make_sphere(0.5f, 1);
  std::vector<Mesh> fr;
  for (int f = 0; f < frames; ++f) {
    Mesh g = m;
    for (auto& v : g.vertices)
      for (auto& c : v) c = q(rng) / 1024.0f;
    fr.push_back(g);
  }
  return MeshSequence::from_meshes(fr);
}

TEST(H5, RoundTripEveryDtypeBitExact) {
  test::TempDir dir;
  const std::string path = dir.file("a.h5");
  std::mt19937 rng(1);
  std::vector<float> f(300000);
  for (auto& x : f) x = std::uniform_real_distribution<float>(-1, 1)(rng);
  f[3] = std::nextafter(1.0f, 2.0f);
  std::vector<double> d = {1.0 / 3.0, -2.5e300};
  std::vector<int32_t> i32 = {-5, 0, 2147483647};
  std::vector<int64_t> i64 = {-9000000000LL, 1};
  std::vector<uint8_t> u8 = {0, 255, 7, 9};
  {
    h5::Writer w(path, prov(), false);
    w.write("group/floats", f.data(), {100000, 3});
    w.write("doubles", d);
    w.write("ints", i32);
    w.write("longs", i64);
    w.write("bytes", u8.data(), {2, 2});
    w.write_strings("names", {"horse", "", "été"});
    w.set_attr("group/floats", "unit", "metre");
    w.set_attr("scale", 0.25);
    w.set_attr("translation", nlohmann::json::array({1.0, 2.0, 3.5}));
    w.commit();
  }
  h5::Reader r(path);
  r.expect_format("dnf.test", 1);
  EXPECT_EQ(r.version(), "1.0");
  EXPECT_EQ(r.seed(), 7u);
  EXPECT_EQ(r.config()["nested"]["a"], 1.5);
  EXPECT_EQ(r.attr("", "command"), "io_formats_test --seed 7");
  const auto rf = r.read_f32("group/floats", {-1, 3});
  EXPECT_EQ(rf.shape, (h5::Shape{100000, 3}));
  EXPECT_EQ(std::memcmp(rf.data.data(), f.data(), f.size() * 4), 0);
  EXPECT_EQ(r.read_f64("doubles").data, d);
  EXPECT_EQ(r.read_i32("ints").data, i32);
  EXPECT_EQ(r.read_i64("longs").data, i64);
  EXPECT_EQ(r.read_u8("bytes", {2, 2}).data, u8);
  EXPECT_EQ(r.read_strings("names", 3), (std::vector<std::string>{"horse", "", "été"}));
  EXPECT_EQ(r.attr("group/floats", "unit"), "metre");
  EXPECT_EQ(r.attr("", "scale"), 0.25);
  EXPECT_EQ(r.attr("", "translation"), nlohmann::json::array({1.0, 2.0, 3.5}));
  EXPECT_EQ(r.datasets(), (std::vector<std::string>{"bytes", "doubles", "group/floats", "ints", "longs", "names"}));
  EXPECT_EQ(r.children("group"), (std::vector<std::string>{"floats"}));
}

TEST(H5, ReaderRejectsWrongFormatVersionShapeAndDtype) {
  test::TempDir dir;
  const std::string path = dir.file("a.h5");
  {
    h5::Provenance p = prov("dnf.sdf-samples");
    p.version = "2.1";
    h5::Writer w(path, p, false);
    std::vector<float> pts(30, 0.5f);
    w.write("points", pts.data(), {10, 3});
    w.commit();
  }
  h5::Reader r(path);
  expect_invalid([&] { r.expect_format("dnf.motion-samples", 1); }, "format is 'dnf.sdf-samples'");
  expect_invalid([&] { r.expect_format("dnf.sdf-samples", 1); }, "newer");
  EXPECT_NO_THROW(r.expect_format("dnf.sdf-samples", 2));
  expect_invalid([&] { r.read_f32("points", {-1, 4}); }, "points");
  expect_invalid([&] { r.read_f32("points", {-1, 4}); }, "expected [*, 4]");
  expect_invalid([&] { r.read_i32("points"); }, "dtype float32, expected int32");
  expect_invalid([&] { r.read_f32("sdf"); }, "missing dataset");
  expect_invalid([&] { r.read_f32("no/such/group"); }, "missing dataset");
  expect_invalid([&] { r.attr("", "nothing"); }, "missing attribute");
}

TEST(H5, TruncatedAndGarbageFilesAreRejected) {
  test::TempDir dir;
  const std::string path = dir.file("a.h5");
  {
    h5::Writer w(path, prov(), false);
    std::vector<float> big(200000, 1.0f);
    w.write("points", big.data(), {200000});
    w.commit();
  }
  auto b = bytes_of(path);
  // b.size() - 30: the HDF5 data itself is cut (the 24-byte dnf4d trailer is gone with it).
  for (size_t keep : {size_t(4), size_t(100), b.size() / 2, b.size() - 30}) {
    const std::string cut = dir.file("cut.h5");
    write_bytes(cut, std::vector<char>(b.begin(), b.begin() + keep));
    expect_invalid(
        [&] {
          h5::Reader r(cut);
          r.read_f32("points");
        },
        "cut.h5");
  }
  write_bytes(dir.file("junk.h5"), std::vector<char>(1000, 'x'));
  expect_invalid([&] { h5::Reader r(dir.file("junk.h5")); }, "not an HDF5 file");
  expect_invalid([&] { h5::Reader r(dir.file("absent.h5")); }, "absent.h5");
}

TEST(H5, AtomicWritesLeaveNothingOnFailureAndRefuseOverwrite) {
  test::TempDir dir;
  const std::string path = dir.file("out.h5");
  {
    h5::Writer w(path, prov(), false);
    std::vector<float> v(10, 1.0f);
    w.write("x", v);
    // Destroyed without commit(): as if the program failed half-way.
  }
  EXPECT_FALSE(test::file_exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  {
    h5::Writer w(path, prov(), false);
    w.commit();
  }
  EXPECT_TRUE(test::file_exists(path));
  try {
    h5::Writer w(path, prov(), false);
    FAIL() << "overwrote without --force";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), kExitFailure);
    EXPECT_EQ(e.hint(), "pass --force to replace it");
  }
  h5::Writer w(path, prov(), true);
  w.commit();
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
}

TEST(H5, SameDataGivesSameBytes) {
  // No object timestamps: a file written twice, a second apart, is byte-identical.
  test::TempDir dir;
  for (const char* name : {"a.h5", "b.h5"}) {
    h5::Writer w(dir.file(name), prov(), false);
    std::vector<float> v(100000, 0.5f);
    w.write("network/layer0/weight", v.data(), {1000, 100});
    w.write_strings("names", {"x"});
    w.create_group("empty/group");
    w.set_attr("network/layer0/weight", "note", "n");
    w.commit();
    if (name[0] == 'a') sleep(1);
  }
  EXPECT_EQ(bytes_of(dir.file("a.h5")), bytes_of(dir.file("b.h5")));
}

TEST(H5, StdoutImageReadsBackAsFile) {
  test::TempDir dir;
  const std::string captured = dir.file("stdout.bin");
  // Point fd 1 at a file while the writer emits its image to "-".
  fflush(stdout);
  const int saved = dup(1);
  const int fd = open(captured.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
  ASSERT_GE(fd, 0);
  dup2(fd, 1);
  close(fd);
  {
    h5::Writer w("-", prov("dnf.piped"), false);
    std::vector<int32_t> v = {1, 2, 3};
    w.write("v", v);
    w.commit();
  }
  std::cout.flush();
  dup2(saved, 1);
  close(saved);
  const auto img = bytes_of(captured);
  ASSERT_TRUE(io::is_hdf5_bytes(img));
  h5::Reader r(img, "<stdin>");
  r.expect_format("dnf.piped", 1);
  EXPECT_EQ(r.read_i32("v").data, (std::vector<int32_t>{1, 2, 3}));
}

TEST(Anime, RoundTripBitExact) {
  test::TempDir dir;
  MeshSequence s = random_sequence(5, 3);
  const auto bytes = io::encode_anime(s);
  write_bytes(dir.file("a.anime"), bytes);
  const MeshSequence back = io::read_sequence(dir.file("a.anime"));
  EXPECT_EQ(back.num_frames, 5);
  EXPECT_EQ(back.num_vertices, s.num_vertices);
  EXPECT_EQ(back.faces, s.faces);
  EXPECT_EQ(std::memcmp(back.positions.data(), s.positions.data(), s.positions.size() * 4), 0);
  EXPECT_EQ(io::encode_anime(back), bytes);
  // And through our writer, by extension.
  io::write_sequence(dir.file("b.anime"), back, prov(), false);
  EXPECT_EQ(bytes_of(dir.file("b.anime")), bytes);
}

TEST(Anime, CorruptFilesAreRejected) {
  test::TempDir dir;
  const auto good = io::encode_anime(random_sequence(3, 4));
  auto put = [&](std::vector<char> b) {
    write_bytes(dir.file("x.anime"), b);
    return dir.file("x.anime");
  };
  expect_invalid([&] { io::read_sequence(put({good.begin(), good.begin() + 8})); }, "too short");
  expect_invalid([&] { io::read_sequence(put({good.begin(), good.end() - 4})); }, "does not match its header");
  auto b = good;
  const int32_t huge = 2000000000;
  std::memcpy(b.data() + 4, &huge, 4);  // vertex count far beyond the file size
  expect_invalid([&] { io::read_sequence(put(b)); }, "does not match its header");
  b = good;
  const int32_t neg = -1;
  std::memcpy(b.data(), &neg, 4);
  expect_invalid([&] { io::read_sequence(put(b)); }, "must be positive");
  // All counts at int32 max: the size arithmetic must not overflow into a match.
  b = good;
  const int32_t mx = 2147483647;
  for (int k = 0; k < 3; ++k) std::memcpy(b.data() + 4 * k, &mx, 4);
  expect_invalid([&] { io::read_sequence(put(b)); }, "does not match its header");
  b = good;
  int32_t nv;
  std::memcpy(&nv, b.data() + 4, 4);
  const int32_t bad_index = nv + 5;
  std::memcpy(b.data() + 12 + 12 * nv, &bad_index, 4);
  expect_invalid([&] { io::read_sequence(put(b)); }, "out of range");
  b = good;
  const float nan = std::nanf("");
  std::memcpy(b.data() + 12 + 4, &nan, 4);
  expect_invalid([&] { io::read_sequence(put(b)); }, "not finite");
  b = good;
  std::memcpy(b.data() + b.size() - 4, &nan, 4);  // in the last frame's offsets
  expect_invalid([&] { io::read_sequence(put(b)); }, "frame 2");
}

TEST(MeshSequenceH5, RoundTripWithAttributes) {
  test::TempDir dir;
  MeshSequence s = random_sequence(4, 5);
  s.attrs = {{"name", "horse_walk"}, {"fps", 30}, {"normalization_translation", {0.5, 0.25, 0.0}}};
  io::write_sequence(dir.file("s.h5"), s, prov(), false);
  const MeshSequence back = io::read_sequence(dir.file("s.h5"));
  EXPECT_EQ(back.positions, s.positions);
  EXPECT_EQ(back.faces, s.faces);
  EXPECT_EQ(back.attrs, s.attrs);
  h5::Reader r(dir.file("s.h5"));
  EXPECT_EQ(r.attr("", "name"), "horse_walk");
  EXPECT_EQ(r.format(), io::kMeshSequenceFormat);
}

TEST(MeshSequenceH5, RejectsBadFacesAndNaN) {
  test::TempDir dir;
  {
    h5::Writer w(dir.file("bad.h5"), prov(io::kMeshSequenceFormat), false);
    std::vector<float> v = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::vector<int32_t> f = {0, 1, 3};
    w.write("vertices", v.data(), {1, 3, 3});
    w.write("faces", f.data(), {1, 3});
    w.commit();
  }
  expect_invalid([&] { io::read_sequence(dir.file("bad.h5")); }, "out of range");
  {
    h5::Writer w(dir.file("nan.h5"), prov(io::kMeshSequenceFormat), false);
    std::vector<float> v = {0, 0, 0, 1, std::nanf(""), 0, 0, 1, 0};
    std::vector<int32_t> f = {0, 1, 2};
    w.write("vertices", v.data(), {1, 3, 3});
    w.write("faces", f.data(), {1, 3});
    w.commit();
  }
  expect_invalid([&] { io::read_sequence(dir.file("nan.h5")); }, "not finite");
  {
    h5::Writer w(dir.file("shape.h5"), prov(io::kMeshSequenceFormat), false);
    std::vector<float> v(9, 0.0f);
    w.write("vertices", v.data(), {3, 3});
    w.commit();
  }
  expect_invalid([&] { io::read_sequence(dir.file("shape.h5")); }, "vertices");
}

TEST(SingleMeshes, RoundTripBitExactInEveryFormat) {
  test::TempDir dir;
  Mesh m = test::make_torus(0.6f, 0.2f, 12, 8);
  std::mt19937 rng(9);
  for (auto& v : m.vertices)
    for (auto& c : v) c += std::uniform_real_distribution<float>(-1e-3f, 1e-3f)(rng);
  for (const char* ext : {".obj", ".ply", ".off"}) {
    const std::string path = dir.file(std::string("m") + ext);
    io::write_mesh(path, m, false);
    const Mesh back = io::read_mesh(path);
    EXPECT_EQ(back.faces, m.faces) << ext;
    ASSERT_EQ(back.vertices.size(), m.vertices.size()) << ext;
    EXPECT_EQ(std::memcmp(back.vertices.data(), m.vertices.data(), m.vertices.size() * 12), 0) << ext;
    const MeshSequence s = io::read_sequence(path);
    EXPECT_EQ(s.num_frames, 1);
  }
}

TEST(SingleMeshes, ParsersHandleVariantsAndRejectCorruption) {
  const std::string obj = "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1/1 2/2/2 3/3/3 -1/4/4\n";
  const Mesh q = io::parse_obj({obj.begin(), obj.end()}, "q.obj");
  EXPECT_EQ(q.num_faces(), 2);
  EXPECT_EQ(q.faces[1], (Tri{0, 2, 3}));
  const std::string bad_obj = "v 0 0 0\nv 1 0 0\nf 1 2 3\n";
  expect_invalid([&] { io::parse_obj({bad_obj.begin(), bad_obj.end()}, "b.obj"); }, "only 2 are defined");
  const std::string nan_obj = "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  expect_invalid([&] { io::parse_obj({nan_obj.begin(), nan_obj.end()}, "n.obj"); }, "not finite");
  const std::string off = "OFF\n# comment\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 255 0 0\n";
  EXPECT_EQ(io::parse_off({off.begin(), off.end()}, "a.off").num_faces(), 1);
  const std::string short_off = "OFF\n4 2 0\n0 0 0\n1 0 0\n";
  expect_invalid([&] { io::parse_off({short_off.begin(), short_off.end()}, "s.off"); }, "ends early");
  const std::string range_off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
  expect_invalid([&] { io::parse_off({range_off.begin(), range_off.end()}, "r.off"); }, "out of range");
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
      "property uchar red\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n"
      "0 0 0 5\n1 0 0 5\n0 1 0 5\n3 0 1 2\n";
  const Mesh p = io::parse_ply({ply.begin(), ply.end()}, "a.ply");
  EXPECT_EQ(p.vertices[1][0], 1.0f);
  EXPECT_EQ(p.num_faces(), 1);
  auto bin = io::encode_ply(test::make_box(1, 1, 1));
  expect_invalid([&] { io::parse_ply({bin.begin(), bin.end() - 20}, "t.ply"); }, "ends early");
  const std::string huge =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  expect_invalid([&] { io::parse_ply({huge.begin(), huge.end()}, "h.ply"); }, "ends early");
}

TEST(LevelSet, VdbRoundTripWithMetadataAndStdinBytes) {
  test::TempDir dir;
  openvdb::initialize();
  auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.5f, openvdb::Vec3f(0, 0, 0), 0.02f);
  io::write_level_set(dir.file("s.vdb"), grid, prov("dnf.level-set"), false, {{"resolution", 100}});
  const io::LevelSet back = io::read_level_set(dir.file("s.vdb"));
  EXPECT_EQ(back.grid->getName(), "sdf");
  EXPECT_EQ(back.metadata["producer"], "io_formats_test");
  EXPECT_EQ(back.metadata["resolution"], 100);
  EXPECT_NEAR(back.grid->voxelSize()[0], 0.02, 1e-9);
  auto acc = back.grid->getConstAccessor();
  auto ref = grid->getConstAccessor();
  for (auto it = grid->cbeginValueOn(); it; ++it)
    ASSERT_EQ(acc.getValue(it.getCoord()), ref.getValue(it.getCoord()));
  write_bytes(dir.file("junk.vdb"), std::vector<char>(100, 'z'));
  expect_invalid([&] { io::read_level_set(dir.file("junk.vdb")); }, "not an OpenVDB file");
  write_bytes(dir.file("empty.vdb"), {});
  expect_invalid([&] { io::read_level_set(dir.file("empty.vdb")); }, "empty.vdb");
}

TEST(LevelSet, DamagedFilesAreRefusedByTheChecksumAndForeignOnesTriedInAChild) {
  test::TempDir dir;
  auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.5f, openvdb::Vec3f(0.f), 0.05f, 3.f);
  io::write_level_set(dir.file("s.vdb"), grid, prov("dnf.level-set"), false);
  const auto good = bytes_of(dir.file("s.vdb"));
  // Any flipped byte after the header is caught by the checksum before OpenVDB reads the trees.
  for (size_t at : {good.size() / 3, good.size() / 2, good.size() - 1}) {
    auto bad = good;
    bad[at] ^= 0x5a;
    expect_invalid([&] { io::parse_level_set(bad, "flipped.vdb"); }, "flipped.vdb");
  }
  // The same grid without our checksum entry (as another program writes it) is read after the
  // trial read in a child; damaged, it is refused, whatever OpenVDB does with it in the child.
  openvdb::GridPtrVec grids{grid};
  std::ostringstream os(std::ios::binary);
  openvdb::io::Stream(os).write(grids);
  const std::string foreign = os.str();
  const std::vector<char> fb(foreign.begin(), foreign.end());
  EXPECT_TRUE(io::parse_level_set(fb, "foreign.vdb").grid);
  auto cut = fb;
  cut.resize(cut.size() * 2 / 3);
  expect_invalid([&] { io::parse_level_set(cut, "cut-foreign.vdb"); }, "cut-foreign.vdb");
  // Sizes before the trees that cannot fit the file are refused before OpenVDB allocates them:
  // here the grid name's length (after the 57-byte header, no file metadata, the grid count).
  auto huge = fb;
  const uint32_t length = 0xfffff000u;
  std::memcpy(huge.data() + 57 + 4 + 4, &length, 4);
  expect_invalid([&] { io::parse_level_set(huge, "huge-name.vdb"); }, "a grid name of 4294963200 bytes");
  // A file written by OpenVDB's File (grid offsets, delayed-load metadata, as Houdini writes) is
  // read too.
  {
    openvdb::io::File f(dir.file("file.vdb"));
    f.write(grids);
    f.close();
  }
  const auto written = bytes_of(dir.file("file.vdb"));
  ASSERT_NE(std::search(written.begin(), written.end(), std::begin("__delayedload"), std::end("__delayedload") - 1),
            written.end());
  EXPECT_TRUE(io::parse_level_set(written, "file.vdb").grid);
  // A matching checksum does not exempt a file from the checks: one of our files with a grid
  // metadata name claiming 2 GB and the checksum computed again (the fuzzer learned to do that;
  // OpenVDB then allocated the name) is refused before OpenVDB reads it.
  {
    auto forged = good;
    const std::string name("\x07\0\0\0command", 11);
    const auto at = std::search(forged.begin(), forged.end(), name.begin(), name.end());
    ASSERT_NE(at, forged.end());
    const uint32_t big = 0x7ffff000u;
    std::memcpy(&*at, &big, 4);
    const std::string key("dnf_checksum\x06\0\0\0string\x10\0\0\0", 26);
    const auto digits = std::search(forged.begin(), forged.end(), key.begin(), key.end()) + 26;
    ASSERT_LT(digits, forged.end());
    std::fill(digits, digits + 16, '0');
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx",
                  static_cast<unsigned long long>(io::checksum64(forged.data(), forged.size())));
    std::copy(hex, hex + 16, digits);
    expect_invalid([&] { io::parse_level_set(forged, "forged.vdb"); }, "a metadata name of 2147479552 bytes");
  }
  // A stream older than OpenVDB 3 (file format below 222) is refused before OpenVDB reads it.
  auto old = fb;
  const uint32_t version = 0;
  std::memcpy(old.data() + 8, &version, 4);
  expect_invalid([&] { io::parse_level_set(old, "old.vdb"); }, "older than OpenVDB 3");
}

// A foreign stream (no dnf4d checksum) of `grid` with the given compression.
static std::vector<char> foreign_vdb(openvdb::FloatGrid::Ptr grid, uint32_t compression) {
  openvdb::GridPtrVec grids{grid};
  std::ostringstream os(std::ios::binary);
  openvdb::io::Stream stream(os);
  stream.setCompression(compression);
  stream.write(grids);
  const std::string s = os.str();
  return {s.begin(), s.end()};
}

// The grids OpenVDB's own Stream reads from `bytes` (the library's readers, no trial), every
// buffer at once (not delay-loaded).
static openvdb::GridPtrVecPtr library_read(const std::vector<char>& bytes) {
  std::istringstream in(std::string(bytes.begin(), bytes.end()), std::ios::binary);
  return openvdb::io::Stream(in, /*delayLoad=*/false).getGrids();
}

// Every value of `want` is in the first grid read from `bytes`.
static void expect_same_values(const openvdb::FloatGrid& want, const std::vector<char>& bytes, const char* what) {
  const auto got = openvdb::gridPtrCast<openvdb::FloatGrid>(library_read(bytes)->at(0));
  ASSERT_TRUE(got) << what;
  auto acc = got->getConstAccessor();
  size_t checked = 0;
  for (auto it = want.cbeginValueAll(); it; ++it, ++checked) ASSERT_EQ(acc.getValue(it.getCoord()), *it) << what;
  EXPECT_GT(checked, 1000u) << what;
}

// The first offset of `b` where a chunk starts whose size word `accept` takes (given the size
// word and the bytes after it; it returns the chunk's uncompressed size, 0 for no chunk).
template <class Accept>
static std::pair<size_t, size_t> find_chunk(const std::vector<char>& b, Accept accept) {
  for (size_t p = 0; p + 8 + 16 < b.size(); ++p) {
    int64_t n = 0;
    std::memcpy(&n, b.data() + p, 8);
    if (n <= 16 || n > int64_t(b.size() - p - 8)) continue;
    const size_t values = accept(n, b.data() + p + 8);
    if (values > 0) return {p, values};
  }
  return {0, 0};
}

static std::vector<char> with_size_word(const std::vector<char>& b, size_t at, int64_t size) {
  auto out = b;
  std::memcpy(out.data() + at, &size, 8);
  return out;
}

#if OPENVDB_LIBRARY_MAJOR_VERSION_NUMBER == 10
TEST(LevelSet, ChunkSizesAreCheckedBeforeAChunkIsRead) {
  // OpenVDB 10.0.1 read a stored blosc chunk of the file's size into a node's buffer and compared
  // the sizes afterwards (the fuzzer's heap-buffer-overflow); vdb.cpp's chunk readers take the
  // library's place and check first. The program's definitions are the ones the dynamic linker
  // binds (libopenvdb calls them through its PLT):
  for (const char* name :
       {"_ZN7openvdb5v10_02io15bloscFromStreamERSiPcm", "_ZN7openvdb5v10_02io15unzipFromStreamERSiPcm"}) {
    Dl_info where{};
    const void* bound = dlsym(RTLD_DEFAULT, name);
    ASSERT_TRUE(bound && dladdr(bound, &where) && where.dli_fname) << name;
    EXPECT_EQ(std::string(where.dli_fname).find("libopenvdb"), std::string::npos) << name << " is " << where.dli_fname;
  }
  openvdb::initialize();
  auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.5f, openvdb::Vec3f(0.f), 0.05f, 3.f);
  // OpenVDB compresses level sets with blosc only (it drops zip for them); a copy of no class
  // gets zip.
  const auto plain = openvdb::gridPtrCast<openvdb::FloatGrid>(grid->deepCopyGrid());
  plain->setGridClass(openvdb::GRID_UNKNOWN);
  using openvdb::io::COMPRESS_ACTIVE_MASK;
  using openvdb::io::COMPRESS_BLOSC;
  using openvdb::io::COMPRESS_ZIP;
  const auto blosc = foreign_vdb(grid, COMPRESS_BLOSC | COMPRESS_ACTIVE_MASK);
  const auto zip = foreign_vdb(plain, COMPRESS_ZIP | COMPRESS_ACTIVE_MASK);
  // Both codecs, with and without the active mask, read every value back.
  expect_same_values(*grid, blosc, "blosc, mask");
  expect_same_values(*grid, foreign_vdb(grid, COMPRESS_BLOSC), "blosc");
  expect_same_values(*grid, zip, "zip, mask");
  expect_same_values(*grid, foreign_vdb(plain, COMPRESS_ZIP), "zip");
  EXPECT_TRUE(io::parse_level_set(blosc, "blosc.vdb").grid);

  // Blosc: a chunk is its compressed size, then a blosc header that says so.
  const auto [at, values] = find_chunk(blosc, [](int64_t n, const char* chunk) {
    size_t nb = 0;
    return blosc_cbuffer_validate(chunk, size_t(n), &nb) == 0 && nb % 4 == 0 ? nb : size_t(0);
  });
  ASSERT_GT(values, 0u) << "no blosc chunk found";
  int64_t n = 0;
  std::memcpy(&n, blosc.data() + at, 8);
  // A stored chunk claiming more than the node's buffer holds (here 6,349 bytes more, as the
  // fuzzer's file did): refused before a byte is read.
  expect_invalid([&] { io::parse_level_set(with_size_word(blosc, at, -int64_t(values) - 6349), "stored.vdb"); },
                 "a stored blosc chunk of " + std::to_string(values + 6349) + " bytes where " + std::to_string(values) +
                     " are expected");
  expect_invalid(
      [&] { io::parse_level_set(with_size_word(blosc, at, std::numeric_limits<int64_t>::min()), "min.vdb"); },
      "a stored blosc chunk of 9223372036854775808 bytes");
  // A compressed chunk larger than blosc can make for the values, and one whose header claims
  // more bytes than the chunk has.
  expect_invalid([&] { io::parse_level_set(with_size_word(blosc, at, int64_t(values) + 17), "big.vdb"); },
                 "a blosc chunk of " + std::to_string(values + 17) + " bytes for " + std::to_string(values));
  {
    auto header = blosc;
    const uint32_t cbytes = uint32_t(n) + 100;
    std::memcpy(header.data() + at + 8 + 12, &cbytes, 4);
    expect_invalid([&] { io::parse_level_set(header, "header.vdb"); }, "whose header does not fit its");
  }

  // Zip: a chunk is its compressed size, then a zlib stream (first byte 0x78). parse_level_set
  // reads every grid before it looks at their class, so the damage is found in this one too.
  std::vector<Bytef> out(size_t(1) << 17);
  const auto [zat, zvalues] = find_chunk(zip, [&](int64_t n, const char* chunk) {
    uLongf m = out.size();
    const bool ok = uint8_t(chunk[0]) == 0x78 &&
                    uncompress(out.data(), &m, reinterpret_cast<const Bytef*>(chunk), uLong(n)) == Z_OK && m % 4 == 0;
    return ok ? size_t(m) : size_t(0);
  });
  ASSERT_GT(zvalues, 0u) << "no zip chunk found";
  expect_invalid([&] { io::parse_level_set(with_size_word(zip, zat, -int64_t(zvalues) - 4), "stored-zip.vdb"); },
                 "a stored zip chunk of " + std::to_string(zvalues + 4) + " bytes where " + std::to_string(zvalues) +
                     " are expected");
  const int64_t bound = int64_t(compressBound(uLong(zvalues)));
  expect_invalid([&] { io::parse_level_set(with_size_word(zip, zat, bound + 1), "big-zip.vdb"); },
                 "a zip chunk of " + std::to_string(bound + 1) + " bytes for " + std::to_string(zvalues));
  {
    auto bad = zip;
    for (int i = 2; i < 10; ++i) bad[zat + 8 + i] ^= 0x55;
    expect_invalid([&] { io::parse_level_set(bad, "inflate.vdb"); }, "a zip chunk that does not decompress to");
  }
  // The library's own Stream, reading in this process, meets the same check.
  try {
    library_read(with_size_word(zip, zat, -int64_t(zvalues) - 4));
    ADD_FAILURE() << "the library read a damaged zip chunk";
  } catch (const openvdb::RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("a stored zip chunk of"), std::string::npos) << e.what();
  }
}
#endif

TEST(H5, TrailerChecksumCatchesDamageAndFilesWithoutOneAreTriedInAChild) {
  test::TempDir dir;
  const std::string path = dir.file("t.h5");
  {
    h5::Writer w(path, prov(), false);
    std::vector<float> v(5000);
    for (size_t i = 0; i < v.size(); ++i) v[i] = float(i);
    w.write("points", v.data(), {5000});
    w.set_attr("note", "kept");
    w.commit();
  }
  const auto good = bytes_of(path);
  ASSERT_GT(good.size(), 24u);
  EXPECT_EQ(std::string(good.end() - 24, good.end() - 16), "DNFH5CK1");
  for (size_t at : {size_t(60), good.size() / 2, good.size() - 30}) {
    auto bad = good;
    bad[at] ^= 0x01;
    expect_invalid([&] { h5::Reader r(bad, "flip.h5"); }, "flip.h5");
  }
  auto grown = good;
  grown.push_back('x');  // a byte after the trailer
  expect_invalid([&] { h5::Reader r(grown, "grown.h5"); }, "bytes added or removed");
  // Without the trailer (dnf4d 0.2 files): read after the trial read, same contents.
  const std::vector<char> old(good.begin(), good.end() - 24);
  h5::Reader r(old, "old.h5");
  EXPECT_EQ(r.read_f32("points").data[4999], 4999.0f);
  EXPECT_EQ(r.attr("", "note"), "kept");
}

TEST(Anime, CountsWhoseProductPassesTwoToThe63AreRefusedBySize) {
  // frames 2^31-1, vertices 2^31-1: (frames - 1) * vertices * 12 overflows int64.
  std::vector<char> b(20, 0);
  const int32_t h[3] = {0x7fffffff, 0x7fffffff, 1};
  std::memcpy(b.data(), h, 12);
  expect_invalid([&] { io::parse_anime(b, "huge.anime"); }, "does not match its header");
}

TEST(Ply, CountsBeyondTheBodyHugeIndicesAndOutOfRangeCoordinatesAreRefused) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                           "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const auto bytes = [](const std::string& t) { return std::vector<char>(t.begin(), t.end()); };
  expect_invalid([&] { io::parse_ply(bytes(head + "0 0 0\n1 0 0\n0 1 1e300\n3 0 1 2\n"), "far.ply"); }, "not a finite float");
  expect_invalid([&] { io::parse_ply(bytes(head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 88888888888888888888\n"), "idx.ply"); },
                 "not an integer index");
  expect_invalid(
      [&] {
        io::parse_ply(bytes("ply\nformat ascii 1.0\nelement vertex 2147483647\nproperty float x\nproperty float y\n"
                            "property float z\nend_header\n0 0 0\n"),
                      "count.ply");
      },
      "promises 2147483647 rows");
  // An element without properties holds no bytes: skipped however large its count.
  const Mesh m = io::parse_ply(bytes("ply\nformat ascii 1.0\nelement junk 2147483647\n" + head.substr(21) +
                                     "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                               "junk.ply");
  EXPECT_EQ(m.num_faces(), 1);
}

TEST(Errors, MessagesFromFileContentStayOnOneLine) {
  const InputError e(std::string("line 3: 'a\nb\rc\x01' is not a number"), "x.obj");
  EXPECT_EQ(std::string(e.what()), "line 3: 'a?b?c?' is not a number (x.obj)");
  const InputError longer(std::string(5000, 'q'), "y.obj");
  EXPECT_LT(std::string(longer.what()).size(), 400u);
  EXPECT_NE(std::string(longer.what()).find("(y.obj)"), std::string::npos);
}

}  // namespace
}  // namespace dnf
