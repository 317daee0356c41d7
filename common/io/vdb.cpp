// OpenVDB level-set files (see vdb.hpp).
#include "common/io/vdb.hpp"

#include <blosc.h>
#include <openvdb/io/Compression.h>
#include <openvdb/io/Stream.h>
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/io/atomic_file.hpp"
#include "common/io/checksum.hpp"
#include "common/io/error.hpp"
#include "common/io/isolate.hpp"

// OpenVDB's readers of a compressed chunk, defined again here with the checks that 10.0.1's
// lack. The program's definitions take the place of the library's: libopenvdb calls these two through its
// PLT (readelf -r shows their JUMP_SLOTs), so the dynamic linker binds its calls to the
// executable's. A chunk starts with an int64: its compressed size, or minus its size when stored
// as is. OpenVDB 10.0.1's bloscFromStream reads a stored chunk of the size the file gives into the
// caller's buffer and compares the two sizes only afterwards, so a damaged size writes past a
// node's value buffer (the fuzzer's heap-buffer-overflow, a write of 6,349 bytes into 52; later
// OpenVDB releases check first). Its compressed branches allocate whatever size the file gives
// and hand blosc a buffer whose header blosc trusts. Here every size is checked before a byte is
// read: a stored chunk must be exactly the expected size, a compressed one no larger than its
// compressor can produce for that size, and blosc's header must fit the chunk
// (blosc_cbuffer_validate) and promise the expected size.
// LevelSet.ChunkSizesAreCheckedBeforeAChunkIsRead checks that these are the ones bound. Only for
// OpenVDB 10: another release's readers are its own to check (and to be fuzzed).
#if OPENVDB_LIBRARY_MAJOR_VERSION_NUMBER == 10
namespace openvdb {
OPENVDB_USE_VERSION_NAMESPACE
namespace OPENVDB_VERSION_NAME {
namespace io {
namespace {
// The chunk's size word: > 0 compressed bytes follow, <= 0 minus the size of a stored chunk.
// A stored chunk of the wrong size is refused before it is read.
int64_t read_chunk_size(std::istream& is, size_t expected, const char* codec) {
  int64_t n = 0;
  is.read(reinterpret_cast<char*>(&n), 8);
  if (!is.good() || is.gcount() != 8) OPENVDB_THROW(RuntimeError, "stream ends in the size of a " << codec << " chunk");
  // Minus the size, computed unsigned: INT64_MIN is 2^63 bytes.
  const uint64_t stored = uint64_t(0) - uint64_t(n);
  if (n <= 0 && stored != expected)
    OPENVDB_THROW(RuntimeError,
                  "a stored " << codec << " chunk of " << stored << " bytes where " << expected << " are expected");
  return n;
}
// Reads `n` bytes into `out` or throws.
void read_exactly(std::istream& is, char* out, int64_t n, const char* codec) {
  is.read(out, n);
  if (is.gcount() != n) OPENVDB_THROW(RuntimeError, "stream ends inside a " << codec << " chunk");
}
// A stored chunk (n <= 0, its size checked) into `data`, or skipped where data is null.
void read_stored(std::istream& is, char* data, int64_t n, const char* codec) {
  if (data) read_exactly(is, data, -n, codec);
  else is.seekg(-n, std::ios_base::cur);
}
// A compressed chunk of `n` > 0 bytes for `numBytes` of values, at most `bound` (the most its
// codec makes of them): its bytes, or null where `data` is null and it was skipped.
std::unique_ptr<char[]> read_compressed(std::istream& is, const char* data, int64_t n, size_t numBytes,
                                        uint64_t bound, const char* codec) {
  if (uint64_t(n) > bound)
    OPENVDB_THROW(RuntimeError, "a " << codec << " chunk of " << n << " bytes for " << numBytes << " bytes of values");
  if (!data) {
    is.seekg(n, std::ios_base::cur);
    return nullptr;
  }
  std::unique_ptr<char[]> buf(new char[size_t(n)]);
  read_exactly(is, buf.get(), n, codec);
  return buf;
}
}  // namespace

void bloscFromStream(std::istream& is, char* data, size_t numBytes) {
  const int64_t n = read_chunk_size(is, numBytes, "blosc");
  if (n <= 0) return read_stored(is, data, n, "blosc");
  // blosc never writes more than the data and its header (BLOSC_MAX_OVERHEAD), nor more than
  // BLOSC_MAX_BUFFERSIZE of data in one chunk.
  const uint64_t bound = numBytes > BLOSC_MAX_BUFFERSIZE ? 0 : uint64_t(numBytes) + BLOSC_MAX_OVERHEAD;
  const auto chunk = read_compressed(is, data, n, numBytes, bound, "blosc");
  if (!chunk) return;
  size_t promised = 0;
  if (blosc_cbuffer_validate(chunk.get(), size_t(n), &promised) != 0 || promised != numBytes)
    OPENVDB_THROW(RuntimeError, "a blosc chunk whose header does not fit its " << n << " bytes or the expected "
                                                                                << numBytes);
  if (blosc_decompress_ctx(chunk.get(), data, numBytes, 1) != int(numBytes))
    OPENVDB_THROW(RuntimeError, "a blosc chunk that does not decompress to " << numBytes << " bytes");
}

void unzipFromStream(std::istream& is, char* data, size_t numBytes) {
  const int64_t n = read_chunk_size(is, numBytes, "zip");
  if (n <= 0) return read_stored(is, data, n, "zip");
  // zlib's bound for the data is the most a compressed chunk can take (zipToStream stores a chunk
  // that does not shrink).
  const auto chunk = read_compressed(is, data, n, numBytes, compressBound(uLong(numBytes)), "zip");
  if (!chunk) return;
  uLongf out = uLongf(numBytes);
  const int status =
      uncompress(reinterpret_cast<Bytef*>(data), &out, reinterpret_cast<const Bytef*>(chunk.get()), uLong(n));
  if (status != Z_OK || out != numBytes)
    OPENVDB_THROW(RuntimeError, "a zip chunk that does not decompress to " << numBytes << " bytes");
}
}  // namespace io
}  // namespace OPENVDB_VERSION_NAME
}  // namespace openvdb
#endif

