// trial-selftest KIND: one trial parse (io::TrialWorker, its child forked by the zygote as in the
// fuzz targets; DNF_FUZZ_NO_ZYGOTE=1 forks it from this program) whose parse function does KIND,
// then prints the trial's answer. tests/cli/fuzz.bats checks that a bug in code that runs in a
// trial child ends the program with the sanitizer's report, where a damaged file's answer would
// hide it from a fuzzer, and that a damaged file's own answers still are answers:
//   overflow  reads past the end of a heap block (an AddressSanitizer error): the program aborts
//   signed    overflows a signed int (an UndefinedBehaviorSanitizer error): the program aborts
//   huge      allocates a block larger than the sanitizer allows (a size read from a damaged
//             file): the answer is that the trial failed
//   crash     dies of SIGSEGV (a library crashing on a damaged file): the answer says so
//   fine      returns: the answer is empty
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/io/isolate.hpp"

namespace {

void parse(const std::vector<char>& bytes, const std::string&) {
  const std::string kind(bytes.begin(), bytes.end());
  if (kind == "overflow") {
    std::vector<char> block(16, 'x');
    volatile const char* p = block.data();
    std::printf("%c\n", p[16 + int(bytes.size() % 2)]);
  } else if (kind == "signed") {
    volatile int big = INT_MAX, one = 1;
    std::printf("%d\n", big + one);
  } else if (kind == "huge") {
    static char* volatile kept;
    kept = new char[size_t(1) << 42];
  } else if (kind == "crash") {
    std::raise(SIGSEGV);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: trial-selftest overflow|signed|huge|crash|fine\n");
    return 2;
  }
  if (!std::getenv("DNF_FUZZ_NO_ZYGOTE")) dnf::io::use_trial_zygote();
  const std::string kind = argv[1];
  dnf::io::TrialWorker trials(&parse);
  const std::string answer = trials.run(std::vector<char>(kind.begin(), kind.end()), "selftest", uint64_t(64) << 20, 5);
  std::printf("answer: %s\n", answer.empty() ? "(none)" : answer.c_str());
  dnf::io::stop_trial_zygote();
  return 0;
}
