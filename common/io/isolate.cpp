// Isolated trial parses (see isolate.hpp).
#include "common/io/isolate.hpp"

#include <fcntl.h>
#include <linux/audit.h>
#include <linux/filter.h>
#include <linux/seccomp.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>
#include <thread>
#include <vector>

// Sanitizer runtimes (the fuzz build) call a death callback when they report an error; the
// child replaces the fuzzer's (on_sanitizer_death), so a fuzzer does not record the child's
// crash as its own.
extern "C" void __sanitizer_set_death_callback(void (*callback)(void)) __attribute__((weak));
// Where their reports go (a file descriptor, passed as a pointer).
extern "C" void __sanitizer_set_report_fd(void* fd) __attribute__((weak));
// Their allocation hooks: how a sanitized child counts what it allocates (RLIMIT_AS cannot bound
// it there, and the resident set grows only as fast as the pages are touched).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                                         void (*free_hook)(const volatile void*))
    __attribute__((weak));
extern "C" size_t __sanitizer_get_allocated_size(const volatile void* p) __attribute__((weak));
extern "C" int __sanitizer_get_ownership(const volatile void* p) __attribute__((weak));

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
constexpr int kBlockTooLargeExit = 98;
constexpr int kSanitizerErrorExit = 96;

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

// The answer for a file whose trial needed more memory than `extra_memory_bytes`.
std::string needed_more(uint64_t extra_memory_bytes) {
  return "needed more than " + std::to_string(extra_memory_bytes >> 20) + " MiB";
}

// What a child's wait status says, for a child given `seconds` and `extra_memory_bytes`.
std::string describe(int status, uint64_t extra_memory_bytes, uint64_t largest_block, int seconds) {
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "";
  if (WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM) return "did not finish in " + std::to_string(seconds) + " s";
  if (WIFSIGNALED(status)) return "crashed (signal " + std::to_string(WTERMSIG(status)) + ")";
  if (WIFEXITED(status) && WEXITSTATUS(status) == kOutOfMemoryExit) return needed_more(extra_memory_bytes);
  if (WIFEXITED(status) && WEXITSTATUS(status) == kBlockTooLargeExit)
    return "allocated a block of more than " + std::to_string(largest_block >> 20) + " MiB";
  return "failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
}

// Seccomp filters for the trial processes (kept by their children; where the kernel has none,
// nothing changes). A sanitizer's report in a trial child (a C++ allocation above its largest
// ends the process with one) started its symbolizer, a program that read the debug information
// for each report printed to /dev/null: most of the .vdb fuzz target's time (525-705 against
// 1,053-1,275 executions a second with starting it forbidden, A/B). The report now goes out
// unsymbolized.
#if defined(__x86_64__)
constexpr uint32_t kAuditArch = AUDIT_ARCH_X86_64;
#elif defined(__aarch64__)
constexpr uint32_t kAuditArch = AUDIT_ARCH_AARCH64;
#else
constexpr uint32_t kAuditArch = 0;  // no filter
#endif
void install_filter(std::vector<sock_filter> body) {
  if (kAuditArch == 0) return;
  std::vector<sock_filter> f = {
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, arch)),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, kAuditArch, 1, 0),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW),
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, nr)),
  };
  f.insert(f.end(), body.begin(), body.end());
  f.push_back(BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW));
  const sock_fprog program{static_cast<unsigned short>(f.size()), f.data()};
  if (prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) == 0) prctl(PR_SET_SECCOMP, SECCOMP_MODE_FILTER, &program);
}
// Fails the syscall `nr` with `error` (the accumulator holds the syscall number).
sock_filter deny_jump(uint32_t nr) { return BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, nr, 0, 1); }
sock_filter deny_return(int error) {
  return BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ERRNO | (uint32_t(error) & SECCOMP_RET_DATA));
}

// No trial process (the zygote included) runs a program.
void forbid_exec() {
  install_filter({deny_jump(__NR_execve), deny_return(EPERM), deny_jump(__NR_execveat), deny_return(EPERM)});
}

