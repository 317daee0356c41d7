// HDF5 files the dnf4d way: typed arrays, self-describing root attributes, checked reads,
// "-" for stdin/stdout (HDF5 file images) and atomic writes.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dnf::h5 {

using Shape = std::vector<int64_t>;
std::string shape_string(const Shape& s);  // "[16, 200, 3]"
int64_t shape_size(const Shape& s);        // product, throws on overflow

template <class T>
struct Array {
  Shape shape;
  std::vector<T> data;
  int64_t dim(size_t i) const { return shape.at(i); }
  int64_t size() const { return static_cast<int64_t>(data.size()); }
};

// The standard root attributes of every dnf4d file (STYLE.md "Files").
struct Provenance {
  std::string format;             // the format name (set by the format owners in common/formats)
  std::string version = "1.0";    // format_version "MAJOR.MINOR"
  std::string producer;           // program and dnf4d version
  std::string command;            // the command line
  nlohmann::json config = nlohmann::json::object();  // resolved options
  uint64_t seed = 0;
};

class Writer {
 public:
  // path "-" writes the file image to stdout at commit(). Refuses an existing file unless force.
  Writer(const std::string& path, const Provenance& prov, bool force);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Datasets; intermediate groups in `name` ("network/layer0/weight") are created.
  void write(const std::string& name, const float* data, const Shape& shape);
  void write(const std::string& name, const double* data, const Shape& shape);
  void write(const std::string& name, const int32_t* data, const Shape& shape);
  void write(const std::string& name, const int64_t* data, const Shape& shape);
  void write(const std::string& name, const uint8_t* data, const Shape& shape);
  template <class T>
  void write(const std::string& name, const Array<T>& a) { write(name, a.data.data(), a.shape); }
  template <class T>
  void write(const std::string& name, const std::vector<T>& v) {
    write(name, v.data(), Shape{static_cast<int64_t>(v.size())});
  }
  // Fixed-length UTF-8 strings (the longest sets the width).
  void write_strings(const std::string& name, const std::vector<std::string>& v);
  // Sets the `format` and `format_version` attributes (format owners in common/formats call this;
  // commit() refuses a file without a format).
  void set_format(const std::string& format, const std::string& version);
  void create_group(const std::string& name);

  // Attribute on an object ("" or "/" = root). Numbers, strings, bools and flat numeric arrays
  // are stored natively; anything else as a JSON string.
  void set_attr(const std::string& object, const std::string& key, const nlohmann::json& value);
  void set_attr(const std::string& key, const nlohmann::json& value) { set_attr("", key, value); }

  const std::string& path() const;
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class Reader {
 public:
  // path "-" reads stdin. Throws InputError when the file is not a readable HDF5 file.
  explicit Reader(const std::string& path);
  // Opens an in-memory image (already read bytes); `name` is used in messages.
  Reader(const std::vector<char>& image, const std::string& name);
  ~Reader();
  Reader(Reader&&) noexcept;
  Reader(const Reader&) = delete;

  const std::string& path() const;
  // Checks the `format` attribute and that format_version's major <= supported_major.
  void expect_format(const std::string& format, int supported_major) const;
  std::string format() const;  // "" when absent
  std::string version() const; // "" when absent
  nlohmann::json config() const;  // the `config` root attribute parsed (empty object if absent)
  uint64_t seed() const;

  bool has(const std::string& name) const;
  bool has_attr(const std::string& object, const std::string& key) const;
  nlohmann::json attr(const std::string& object, const std::string& key) const;  // throws if absent
  nlohmann::json attr_or(const std::string& object, const std::string& key,
                         const nlohmann::json& fallback) const;
  std::vector<std::string> children(const std::string& group) const;  // sorted names
  std::vector<std::string> attr_names(const std::string& object) const;  // sorted; "" = root
  Shape shape(const std::string& name) const;
  // Every dataset in the file, as full paths without the leading "/" (sorted).
  std::vector<std::string> datasets() const;
  std::string dtype(const std::string& name) const;  // "float32", "int32", "string", ...

  // `expected`: rank and dims to check; -1 = any extent. Empty = any shape.
  Array<float> read_f32(const std::string& name, const Shape& expected = {}) const;
  Array<double> read_f64(const std::string& name, const Shape& expected = {}) const;
  Array<int32_t> read_i32(const std::string& name, const Shape& expected = {}) const;
  Array<int64_t> read_i64(const std::string& name, const Shape& expected = {}) const;
  Array<uint8_t> read_u8(const std::string& name, const Shape& expected = {}) const;
  std::vector<std::string> read_strings(const std::string& name, int64_t expected_count = -1) const;

 private:
  Reader();
  // Opens already checked bytes and reads every attribute and dataset, ignoring errors: the
  // isolated trial parse of a file without a dnf4d checksum (or holding unchecked structures).
  static void walk_image(const std::vector<char>& image, const std::string& name);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Checks an HDF5 file image's superblock (version 2/3 with a valid checksum, addresses within the
// image); InputError naming `where` otherwise. Every Reader does this before the library parses
// anything.
void check_superblock(const std::vector<char>& image, const std::string& where);

// True when an HDF5 image holds a structure HDF5 1.10 reads without a checksum (a fractal heap's
// blocks, a version-1 B-tree and its symbol-table nodes, a local or global heap), found by the
// signature each begins with (HDF5 checks it when it loads one). Such a file is read after the
// trial walk even with a matching dnf4d trailer (anyone can compute the trailer); dnf4d's own
// files hold none.
bool holds_unchecked_structures(const std::vector<char>& image);

// How many files this process has walked in a trial child so far (for tests).
int trial_walks();

}  // namespace dnf::h5
