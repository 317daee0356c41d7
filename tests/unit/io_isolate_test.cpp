// Trial parses in a long-lived child: one fork serves many files; a crash, a hang or a memory
// bomb is reported and the next call gets a new child; a failure that comes from what a child
// kept from earlier files is not blamed on the file.
#include <csignal>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "common/io/isolate.hpp"

namespace dnf::io {
namespace {

// The first byte says what the parse does: 'C' crashes, 'H' hangs, 'M' touches 512 MiB, 'A' asks
// for 64 GiB (more than the child's address space may grow), 'T' throws "bad file", 'L' a
// 10,000-character message, 'O' an int, 'S' crashes on the third call in the same child (state),
// 'P' crashes in a child of this process itself (not of the zygote), 'E' runs /bin/true in place
// of the child (which then ends without an answer), 'F' crashes if it can fork, 'W' crashes if it
// cannot start a thread, anything else returns.
pid_t g_test_process = getpid();
void parse(const std::vector<char>& bytes, const std::string&) {
  static int calls = 0;
  ++calls;
  switch (bytes.empty() ? 0 : bytes[0]) {
    case 'C':
      std::raise(SIGSEGV);
      break;
    case 'H':
      for (volatile bool forever = true; forever;) {
      }
      break;
    case 'M': {
      std::vector<char> big(size_t(512) << 20);
      std::memset(big.data(), 1, big.size());
      volatile char keep = big[12345];
      (void)keep;
      break;
    }
    case 'A': {
      std::unique_ptr<char[]> huge(new char[size_t(64) << 30]);
      huge[0] = 1;
      break;
    }
    case 'T':
      throw std::runtime_error("bad file");
    case 'L':
      throw std::runtime_error(std::string(10000, 'L'));
    case 'O':
      throw 7;
    case 'S':
      if (calls >= 3) std::raise(SIGSEGV);
      break;
    case 'E':
      execl("/bin/true", "true", static_cast<char*>(nullptr));
      break;
    case 'F': {
      const pid_t pid = fork();
      if (pid == 0) _exit(0);
      if (pid > 0) std::raise(SIGSEGV);
      break;
    }
    case 'W':
      try {
        std::thread([] {}).join();
      } catch (...) {
        std::raise(SIGSEGV);
      }
      break;
    case 'P':
      if (getppid() == g_test_process) std::raise(SIGSEGV);
      break;
  }
}

std::vector<char> file(char what) { return std::vector<char>{what, 'x', 'y'}; }
constexpr uint64_t kMiB = uint64_t(1) << 20;

// A file for the worker, the answer it must get, and the seconds it is given.
struct Step {
  char what;
  std::string answer;
  int seconds = 5;
};
void expect_answers(TrialWorker& w, const std::vector<Step>& steps) {
  for (const Step& s : steps) EXPECT_EQ(w.run(file(s.what), "f", 64 * kMiB, s.seconds), s.answer) << "file " << s.what;
}

TEST(TrialWorker, OneChildServesManyFiles) {
  TrialWorker w(&parse);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(w.run(file(i % 2 ? 'T' : 'x'), "f", 64 * kMiB, 5), "");
  EXPECT_EQ(w.children(), 1);
}

// What a parse that threw said comes back, so that the caller need not parse the file again;
// a parse that returned, crashed or ran out of memory leaves it without a value.
TEST(TrialWorker, AThrownMessageComesBackFromTheChild) {
  TrialWorker w(&parse);
  std::optional<std::string> thrown = "stale";
  EXPECT_EQ(w.run(file('T'), "f", 64 * kMiB, 5, UINT64_MAX, &thrown), "");
  EXPECT_EQ(thrown, std::optional<std::string>("bad file"));
  EXPECT_EQ(w.run(file('x'), "f", 64 * kMiB, 5, UINT64_MAX, &thrown), "");
  EXPECT_FALSE(thrown);
  EXPECT_EQ(w.run(file('L'), "f", 64 * kMiB, 5, UINT64_MAX, &thrown), "");
  EXPECT_EQ(thrown, std::optional<std::string>(std::string(4096, 'L')));
  EXPECT_EQ(w.run(file('O'), "f", 64 * kMiB, 5, UINT64_MAX, &thrown), "");
  EXPECT_EQ(thrown, std::optional<std::string>(""));
  EXPECT_EQ(w.run(file('A'), "f", 64 * kMiB, 5, UINT64_MAX, &thrown), "needed more than 64 MiB");
  EXPECT_FALSE(thrown);
  EXPECT_EQ(w.run(file('T'), "f", 64 * kMiB, 5), "");  // without the pointer, as before
  EXPECT_EQ(w.run(file('C'), "f", 64 * kMiB, 5, UINT64_MAX, &thrown), "crashed (signal 11)");
  EXPECT_FALSE(thrown);
  // One child served every call up to the crash; the crash was tried again in a fresh one.
  EXPECT_EQ(w.children(), 2);
}

TEST(TrialWorker, CrashHangAndMemoryAreReportedAndTheNextFileGetsANewChild) {
  TrialWorker w(&parse);
  expect_answers(w, {{'C', "crashed (signal 11)"},
                     {'x', ""},
                     {'H', "did not finish in 1 s", 1},
                     {'M', "needed more than 64 MiB"},
                     {'x', ""}});
  EXPECT_GE(w.children(), 4);  // one per failure, one for the file after it
}

// An allocation the child may not make is one the parent would make without a limit: the file
// is refused (it once passed: the child caught std::bad_alloc like any other error), and the
// child, whose memory did not grow, serves the next file.
TEST(TrialWorker, AnAllocationTheChildMayNotMakeRefusesTheFile) {
  TrialWorker w(&parse);
  expect_answers(w, {{'x', ""}, {'A', "needed more than 64 MiB"}, {'x', ""}});
  EXPECT_EQ(w.children(), 1);
}

TEST(TrialWorker, AFailureFromAnEarlierFileIsNotBlamedOnTheFile) {
  TrialWorker w(&parse);
  // The third call in one child crashes whatever the file: tried again in a fresh child, where
  // it is the first call, the file passes.
  expect_answers(w, {{'S', ""}, {'S', ""}, {'S', ""}});
  EXPECT_EQ(w.children(), 2);
  // A file that crashes a fresh child too is reported.
  expect_answers(w, {{'x', ""}, {'C', "crashed (signal 11)"}});
}

// With a zygote, children are forked from it (their parent is not this process), and what
// becomes of them reaches the caller as before: the zygote reaps them and passes on the status.
TEST(TrialWorker, AZygoteForksTheChildrenAndPassesOnWhatBecameOfThem) {
  {
    TrialWorker without(&parse);
    expect_answers(without, {{'P', "crashed (signal 11)"}});
  }
  use_trial_zygote();
  {
    TrialWorker w(&parse);
    expect_answers(w, {{'P', ""}, {'T', ""}});
    EXPECT_EQ(w.children(), 1);
    expect_answers(w, {{'C', "crashed (signal 11)"},
                       {'H', "did not finish in 1 s", 1},
                       {'M', "needed more than 64 MiB"},
                       {'P', ""}});
    EXPECT_GE(w.children(), 4);
  }
  stop_trial_zygote();
  // Once it is gone, children are forked from this process again.
  TrialWorker after(&parse);
  expect_answers(after, {{'P', "crashed (signal 11)"}});
}

// A child runs no program and makes no process, but may start threads: a sanitizer's report
// there had started its symbolizer.
TEST(TrialWorker, AChildCannotStartAProgramOrAProcess) {
  TrialWorker w(&parse);
  expect_answers(w, {{'E', ""}, {'F', ""}, {'W', ""}, {'x', ""}});
  EXPECT_EQ(w.children(), 1);
}

}  // namespace
}  // namespace dnf::io