// A trial child, once its watchdog thread runs, makes no process: a sanitizer's report then does
// not even fork for its symbolizer. Threads are still allowed (clone with CLONE_THREAD; clone3,
// whose flags a filter cannot read, says ENOSYS, and the C library falls back to clone).
void forbid_fork() {
  install_filter({
      deny_jump(__NR_clone3), deny_return(ENOSYS),
#if defined(__NR_fork)
      deny_jump(__NR_fork), deny_return(EPERM),
#endif
#if defined(__NR_vfork)
      deny_jump(__NR_vfork), deny_return(EPERM),
#endif
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, __NR_clone, 0, 3),
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, args[0])),
      BPF_JUMP(BPF_JMP | BPF_JSET | BPF_K, CLONE_THREAD, 1, 0),
      deny_return(EPERM),
  });
}

// A sanitized trial child's sanitizer reports go to a memory file (g_report_memory), emptied at
// each call, and g_report_stderr is the program's stderr. A report of an allocation larger than
// the sanitizer allows is a damaged file's (a size read from it): the child ends as before, and
// the file is refused. Any other report (a memory error, undefined behaviour) is a bug in code
// that runs in the child, which a refused file would hide from a fuzzer: the report goes to the
// program's stderr, and the child's exit status (kSanitizerErrorExit) ends the program.
int g_report_memory = -1;
int g_report_stderr = -1;
void on_sanitizer_death() {
  static char text[1 << 16];
  const off_t size = lseek(g_report_memory, 0, SEEK_END);
  const off_t from = size > off_t(sizeof text - 1) ? size - off_t(sizeof text - 1) : 0;  // the end has the summary
  const ssize_t n = size > 0 ? pread(g_report_memory, text, sizeof text - 1, from) : 0;
  text[n > 0 ? n : 0] = '\0';
  for (const char* kind : {"SUMMARY: AddressSanitizer: out-of-memory", "SUMMARY: AddressSanitizer: allocation-size-too-big",
                           "SUMMARY: AddressSanitizer: calloc-overflow"})
    if (std::strstr(text, kind)) return;
  if (g_report_stderr >= 0 && n > 0 && write(g_report_stderr, text, size_t(n)) < 0) {
  }
  _exit(kSanitizerErrorExit);
}
void clear_report() {
  if (g_report_memory < 0) return;
  if (ftruncate(g_report_memory, 0) == 0) lseek(g_report_memory, 0, SEEK_SET);
}

// In a new child: stderr to /dev/null, no program started (forbid_exec), and a crash or the
// child's own alarm is the answer the parent waits for: no handler (a sanitizer's, a fuzzer's:
// libFuzzer handles SIGALRM) reports it, and no core file is written. Sanitizer reports as above
// (a zygote's child keeps the program's stderr it inherited).
void become_trial_child() {
  if (kSanitized && __sanitizer_set_report_fd && __sanitizer_set_death_callback) {
    if (g_report_stderr < 0) g_report_stderr = fcntl(2, F_DUPFD_CLOEXEC, 3);
    if (g_report_memory >= 0) close(g_report_memory);
    g_report_memory = memfd_create("trial-sanitizer-report", MFD_CLOEXEC);
    if (g_report_memory >= 0) __sanitizer_set_report_fd(reinterpret_cast<void*>(intptr_t(g_report_memory)));
  }
  if (FILE* null = std::fopen("/dev/null", "w")) dup2(fileno(null), 2);
  for (int sig : {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT, SIGPIPE, SIGALRM}) signal(sig, SIG_DFL);
  if (__sanitizer_set_death_callback) __sanitizer_set_death_callback(g_report_memory >= 0 ? on_sanitizer_death : nullptr);
  const rlimit no_core{0, 0};
  setrlimit(RLIMIT_CORE, &no_core);
  forbid_exec();
}