namespace dnf::io {

static void init_openvdb() {
  static const bool once = [] {
    openvdb::initialize();
    return true;
  }();
  (void)once;
}

namespace {

// Our .vdb files carry a checksum of the whole stream in the file-level metadata entry
// "dnf_checksum" (16 hex digits, computed with the digits as '0'), so a damaged file is refused
// before OpenVDB, which trusts sizes and indices in the trees, parses it.
constexpr const char* kChecksumKey = "dnf_checksum";
constexpr size_t kChecksumDigits = 16;
constexpr uint32_t kFirstModernVersion = 222;  // the header layout find_checksum knows (OpenVDB 3+)

struct Cursor {
  const std::vector<char>& b;
  size_t at = 0;
  bool take(void* out, size_t n) {
    if (n > b.size() - at) return false;
    std::memcpy(out, b.data() + at, n);
    at += n;
    return true;
  }
  bool skip(size_t n) {
    if (n > b.size() - at) return false;
    at += n;
    return true;
  }
  // A length-prefixed string (uint32 length, then the bytes), as OpenVDB writes names.
  bool text(std::string& out) {
    uint32_t n = 0;
    if (!take(&n, 4) || n > b.size() - at) return false;
    out.assign(b.data() + at, n);
    at += n;
    return true;
  }
};

// Where the checksum digits are (offset), or -1 when the stream has none (a file from another
// program or an older dnf4d). InputError when it is no VDB stream, one older than OpenVDB 3, or
// its file metadata runs past the end.
int64_t find_checksum(const std::vector<char>& b, const std::string& where) {
  Cursor c{b};
  int64_t magic = 0;
  uint32_t version = 0;
  if (!c.take(&magic, 8) || magic != 0x56444220 || !c.take(&version, 4))
    throw InputError("not an OpenVDB file", where);
  // Older streams (OpenVDB 2, before 2014) are refused: their headers are not checked here, and
  // OpenVDB reads them trusting sizes that a damaged file sets to tens of MB (the fuzzer's
  // version-0 inputs).
  if (version < kFirstModernVersion)
    throw InputError("OpenVDB file format " + std::to_string(version) + " is older than OpenVDB 3's (" +
                         std::to_string(kFirstModernVersion) + "): not supported; save it again with a current OpenVDB",
                     where);
  // library major and minor, hasGridOffsets, the 36-character UUID
  if (!c.skip(4 + 4 + 1 + 36)) throw InputError("OpenVDB header truncated", where);
  uint32_t count = 0;
  if (!c.take(&count, 4)) throw InputError("OpenVDB metadata truncated", where);
  for (uint32_t i = 0; i < count; ++i) {
    std::string name, type;
    uint32_t n = 0;
    if (!c.text(name) || !c.text(type) || !c.take(&n, 4) || n > b.size() - c.at)
      throw InputError("OpenVDB metadata truncated", where);
    if (name == kChecksumKey && type == openvdb::StringMetadata::staticTypeName() && n == kChecksumDigits)
      return static_cast<int64_t>(c.at);
    c.at += n;
  }
  return -1;
}

// The sizes OpenVDB reads before a grid's tree (the file's metadata, the grid count, the first
// grid's descriptor and metadata, its transform's type), checked against the bytes that follow:
// OpenVDB allocates each string and buffer at the size it reads before reading into it, so a
// damaged size is a block of up to 4 GiB for a 26 KB file. InputError naming `where` when one
// cannot fit. (Sizes inside the trees are left to the trial parse.)
void check_sizes(const std::vector<char>& b, const std::string& where) {
  Cursor c{b};
  const auto fail = [&](const std::string& what) { throw InputError("OpenVDB file damaged (" + what + ")", where); };
  // A length-prefixed block (a string, a metadata value): its length, checked to fit.
  const auto length = [&](const char* what) {
    uint32_t n = 0;
    if (!c.take(&n, 4) || n > b.size() - c.at)
      fail(std::string(what) + " of " + std::to_string(n) + " bytes where " + std::to_string(b.size() - c.at) +
           " remain");
    return n;
  };
  const auto text = [&](const char* what) {
    const uint32_t n = length(what);
    c.at += n;
    return std::string(b.data() + c.at - n, n);
  };
  const auto metadata = [&](const char* what) {
    uint32_t count = 0;
    if (!c.take(&count, 4) || count > (b.size() - c.at) / 12)  // each entry: two lengths and a size at least
      fail(std::string(what) + ": " + std::to_string(count) + " entries do not fit");
    for (uint32_t i = 0; i < count; ++i) {
      text("a metadata name");
      const std::string type = text("a metadata type");
      const uint32_t n = length("a metadata value");
      // Delayed-load metadata holds one entry per leaf node, and each leaf takes 64 bytes of the
      // file at least.
      if (type == "__delayedload" && n >= 4) {
        uint32_t leaves = 0;
        std::memcpy(&leaves, b.data() + c.at, 4);
        if (leaves > b.size() / 64) fail("delayed-load metadata for " + std::to_string(leaves) + " leaf nodes");
      }
      c.at += n;
    }
  };
  c.skip(8 + 4 + 4 + 4 + 1 + 36);  // magic, file version, library version, grid offsets flag, UUID
  metadata("the file's metadata");
  int32_t grids = 0;
  if (!c.take(&grids, 4) || grids < 0 || uint64_t(grids) > (b.size() - c.at) / 40)
    fail(std::to_string(grids) + " grids do not fit the file");
  if (grids == 0) return;
  text("a grid name");
  text("a grid type");
  text("an instance parent's name");
  if (!c.skip(3 * 8 + 4)) fail("grid descriptor truncated");  // its three stream positions, compression
  metadata("a grid's metadata");
  text("a transform type");
}

std::string checksum_digits(std::vector<char> b, size_t at) {
  std::memset(b.data() + at, '0', kChecksumDigits);
  char hex[kChecksumDigits + 1];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(checksum64(b.data(), b.size())));
  return std::string(hex, kChecksumDigits);
}

openvdb::GridPtrVecPtr parse_grids(const std::vector<char>& bytes) {
  // Here and not only in the callers: a trial child forked from a zygote (io::use_trial_zygote)
  // has the program's state of the zygote's making, which can come before these callers ran.
  // Without the grid types registered every file throws there, and the trial passed a file
  // whose parse then allocated 1.7 GB in the program.
  init_openvdb();
  std::istringstream in(std::string(bytes.begin(), bytes.end()), std::ios::binary);
  // A read past the end throws: OpenVDB reads counts from the stream and loops over them without
  // checking the stream, so a damaged count (a root node claiming 2^31 children) spun on a failed
  // stream until the time or memory limit stopped the trial (the fuzzer's slowest inputs).
  in.exceptions(std::ios::failbit | std::ios::badbit);
  // delayLoad false: a delayed-loading Stream copies itself to a temporary file.
  openvdb::io::Stream stream(in, /*delayLoad=*/false);
  return stream.getGrids();
}

}  // namespace

