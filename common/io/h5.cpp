// HDF5 reader and writer over the C API (see h5.hpp).
#include "common/io/h5.hpp"

#include <hdf5.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <limits>
#include <new>
#include <set>

#include "common/io/atomic_file.hpp"
#include "common/io/checksum.hpp"
#include "common/io/error.hpp"
#include "common/io/isolate.hpp"

namespace dnf::h5 {
namespace {

// HDF5 prints its own error stacks by default; we report our own one-line errors instead.
// Its free list of fixed-size blocks keeps at most 256 KiB per kind by default, less than one
// file's metadata cache (512 KiB): every open then allocated, zeroed and unmapped it afresh,
// a third of the time of opening a small file under a sanitizer. 1 MiB per kind keeps two.
struct SilenceHdf5 {
  SilenceHdf5() {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    H5set_free_list_limits(4 << 20, 1 << 20, 4 << 20, 256 << 10, 16 << 20, 1 << 20);
  }
};
const SilenceHdf5 silence_hdf5;

}  // namespace

// Closes an HDF5 handle with the right function when it goes out of scope. Not in the anonymous
// namespace: Writer::Impl and Reader::Impl, which have external linkage, hold one.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) { reset(); id_ = o.id_; close_ = o.close_; o.id_ = -1; }
    return *this;
  }
  Handle(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }
  // Closes now and reports the library's result (a failed close can mean lost data).
  herr_t close() {
    herr_t r = id_ >= 0 && close_ ? close_(id_) : 0;
    id_ = -1;
    return r;
  }

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

namespace {

template <class T> hid_t mem_type();
template <> hid_t mem_type<float>() { return H5T_NATIVE_FLOAT; }
template <> hid_t mem_type<double>() { return H5T_NATIVE_DOUBLE; }
template <> hid_t mem_type<int32_t>() { return H5T_NATIVE_INT32; }
template <> hid_t mem_type<int64_t>() { return H5T_NATIVE_INT64; }
template <> hid_t mem_type<uint8_t>() { return H5T_NATIVE_UINT8; }

template <class T> const char* type_name();
template <> const char* type_name<float>() { return "float32"; }
template <> const char* type_name<double>() { return "float64"; }
template <> const char* type_name<int32_t>() { return "int32"; }
template <> const char* type_name<int64_t>() { return "int64"; }
template <> const char* type_name<uint8_t>() { return "uint8"; }

template <class T> bool type_matches(hid_t t) {
  const H5T_class_t cls = H5Tget_class(t);
  const size_t size = H5Tget_size(t);
  if constexpr (std::is_floating_point_v<T>) return cls == H5T_FLOAT && size == sizeof(T);
  else return cls == H5T_INTEGER && size == sizeof(T) &&
              (H5Tget_sign(t) == H5T_SGN_NONE) == std::is_unsigned_v<T>;
}

std::string describe_type(hid_t t) {
  const H5T_class_t cls = H5Tget_class(t);
  const size_t bits = 8 * H5Tget_size(t);
  if (cls == H5T_FLOAT) return "float" + std::to_string(bits);
  if (cls == H5T_INTEGER)
    return (H5Tget_sign(t) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits);
  if (cls == H5T_STRING) return "string";
  return "an unsupported type";
}

// Strings are fixed-length (null-padded UTF-8): variable-length strings live in HDF5's global
// heap, which has no checksum, and a damaged one can crash the library while reading.
Handle fixed_string_type(size_t size) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), std::max<size_t>(size, 1));
  H5Tset_strpad(t.get(), H5T_STR_NULLPAD);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

std::string object_path(const std::string& object) { return object.empty() ? "/" : object; }

}  // namespace

std::string shape_string(const Shape& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "]";
}

int64_t shape_size(const Shape& s) {
  int64_t n = 1;
  for (int64_t d : s) {
    if (d < 0) throw Failure("negative dimension in shape " + shape_string(s));
    if (d != 0 && n > std::numeric_limits<int64_t>::max() / d)
      throw Failure("shape too large " + shape_string(s));
    n *= d;
  }
  return n;
}

// ---------------------------------------------------------------------------------------------
struct Writer::Impl {
  std::string path;
  io::AtomicFile out;
  Handle file;
  Impl(const std::string& p, bool force) : path(p), out(p, force) {}

