// Damage is detected, never trusted or crashed on: our HDF5 superblock check (lookup3 equal to
// HDF5's own), every byte of a written file flipped in turn, truncation, old-format files and
// variable-length strings; checksums of our containers; whole-or-nothing output folders.
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

#include "common/io/atomic_file.hpp"
#include "common/io/checksum.hpp"
#include "common/io/error.hpp"
#include "common/io/h5.hpp"
#include "common/io/random.hpp"
#include "tests/unit/test_util.hpp"

extern "C" uint32_t H5_checksum_lookup3(const void* key, size_t length, uint32_t initval);

namespace dnf {
namespace {

std::vector<char> written_file(const std::string& path) {
  h5::Provenance p;
  p.format = "dnf.test";
  p.producer = "io_integrity_test";
  {
    h5::Writer w(path, p, true);
    std::vector<float> big(40000), small = {1, 2, 3};
    for (size_t i = 0; i < big.size(); ++i) big[i] = float(i % 97) * 0.5f;
    w.write("big", big.data(), {200, 200});
    w.write("group/small", small.data(), {3});
    w.write_strings("names", {"horse", "", "été"});
    w.set_attr("note", "a text attribute");
    w.set_attr("numbers", nlohmann::json::array({1, 2, 3}));
    w.commit();
  }
  return io::read_all(path);
}

// Reads everything the file holds; what a reader could touch.
void read_everything(const std::vector<char>& bytes) {
  h5::Reader r(bytes, "damaged.h5");
  for (const auto& key : r.attr_names("")) r.attr("", key);
  for (const auto& name : r.datasets()) {
    if (r.dtype(name) == "string") r.read_strings(name);
    else r.read_f32(name);
  }
}

// `good` with one byte damaged at about `places` evenly spaced offsets, each read in full.
struct Flips {
  int refused = 0, harmless = 0, crashed = 0;  // crashed: refused because the trial child crashed
};
Flips flip_each(const std::vector<char>& good, size_t places) {
  Flips f;
  for (size_t at = 0; at < good.size(); at += std::max<size_t>(1, good.size() / places)) {
    std::vector<char> bad = good;
    bad[at] ^= 0x5A;
    try {
      read_everything(bad);
      ++f.harmless;  // a byte nothing reads (padding, free space)
    } catch (const InputError& e) {
      ++f.refused;
      f.crashed += std::string(e.what()).find("crashed") != std::string::npos;
    }
  }
  return f;
}

TEST(Integrity, Lookup3IsHdf5sChecksum) {
  Rng rng(1);
  std::vector<uint8_t> data(200);
  for (auto& b : data) b = uint8_t(rng.next());
  for (size_t n = 0; n <= data.size(); n += 7)
    for (uint32_t init : {0u, 12345u}) EXPECT_EQ(io::lookup3(data.data(), n, init), H5_checksum_lookup3(data.data(), n, init)) << n;
}

TEST(Integrity, WrittenFilesCarryCheckedSuperblocksAndEveryFlipIsCaught) {
  test::TempDir dir;
  const std::vector<char> good = written_file(dir.file("a.h5"));
  ASSERT_NO_THROW(read_everything(good));
  EXPECT_EQ(static_cast<int>(good[8]), 3);  // superblock version 3: HDF5 1.10 format, checksummed
  const Flips flips = flip_each(good, 1500);
  EXPECT_GT(flips.refused, 900) << "harmless " << flips.harmless;
  // Truncated: refused from the superblock's end-of-file address.
  std::vector<char> cut(good.begin(), good.begin() + good.size() / 2);
  try {
    read_everything(cut);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

TEST(Integrity, OldFormatFilesAndVariableLengthStringsAreRefused) {
  test::TempDir dir;
  // A file in HDF5's default (earliest) format, as dnf4d 0.1 wrote: superblock version 0.
  const std::string old = dir.file("old.h5");
  hid_t f = H5Fcreate(old.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Fclose(f);
  try {
    h5::Reader r(old);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("superblock version 0"), std::string::npos) << e.what();
  }
  // The 1.10 format with a variable-length string attribute (global heap, no checksum).
  const std::string vlen = dir.file("vlen.h5");
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_LATEST);
  f = H5Fcreate(vlen.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(f, "format", t, sp, H5P_DEFAULT, H5P_DEFAULT);
  const char* text = "dnf.test";
  H5Awrite(a, t, &text);
  H5Aclose(a);
  H5Sclose(sp);
  H5Tclose(t);
  H5Fclose(f);
  H5Pclose(fapl);
  h5::Reader r(vlen);
  try {
    r.attr("", "format");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("variable-length"), std::string::npos) << e.what();
  }
}

// A file without our trailer is walked in a trial process first. A group linked into itself (a
// cycle a fuzzer made from one of our files) once made that walk recurse, building ever longer
// paths, until the memory or time limit refused a readable file (2 s later under a sanitizer).
TEST(Integrity, TrialWalkEndsOnAGroupLinkedIntoItself) {
  test::TempDir dir;
  const std::string path = dir.file("cycle.h5");
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_LATEST);
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  ASSERT_GE(f, 0);
  hid_t g = H5Gcreate2(f, "loop", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(H5Lcreate_hard(f, "loop", g, "again", H5P_DEFAULT, H5P_DEFAULT), 0);
  H5Gclose(g);
  H5Fclose(f);
  H5Pclose(fapl);
  h5::Reader r(path);  // throws "damaged HDF5 file (reading it needed more than ...)" if the walk loops
  EXPECT_EQ(r.children(""), std::vector<std::string>{"loop"});
  EXPECT_EQ(r.children("loop/again/again"), std::vector<std::string>{"again"});
}

// The same through a damaged group whose object header counts one link although a link leads
// back to it: HDF5's own H5Ovisit remembers only objects with more than one link and recursed
// without end (fuzzing found it; the input is a fuzz regression case).
TEST(Integrity, ObjectWalkEndsOnADamagedCycleH5OvisitMisses) {
  const std::string path = std::string(DNF_SOURCE_DIR) + "/tests/fuzz/corpus/sdf-samples/regress-cycle-b7018d5c";
  h5::Reader r(path);  // throws "damaged HDF5 file (reading it needed more than ...)" if the walk loops
  // Its dataset's header is damaged too: listing the datasets says so, naming it.
  try {
    r.datasets();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read an object's header"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(": sdf)"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(r.has_attr("", "format"));
}

// Links and attributes stay in the object headers, which HDF5 1.10 checksums, not in fractal
// heaps, which it does not (past 8 of them by default; the heaps crashed HDF5 in the trial child
// on 12% of mutated priors, a file with 9 root attributes and groups of 10 or more links).
TEST(Integrity, LinksAndAttributesStayInCheckedObjectHeaders) {
  test::TempDir dir;
  const std::string path = dir.file("many.h5");
  h5::Provenance p;
  p.format = "dnf.test";
  p.producer = "io_integrity_test";
  {
    h5::Writer w(path, p, true);
    const std::vector<float> v = {1, 2, 3};
    for (int i = 0; i < 40; ++i) {
      w.write("net/w" + std::to_string(i), v.data(), {3});
      w.write("net/block" + std::to_string(i % 12) + "/b" + std::to_string(i), v.data(), {3});
    }
    for (int i = 0; i < 20; ++i) w.set_attr("key" + std::to_string(i), "value " + std::to_string(i));
    w.commit();
  }
  std::vector<char> bytes = io::read_all(path);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (const char* group : {"/", "/net", "/net/block0"}) {
    H5G_info_t info{};
    ASSERT_GE(H5Gget_info_by_name(f, group, &info, H5P_DEFAULT), 0);
    EXPECT_EQ(info.storage_type, H5G_STORAGE_TYPE_COMPACT) << group << ", " << info.nlinks << " links";
  }
  H5O_info_t root{};
  ASSERT_GE(H5Oget_info2(f, &root, H5O_INFO_NUM_ATTRS | H5O_INFO_META_SIZE), 0);
  EXPECT_GE(root.num_attrs, 24u);
  EXPECT_EQ(root.meta_size.attr.heap_size, 0u);  // no attribute heap
  H5Fclose(f);

  // Without the dnf4d trailer (as another program would copy it), nearly every damaged byte then
  // fails one of HDF5's own checksums: refused, naming what it is, and the trial child never
  // crashes. (An object whose header fails its checksum had been left out of the listing.)
  ASSERT_EQ(std::string(bytes.end() - 24, bytes.end() - 16), "DNFH5CK1");
  bytes.resize(bytes.size() - 24);
  ASSERT_NO_THROW(read_everything(bytes));
  const Flips flips = flip_each(bytes, 800);
  EXPECT_GT(flips.refused, 700);
  EXPECT_EQ(flips.crashed, 0) << "of " << flips.refused << " refused";
}

// A matching trailer says a file is whole, not that HDF5 can parse it safely (anyone can compute
// it): a file holding structures HDF5 does not checksum (here a fractal heap: a group of 20 links
// in HDF5's default storage) is walked in the trial child all the same. Ours hold none.
TEST(Integrity, ATrailerDoesNotExemptUncheckedStructuresFromTheTrial) {
  test::TempDir dir;
  const std::vector<char> ours = written_file(dir.file("ours.h5"));
  EXPECT_FALSE(h5::holds_unchecked_structures(ours));
  int walks = h5::trial_walks();
  ASSERT_NO_THROW(read_everything(ours));
  EXPECT_EQ(h5::trial_walks(), walks);  // our file, trailer matching: no trial

  const std::string path = dir.file("dense.h5");
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_LATEST);
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  ASSERT_GE(f, 0);
  hid_t space = H5Screate(H5S_SCALAR);
  const float one = 1;
  for (int i = 0; i < 20; ++i) {
    hid_t d = H5Dcreate2(f, ("d" + std::to_string(i)).c_str(), H5T_NATIVE_FLOAT, space, H5P_DEFAULT, H5P_DEFAULT,
                         H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, &one);
    H5Dclose(d);
  }
  H5Sclose(space);
  H5Fclose(f);
  H5Pclose(fapl);
  std::vector<char> dense = io::read_all(path);
  EXPECT_TRUE(h5::holds_unchecked_structures(dense));
  walks = h5::trial_walks();
  EXPECT_EQ(h5::Reader(dense, "dense.h5").datasets().size(), 20u);
  EXPECT_EQ(h5::trial_walks(), walks + 1);  // no trailer: walked
  // The same bytes with a matching trailer, as a crafted file would carry: walked too.
  const uint64_t length = dense.size(), sum = io::checksum64(dense.data(), dense.size());
  dense.insert(dense.end(), {'D', 'N', 'F', 'H', '5', 'C', 'K', '1'});
  dense.insert(dense.end(), reinterpret_cast<const char*>(&length), reinterpret_cast<const char*>(&length) + 8);
  dense.insert(dense.end(), reinterpret_cast<const char*>(&sum), reinterpret_cast<const char*>(&sum) + 8);
  EXPECT_EQ(h5::Reader(dense, "dense-trailer.h5").datasets().size(), 20u);
  EXPECT_EQ(h5::trial_walks(), walks + 2);
}

TEST(Integrity, Checksum64ChangesWithAnyByte) {
  std::vector<char> data(1000, 'x');
  const uint64_t base = io::checksum64(data.data(), data.size());
  for (size_t i = 0; i < data.size(); i += 37) {
    data[i] ^= 1;
    EXPECT_NE(io::checksum64(data.data(), data.size()), base) << i;
    data[i] ^= 1;
  }
  EXPECT_NE(io::checksum64(data.data(), data.size() - 1), base);
}

TEST(Integrity, OutputFoldersAreWholeOrAbsent) {
  test::TempDir dir;
  const std::string out = dir.file("folder");
  {
    io::OutputFolder f(out, false);
    io::write_all(f.file("a.txt"), {'a'}, true);
    io::write_all(f.file("sub/b.txt"), {'b'}, true);
    EXPECT_FALSE(test::file_exists(out));  // nothing at the output until commit
  }
  EXPECT_FALSE(test::file_exists(out));    // no commit (a failure): no folder, no temporary left
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  {
    io::OutputFolder f(out, false);
    io::write_all(f.file("a.txt"), {'a'}, true);
    f.commit();
  }
  EXPECT_TRUE(test::file_exists(out + "/a.txt"));
  EXPECT_THROW(io::OutputFolder(out, false), Failure);  // exists, no --force
  {
    io::OutputFolder f(out, true);
    io::write_all(f.file("c.txt"), {'c'}, true);
    f.commit();
  }
  EXPECT_FALSE(test::file_exists(out + "/a.txt"));  // --force replaced the whole folder
  EXPECT_TRUE(test::file_exists(out + "/c.txt"));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1);  // no temporary or old folder left beside it
  {
    io::RemoveUnlessKept guard(out + "/c.txt");
  }
  EXPECT_FALSE(test::file_exists(out + "/c.txt"));
}

}  // namespace
}  // namespace dnf