void write_level_set(const std::string& path, openvdb::FloatGrid::Ptr grid, const h5::Provenance& prov, bool force,
                     const nlohmann::json& extra) {
  init_openvdb();
  if (!grid) throw Failure("no grid to write (" + path + ")");
  if (grid->getName().empty()) grid->setName("sdf");
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  grid->insertMeta("format", openvdb::StringMetadata(prov.format.empty() ? kLevelSetFormat : prov.format));
  grid->insertMeta("format_version", openvdb::StringMetadata(prov.version));
  grid->insertMeta("producer", openvdb::StringMetadata(prov.producer));
  grid->insertMeta("command", openvdb::StringMetadata(prov.command));
  grid->insertMeta("config", openvdb::StringMetadata(prov.config.dump()));
  grid->insertMeta("seed", openvdb::Int64Metadata(static_cast<int64_t>(prov.seed)));
  for (const auto& [k, v] : extra.items()) {
    if (v.is_string()) grid->insertMeta(k, openvdb::StringMetadata(v.get<std::string>()));
    else if (v.is_number_integer()) grid->insertMeta(k, openvdb::Int64Metadata(v.get<int64_t>()));
    else if (v.is_number()) grid->insertMeta(k, openvdb::DoubleMetadata(v.get<double>()));
    else grid->insertMeta(k, openvdb::StringMetadata(v.dump()));
  }
  openvdb::GridPtrVec grids{grid};
  openvdb::MetaMap file_meta;
  file_meta.insertMeta(kChecksumKey, openvdb::StringMetadata(std::string(kChecksumDigits, '0')));
  std::ostringstream buf(std::ios::binary);
  openvdb::io::Stream(buf).write(grids, file_meta);
  const std::string s = buf.str();
  std::vector<char> bytes(s.begin(), s.end());
  const int64_t at = find_checksum(bytes, path);
  if (at < 0) throw Failure("cannot place the checksum in the OpenVDB stream (" + path + ")");
  const std::string digits = checksum_digits(bytes, static_cast<size_t>(at));
  std::memcpy(bytes.data() + at, digits.data(), kChecksumDigits);
  write_all(path, bytes, force);
}

