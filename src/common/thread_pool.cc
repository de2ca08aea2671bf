#include "colonsim/common/thread_pool.h"

#include <immintrin.h>

#include <utility>

namespace colonsim {

void SpinThenWait(const std::atomic<uint32_t>& a, uint32_t old) {
  for (int i = 0; i < 4000; ++i) {  // ~10-20 us
    if (a.load(std::memory_order_acquire) != old) return;
    _mm_pause();
  }
  while (a.load(std::memory_order_acquire) == old) a.wait(old, std::memory_order_acquire);
}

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
    // join only the job woken for, and only while it is open: a late worker
    // must not touch a job whose caller has returned, nor join a later job
    // twice (its fn would run twice for the same t)
    uint64_t s = state_.load();
    bool joined = false;
    while ((s >> 32) == seen && (s & kOpen) && !joined)
      joined = state_.compare_exchange_weak(s, s + 1);
    if (!joined) continue;
    call_(fn_, t);
    finished_.fetch_add(1);
    finished_.notify_all();
  }
}

void ThreadPool::Open(CallFn call, void* fn) {
  call_ = call, fn_ = fn;
  finished_.store(0);
  const uint32_t gen = generation_.load() + 1;
  state_.store(uint64_t(gen) << 32 | kOpen);
  generation_.store(gen);
  generation_.notify_all();
}

void ThreadPool::WaitFinished(uint32_t joined) {
  for (uint32_t f = finished_.load(); f < joined; f = finished_.load()) SpinThenWait(finished_, f);
}

void ThreadPool::RunRaw(CallFn call, void* fn) {
  if (n_ == 1) {
    call(fn, 0);
    return;
  }
  Open(call, fn);
  call(fn, 0);
  const uint32_t joined = uint32_t(state_.fetch_and(~kOpen) & (kOpen - 1));  // close the job
  WaitFinished(joined);
}

void ThreadPool::CallCatching(void* pool, int t) {
  auto* self = static_cast<ThreadPool*>(pool);
  try {
    self->each_call_(self->each_fn_, t);
  } catch (...) {
    std::lock_guard<std::mutex> lock(self->error_mu_);
    if (!self->error_) self->error_ = std::current_exception();
  }
}

void ThreadPool::RunOnEachRaw(CallFn call, void* fn) {
  if (n_ == 1) {
    call(fn, 0);
    return;
  }
  each_call_ = call, each_fn_ = fn;
  Open(&CallCatching, this);
  CallCatching(this, 0);
  // the job stays open until every worker has joined: each wakes for it,
  // since no later job can start before this one returns
  WaitFinished(uint32_t(n_ - 1));
  state_.fetch_and(~kOpen);
  std::exception_ptr error;
  {
    std::lock_guard<std::mutex> lock(error_mu_);
    error = std::exchange(error_, nullptr);
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace colonsim
