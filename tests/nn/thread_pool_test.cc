// The pool's contract: in every Run, the caller runs fn(0) once, a worker
// runs fn(t) at most once, and claimed items are each done exactly once,
// also when a busy thread beside makes workers wake late.
#include "colonsim/nn/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "nn_test_util.h"

namespace colonsim::nn {
namespace {

TEST(NnThreadPoolTest, EveryThreadRunsEachJobAtMostOnceAndEveryItemOnce) {
  ThreadPool pool(2);
  test::BusyThread busy;  // the worker often wakes after the caller is done
  constexpr int kRuns = 4000, kItems = 16;
  int caller_calls = 0, repeated = 0, lost = 0, worker_runs = 0;
  for (int r = 0; r < kRuns; ++r) {
    std::atomic<int> calls[2] = {0, 0};
    std::atomic<int> done[kItems] = {};
    TaskCounter tasks;
    pool.Run([&](int t) {
      calls[t].fetch_add(1);
      for (int i; (i = int(tasks.Claim())) < kItems;) {
        std::atomic<int> spin{0};  // a few us of work: time for the worker to join
        while (spin.fetch_add(1, std::memory_order_relaxed) < 500) {
        }
        done[i].fetch_add(1);
      }
    });
    caller_calls += calls[0].load();
    repeated += calls[1].load() > 1;
    worker_runs += calls[1].load();
    for (auto& d : done) lost += d.load() != 1;
  }
  EXPECT_EQ(caller_calls, kRuns);
  EXPECT_EQ(repeated, 0);
  EXPECT_EQ(lost, 0);
  EXPECT_GT(worker_runs, 0);  // the worker did take part
}

}  // namespace
}  // namespace colonsim::nn
