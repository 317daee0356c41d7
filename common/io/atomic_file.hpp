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
  // Renames the temporary file (written by someone else) over the destination, or writes the
  // stdout bytes.
  void commit();
  // Writes `bytes` to the temporary file (every write, the fsync and the close checked) and
  // commits; on any failure the temporary file is removed and Failure names the output and the
  // system's reason ("No space left on device").
  void commit_bytes(const std::vector<char>& bytes);

 private:
  std::string path_;
  std::string temp_;
  std::vector<char> bytes_;
  bool committed_ = false;
};

// For programs with several outputs: once one output is committed, this removes it again unless
// keep() is called, so a failure while writing a later output leaves none of them behind.
class RemoveUnlessKept {
 public:
  explicit RemoveUnlessKept(std::string path) : path_(std::move(path)) {}
  ~RemoveUnlessKept();
  RemoveUnlessKept(const RemoveUnlessKept&) = delete;
  RemoveUnlessKept& operator=(const RemoveUnlessKept&) = delete;
  void keep() { kept_ = true; }

 private:
  std::string path_;
  bool kept_ = false;
};

// An output folder written as a whole: files go into a temporary sibling folder, and commit()
// puts it in place (replacing an existing folder only with `force`); on failure, or without
// commit(), the temporary folder is removed, so a failed run leaves no partial folder.
class OutputFolder {
 public:
  // Refuses an existing non-empty folder unless force (UsageError-style Failure with a hint).
  OutputFolder(std::string path, bool force);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::string& path() const { return path_; }
  // Where to write `name` (relative, may contain '/'; sub-folders are created) until commit().
  std::string file(const std::string& name) const;
  // The temporary folder itself (for writers that lay out their own tree).
  const std::string& temp_path() const { return temp_; }
  void commit();

 private:
  std::string path_, temp_;
  bool force_ = false, committed_ = false;
};

// Whole-file helpers used by the simple formats.
std::vector<char> read_all(const std::string& path);  // "-" reads stdin
void write_all(const std::string& path, const std::vector<char>& bytes, bool force);
bool is_hdf5_bytes(const std::vector<char>& bytes);
std::string lowercase_extension(const std::string& path);  // ".obj", ".h5", "" for "-"

}  // namespace dnf::io
