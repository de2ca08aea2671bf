#include "colonsim/nn/thread_pool.h"

#include <immintrin.h>

namespace colonsim::nn {

namespace {

// waits until a != old: ~10-20 us of spinning, then a futex sleep
void SpinThenWait(const std::atomic<uint32_t>& a, uint32_t old) {
  for (int i = 0; i < 4000; ++i) {
    if (a.load(std::memory_order_acquire) != old) return;
    _mm_pause();
  }
  while (a.load(std::memory_order_acquire) == old) a.wait(old, std::memory_order_acquire);
}

}  // namespace

ThreadPool::ThreadPool(int n) : n_(n < 1 ? 1 : n) {
  for (int t = 1; t < n_; ++t) workers_.emplace_back([this, t] { Work(t); });
}

ThreadPool::~ThreadPool() {
  stop_.store(true);
  generation_.fetch_add(1);
  generation_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::Work(int t) {
  uint32_t seen = 0;
  for (;;) {
    SpinThenWait(generation_, seen);
    seen = generation_.load();
    if (stop_.load()) return;
    call_(fn_, t);
    pending_.fetch_sub(1);
    pending_.notify_all();
  }
}

void ThreadPool::RunRaw(void (*call)(void*, int), void* fn) {
  if (n_ == 1) {
    call(fn, 0);
    return;
  }
  call_ = call, fn_ = fn;
  pending_.store(n_ - 1);
  generation_.fetch_add(1);
  generation_.notify_all();
  call(fn, 0);
  for (uint32_t p = pending_.load(); p != 0; p = pending_.load()) SpinThenWait(pending_, p);
}

void ThreadPool::Barrier() {
  if (n_ == 1) return;
  const uint32_t gen = barrier_gen_.load();
  if (arrived_.fetch_add(1) == uint32_t(n_ - 1)) {
    arrived_.store(0);
    barrier_gen_.fetch_add(1);
    barrier_gen_.notify_all();
  } else {
    SpinThenWait(barrier_gen_, gen);
  }
}

}  // namespace colonsim::nn