// Limits the child's address space to what it has plus 4 GiB plus `extra` (where no sanitizer
// owns the address space: its shadow memory is address space too).
void limit_address_space(uint64_t extra) {
  if (kSanitized) return;
  const rlim_t limit = rlim_t(statm().size) + (rlim_t(4) << 30) + rlim_t(extra);
  rlimit r{};
  getrlimit(RLIMIT_AS, &r);
  r.rlim_cur = r.rlim_max == RLIM_INFINITY ? limit : std::min<rlim_t>(limit, r.rlim_max);
  setrlimit(RLIMIT_AS, &r);
}

bool send_all(int fd, const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t k = send(fd, p, n, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= size_t(k);
  }
  return true;
}

bool recv_all(int fd, void* data, size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t k = recv(fd, p, n, 0);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= size_t(k);
  }
  return true;
}

struct Request {
  uint64_t bytes, extra_memory, largest_block, where_length;
  int64_t seconds;
};

// The child's resident limit for the call in progress (the watchdog thread reads it).
std::atomic<uint64_t> g_resident_limit{std::numeric_limits<uint64_t>::max()};

// In a sanitized child: the bytes allocated and not yet freed since the hooks went in (negative
// when more was freed than allocated since), and what the call in progress may add to it. A
// memory bomb then ends at the allocation that crosses the limit, before any page of it is
// touched: a bomb of many small blocks had taken about 2 s to reach 78 MiB resident.
std::atomic<int64_t> g_allocated{0};
std::atomic<int64_t> g_allocation_limit{std::numeric_limits<int64_t>::max()};
std::atomic<uint64_t> g_block_limit{std::numeric_limits<uint64_t>::max()};
void count_malloc(const volatile void*, size_t n) {
  if (n > g_block_limit.load(std::memory_order_relaxed)) _exit(kBlockTooLargeExit);
  if (g_allocated.fetch_add(int64_t(n), std::memory_order_relaxed) + int64_t(n) > g_allocation_limit.load())
    _exit(kOutOfMemoryExit);
}
void count_free(const volatile void* p) {
  // Not every pointer freed is the sanitizer's (a damaged file can make a library free a bad one:
  // the sanitizer reports that itself, after this hook).
  if (p && __sanitizer_get_ownership(p))
    g_allocated.fetch_sub(int64_t(__sanitizer_get_allocated_size(p)), std::memory_order_relaxed);
}
bool count_allocations() {
  return kSanitized && __sanitizer_install_malloc_and_free_hooks && __sanitizer_get_allocated_size &&
         __sanitizer_get_ownership &&
         __sanitizer_install_malloc_and_free_hooks(count_malloc, count_free) != 0;
}
constexpr uint64_t kRecycleBytes = uint64_t(512) << 20;
// The most of a thrown exception's message a child passes back.
constexpr size_t kThrownMessageBytes = 4096;
// A trial child: answers the requests that come down `fd` until the parent closes it.
[[noreturn]] void serve(TrialWorker::Parse parse, int fd) {
  const uint64_t start = statm().resident;
  const bool counting = count_allocations();
  std::thread([] {
    for (;;) {
      if (statm().resident > g_resident_limit.load()) _exit(kOutOfMemoryExit);
      usleep(2000);
    }
  }).detach();
  forbid_fork();
  for (;;) {
    Request q{};
    if (!recv_all(fd, &q, sizeof q)) _exit(0);  // the parent is done (or gone)
    std::vector<char> bytes(q.bytes);
    std::string where(q.where_length, '\0');
    if (!recv_all(fd, bytes.data(), bytes.size()) || !recv_all(fd, where.data(), where.size())) _exit(0);
    limit_address_space(q.extra_memory);
    g_resident_limit = statm().resident + q.extra_memory;
    if (counting) {
      g_allocation_limit = g_allocated.load() + int64_t(q.extra_memory);
      g_block_limit = q.largest_block;
    }
    clear_report();
    alarm(static_cast<unsigned>(q.seconds));
    // An allocation the child could not make (its address-space limit, or a sanitizer's largest
    // allocation) is one the parent would try too, without a limit: the file's answer, and the
    // child, whose memory did not grow, serves on.
    bool refused = false, threw = false;
    std::string thrown;
    try {
      parse(bytes, where);
    } catch (const std::bad_alloc&) {
      refused = true;
    } catch (const std::exception& e) {
      threw = true;
      // At most what goes back, copied while the limits still hold: a bad_alloc here would end
      // the child as a crash.
      try {
        thrown.assign(e.what(), strnlen(e.what(), kThrownMessageBytes));
      } catch (...) {
      }
    } catch (...) {
      threw = true;
    }
    alarm(0);
    g_allocation_limit = std::numeric_limits<int64_t>::max();
    g_block_limit = std::numeric_limits<uint64_t>::max();
    g_resident_limit = std::numeric_limits<uint64_t>::max();
    std::vector<char>().swap(bytes);
    // K: fine; M: an allocation was refused; T: the parse threw, its message follows (length,
    // then the bytes); R, N, U: the same, and leaving (it grew too much).
    const bool leave = statm().resident > start + kRecycleBytes;
    const char answer = refused ? (leave ? 'N' : 'M') : threw ? (leave ? 'U' : 'T') : (leave ? 'R' : 'K');
    if (!send_all(fd, &answer, 1)) _exit(0);
    if (threw) {
      const uint32_t n = static_cast<uint32_t>(thrown.size());  // at most kThrownMessageBytes
      if (!send_all(fd, &n, sizeof n) || !send_all(fd, thrown.data(), n)) _exit(0);
    }
    if (leave) _exit(0);
  }
}

