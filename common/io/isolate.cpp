// Isolated trial parses (see isolate.hpp).
#include "common/io/isolate.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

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
}  // namespace

std::string run_isolated(const std::function<void()>& fn, uint64_t extra_memory_bytes, int seconds) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return "";
  if (pid == 0) {
    if (FILE* null = std::fopen("/dev/null", "w")) dup2(fileno(null), 2);
    if (!kSanitized) {  // a sanitizer's shadow memory is address space too
      long pages = 0;
      if (FILE* f = std::fopen("/proc/self/statm", "r")) {
        if (std::fscanf(f, "%ld", &pages) != 1) pages = 0;
        std::fclose(f);
      }
      const rlim_t limit = rlim_t(pages) * rlim_t(sysconf(_SC_PAGESIZE)) + rlim_t(extra_memory_bytes);
      const rlimit r{limit, limit};
      setrlimit(RLIMIT_AS, &r);
    }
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
  return "ran out of memory or aborted";
}

}  // namespace dnf::io
