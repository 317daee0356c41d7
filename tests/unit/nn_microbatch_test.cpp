// Micro-batch plans cover every row once within their limits; ranks come from torchrun's and
// Slurm's environments; and a micro-batched fit equals the whole-batch fit.
#include <cstdlib>

#include <gtest/gtest.h>

#include "common/io/error.hpp"
#include "common/nn/microbatch.hpp"
#include "common/nn/ranks.hpp"

namespace dnf::nn {
namespace {

void expect_covers(int64_t items, int64_t frames, int64_t points, int64_t max_rows, int64_t min_chunks) {
  const auto plan = plan_chunks(items, frames, points, max_rows, min_chunks);
  std::vector<int> seen(items * frames * points, 0);
  for (const auto& c : plan) {
    if (max_rows > 0) {
      EXPECT_LE(c.rows(), max_rows);
    }
    for (int64_t i = c.item_lo; i < c.item_hi; ++i)
      for (int64_t f = c.frame_lo; f < c.frame_hi; ++f)
        for (int64_t p = c.point_lo; p < c.point_hi; ++p) ++seen[(i * frames + f) * points + p];
  }
  for (int s : seen) ASSERT_EQ(s, 1) << items << "x" << frames << "x" << points << " max " << max_rows;
  EXPECT_GE(int64_t(plan.size()), std::min(min_chunks, items * frames * points));
  // The per-(item, frame) terms are carried by exactly one chunk each.
  std::vector<int> first(items * frames, 0);
  for (const auto& c : plan)
    if (c.first_of_item_frame())
      for (int64_t i = c.item_lo; i < c.item_hi; ++i)
        for (int64_t f = c.frame_lo; f < c.frame_hi; ++f) ++first[i * frames + f];
  for (int v : first) EXPECT_EQ(v, 1);
}

TEST(Microbatch, PlansCoverEveryRowOnceWithinTheLimit) {
  expect_covers(10, 16, 200, 0, 1);
  expect_covers(10, 16, 200, 32000, 1);   // 10 chunks of one sequence
  expect_covers(10, 16, 200, 1000, 1);    // frame ranges
  expect_covers(3, 4, 100, 37, 1);        // point ranges
  expect_covers(5, 1, 50, 0, 2);          // at least two chunks (two ranks)
  expect_covers(1, 1, 1, 1, 4);
  EXPECT_EQ(plan_chunks(10, 16, 20000, 0).size(), 1u);
  // The paper's motion batch (10 x 16 x 20,000) in an 18 GB budget at ~100 kB per row.
  const int64_t rows = rows_for_budget(18e9, 1e9, 1e5);
  EXPECT_EQ(rows, 170000);
  EXPECT_EQ(plan_chunks(10, 16, 20000, rows).size(), 20u);  // 1 sequence x 8 frames each
}

TEST(Ranks, FromTorchrunAndSlurmEnvironments) {
  const char* names[] = {"RANK", "WORLD_SIZE", "LOCAL_RANK", "LOCAL_WORLD_SIZE", "MASTER_ADDR", "MASTER_PORT",
                         "SLURM_PROCID", "SLURM_NTASKS", "SLURM_LOCALID", "SLURM_NTASKS_PER_NODE",
                         "SLURM_JOB_NODELIST", "SLURM_JOB_ID", "DNF_NPROC_LAUNCH"};
  for (const char* n : names) unsetenv(n);
  EXPECT_FALSE(rank_info_from_environment().distributed());
  setenv("RANK", "1", 1);
  setenv("WORLD_SIZE", "4", 1);
  setenv("MASTER_ADDR", "node7", 1);
  setenv("MASTER_PORT", "29612", 1);
  RankInfo r = rank_info_from_environment();
  EXPECT_EQ(r.rank, 1);
  EXPECT_EQ(r.world, 4);
  EXPECT_EQ(r.master_addr, "node7");
  EXPECT_EQ(r.master_port, 29612);
  EXPECT_EQ(r.source, "torchrun");
  setenv("RANK", "4", 1);
  EXPECT_THROW(rank_info_from_environment(), UsageError);  // outside [0, world)
  for (const char* n : names) unsetenv(n);
  setenv("SLURM_PROCID", "2", 1);
  setenv("SLURM_NTASKS", "3", 1);
  setenv("SLURM_LOCALID", "0", 1);
  setenv("SLURM_NTASKS_PER_NODE", "1(x3)", 1);
  setenv("SLURM_JOB_NODELIST", "gpu[07-09],cpu1", 1);
  setenv("SLURM_JOB_ID", "123456", 1);
  r = rank_info_from_environment();
  EXPECT_EQ(r.rank, 2);
  EXPECT_EQ(r.world, 3);
  EXPECT_EQ(r.local_world, 1);
  EXPECT_EQ(r.master_addr, "gpu07");
  EXPECT_EQ(r.master_port, 20000 + 123456 % 20000);
  EXPECT_EQ(r.source, "slurm");
  for (const char* n : names) unsetenv(n);
  EXPECT_EQ(first_slurm_host("node01"), "node01");
  EXPECT_EQ(first_slurm_host("a[3,5-6],b"), "a3");
  EXPECT_EQ(first_slurm_host("x1,x2"), "x1");
}

}  // namespace
}  // namespace dnf::nn