LevelSet read_level_set(const std::string& path, const std::string& grid_name) {
  return parse_level_set(read_all(path), path == "-" ? "<stdin>" : path, grid_name);
}

namespace {
// No block OpenVDB allocates for a file is larger than the file (its copies, a metadata string)
// or this (a tree node's table: 32^3 entries); a larger one is a size read from damaged bytes.
constexpr uint64_t kLargestBlock = uint64_t(4) << 20;

// What a parse_grids that threw says about the file; called in its catch block.
std::string why_unreadable() {
  try {
    throw;
  } catch (const std::ios_base::failure&) {
    return "not a readable OpenVDB file (truncated or damaged: it reads past its end)";
  } catch (const std::exception& e) {
    return std::string("not a readable OpenVDB file: ") + e.what();
  } catch (...) {
    return "not a readable OpenVDB file";
  }
}

// Trial parses of .vdb files, one child for all of them. A parse that throws there says why in
// its message, so the program does not parse the file again (OpenVDB leaks the node it was
// reading when it throws).
TrialWorker& vdb_trials() {
  static TrialWorker trials([](const std::vector<char>& bytes, const std::string&) {
    try {
      parse_grids(bytes);
    } catch (const std::bad_alloc&) {
      throw;
    } catch (...) {
      throw std::runtime_error(why_unreadable());
    }
  });
  return trials;
}
}  // namespace