  // Objects carry no timestamps, so the same data always gives the same bytes.
  Handle create_props() {
    ensure_parents();
    return Handle(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  }
  std::string pending_name;  // the object about to be created (its parent groups are made first)
  void ensure_parents() {
    size_t pos = 0;
    while ((pos = pending_name.find('/', pos + 1)) != std::string::npos) {
      const std::string prefix = pending_name.substr(0, pos);
      if (prefix.empty() || H5Lexists(file.get(), prefix.c_str(), H5P_DEFAULT) > 0) continue;
      Handle gcpl = untimed(H5P_GROUP_CREATE);
      Handle g(H5Gcreate2(file.get(), prefix.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
      if (!g.valid()) throw Failure("cannot create group " + prefix + " (" + path + ")");
    }
  }
  static Handle untimed(hid_t cls) {
    Handle p(H5Pcreate(cls), H5Pclose);
    H5Pset_obj_track_times(p.get(), 0);
    keep_compact(p.get(), cls != H5P_DATASET_CREATE);
    return p;
  }
  // Links and attributes stay in their object's header (up to 4,096 of each, and attributes up
  // to HDF5's 64 KiB message size), which HDF5 1.10 checksums. By default a group moves its links,
  // and an object its attributes, to a fractal heap past 8 of them, and HDF5 checksums no heap
  // block, so a damaged one crashes the library: the trial child of a file without the dnf4d
  // trailer crashed on 12% of mutated priors (9 root attributes, groups of 10 or more links).
  static void keep_compact(hid_t plist, bool links) {
    constexpr unsigned kMost = 4096;
    if (links) H5Pset_link_phase_change(plist, kMost, kMost);
    H5Pset_attr_phase_change(plist, kMost, kMost);
  }

  // Every non-empty dataset is chunked along its first axis (about 1 MiB chunks) with a
  // Fletcher-32 checksum, so readers detect damaged data; arrays above 64 KiB are also shuffled
  // and deflate-compressed.
  Handle data_props(const Shape& shape, size_t elem_size) {
    Handle dcpl = untimed(H5P_DATASET_CREATE);
    const int64_t n = shape_size(shape);
    if (shape.empty() || n == 0) return dcpl;
    std::vector<hsize_t> chunk(shape.begin(), shape.end());
    const int64_t row = n / shape[0];
    const int64_t rows =
        std::max<int64_t>(1, std::min<int64_t>(shape[0], (1 << 20) / std::max<int64_t>(1, row * int64_t(elem_size))));
    chunk[0] = static_cast<hsize_t>(rows);
    if (H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) < 0)
      throw Failure("cannot set the chunking of a dataset (" + path + ")");
    if (n * static_cast<int64_t>(elem_size) > (1 << 16)) {
      H5Pset_shuffle(dcpl.get());
      H5Pset_deflate(dcpl.get(), 4);
    }
    H5Pset_fletcher32(dcpl.get());
    return dcpl;
  }

  void write_raw(const std::string& name, hid_t type, const void* data, const Shape& shape, size_t elem_size) {
    const int64_t n = shape_size(shape);
    std::vector<hsize_t> dims(shape.begin(), shape.end());
    Handle space(shape.empty() ? H5Screate(H5S_SCALAR)
                               : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                 H5Sclose);
    Handle dcpl = data_props(shape, elem_size);
    pending_name = name;
    Handle lcpl = create_props();
    Handle ds(H5Dcreate2(file.get(), name.c_str(), type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT), H5Dclose);
    if (!ds.valid()) throw Failure("cannot create dataset " + name + " (" + path + ")");
    if (n > 0 && H5Dwrite(ds.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      throw Failure("cannot write dataset " + name + " (" + path + ")");
    if (ds.close() < 0) throw Failure("cannot write dataset " + name + " (" + path + ")");
  }

  template <class T>
  void write(const std::string& name, const T* data, const Shape& shape) {
    write_raw(name, mem_type<T>(), data, shape, sizeof(T));
  }
  bool format_set = false;
};

Writer::Writer(const std::string& path, const Provenance& prov, bool force)
    : impl_(std::make_unique<Impl>(path, force)) {
  // The file is built in memory (HDF5's core driver, no backing store) and written out by
  // commit() with checked writes: HDF5 never touches the disk, so a full disk cannot leave a
  // damaged file or a library in a bad state. The 1.10 format checksums all metadata.
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (H5Pset_fapl_core(fapl.get(), 1 << 20, 0) < 0 ||
      H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST) < 0)
    throw Failure("cannot set up the HDF5 file access (" + path + ")");
  // The root group, like every object, without timestamps (same data, same bytes).
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  H5Pset_obj_track_times(fcpl.get(), 0);
  Impl::keep_compact(fcpl.get(), true);
  impl_->file = Handle(H5Fcreate("dnf-image.h5", H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose);
  if (!impl_->file.valid()) throw Failure("cannot create HDF5 file (" + path + ")");
  if (!prov.format.empty()) set_format(prov.format, prov.version);
  set_attr("producer", prov.producer);
  set_attr("command", prov.command);
  set_attr("config", prov.config.dump());
  set_attr("seed", prov.seed);
}

Writer::~Writer() = default;

const std::string& Writer::path() const { return impl_->path; }

void Writer::set_format(const std::string& format, const std::string& version) {
  set_attr("format", format);
  set_attr("format_version", version);
  impl_->format_set = true;
}

void Writer::write(const std::string& n, const float* d, const Shape& s) { impl_->write(n, d, s); }
void Writer::write(const std::string& n, const double* d, const Shape& s) { impl_->write(n, d, s); }
void Writer::write(const std::string& n, const int32_t* d, const Shape& s) { impl_->write(n, d, s); }
void Writer::write(const std::string& n, const int64_t* d, const Shape& s) { impl_->write(n, d, s); }
void Writer::write(const std::string& n, const uint8_t* d, const Shape& s) { impl_->write(n, d, s); }

void Writer::write_strings(const std::string& name, const std::vector<std::string>& v) {
  size_t width = 1;
  for (const auto& s : v) width = std::max(width, s.size());
  std::vector<char> buf(v.size() * width, '\0');
  for (size_t i = 0; i < v.size(); ++i) std::memcpy(buf.data() + i * width, v[i].data(), v[i].size());
  Handle type = fixed_string_type(width);
  impl_->write_raw(name, type.get(), buf.data(), Shape{static_cast<int64_t>(v.size())}, width);
}

void Writer::create_group(const std::string& name) {
  if (H5Lexists(impl_->file.get(), name.c_str(), H5P_DEFAULT) > 0) return;
  impl_->pending_name = name;
  Handle lcpl = impl_->create_props();
  Handle gcpl = Impl::untimed(H5P_GROUP_CREATE);
  Handle g(H5Gcreate2(impl_->file.get(), name.c_str(), lcpl.get(), gcpl.get(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) throw Failure("cannot create group " + name + " (" + path() + ")");
}

void Writer::set_attr(const std::string& object, const std::string& key, const nlohmann::json& value) {
  const hid_t f = impl_->file.get();
  const std::string obj = object_path(object);
  if (H5Aexists_by_name(f, obj.c_str(), key.c_str(), H5P_DEFAULT) > 0)
    H5Adelete_by_name(f, obj.c_str(), key.c_str(), H5P_DEFAULT);
  auto write_scalar = [&](hid_t type, const void* data) {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle a(H5Acreate_by_name(f, obj.c_str(), key.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                               H5P_DEFAULT),
             H5Aclose);
    if (!a.valid() || H5Awrite(a.get(), type, data) < 0)
      throw Failure("cannot write attribute " + key + " on " + obj + " (" + path() + ")");
  };
  auto write_array = [&](hid_t type, const void* data, hsize_t n) {
    Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    Handle a(H5Acreate_by_name(f, obj.c_str(), key.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                               H5P_DEFAULT),
             H5Aclose);
    if (!a.valid() || (n > 0 && H5Awrite(a.get(), type, data) < 0))
      throw Failure("cannot write attribute " + key + " on " + obj + " (" + path() + ")");
  };
  if (value.is_string()) {
    const std::string s = value.get<std::string>();
    Handle t = fixed_string_type(s.size());
    const std::string padded = s.empty() ? std::string(1, '\0') : s;
    write_scalar(t.get(), padded.data());
  } else if (value.is_boolean()) {
    const uint8_t b = value.get<bool>();
    write_scalar(H5T_NATIVE_UINT8, &b);
  } else if (value.is_number_unsigned()) {
    const uint64_t v = value.get<uint64_t>();
    write_scalar(H5T_NATIVE_UINT64, &v);
  } else if (value.is_number_integer()) {
    const int64_t v = value.get<int64_t>();
    write_scalar(H5T_NATIVE_INT64, &v);
  } else if (value.is_number_float()) {
    const double v = value.get<double>();
    write_scalar(H5T_NATIVE_DOUBLE, &v);
  } else if (value.is_array() && !value.empty() &&
             std::all_of(value.begin(), value.end(), [](const nlohmann::json& e) { return e.is_number(); })) {
    const bool all_int = std::all_of(value.begin(), value.end(),
                                     [](const nlohmann::json& e) { return e.is_number_integer(); });
    if (all_int) {
      std::vector<int64_t> v;
      for (const auto& e : value) v.push_back(e.get<int64_t>());
      write_array(H5T_NATIVE_INT64, v.data(), v.size());
    } else {
      std::vector<double> v;
      for (const auto& e : value) v.push_back(e.get<double>());
      write_array(H5T_NATIVE_DOUBLE, v.data(), v.size());
    }
  } else {
    set_attr(object, key, nlohmann::json(value.dump()));
  }
}

void seal_superblock(std::vector<char>& image);  // below, beside the reader's check

namespace {
std::atomic<int> g_trial_walks{0};
}  // namespace

int trial_walks() { return g_trial_walks.load(); }

bool holds_unchecked_structures(const std::vector<char>& image) {
  // A fractal heap (dense links and attributes; its blocks are reached through its header), a
  // version-1 B-tree (old-style groups, whose symbol-table nodes it leads to, and chunk
  // indexes), a local heap (old-style groups' names), a global heap (variable-length data).
  for (const char* sig : {"FRHP", "TREE", "HEAP", "GCOL"})
    if (memmem(image.data(), image.size(), sig, 4)) return true;
  return false;
}

// Our HDF5 files end with a trailer after the HDF5 data (which HDF5 and other readers ignore):
// "DNFH5CK1", the length of the bytes before it and their checksum64. The reader checks it
// before the library parses anything, because HDF5 does not checksum every structure (the
// fractal heaps of large groups, for one) and crashes on some damaged ones.
namespace {
constexpr char kTrailerMagic[9] = "DNFH5CK1";
constexpr size_t kTrailerBytes = 24;

void append_trailer(std::vector<char>& b) {
  const uint64_t length = b.size(), sum = io::checksum64(b.data(), b.size());
  const size_t at = b.size();
  b.resize(at + kTrailerBytes);
  std::memcpy(b.data() + at, kTrailerMagic, 8);
  std::memcpy(b.data() + at + 8, &length, 8);
  std::memcpy(b.data() + at + 16, &sum, 8);
}

// True (and the trailer removed) when the image has a trailer that matches; false when it has
// none (a dnf4d 0.2 file or another program's); InputError when it has one that does not match.
bool strip_trailer(std::vector<char>& b, const std::string& where) {
  if (b.size() < kTrailerBytes || std::memcmp(b.data() + b.size() - kTrailerBytes, kTrailerMagic, 8) != 0) {
    // Our magic elsewhere near the end: one of our files with bytes added or removed.
    const size_t from = b.size() > (size_t(1) << 20) ? b.size() - (size_t(1) << 20) : 0;
    if (memmem(b.data() + from, b.size() - from, kTrailerMagic, 8))
      throw InputError("damaged HDF5 file (the dnf4d trailer is not at the end: bytes added or removed)", where);
    return false;
  }
  uint64_t length = 0, sum = 0;
  std::memcpy(&length, b.data() + b.size() - 16, 8);
  std::memcpy(&sum, b.data() + b.size() - 8, 8);
  if (length != b.size() - kTrailerBytes)
    throw InputError("HDF5 file truncated or extended (" + std::to_string(b.size() - kTrailerBytes) +
                         " bytes before the dnf4d trailer, which says " + std::to_string(length) + ")",
                     where);
  if (io::checksum64(b.data(), length) != sum) throw InputError("damaged HDF5 file (dnf4d checksum mismatch)", where);
  b.resize(length);
  return true;
}
}  // namespace

void Writer::commit() {
  if (!impl_->format_set) throw Failure("internal error: no format attribute was set (" + path() + ")");
  if (H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL) < 0) throw Failure("cannot flush (" + path() + ")");
  const ssize_t size = H5Fget_file_image(impl_->file.get(), nullptr, 0);
  if (size < 0) throw Failure("cannot build the HDF5 file image (" + path() + ")");
  std::vector<char> bytes(static_cast<size_t>(size));
  if (H5Fget_file_image(impl_->file.get(), bytes.data(), bytes.size()) != size || impl_->file.close() < 0)
    throw Failure("cannot build the HDF5 file image (" + path() + ")");
  seal_superblock(bytes);
  append_trailer(bytes);
  impl_->out.commit_bytes(bytes);
}

// ---------------------------------------------------------------------------------------------
// HDF5 1.10 takes the image of an open file with its "open for writing" flag cleared in the
// copy but the checksum still computed over the flag set: the image is sealed here as the library
// leaves a closed file (flags 0, checksum over them).
void seal_superblock(std::vector<char>& image) {
  if (image.size() < 48 || (image[8] != 2 && image[8] != 3)) return;
  image[11] = 0;
  const uint32_t sum = io::lookup3(image.data(), 44, 0);
  std::memcpy(image.data() + 44, &sum, 4);
}

void check_superblock(const std::vector<char>& image, const std::string& where) {
  // Superblock version 2 or 3 (what our writer makes: HDF5 1.10 format) at offset 0: signature,
  // version, offset and length sizes, flags, four addresses, then a lookup3 checksum. Older
  // superblocks have no checksum and their files none on any metadata, so they are refused.
  const auto* u = reinterpret_cast<const uint8_t*>(image.data());
  if (image.size() < 48) throw InputError("HDF5 file too short for its superblock", where);
  const int version = u[8];
  if (version < 2 || version > 3)
    throw InputError("HDF5 superblock version " + std::to_string(version) +
                         " has no checksums (a file of dnf4d 0.1 or another program)",
                     where, "regenerate it with this version of dnf4d");
  if (u[9] != 8 || u[10] != 8) throw InputError("HDF5 superblock with unsupported address sizes", where);
  uint32_t stored;
  std::memcpy(&stored, u + 44, 4);
  if (io::lookup3(u, 44, 0) != stored) throw InputError("damaged HDF5 file (superblock checksum)", where);
  uint64_t base, eof;
  std::memcpy(&base, u + 12, 8);
  std::memcpy(&eof, u + 28, 8);
  if (base != 0 || eof > image.size())
    throw InputError("HDF5 file truncated (" + std::to_string(image.size()) + " of " + std::to_string(eof) + " bytes)",
                     where);
}

struct Reader::Impl {
  std::string path;
  std::vector<char> image;  // the file's bytes until the library has its own copy
  double image_bytes = 0;
  Handle file;

  [[noreturn]] void bad(const std::string& what, const std::string& name = {}) const {
    throw InputError(what, name.empty() ? path : path + ": " + name);
  }
  [[noreturn]] void bad_vlen(const std::string& what, const std::string& name) const {
    bad(what + " holds variable-length strings (a file of dnf4d 0.1 or another program)", name);
  }
  // A dataset cannot hold more than its file's bytes times deflate's best ratio (about 1032:1):
  // a damaged header claiming more is refused before anything is allocated.
  void check_fits(int64_t count, size_t elem_size, const std::string& name) const {
    const double bytes = double(count) * double(elem_size);
    if (bytes > 1100.0 * image_bytes + 4096.0) bad("dataset larger than its file could hold", name);
  }

  struct Object {
    std::string path;  // "" for the root group, else "/a/b"
    H5O_type_t type;
  };
  // Every object the hard links reach, once each. Our own walk, not H5Ovisit: HDF5 1.10 remembers
  // the objects it visited only when their headers count more than one link, so a damaged group
  // that links back to itself with a count of 1 made H5Ovisit recurse without end (fuzzing found
  // it). Soft and external links are not followed (readers open objects by path). A file cannot
  // hold more objects than it has 16-byte blocks; std::bad_alloc escapes for the trial's answer.
  // An object whose header HDF5 cannot read (its checksum failed) is an error, except in the
  // trial's walk (`skip_damaged`), which goes on to read every other object.
  std::vector<Object> objects(bool skip_damaged = false) const {
    struct Walk {
      std::string group;
      std::set<haddr_t> seen;
      std::vector<Object> found;
      size_t limit;
      bool skip_damaged;
      bool out_of_memory = false, too_many = false;
      std::string damaged;
    } w{"", {}, {}, static_cast<size_t>(image_bytes / 16) + 1, skip_damaged, false, false, ""};
    H5O_info_t root;
    if (H5Oget_info_by_name2(file.get(), "/", &root, H5O_INFO_BASIC, H5P_DEFAULT) < 0) bad("unreadable root group");
    w.seen.insert(root.addr);
    w.found.push_back({"", H5O_TYPE_GROUP});
    auto link = [](hid_t group, const char* name, const H5L_info_t* info, void* data) -> herr_t {
      auto& w = *static_cast<Walk*>(data);
      try {
        if (info->type != H5L_TYPE_HARD || !w.seen.insert(info->u.address).second) return 0;
        if (w.found.size() >= w.limit) {
          w.too_many = true;
          return -1;
        }
        H5O_info_t object;
        if (H5Oget_info_by_name2(group, name, &object, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
          if (w.skip_damaged) return 0;
          w.damaged = w.group + "/" + name;
          return -1;
        }
        w.found.push_back({w.group + "/" + name, object.type});
        return 0;
      } catch (const std::bad_alloc&) {
        w.out_of_memory = true;  // thrown below: no exception through the library's frames
        return -1;
      }
    };
    for (size_t next = 0; next < w.found.size() && !w.out_of_memory && !w.too_many && w.damaged.empty(); ++next) {
      if (w.found[next].type != H5O_TYPE_GROUP) continue;
      w.group = w.found[next].path;
      Handle g(H5Gopen2(file.get(), w.group.empty() ? "/" : w.group.c_str(), H5P_DEFAULT), H5Gclose);
      if (g.valid()) H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, link, &w);
    }
    if (w.out_of_memory) throw std::bad_alloc();
    if (w.too_many) bad("more objects than the file could hold");
    if (!w.damaged.empty()) bad("damaged HDF5 file (cannot read an object's header)", w.damaged.substr(1));
    return std::move(w.found);
  }

  Handle open_dataset(const std::string& name) const {
    if (!exists(name)) bad("missing dataset", name);
    Handle ds(H5Dopen2(file.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!ds.valid()) bad("cannot open dataset", name);
    return ds;
  }

  bool exists(const std::string& name) const {
    // Walk the path so a missing intermediate group is not an error.
    size_t pos = 0;
    while (true) {
      pos = name.find('/', pos + 1);
      const std::string prefix = name.substr(0, pos);
      if (!prefix.empty() && prefix != "/" && H5Lexists(file.get(), prefix.c_str(), H5P_DEFAULT) <= 0)
        return false;
      if (pos == std::string::npos) return true;
    }
  }

  Shape shape_of(hid_t ds, const std::string& name) const {
    Handle space(H5Dget_space(ds), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) bad("unreadable dataspace", name);
    std::vector<hsize_t> dims(rank);
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    return Shape(dims.begin(), dims.end());
  }

  void check_shape(const Shape& got, const Shape& expected, const std::string& name) const {
    if (expected.empty()) return;
    bool ok = got.size() == expected.size();
    for (size_t i = 0; ok && i < got.size(); ++i) ok = expected[i] < 0 || expected[i] == got[i];
    if (!ok) {
      std::string want = "[";
      for (size_t i = 0; i < expected.size(); ++i)
        want += (i ? ", " : "") + (expected[i] < 0 ? std::string("*") : std::to_string(expected[i]));
      bad("shape " + shape_string(got) + ", expected " + want + "]", name);
    }
  }

  template <class T>
  Array<T> read(const std::string& name, const Shape& expected) const {
    Handle ds = open_dataset(name);
    Handle type(H5Dget_type(ds.get()), H5Tclose);
    if (!type_matches<T>(type.get()))
      bad("dtype " + describe_type(type.get()) + ", expected " + type_name<T>(), name);
    Array<T> a;
    a.shape = shape_of(ds.get(), name);
    check_shape(a.shape, expected, name);
    int64_t n;
    try {
      n = shape_size(a.shape);
    } catch (const Error&) {
      bad("dataset too large", name);
    }
    // A corrupt header can claim more data than the file can hold; check before allocating.
    check_fits(n, sizeof(T), name);
    const haddr_t storage = H5Dget_storage_size(ds.get());
    if (n > 0 && H5Pget_layout(Handle(H5Dget_create_plist(ds.get()), H5Pclose).get()) == H5D_CONTIGUOUS &&
        storage < static_cast<haddr_t>(n) * sizeof(T))
      bad("dataset truncated", name);
    a.data.resize(static_cast<size_t>(n));
    if (n > 0 && H5Dread(ds.get(), mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, a.data.data()) < 0)
      bad("cannot read dataset (damaged file: checksum or decompression failed)", name);
    return a;
  }

  // trusted: the bytes were checked already (the isolated trial parse of an unchecked file).
  void open_image(const std::string& name, bool trusted = false) {
    if (!io::is_hdf5_bytes(image)) bad("not an HDF5 file");
    const bool checked = trusted || strip_trailer(image, path);
    check_superblock(image, path);
    if (!trusted && (!checked || holds_unchecked_structures(image))) {
      // No dnf4d checksum, or structures whose damage (or a crafted file's) HDF5 would not see:
      // every object, attribute and dataset is read once in a child process, so a damaged file
      // can crash or exhaust only the child.
      ++g_trial_walks;
      static io::TrialWorker trials(&Reader::walk_image);
      const std::string what =
          trials.run(image, path, io::trial_memory(image.size(), 1100), io::trial_seconds(image.size()));
      if (!what.empty()) bad("damaged HDF5 file (reading it " + what + ")");
    }
    // The core driver on a copy of the image, without a backing file. (H5LTopen_file_image leaks
    // its callback data in HDF5 1.10.) The name only has to be unique among open files.
    static std::atomic<uint64_t> images{0};
    const std::string unique = "dnf-read-image-" + std::to_string(images++);
    const Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    if (fapl.get() < 0 || H5Pset_fapl_core(fapl.get(), 1 << 16, 0) < 0 ||
        H5Pset_file_image(fapl.get(), image.data(), image.size()) < 0)
      bad("cannot open the HDF5 file image");
    const hid_t id = H5Fopen(unique.c_str(), H5F_ACC_RDONLY, fapl.get());
    if (id < 0) bad("not a readable HDF5 file (truncated or corrupt?)");
    file = Handle(id, H5Fclose);
    image_bytes = double(image.size());
    std::vector<char>().swap(image);
  }
};

Reader::Reader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path == "-" ? "<stdin>" : path;
  if (path == "-") {
    impl_->image = io::read_all("-");
    impl_->open_image(path);
    return;
  }
  // Read the whole file: it lets truncated files fail cleanly and is how stdin works anyway.
  impl_->image = io::read_all(path);
  impl_->open_image(path);
}

Reader::Reader(const std::vector<char>& image, const std::string& name) : impl_(std::make_unique<Impl>()) {
  impl_->path = name;
  impl_->image = image;
  impl_->open_image(name);
}

void Reader::walk_image(const std::vector<char>& image, const std::string& name) {
  Reader r;
  r.impl_->path = name;
  r.impl_->image = image;
  r.impl_->open_image(name, /*trusted=*/true);
  const auto attempt = [](auto&& f) {
    try {
      f();
    } catch (const std::bad_alloc&) {
      throw;  // the trial's answer: the reader would need more memory than it may have
    } catch (const std::exception&) {
    }
  };
  // Every object once: its attributes, a group's links, a dataset's data.
  std::vector<Impl::Object> objects;
  attempt([&] { objects = r.impl_->objects(/*skip_damaged=*/true); });
  for (const Impl::Object& o : objects) {
    attempt([&] {
      for (const auto& key : r.attr_names(o.path)) attempt([&] { r.attr(o.path, key); });
    });
    if (o.type == H5O_TYPE_GROUP) attempt([&] { r.children(o.path); });
    if (o.type == H5O_TYPE_DATASET)
      attempt([&] {
        const std::string d = o.path.substr(1);
        const std::string t = r.dtype(d);
        if (t == "float32") r.read_f32(d);
        else if (t == "float64") r.read_f64(d);
        else if (t == "int32") r.read_i32(d);
        else if (t == "int64") r.read_i64(d);
        else if (t == "uint8") r.read_u8(d);
        else r.read_strings(d);
      });
  }
}

Reader::Reader() : impl_(std::make_unique<Impl>()) {}

Reader::~Reader() = default;
Reader::Reader(Reader&&) noexcept = default;

const std::string& Reader::path() const { return impl_->path; }

bool Reader::has(const std::string& name) const { return impl_->exists(name); }

bool Reader::has_attr(const std::string& object, const std::string& key) const {
  const std::string obj = object_path(object);
  if (obj != "/" && !impl_->exists(obj)) return false;
  return H5Aexists_by_name(impl_->file.get(), obj.c_str(), key.c_str(), H5P_DEFAULT) > 0;
}

nlohmann::json Reader::attr(const std::string& object, const std::string& key) const {
  const std::string obj = object_path(object);
  if (!has_attr(object, key)) impl_->bad("missing attribute " + key, obj);
  Handle a(H5Aopen_by_name(impl_->file.get(), obj.c_str(), key.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  Handle space(H5Aget_space(a.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  const H5T_class_t cls = H5Tget_class(type.get());
  const bool scalar = H5Sget_simple_extent_type(space.get()) == H5S_SCALAR;
  if (n < 0 || n > (1 << 24)) impl_->bad("attribute " + key + " has a bad size", obj);
  if (cls == H5T_STRING) {
    if (!scalar) impl_->bad("attribute " + key + " is a string array", obj);
    if (H5Tis_variable_str(type.get()) != 0) impl_->bad_vlen("attribute " + key, obj);
    const size_t size = H5Tget_size(type.get());
    if (size == 0 || double(size) > impl_->image_bytes) impl_->bad("attribute " + key + " has a bad size", obj);
    std::string s(size, '\0');
    Handle mt = fixed_string_type(size);
    if (H5Aread(a.get(), mt.get(), s.data()) < 0) impl_->bad("cannot read attribute " + key, obj);
    s.resize(std::strlen(s.c_str()));
    return s;
  }
  if (cls == H5T_INTEGER || cls == H5T_FLOAT) {
    nlohmann::json out = nlohmann::json::array();
    if (cls == H5T_FLOAT) {
      std::vector<double> v(n);
      H5Aread(a.get(), H5T_NATIVE_DOUBLE, v.data());
      for (double x : v) out.push_back(x);
    } else if (H5Tget_sign(type.get()) == H5T_SGN_NONE) {
      std::vector<uint64_t> v(n);
      H5Aread(a.get(), H5T_NATIVE_UINT64, v.data());
      for (auto x : v) out.push_back(x);
    } else {
      std::vector<int64_t> v(n);
      H5Aread(a.get(), H5T_NATIVE_INT64, v.data());
      for (auto x : v) out.push_back(x);
    }
    return scalar ? out[0] : out;
  }
  impl_->bad("attribute " + key + " has an unsupported type", obj);
}

nlohmann::json Reader::attr_or(const std::string& object, const std::string& key,
                               const nlohmann::json& fallback) const {
  return has_attr(object, key) ? attr(object, key) : fallback;
}

std::string Reader::format() const {
  const auto v = attr_or("", "format", "");
  return v.is_string() ? v.get<std::string>() : "";
}

std::string Reader::version() const {
  const auto v = attr_or("", "format_version", "");
  return v.is_string() ? v.get<std::string>() : "";
}

void Reader::expect_format(const std::string& format, int supported_major) const {
  const std::string got = this->format();
  if (got != format)
    throw InputError("format is " + (got.empty() ? std::string("missing") : "'" + got + "'") +
                         ", expected '" + format + "'",
                     impl_->path);
  const std::string ver = version();
  int major = -1;
  try {
    major = std::stoi(ver);
  } catch (...) {
    throw InputError("format_version '" + ver + "' is not MAJOR.MINOR", impl_->path);
  }
  if (major > supported_major)
    throw InputError("format_version " + ver + " is newer than this program reads (" +
                         std::to_string(supported_major) + ".x)",
                     impl_->path, "upgrade dnf4d");
}

nlohmann::json Reader::config() const {
  const auto v = attr_or("", "config", "{}");
  if (!v.is_string()) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(v.get<std::string>());
  } catch (const std::exception&) {
    throw InputError("attribute config is not valid JSON", impl_->path);
  }
}

uint64_t Reader::seed() const {
  const auto v = attr_or("", "seed", 0);
  return v.is_number() ? v.get<uint64_t>() : 0;
}

std::vector<std::string> Reader::children(const std::string& group) const {
  const std::string g = object_path(group);
  if (g != "/" && !impl_->exists(g)) impl_->bad("missing group", g);
  Handle gid(H5Gopen2(impl_->file.get(), g.c_str(), H5P_DEFAULT), H5Gclose);
  if (!gid.valid()) impl_->bad("not a group", g);
  H5G_info_t info;
  if (H5Gget_info(gid.get(), &info) < 0) impl_->bad("unreadable group", g);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len = H5Lget_name_by_idx(gid.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0 || double(len) > impl_->image_bytes) impl_->bad("unreadable link name", g);
    std::string name(static_cast<size_t>(len), '\0');
    if (H5Lget_name_by_idx(gid.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), len + 1, H5P_DEFAULT) < 0)
      impl_->bad("unreadable link name", g);
    names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> Reader::attr_names(const std::string& object) const {
  const std::string obj = object_path(object);
  if (obj != "/" && !impl_->exists(obj)) impl_->bad("missing object", obj);
  std::vector<std::string> names;
  auto visit = [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->push_back(name);
    return 0;
  };
  if (H5Aiterate_by_name(impl_->file.get(), obj.c_str(), H5_INDEX_NAME, H5_ITER_INC, nullptr, visit, &names,
                         H5P_DEFAULT) < 0)
    impl_->bad("cannot list attributes", obj);
  std::sort(names.begin(), names.end());
  return names;
}

Shape Reader::shape(const std::string& name) const {
  Handle ds = impl_->open_dataset(name);
  return impl_->shape_of(ds.get(), name);
}

std::vector<std::string> Reader::datasets() const {
  std::vector<std::string> out;
  for (const Impl::Object& o : impl_->objects())
    if (o.type == H5O_TYPE_DATASET) out.push_back(o.path.substr(1));
  std::sort(out.begin(), out.end());
  return out;
}

std::string Reader::dtype(const std::string& name) const {
  Handle ds = impl_->open_dataset(name);
  Handle type(H5Dget_type(ds.get()), H5Tclose);
  return describe_type(type.get());
}

Array<float> Reader::read_f32(const std::string& n, const Shape& e) const { return impl_->read<float>(n, e); }
Array<double> Reader::read_f64(const std::string& n, const Shape& e) const { return impl_->read<double>(n, e); }
Array<int32_t> Reader::read_i32(const std::string& n, const Shape& e) const { return impl_->read<int32_t>(n, e); }
Array<int64_t> Reader::read_i64(const std::string& n, const Shape& e) const { return impl_->read<int64_t>(n, e); }
Array<uint8_t> Reader::read_u8(const std::string& n, const Shape& e) const { return impl_->read<uint8_t>(n, e); }

std::vector<std::string> Reader::read_strings(const std::string& name, int64_t expected_count) const {
  Handle ds = impl_->open_dataset(name);
  Handle type(H5Dget_type(ds.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) impl_->bad("dtype " + describe_type(type.get()) + ", expected strings", name);
  if (H5Tis_variable_str(type.get()) != 0) impl_->bad_vlen("dataset", name);
  const Shape s = impl_->shape_of(ds.get(), name);
  if (s.size() != 1) impl_->bad("shape " + shape_string(s) + ", expected one dimension", name);
  if (expected_count >= 0 && s[0] != expected_count)
    impl_->bad(std::to_string(s[0]) + " strings, expected " + std::to_string(expected_count), name);
  const size_t width = H5Tget_size(type.get());
  impl_->check_fits(s[0], width, name);
  std::vector<char> buf(static_cast<size_t>(s[0]) * width);
  Handle mt = fixed_string_type(width);
  if (!buf.empty() && H5Dread(ds.get(), mt.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
    impl_->bad("cannot read dataset (damaged file?)", name);
  std::vector<std::string> out;
  for (int64_t i = 0; i < s[0]; ++i) {
    const char* p = buf.data() + i * width;
    out.emplace_back(p, strnlen(p, width));
  }
  return out;
}

}  // namespace dnf::h5
