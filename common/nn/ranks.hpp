// Data-parallel runs without libtorch in the header: which rank this process is (from
// torchrun's or Slurm's environment), and `--nproc N`, which starts N local ranks of the same
// program and supervises them. The process group itself is nn::Distributed (distributed.hpp).
#pragma once
#include <string>
#include <vector>

namespace dnf::nn {

struct RankInfo {
  int rank = 0, world = 1;              // this process and the number of ranks
  int local_rank = 0, local_world = 1;  // on this node (threads are shared among them)
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  std::string source = "single";        // "single", "torchrun", "slurm" or "nproc"
  bool distributed() const { return world > 1; }
};

// torchrun-style RANK, WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE, MASTER_ADDR, MASTER_PORT; else
// Slurm's SLURM_PROCID, SLURM_NTASKS, SLURM_LOCALID, SLURM_NTASKS_PER_NODE, the first host of
// SLURM_JOB_NODELIST (port MASTER_PORT, else derived from SLURM_JOB_ID); else a single process.
// UsageError for inconsistent values (a rank outside [0, world), a bad port).
RankInfo rank_info_from_environment();

// The first host of a Slurm node list: "gpu[01-04,07],cpu3" -> "gpu01".
std::string first_slurm_host(const std::string& nodelist);

// Starts `n` copies of `argv` (argv[0] is the program) with RANK/WORLD_SIZE/... set for a
// single node and a free MASTER_PORT, forwards SIGINT/SIGTERM to them and waits. When a rank
// fails, the others are stopped (SIGTERM, then SIGKILL after `grace_s`) and its exit code is
// returned with a message; 0 when all succeed, 4 when all were interrupted.
int launch_local_ranks(int n, const std::vector<std::string>& argv, double grace_s);

}  // namespace dnf::nn
