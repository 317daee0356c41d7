// Output folders written as a whole: the files go into a temporary sibling folder that takes the
// destination's place only on commit(), so a failed run leaves nothing at the destination.
#pragma once
#include <string>

namespace dnf::io {

class AtomicFolder {
 public:
  // Refuses an existing destination unless `force` (then commit() replaces it).
  AtomicFolder(std::string path, bool force);
  ~AtomicFolder();  // removes the temporary folder when not committed
  AtomicFolder(const AtomicFolder&) = delete;
  AtomicFolder& operator=(const AtomicFolder&) = delete;

  const std::string& path() const { return path_; }
  // Where to write now.
  const std::string& temp_path() const { return temp_; }
  void commit();

 private:
  std::string path_;
  std::string temp_;
  bool committed_ = false;
};

}  // namespace dnf::io
