// Ranks from the environment and the local launcher (see ranks.hpp).
#include "common/nn/ranks.hpp"

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "common/cli/program.hpp"
#include "common/io/error.hpp"

namespace dnf::nn {

namespace {

const char* env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

int env_int(const char* name, int fallback, int lo, int hi) {
  const char* v = env(name);
  if (!v) return fallback;
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(v, &end, 10);
  if (errno || *end || x < lo || x > hi)
    throw UsageError(std::string("environment variable ") + name + "=" + v + " is not an integer in [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(x);
}

// A TCP port the kernel says is free now (the ranks' master binds it right after).
int free_port() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  if (s < 0) return 29500;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  int port = 29500;
  if (bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 && getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  close(s);
  return port;
}

volatile sig_atomic_t g_forward = 0;
void remember_signal(int sig) { g_forward = sig; }

}  // namespace

std::string first_slurm_host(const std::string& list) {
  // The first entry, up to a top-level comma; a bracket range keeps its first member.
  std::string first;
  int depth = 0;
  for (char c : list) {
    if (c == '[') ++depth;
    if (c == ']') --depth;
    if (c == ',' && depth == 0) break;
    first += c;
  }
  const auto open = first.find('[');
  if (open == std::string::npos) return first;
  const std::string prefix = first.substr(0, open);
  std::string inner = first.substr(open + 1);
  if (!inner.empty() && inner.back() == ']') inner.pop_back();
  const auto cut = inner.find_first_of(",-");
  return prefix + inner.substr(0, cut);
}

RankInfo rank_info_from_environment() {
  RankInfo r;
  if (env("RANK") && env("WORLD_SIZE")) {
    r.source = env("DNF_NPROC_LAUNCH") ? "nproc" : "torchrun";
    r.world = env_int("WORLD_SIZE", 1, 1, 65536);
    r.rank = env_int("RANK", 0, 0, r.world - 1);
    r.local_rank = env_int("LOCAL_RANK", r.rank, 0, r.world - 1);
    r.local_world = env_int("LOCAL_WORLD_SIZE", r.world, 1, r.world);
    if (env("MASTER_ADDR")) r.master_addr = env("MASTER_ADDR");
    r.master_port = env_int("MASTER_PORT", 29500, 1, 65535);
  } else if (env("SLURM_PROCID") && env("SLURM_NTASKS")) {
    r.source = "slurm";
    r.world = env_int("SLURM_NTASKS", 1, 1, 65536);
    r.rank = env_int("SLURM_PROCID", 0, 0, r.world - 1);
    r.local_rank = env_int("SLURM_LOCALID", 0, 0, r.world - 1);
    // SLURM_NTASKS_PER_NODE may read "2(x3)"; its leading number is what each node runs.
    if (const char* per = env("SLURM_NTASKS_PER_NODE")) r.local_world = std::max(1, std::atoi(per));
    else r.local_world = r.world;
    if (env("MASTER_ADDR")) r.master_addr = env("MASTER_ADDR");
    else if (env("SLURM_JOB_NODELIST")) r.master_addr = first_slurm_host(env("SLURM_JOB_NODELIST"));
    r.master_port = env("MASTER_PORT") ? env_int("MASTER_PORT", 29500, 1, 65535)
                                       : 20000 + env_int("SLURM_JOB_ID", 0, 0, 2147483647) % 20000;
  }
  return r;
}

int launch_local_ranks(int n, const std::vector<std::string>& argv, double grace_s) {
  const int port = free_port();
  std::vector<pid_t> pids;
  struct sigaction sa {}, old_int {}, old_term {};
  sa.sa_handler = remember_signal;
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  for (int r = 0; r < n; ++r) {
    const pid_t pid = fork();
    if (pid < 0) throw Failure(std::string("cannot start rank ") + std::to_string(r) + ": " + std::strerror(errno));
    if (pid == 0) {
      setenv("RANK", std::to_string(r).c_str(), 1);
      setenv("LOCAL_RANK", std::to_string(r).c_str(), 1);
      setenv("WORLD_SIZE", std::to_string(n).c_str(), 1);
      setenv("LOCAL_WORLD_SIZE", std::to_string(n).c_str(), 1);
      setenv("MASTER_ADDR", "127.0.0.1", 1);
      setenv("MASTER_PORT", std::to_string(port).c_str(), 1);
      setenv("DNF_NPROC_LAUNCH", "1", 1);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execv("/proc/self/exe", args.data());
      std::fprintf(stderr, "%s: error: cannot start rank %d: %s\n", cli::program_name().c_str(), r, std::strerror(errno));
      _exit(1);
    }
    pids.push_back(pid);
  }
  int result = 0, interrupted = 0, alive = n, first_failed = -1;
  double stop_at = -1;
  while (alive > 0) {
    if (g_forward) {
      for (pid_t p : pids)
        if (p > 0) kill(p, g_forward);
      g_forward = 0;
    }
    int status = 0;
    const pid_t done = waitpid(-1, &status, WNOHANG);
    if (done <= 0) {
      if (stop_at > 0 && cli::now_seconds() > stop_at)
        for (pid_t p : pids)
          if (p > 0) kill(p, SIGKILL);
      usleep(20000);
      continue;
    }
    int rank = -1;
    for (int r = 0; r < n; ++r)
      if (pids[r] == done) rank = r, pids[r] = -1;
    if (rank < 0) continue;
    --alive;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (code == kExitInterrupted) ++interrupted;
    if (code != 0 && code != kExitInterrupted && first_failed < 0) {
      first_failed = rank;
      result = code >= 128 ? kExitFailure : code;
      cli::warn("rank " + std::to_string(rank) + " of " + std::to_string(n) + " failed (" +
                (WIFEXITED(status) ? "exit " + std::to_string(code) : "signal " + std::to_string(WTERMSIG(status))) +
                "); stopping the other ranks");
      for (pid_t p : pids)
        if (p > 0) kill(p, SIGTERM);
      stop_at = cli::now_seconds() + grace_s;
    }
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  if (first_failed >= 0) return result;
  return interrupted > 0 ? kExitInterrupted : 0;
}

}  // namespace dnf::nn
