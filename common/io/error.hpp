// Errors every dnf4d program reports the same way: one line, a documented exit code.
#pragma once
#include <stdexcept>
#include <string>

namespace dnf {

// Exit codes shared by all programs (docs/stages.md lists them).
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,      // the work failed (I/O error, diverged training, ...)
  kExitUsage = 2,        // bad command line
  kExitInvalidInput = 3, // an input file was rejected as invalid
  kExitInterrupted = 4,  // SIGINT/SIGTERM: a checkpoint was written, resume with --resume
};

class Error : public std::runtime_error {
 public:
  Error(int code, const std::string& what, std::string hint = {})
      : std::runtime_error(what), code_(code), hint_(std::move(hint)) {}
  int code() const { return code_; }
  const std::string& hint() const { return hint_; }

 private:
  int code_;
  std::string hint_;
};

// Text from a file (a quoted line, a dataset name) made fit for a one-line message: control
// characters become '?', and more than `max` bytes are cut with "...".
inline std::string one_line(std::string s, size_t max = 300) {
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  if (s.size() > max) s = s.substr(0, max) + "...";
  return s;
}

// An input file is malformed or inconsistent: exit 3. `where` names the file (and dataset).
class InputError : public Error {
 public:
  InputError(const std::string& what, const std::string& where, std::string hint = {})
      : Error(kExitInvalidInput, where.empty() ? one_line(what) : one_line(what) + " (" + one_line(where, 1000) + ")",
              std::move(hint)) {}
};

class UsageError : public Error {
 public:
  explicit UsageError(const std::string& what, std::string hint = {})
      : Error(kExitUsage, what, std::move(hint)) {}
};

class Failure : public Error {
 public:
  explicit Failure(const std::string& what, std::string hint = {})
      : Error(kExitFailure, what, std::move(hint)) {}
};

class Interrupted : public Error {
 public:
  explicit Interrupted(const std::string& what, std::string hint = {})
      : Error(kExitInterrupted, what, std::move(hint)) {}
};

}  // namespace dnf