// Forks a child connected to this process by a socket: the child becomes a trial child and runs
// `in_child` on its end (which does not return); this process gets the other end in `fd`.
// Returns the child's pid, or -1 where it cannot fork.
template <class InChild>
pid_t fork_connected(int& fd, InChild&& in_child) {
  int sv[2];
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) < 0) return -1;
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    close(sv[0]);
    become_trial_child();
    in_child(sv[1]);
  }
  close(sv[1]);
  if (pid < 0) {
    close(sv[0]);
    return -1;
  }
  fd = sv[0];
  return pid;
}

// The zygote (use_trial_zygote): a copy of the program made at its first trial, which forks the
// trial children on the program's behalf and reaps them. It answers a spawn with the child's pid
// and its socket (passed as SCM_RIGHTS), and a wait with the child's wait status.
struct ZygoteRequest {
  char op;  // 'F': fork a child for the parse function `arg`; 'W': wait for the child `arg`
  int64_t arg;
};
struct Zygote {
  std::mutex mutex;
  bool wanted = false;  // use_trial_zygote was called, and no zygote has failed since
  int fd = -1;
  pid_t pid = -1;
};
Zygote& zygote() {
  static Zygote z;
  return z;
}

// Lets the zygote go (it leaves when its socket closes) and reaps it; trials fork from the
// program from then on. The caller holds its mutex.
void end_zygote(Zygote& z) {
  z.wanted = false;
  if (z.fd < 0) return;
  close(z.fd);
  z.fd = -1;
  while (waitpid(z.pid, nullptr, 0) < 0 && errno == EINTR) {
  }
  z.pid = -1;
}

bool send_fd(int socket, int64_t pid, int fd) {
  char control[CMSG_SPACE(sizeof(int))] = {};
  iovec io{&pid, sizeof pid};
  msghdr m{};
  m.msg_iov = &io;
  m.msg_iovlen = 1;
  if (fd >= 0) {
    m.msg_control = control;
    m.msg_controllen = sizeof control;
    cmsghdr* c = CMSG_FIRSTHDR(&m);
    c->cmsg_level = SOL_SOCKET;
    c->cmsg_type = SCM_RIGHTS;
    c->cmsg_len = CMSG_LEN(sizeof(int));
    std::memcpy(CMSG_DATA(c), &fd, sizeof fd);
  }
  ssize_t k;
  while ((k = sendmsg(socket, &m, MSG_NOSIGNAL)) < 0 && errno == EINTR) {
  }
  return k == ssize_t(sizeof pid);
}

