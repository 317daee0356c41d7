// Running a risky parse of an untrusted file where its failure cannot hurt: a child process with
// a memory limit (where no sanitizer owns the address space) and a time limit. Used for files
// that carry no checksum of ours (another program's .vdb or HDF5, or a dnf4d 0.2 HDF5 file),
// because the libraries that read them (OpenVDB, HDF5) trust sizes and indices in the file and
// can crash on a damaged one.
#pragma once
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace dnf::io {

// Trial parses of one kind in a long-lived child process, with a memory limit (resident memory,
// and address space where no sanitizer owns it, or the bytes allocated where one does) and a time
// limit per call. Forked at the first
// call, the child serves every later one (the bytes go down a socket, the verdict comes back), so
// a program or a fuzzer that trial-reads many files forks once instead of once per file (a fork
// was most of a small file's trial parse: about 10 ms under a sanitizer). A crash, a hang or too
// much memory ends the child and the next call forks another; a crash in a child that had
// served earlier calls is tried again in a fresh one before it is blamed on the file, so what a
// child kept from earlier files cannot fail a good one (time and memory limits count from the
// call's start). A child whose memory grew by more than 512 MiB over its calls leaves after its
// answer. One call at a time (calls from several threads wait for each other).
class TrialWorker {
 public:
  // `parse` reads `bytes` (named `where` in its errors) and returns or throws. It sets up what it
  // needs itself (a library's initialisation): a child forked from the zygote has the program's
  // state of when the zygote was made, not of the call.
  using Parse = void (*)(const std::vector<char>& bytes, const std::string& where);
  explicit TrialWorker(Parse parse);
  ~TrialWorker();
  TrialWorker(const TrialWorker&) = delete;
  TrialWorker& operator=(const TrialWorker&) = delete;

  // Parses `bytes` in the child, which may grow its resident memory by at most
  // `extra_memory_bytes` and run `seconds`. Returns "" when the parse returned or threw (the
  // caller's own parse, or `thrown` below, reports the error), else what went wrong: "crashed
  // (signal 11)", "did not finish in N s", "needed more than N MiB". Returns "" without a trial
  // where no process can be forked. Where the parse threw (anything but std::bad_alloc),
  // `*thrown`, when given, gets the exception's what() (empty for one that is no std::exception;
  // at most 4 KiB), so that the caller can report it without parsing the file itself; it holds no
  // value otherwise. (A parse that throws can leave what it built unfreed in the library:
  // OpenVDB's did, about 270 KB an input in the .vdb fuzz target, until the fuzzer ran out of
  // memory.)
  // Where a sanitizer counts the child's allocations, a single block larger than
  // `largest_block` ends it too ("allocated a block of more than N MiB"): for formats in which
  // nothing legitimately needs a block larger than the file, it stops a size read from damaged
  // bytes before the block is filled (a 50 MiB metadata string in a 26 KB .vdb).
  std::string run(const std::vector<char>& bytes, const std::string& where, uint64_t extra_memory_bytes, int seconds,
                  uint64_t largest_block = UINT64_MAX, std::optional<std::string>* thrown = nullptr);
  // Children forked so far (for tests).
  int children() const { return forks_; }

 private:
  bool spawn();
  int reap();  // waits for the child; returns its wait status
  Parse parse_;
  int fd_ = -1, pid_ = -1, served_ = 0, forks_ = 0;
  bool from_zygote_ = false;  // the child is the zygote's (it reaps it)
  std::mutex mutex_;
};

// A program that will trial-parse many files (a fuzzer) calls this: from the next trial on, the
// children are forked (and reaped) by a zygote, a copy of the program made at that trial, instead
// of by the program. A new child then copies a process that has not grown since, and the
// program's own pages are not made copy-on-write by each fork. It matters where files crash the
// trial child often: the prior fuzz target, where about 1 input in 22 crashes HDF5, runs 1.7x
// the executions a second (about 310 to 530, A/B). The zygote is not forked at once: a library's
// thread pool (log4cplus, OpenVDB's logging) starts with the program, and a zygote forked while
// one of its threads held the sanitizer's allocator lock kept it held, so that its children
// deadlocked in their first allocation of that size (and the fuzzer timed out). Where the zygote
// cannot be forked or is gone, trials fork from the program. stop_trial_zygote ends it.
void use_trial_zygote();
void stop_trial_zygote();

// The time limit for a trial parse of `bytes` bytes: 5 s plus 1 s per 20 MB.
inline int trial_seconds(uint64_t bytes) { return 5 + static_cast<int>(bytes / 20000000); }
// The memory a trial parse may add: 64 MiB plus `ratio` times the file (how far the format's
// compression can expand it). A small file's walk needs a few MiB; a bomb is stopped once it has
// touched the limit, which takes about 0.5 s per 64 MiB under a sanitizer here.
inline uint64_t trial_memory(uint64_t bytes, uint64_t ratio) { return (uint64_t(64) << 20) + bytes * ratio; }

}  // namespace dnf::io
