// Atomic output files and whole-file reads (see atomic_file.hpp).
#include "common/io/atomic_file.hpp"

#include <unistd.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>

#include "common/io/error.hpp"

namespace dnf::io {

void check_output_path(const std::string& path, bool force) {
  if (path.empty()) throw UsageError("no output given", "pass -o PATH (or -o - for stdout)");
  if (path == "-") {
    if (isatty(STDOUT_FILENO))
      throw UsageError("refusing to write binary data to a terminal (-o -)",
                       "redirect stdout to a file or a pipe");
    return;
  }
  struct stat st;
  if (stat(path.c_str(), &st) == 0 && !force)
    throw Failure("output exists, not overwriting (" + path + ")", "pass --force to replace it");
}

static std::string make_temp_name(const std::string& path) {
  std::random_device rd;
  char suffix[32];
  std::snprintf(suffix, sizeof suffix, ".tmp%d.%08x", static_cast<int>(getpid()), rd());
  return path + suffix;
}

AtomicFile::AtomicFile(std::string path, bool force) : path_(std::move(path)) {
  check_output_path(path_, force);
  if (!is_stdout()) temp_ = make_temp_name(path_);
}

AtomicFile::~AtomicFile() {
  if (!committed_ && !temp_.empty()) std::remove(temp_.c_str());
}

void AtomicFile::commit() {
  if (committed_) return;
  if (is_stdout()) {
    std::cout.write(bytes_.data(), static_cast<std::streamsize>(bytes_.size()));
    std::cout.flush();
    if (!std::cout) throw Failure("cannot write to stdout");
  } else {
    if (std::rename(temp_.c_str(), path_.c_str()) != 0)
      throw Failure(std::string("cannot create output: ") + std::strerror(errno) + " (" + path_ + ")");
  }
  committed_ = true;
}

std::vector<char> read_all(const std::string& path) {
  std::vector<char> bytes;
  if (path == "-") {
    std::cin.sync_with_stdio(false);
    bytes.assign(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>());
    return bytes;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(std::string("cannot open: ") + std::strerror(errno), path);
  in.seekg(0, std::ios::end);
  const auto size = in.tellg();
  if (size < 0) throw InputError("cannot read", path);
  in.seekg(0);
  bytes.resize(static_cast<size_t>(size));
  if (!bytes.empty() && !in.read(bytes.data(), size)) throw InputError("cannot read", path);
  return bytes;
}

void write_all(const std::string& path, const std::vector<char>& bytes, bool force) {
  AtomicFile out(path, force);
  if (out.is_stdout()) {
    out.set_stdout_bytes(bytes);
  } else {
    std::ofstream f(out.temp_path(), std::ios::binary);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.close();
    if (!f) throw Failure("cannot write (" + path + ")");
  }
  out.commit();
}

bool is_hdf5_bytes(const std::vector<char>& bytes) {
  static const char sig[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  return bytes.size() >= 8 && std::equal(sig, sig + 8, bytes.begin());
}

std::string lowercase_extension(const std::string& path) {
  if (path == "-") return "";
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace dnf::io
