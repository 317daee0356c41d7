// Running a risky parse of an untrusted file where its failure cannot hurt: a child process with
// a memory limit (where no sanitizer owns the address space) and a time limit. Used for files
// that carry no checksum of ours (another program's .vdb or HDF5, or a dnf4d 0.2 HDF5 file),
// because the libraries that read them (OpenVDB, HDF5) trust sizes and indices in the file and
// can crash on a damaged one.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

namespace dnf::io {

// Runs `fn` in a forked child (stderr to /dev/null) that may grow its resident memory by at most
// `extra_memory_bytes` and run `seconds`. Returns "" when it returned or threw (the caller's own
// parse reports the error), else what went wrong: "crashed (signal 11)", "did not finish in N s",
// "needed more than N MiB". Returns "" without running it where no process can be forked.
std::string run_isolated(const std::function<void()>& fn, uint64_t extra_memory_bytes, int seconds);
// The time limit for a trial parse of `bytes` bytes: 5 s plus 1 s per 20 MB.
inline int trial_seconds(uint64_t bytes) { return 5 + static_cast<int>(bytes / 20000000); }
// The memory a trial parse may add: 256 MiB plus `ratio` times the file (how far the format's
// compression can expand it).
inline uint64_t trial_memory(uint64_t bytes, uint64_t ratio) { return (uint64_t(256) << 20) + bytes * ratio; }

}  // namespace dnf::io
