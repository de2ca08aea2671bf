// The pool's contract. Run: the caller runs fn(0) once, a worker runs fn(t)
// at most once, and claimed items are each done exactly once, also when a
// busy thread beside makes workers wake late. RunOnEach: every thread runs
// fn(t) exactly once, always on the same thread for the same t, and the
// first exception reaches the caller after all have finished.
#include "colonsim/common/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "busy_thread.h"

namespace colonsim {
namespace {

using test::BusyThread;

void SpinAFewMicroseconds() {
  std::atomic<int> spin{0};
  while (spin.fetch_add(1, std::memory_order_relaxed) < 500) {
  }
}

TEST(ThreadPoolTest, EveryThreadRunsEachJobAtMostOnceAndEveryItemOnce) {
  ThreadPool pool(2);
  BusyThread busy;  // the worker often wakes after the caller is done
  constexpr int kRuns = 4000, kItems = 16;
  int caller_calls = 0, repeated = 0, lost = 0, worker_runs = 0;
  for (int r = 0; r < kRuns; ++r) {
    std::atomic<int> calls[2] = {0, 0};
    std::atomic<int> done[kItems] = {};
    TaskCounter tasks;
    pool.Run([&](int t) {
      calls[t].fetch_add(1);
      for (int i; (i = int(tasks.Claim())) < kItems;) {
        SpinAFewMicroseconds();  // time for the worker to join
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

// Run and RunOnEach interleaved, as a training run does (env steps, then the
// net): each RunOnEach still reaches every thread once, on its own thread
TEST(ThreadPoolTest, RunOnEachRunsEveryThreadOnceOnItsOwnThread) {
  for (int n : {1, 2, 3}) {
    ThreadPool pool(n);
    BusyThread busy;
    std::vector<std::thread::id> ids(n);
    pool.RunOnEach([&](int t) { ids[t] = std::this_thread::get_id(); });
    EXPECT_EQ(ids[0], std::this_thread::get_id());
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) EXPECT_NE(ids[a], ids[b]) << a << " " << b;
    int wrong_count = 0;
    std::atomic<int> wrong_thread{0};
    for (int r = 0; r < 2000; ++r) {
      std::vector<std::atomic<int>> calls(n);
      pool.RunOnEach([&](int t) {
        if (t == r % n) SpinAFewMicroseconds();  // one thread late, in turn
        calls[t].fetch_add(1);
        if (std::this_thread::get_id() != ids[t]) wrong_thread.fetch_add(1);
      });
      for (auto& c : calls) wrong_count += c.load() != 1;
      TaskCounter tasks;
      pool.Run([&](int) {
        while (tasks.Claim() < 4) SpinAFewMicroseconds();
      });
    }
    EXPECT_EQ(wrong_count, 0) << "n = " << n;
    EXPECT_EQ(wrong_thread.load(), 0) << "n = " << n;
  }
}

TEST(ThreadPoolTest, RunOnEachRethrowsTheFirstErrorAfterAllFinished) {
  for (int n : {1, 3}) {
    ThreadPool pool(n);
    for (int thrower = 0; thrower < n; ++thrower) {
      std::vector<std::atomic<int>> finished(n);
      try {
        pool.RunOnEach([&](int t) {
          if (t == thrower) throw std::runtime_error("thread " + std::to_string(t));
          SpinAFewMicroseconds();
          finished[t].store(1);
        });
        ADD_FAILURE() << "no exception, n = " << n;
      } catch (const std::runtime_error& e) {
        EXPECT_EQ(std::string(e.what()), "thread " + std::to_string(thrower));
      }
      for (int t = 0; t < n; ++t) EXPECT_EQ(finished[t].load(), t != thrower) << n << " " << t;
    }
    // the error is not raised again, and the pool keeps working
    std::atomic<int> calls{0};
    pool.RunOnEach([&](int) { calls.fetch_add(1); });
    EXPECT_EQ(calls.load(), n);
  }
  // every thread throws: one error comes out
  ThreadPool pool(2);
  EXPECT_THROW(pool.RunOnEach([](int) { throw std::runtime_error("each"); }), std::runtime_error);
}

}  // namespace
}  // namespace colonsim