// Returns the pid sent with the socket (-1 where the zygote could not fork), or -2 where the
// zygote is gone; `fd` gets the socket.
int64_t recv_fd(int socket, int& fd) {
  char control[CMSG_SPACE(sizeof(int))] = {};
  int64_t pid = -2;
  iovec io{&pid, sizeof pid};
  msghdr m{};
  m.msg_iov = &io;
  m.msg_iovlen = 1;
  m.msg_control = control;
  m.msg_controllen = sizeof control;
  ssize_t k;
  while ((k = recvmsg(socket, &m, MSG_CMSG_CLOEXEC)) < 0 && errno == EINTR) {
  }
  if (k != ssize_t(sizeof pid)) return -2;
  fd = -1;
  for (cmsghdr* c = CMSG_FIRSTHDR(&m); c; c = CMSG_NXTHDR(&m, c))
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_RIGHTS) std::memcpy(&fd, CMSG_DATA(c), sizeof fd);
  if (pid >= 0 && fd < 0) return -2;
  return pid;
}

[[noreturn]] void run_zygote(int fd) {
  for (;;) {
    ZygoteRequest q{};
    if (!recv_all(fd, &q, sizeof q)) _exit(0);  // the program is done (or gone)
    if (q.op == 'F') {
      int child = -1;
      const pid_t pid = fork_connected(child, [&](int end) {
        close(fd);
        serve(reinterpret_cast<TrialWorker::Parse>(q.arg), end);
      });
      const bool sent = send_fd(fd, pid, child);
      if (pid > 0) close(child);
      if (!sent) _exit(0);
    } else {
      int status = 0;
      while (waitpid(pid_t(q.arg), &status, 0) < 0 && errno == EINTR) {
      }
      if (!send_all(fd, &status, sizeof status)) _exit(0);
    }
  }
}

// Asks the zygote for a child serving `parse`: its pid, or -1 where no zygote is wanted or it
// could not fork one. The zygote is forked at the first call (see use_trial_zygote); one found
// gone is reaped, and the program forks its own children from then on.
pid_t zygote_spawn(TrialWorker::Parse parse, int& fd) {
  Zygote& z = zygote();
  std::lock_guard<std::mutex> lock(z.mutex);
  if (!z.wanted) return -1;
  if (z.fd < 0) z.pid = fork_connected(z.fd, [](int end) { run_zygote(end); });
  if (z.pid < 0) {
    z.wanted = false;
    return -1;
  }
  const ZygoteRequest q{'F', int64_t(reinterpret_cast<intptr_t>(parse))};
  const int64_t pid = send_all(z.fd, &q, sizeof q) ? recv_fd(z.fd, fd) : -2;
  if (pid == -2) end_zygote(z);
  return pid_t(pid < 0 ? -1 : pid);
}

// The zygote's child `pid`'s wait status (0 where the zygote is gone: it took its children's
// statuses with it).
int zygote_wait(pid_t pid) {
  Zygote& z = zygote();
  std::lock_guard<std::mutex> lock(z.mutex);
  int status = 0;
  const ZygoteRequest q{'W', int64_t(pid)};
  if (z.fd < 0 || !send_all(z.fd, &q, sizeof q) || !recv_all(z.fd, &status, sizeof status)) return 0;
  return status;
}
}  // namespace

void use_trial_zygote() {
  Zygote& z = zygote();
  std::lock_guard<std::mutex> lock(z.mutex);
  z.wanted = true;
}

void stop_trial_zygote() {
  Zygote& z = zygote();
  std::lock_guard<std::mutex> lock(z.mutex);
  end_zygote(z);
}