LevelSet parse_level_set(const std::vector<char>& bytes, const std::string& where, const std::string& grid_name) {
  init_openvdb();
  const int64_t at = find_checksum(bytes, where);
  if (at >= 0) {
    const std::string stored(bytes.data() + at, kChecksumDigits);
    if (stored != checksum_digits(bytes, static_cast<size_t>(at)))
      throw InputError("OpenVDB file damaged (checksum mismatch)", where);
  } else if (memmem(bytes.data(), std::min<size_t>(bytes.size(), size_t(1) << 16), kChecksumKey,
                    std::strlen(kChecksumKey))) {
    throw InputError("OpenVDB file damaged (its dnf4d checksum entry is unreadable)", where);
  }
  // A matching checksum says a file is whole, not that it is safe to parse: anyone can compute
  // it (the fuzzer learned to, from the comparison, and then a 2 KB file made OpenVDB allocate
  // 1.9 GB for a metadata name). OpenVDB checks nothing it reads, so every file gets the size
  // check and the trial parse; the checksum only names the damage.
  check_sizes(bytes, where);
  std::optional<std::string> thrown;
  const std::string what = vdb_trials().run(bytes, where, trial_memory(bytes.size(), 64), trial_seconds(bytes.size()),
                                            kLargestBlock + 2 * bytes.size(), &thrown);
  if (!what.empty()) throw InputError("damaged OpenVDB file (reading it " + what + ")", where);
  if (thrown) throw InputError(thrown->empty() ? "not a readable OpenVDB file" : *thrown, where);
  openvdb::GridPtrVecPtr grids;
  try {
    grids = parse_grids(bytes);
  } catch (...) {
    throw InputError(why_unreadable(), where);
  }
  LevelSet out;
  for (const auto& g : *grids) {
    auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
    if (!fg || (!grid_name.empty() && fg->getName() != grid_name)) continue;
    out.grid = fg;
    break;
  }
  if (!out.grid)
    throw InputError(grid_name.empty() ? "no float grid in file" : "no float grid named '" + grid_name + "'", where);
  if (out.grid->getGridClass() != openvdb::GRID_LEVEL_SET) throw InputError("grid is not a level set", where);
  for (auto it = out.grid->beginMeta(); it != out.grid->endMeta(); ++it) {
    const auto& m = *it->second;
    if (m.typeName() == openvdb::StringMetadata::staticTypeName())
      out.metadata[it->first] = static_cast<const openvdb::StringMetadata&>(m).value();
    else if (m.typeName() == openvdb::Int64Metadata::staticTypeName())
      out.metadata[it->first] = static_cast<const openvdb::Int64Metadata&>(m).value();
    else if (m.typeName() == openvdb::DoubleMetadata::staticTypeName())
      out.metadata[it->first] = static_cast<const openvdb::DoubleMetadata&>(m).value();
    else if (m.typeName() == openvdb::FloatMetadata::staticTypeName())
      out.metadata[it->first] = static_cast<const openvdb::FloatMetadata&>(m).value();
    else if (m.typeName() == openvdb::Int32Metadata::staticTypeName())
      out.metadata[it->first] = static_cast<const openvdb::Int32Metadata&>(m).value();
  }
  return out;
}

}  // namespace dnf::io
