// Atomic output files and whole-file reads (see atomic_file.hpp).
#include "common/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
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

namespace {
// write(2) until done; false with errno set on failure.
bool write_fully(int fd, const char* p, size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}
}  // namespace

void AtomicFile::commit_bytes(const std::vector<char>& bytes) {
  if (committed_) return;
  if (is_stdout()) {
    bytes_ = bytes;
    commit();
    return;
  }
  const int fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Failure(std::string("cannot create output: ") + std::strerror(errno) + " (" + path_ + ")");
  bool ok = write_fully(fd, bytes.data(), bytes.size()) && ::fsync(fd) == 0;
  const int err = errno;
  ok = (::close(fd) == 0) && ok;
  if (!ok) {
    std::remove(temp_.c_str());
    throw Failure(std::string("cannot write: ") + std::strerror(err ? err : errno) + " (" + path_ + ")");
  }
  commit();
}

void AtomicFile::commit() {
  if (committed_) return;
  if (is_stdout()) {
    std::cout.write(bytes_.data(), static_cast<std::streamsize>(bytes_.size()));
    std::cout.flush();
    if (!std::cout) throw Failure(std::string("cannot write to stdout: ") + std::strerror(errno));
  } else {
    if (std::rename(temp_.c_str(), path_.c_str()) != 0)
      throw Failure(std::string("cannot create output: ") + std::strerror(errno) + " (" + path_ + ")");
  }
  committed_ = true;
}

OutputFolder::OutputFolder(std::string path, bool force) : path_(std::move(path)), force_(force) {
  namespace fs = std::filesystem;
  if (path_.empty() || path_ == "-") throw UsageError("this program writes a folder: pass -o DIR");
  while (path_.size() > 1 && path_.back() == '/') path_.pop_back();
  std::error_code ec;
  if (fs::exists(path_, ec)) {
    if (!fs::is_directory(path_, ec)) throw Failure("output exists and is not a folder (" + path_ + ")");
    if (!fs::is_empty(path_, ec) && !force_)
      throw Failure("output folder exists, not overwriting (" + path_ + ")", "pass --force to replace it");
  }
  temp_ = make_temp_name(path_);
  if (!fs::create_directories(temp_, ec) || ec)
    throw Failure("cannot create output folder: " + ec.message() + " (" + path_ + ")");
}

OutputFolder::~OutputFolder() {
  if (committed_ || temp_.empty()) return;
  std::error_code ec;
  std::filesystem::remove_all(temp_, ec);
}

std::string OutputFolder::file(const std::string& name) const {
  const std::filesystem::path p = std::filesystem::path(temp_) / name;
  std::error_code ec;
  std::filesystem::create_directories(p.parent_path(), ec);
  if (ec) throw Failure("cannot create folder: " + ec.message() + " (" + p.parent_path().string() + ")");
  return p.string();
}

void OutputFolder::commit() {
  namespace fs = std::filesystem;
  if (committed_) return;
  std::error_code ec;
  std::string old;
  if (fs::exists(path_, ec)) {
    // Move the old folder aside first: rename cannot replace a non-empty folder.
    old = make_temp_name(path_ + ".old");
    fs::rename(path_, old, ec);
    if (ec) throw Failure("cannot replace the output folder: " + ec.message() + " (" + path_ + ")");
  }
  fs::rename(temp_, path_, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, path_, ec);
    throw Failure("cannot create the output folder: " + ec.message() + " (" + path_ + ")");
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

RemoveUnlessKept::~RemoveUnlessKept() {
  if (!kept_ && !path_.empty() && path_ != "-") std::remove(path_.c_str());
}

std::vector<char> read_all(const std::string& path) {
  std::vector<char> bytes;
  const bool from_stdin = path == "-";
  const int fd = from_stdin ? STDIN_FILENO : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(std::string("cannot open: ") + std::strerror(errno), path);
  struct Close {
    int fd;
    ~Close() {
      if (fd != STDIN_FILENO) ::close(fd);
    }
  } closing{fd};
  struct stat st;
  if (fstat(fd, &st) != 0) throw InputError(std::string("cannot read: ") + std::strerror(errno), path);
  // A folder opens, and a stream's seek to its end reported a size of 2^63 (the allocation then
  // failed as "out of memory"): the size comes from the file's own type and length.
  if (S_ISDIR(st.st_mode)) throw InputError("a folder, not a file", path);
  // A regular file is read to its length; a pipe, a device or stdin (from wherever it stands) until
  // it ends.
  const bool regular = !from_stdin && S_ISREG(st.st_mode);
  bytes.resize(regular ? static_cast<size_t>(st.st_size) : size_t(1) << 16);
  size_t got = 0;
  for (;;) {
    if (got == bytes.size()) {
      if (regular) break;
      bytes.resize(bytes.size() * 2);
    }
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(std::string("cannot read: ") + std::strerror(errno), path);
    if (n == 0) break;
    got += static_cast<size_t>(n);
  }
  if (regular && got != bytes.size()) throw InputError("cannot read (the file shrank while it was read)", path);
  bytes.resize(got);
  return bytes;
}

void write_all(const std::string& path, const std::vector<char>& bytes, bool force) {
  AtomicFile out(path, force);
  out.commit_bytes(bytes);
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