TrialWorker::TrialWorker(Parse parse) : parse_(parse) {}

TrialWorker::~TrialWorker() {
  if (pid_ > 0) reap();  // closing the socket ends the child's requests: it leaves
}

bool TrialWorker::spawn() {
  int fd = -1;
  pid_t pid = zygote_spawn(parse_, fd);
  from_zygote_ = pid > 0;
  if (!from_zygote_) pid = fork_connected(fd, [this](int end) { serve(parse_, end); });
  if (pid < 0) return false;
  fd_ = fd;
  pid_ = pid;
  served_ = 0;
  ++forks_;
  return true;
}

int TrialWorker::reap() {
  int status = 0;
  if (fd_ >= 0) close(fd_);
  if (from_zygote_) {
    status = zygote_wait(pid_);
  } else {
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
  fd_ = pid_ = -1;
  return status;
}

std::string TrialWorker::run(const std::vector<char>& bytes, const std::string& where, uint64_t extra_memory_bytes,
                             int seconds, uint64_t largest_block, std::optional<std::string>* thrown) {
  if (thrown) thrown->reset();
  if (seconds < 1) seconds = 1;
  std::lock_guard<std::mutex> lock(mutex_);
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (pid_ < 0 && !spawn()) return "";  // no process can be forked: the caller's own parse decides
    const bool fresh = served_ == 0;
    const Request q{bytes.size(), extra_memory_bytes, largest_block, where.size(), seconds};
    if (!send_all(fd_, &q, sizeof q) || !send_all(fd_, bytes.data(), bytes.size()) ||
        !send_all(fd_, where.data(), where.size())) {
      reap();  // it left (or died) before this call: a new one takes it
      continue;
    }
    // The child's alarm ends a hang; the poll's limit is only a backstop.
    pollfd p{fd_, POLLIN, 0};
    int ready;
    while ((ready = poll(&p, 1, (seconds + 5) * 1000)) < 0 && errno == EINTR) {
    }
    char answer = 0;
    if (ready > 0 && recv_all(fd_, &answer, 1)) {
      ++served_;
      if (answer == 'T' || answer == 'U') {
        uint32_t n = 0;
        std::string message;
        bool got = recv_all(fd_, &n, sizeof n) && n <= kThrownMessageBytes;
        if (got) {
          message.resize(n);
          got = recv_all(fd_, message.data(), n);
        }
        if (!got) {
          reap();  // gone before its message: the caller's own parse reports the error
          return "";
        }
        if (thrown) *thrown = std::move(message);
      }
      if (answer == 'R' || answer == 'N' || answer == 'U') reap();
      return answer == 'M' || answer == 'N' ? needed_more(extra_memory_bytes) : "";
    }
    if (ready == 0) kill(pid_, SIGKILL);
    const int status = reap();
    if (kSanitized && WIFEXITED(status) && WEXITSTATUS(status) == kSanitizerErrorExit) {
      std::fprintf(stderr,
                   "trial parse of %s: the sanitizer reported an error in the trial process (above): a bug in code "
                   "that runs there, not a damaged file\n",
                   where.c_str());
      std::abort();
    }
    const std::string what = ready == 0 ? "did not finish in " + std::to_string(seconds) + " s"
                                        : describe(status, extra_memory_bytes, largest_block, seconds);
    // A crash or an odd exit in a child that had served earlier calls may come from what it kept
    // from them: a fresh child decides. Time and memory are the file's own (limits count from
    // the call's start).
    const bool file_own = WIFSIGNALED(status) ? WTERMSIG(status) == SIGALRM || ready == 0
                                              : WIFEXITED(status) && (WEXITSTATUS(status) == kOutOfMemoryExit ||
                                                                      WEXITSTATUS(status) == kBlockTooLargeExit);
    if (fresh || file_own) return what.empty() ? "failed (the trial process ended without an answer)" : what;
  }
  return "";
}

}  // namespace dnf::io
