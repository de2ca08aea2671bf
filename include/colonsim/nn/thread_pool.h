// A tiny fork-join pool for the net's 1-2 threads. Waiters spin briefly, then
// sleep on a futex (std::atomic::wait): on an idle machine a sync costs about
// a microsecond, on a busy one (simulator, compilers) a waiting thread gives
// its core away instead of spinning through a time slice, which is what made
// OpenMP's default barriers 10-100x slower there.
#ifndef COLONSIM_NN_THREAD_POOL_H_
#define COLONSIM_NN_THREAD_POOL_H_

#include <atomic>
#include <cstdint>
#include <functional>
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
  // runs fn(t) for t = 0..n-1 (t = 0 on the caller) and returns when all are done
  void Run(const std::function<void(int)>& fn);
  // inside Run only: returns once all n threads have called it
  void Barrier();

 private:
  void Work(int t);

  int n_;
  std::vector<std::thread> workers_;
  const std::function<void(int)>* job_ = nullptr;
  std::atomic<uint32_t> generation_{0};  // one step per Run; workers wait on it
  std::atomic<uint32_t> pending_{0};     // workers still inside the job
  std::atomic<uint32_t> arrived_{0}, barrier_gen_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace colonsim::nn

#endif  // COLONSIM_NN_THREAD_POOL_H_
