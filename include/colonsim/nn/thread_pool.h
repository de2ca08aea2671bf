// A tiny fork-join pool for the net's 1-2 threads. Waiters spin briefly, then
// sleep on a futex (std::atomic::wait): on an idle machine a sync costs about
// a microsecond, on a busy one (simulator, compilers) a waiting thread gives
// its core away instead of spinning through a time slice, which is what made
// OpenMP's default barriers 10-100x slower there.
#ifndef COLONSIM_NN_THREAD_POOL_H_
#define COLONSIM_NN_THREAD_POOL_H_

#include <atomic>
#include <cstdint>
#include <type_traits>
#include <thread>
#include <vector>

namespace colonsim::nn {

class ThreadPool {
 public:
  // n threads in all: the caller plus n - 1 workers (n >= 1)
  explicit ThreadPool(int n);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return n_; }
  // runs fn(t) for t = 0..n-1 (t = 0 on the caller) and returns when all are
  // done; fn is called through a pointer, never copied (no allocation)
  template <typename F>
  void Run(F&& fn) {
    using Fn = std::remove_reference_t<F>;
    RunRaw([](void* f, int t) { (*static_cast<Fn*>(f))(t); }, const_cast<void*>(static_cast<const void*>(&fn)));
  }
  // inside Run only: returns once all n threads have called it
  void Barrier();

 private:
  void RunRaw(void (*call)(void*, int), void* fn);
  void Work(int t);

  int n_;
  std::vector<std::thread> workers_;
  void (*call_)(void*, int) = nullptr;
  void* fn_ = nullptr;
  std::atomic<uint32_t> generation_{0};  // one step per Run; workers wait on it
  std::atomic<uint32_t> pending_{0};     // workers still inside the job
  std::atomic<uint32_t> arrived_{0}, barrier_gen_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace colonsim::nn

#endif  // COLONSIM_NN_THREAD_POOL_H_
