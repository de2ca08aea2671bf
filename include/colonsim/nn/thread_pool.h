// A tiny fork-join pool for the net's 1-2 threads. Waiters spin briefly, then
// sleep on a futex (std::atomic::wait): on an idle machine a sync costs about
// a microsecond, on a busy one (simulator, compilers) a waiting thread gives
// its core away instead of spinning through a time slice, which is what made
// OpenMP's default barriers 10-100x slower there. Work is claimed, not
// assigned, so a thread that is not running cannot stall the others.
#ifndef COLONSIM_NN_THREAD_POOL_H_
#define COLONSIM_NN_THREAD_POOL_H_

#include <atomic>
#include <cstdint>
#include <type_traits>
#include <thread>
#include <vector>

namespace colonsim::nn {

// Waits until a != old: a short spin, then a futex sleep.
void SpinThenWait(const std::atomic<uint32_t>& a, uint32_t old);

// Items 0..n-1 of one phase of a Run, claimed by whichever thread asks first,
// and a count of the finished ones that the next phase waits for. A thread the
// OS parks mid-step then holds back only the item it has, and a worker that
// has not woken up yet holds back nothing (there is no all-threads barrier).
struct TaskCounter {
  std::atomic<uint32_t> next{0}, done{0};
  void Reset() { next.store(0), done.store(0); }
  uint32_t Claim() { return next.fetch_add(1, std::memory_order_relaxed); }
  void Finish() {
    done.fetch_add(1, std::memory_order_release);
    done.notify_all();
  }
  // returns once `total` items are finished
  void WaitAll(uint32_t total) const {
    for (uint32_t d = done.load(std::memory_order_acquire); d < total;
         d = done.load(std::memory_order_acquire))
      SpinThenWait(done, d);
  }
};

class ThreadPool {
 public:
  // n threads in all: the caller plus n - 1 workers (n >= 1)
  explicit ThreadPool(int n);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return n_; }
  // runs fn(t) on the caller (t = 0) and on every worker (t = 1..n-1) that
  // wakes up before the caller is done with its own fn(0); returns when those
  // are done. fn must therefore share its work out through TaskCounters.
  // fn is called through a pointer, never copied (no allocation).
  template <typename F>
  void Run(F&& fn) {
    using Fn = std::remove_reference_t<F>;
    RunRaw([](void* f, int t) { (*static_cast<Fn*>(f))(t); },
           const_cast<void*>(static_cast<const void*>(&fn)));
  }

 private:
  // state_: the Run's generation in the high half, kOpen while workers may
  // still join, the number that joined in the low bits. A worker joins only
  // the generation it woke up for, so it never runs one Run's fn twice.
  static constexpr uint64_t kOpen = 1u << 31;
  void RunRaw(void (*call)(void*, int), void* fn);
  void Work(int t);

  int n_;
  std::vector<std::thread> workers_;
  void (*call_)(void*, int) = nullptr;
  void* fn_ = nullptr;
  std::atomic<uint32_t> generation_{0};  // one step per Run; workers wait on it
  std::atomic<uint64_t> state_{0};
  std::atomic<uint32_t> finished_{0};    // joined workers that are done
  std::atomic<bool> stop_{false};
};

}  // namespace colonsim::nn

#endif  // COLONSIM_NN_THREAD_POOL_H_
