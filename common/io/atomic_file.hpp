// Writes that never leave a half-written file: data goes to a temporary name in the
// destination's folder and is renamed over the destination only on commit().
#pragma once
#include <string>
#include <vector>

namespace dnf::io {

// Refuses to replace an existing file unless `force`, and refuses binary on a terminal.
void check_output_path(const std::string& path, bool force);

class AtomicFile {
 public:
  // path "-" means stdout: the bytes are collected and written at commit().
  AtomicFile(std::string path, bool force);
  ~AtomicFile();  // removes the temporary file when not committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  bool is_stdout() const { return path_ == "-"; }
  // Where to write now: the temporary file (empty for stdout).
  const std::string& temp_path() const { return temp_; }
  const std::string& path() const { return path_; }
  // For stdout: the bytes to emit on commit.
  void set_stdout_bytes(std::vector<char> bytes) { bytes_ = std::move(bytes); }
  void commit();

 private:
  std::string path_;
  std::string temp_;
  std::vector<char> bytes_;
  bool committed_ = false;
};

// Whole-file helpers used by the simple formats.
std::vector<char> read_all(const std::string& path);  // "-" reads stdin
void write_all(const std::string& path, const std::vector<char>& bytes, bool force);
bool is_hdf5_bytes(const std::vector<char>& bytes);
std::string lowercase_extension(const std::string& path);  // ".obj", ".h5", "" for "-"

}  // namespace dnf::io
