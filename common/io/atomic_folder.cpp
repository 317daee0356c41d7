// Output folders written as a whole (see atomic_folder.hpp).
#include "common/io/atomic_folder.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <system_error>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"

namespace dnf::io {
namespace fs = std::filesystem;

namespace {
std::string sibling_name(const std::string& path, const char* tag) {
  std::random_device rd;
  char suffix[48];
  std::snprintf(suffix, sizeof suffix, ".%s%d.%08x", tag, static_cast<int>(getpid()), rd());
  std::string base = path;
  while (base.size() > 1 && base.back() == '/') base.pop_back();
  return base + suffix;
}
}  // namespace

AtomicFolder::AtomicFolder(std::string path, bool force) : path_(std::move(path)) {
  if (path_ == "-") throw UsageError("this output is a folder: -o DIR, not -o -");
  check_output_path(path_, force);
  temp_ = sibling_name(path_, "tmp");
  std::error_code ec;
  fs::create_directories(temp_, ec);
  if (ec) throw Failure("cannot create the output folder: " + ec.message() + " (" + temp_ + ")");
}

AtomicFolder::~AtomicFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temp_, ec);
}

void AtomicFolder::commit() {
  if (committed_) return;
  std::error_code ec;
  std::string old;
  if (fs::exists(fs::symlink_status(path_))) {
    // Moved aside first, so the destination is never a mix of the old and the new folder.
    old = sibling_name(path_, "old");
    fs::rename(path_, old, ec);
    if (ec) throw Failure("cannot replace the output: " + ec.message() + " (" + path_ + ")");
  }
  fs::rename(temp_, path_, ec);
  if (ec) {
    std::error_code back;
    if (!old.empty()) fs::rename(old, path_, back);
    throw Failure("cannot create the output: " + ec.message() + " (" + path_ + ")");
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace dnf::io
