// Isolated trial parses (see isolate.hpp).
#include "common/io/isolate.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <thread>

// Sanitizer runtimes (the fuzz build) call a death callback when they report an error; the
// child clears it so a fuzzer does not record the child's crash as its own.
extern "C" void __sanitizer_set_death_callback(void (*callback)(void)) __attribute__((weak));

namespace dnf::io {

namespace {
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif
constexpr int kOutOfMemoryExit = 97;

// /proc/self/statm: the address-space size and the resident set, in bytes.
struct Statm {
  uint64_t size = 0, resident = 0;
};
Statm statm() {
  long size = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &size, &resident) != 2) size = resident = 0;
    std::fclose(f);
  }
  const uint64_t page = uint64_t(sysconf(_SC_PAGESIZE));
  return {uint64_t(size) * page, uint64_t(resident) * page};
}
}  // namespace

std::string run_isolated(const std::function<void()>& fn, uint64_t extra_memory_bytes, int seconds) {
  if (seconds < 1) seconds = 1;
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return "";
  if (pid == 0) {
    if (FILE* null = std::fopen("/dev/null", "w")) dup2(fileno(null), 2);
    // A crash is the answer the parent waits for: no handler (a sanitizer's, a fuzzer's) reports
    // it, and no core file is written.
    for (int sig : {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT}) signal(sig, SIG_DFL);
    if (__sanitizer_set_death_callback) __sanitizer_set_death_callback(nullptr);
    const rlimit no_core{0, 0};
    setrlimit(RLIMIT_CORE, &no_core);
    const Statm at_start = statm();
    if (!kSanitized) {  // a sanitizer's shadow memory is address space too
      const rlim_t limit = rlim_t(at_start.size) + (rlim_t(4) << 30) + rlim_t(extra_memory_bytes);
      const rlimit r{limit, limit};
      setrlimit(RLIMIT_AS, &r);
    }
    // Resident memory is watched as well (address-space limits do not work under a sanitizer,
    // and a bomb can stay below one while touching gigabytes).
    std::thread([start = at_start.resident, extra_memory_bytes] {
      for (;;) {
        if (statm().resident > start + extra_memory_bytes) _exit(kOutOfMemoryExit);
        usleep(2000);
      }
    }).detach();
    alarm(static_cast<unsigned>(seconds));
    try {
      fn();
    } catch (...) {
    }
    _exit(0);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return "";
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "";
  if (WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM) return "did not finish in " + std::to_string(seconds) + " s";
  if (WIFSIGNALED(status)) return "crashed (signal " + std::to_string(WTERMSIG(status)) + ")";
  if (WIFEXITED(status) && WEXITSTATUS(status) == kOutOfMemoryExit)
    return "needed more than " + std::to_string(extra_memory_bytes >> 20) + " MiB";
  return "failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
}

}  // namespace dnf::io
