// What every fuzz target checks: a reader given any bytes either returns or throws InputError
// (the programs' exit 3) with one line naming the input. Any other exception, a crash, a hang or
// an unbounded allocation (libFuzzer's -rss_limit_mb/-malloc_limit_mb) is a bug.
// DNF_FUZZ_VERBOSE=1 prints why each rejected input was rejected.
#pragma once
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "common/io/error.hpp"
#include "common/io/h5.hpp"
#include "common/io/isolate.hpp"

// Readers trial-parse files without a checksum of ours in a child process. The children are forked
// from a copy of the fuzzer made at its first trial (io::use_trial_zygote), not from the fuzzer.
// DNF_FUZZ_NO_ZYGOTE=1 forks them from the fuzzer itself (to measure the difference).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (!std::getenv("DNF_FUZZ_NO_ZYGOTE")) dnf::io::use_trial_zygote();
  return 0;
}

namespace dnf::fuzz {

inline const std::string kInput = "fuzz-input";

template <class Read>
int check_reader(const uint8_t* data, size_t size, Read&& read) {
  // The harness's own test (tests/cli/fuzz.bats): a stand-in for a reader that crashes.
  if (std::getenv("DNF_FUZZ_SELFTEST") && size >= 5 && std::memcmp(data, "CRASH", 5) == 0) std::abort();
  const std::vector<char> bytes(reinterpret_cast<const char*>(data), reinterpret_cast<const char*>(data) + size);
  try {
    read(bytes);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (std::getenv("DNF_FUZZ_VERBOSE")) std::fprintf(stderr, "rejected: %s\n", e.what());
    if (e.code() != kExitInvalidInput) {
      std::fprintf(stderr, "reader threw exit code %d, not 3: %s\n", e.code(), e.what());
      std::abort();
    }
    if (what.find(kInput) == std::string::npos || what.find('\n') != std::string::npos) {
      std::fprintf(stderr, "message does not name the input on one line: %s\n", e.what());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "reader let an exception other than InputError escape: %s\n", e.what());
    std::abort();
  }
  return 0;
}

// HDF5 readers: the bytes as a file image.
template <class Read>
int check_h5_reader(const uint8_t* data, size_t size, Read&& read) {
  return check_reader(data, size, [&](const std::vector<char>& bytes) {
    const h5::Reader r(bytes, kInput);
    read(r);
  });
}

}  // namespace dnf::fuzz
