// A small fork-join pool: the caller plus n - 1 workers. A training run has
// one, shared by the net's forward and backward (Run), Adam's step (Run) and
// the vectorised env (RunOnEach); evaluation runs its episodes on one
// (RunOnEach). Waiters spin briefly, then sleep on a futex
// (std::atomic::wait): on an idle machine a sync costs about a microsecond, on
// a busy one (simulator, compilers) a waiting thread gives its core away
// instead of spinning through a time slice. Run's work is claimed, not
// assigned, so a thread that is not running cannot stall the others.
//
// One Run or RunOnEach at a time, and never from inside one (a pool's fn must
// not use the same pool).
#ifndef COLONSIM_COMMON_THREAD_POOL_H_
#define COLONSIM_COMMON_THREAD_POOL_H_

#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace colonsim {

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
  // n threads in all: the caller (t = 0) plus n - 1 workers (n >= 1)
  explicit ThreadPool(int n);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return n_; }

  // runs fn(t) on the caller (t = 0) and on every worker (t = 1..n-1) that
  // wakes up before the caller is done with its own fn(0); returns when those
  // are done. fn must therefore share its work out through TaskCounters.
  // fn is called through a pointer, never copied (no allocation); it must not
  // throw.
  template <typename F>
  void Run(F&& fn) {
    RunRaw(&Call<std::remove_reference_t<F>>, Erase(fn));
  }

  // runs fn(t) exactly once on every thread t = 0..n-1 (0 the caller, t >= 1
  // always the same worker) and returns when all are done: for thread-affine
  // work such as GL contexts. An exception from any fn(t) is caught on its
  // thread; the first one is rethrown here once all have finished.
  template <typename F>
  void RunOnEach(F&& fn) {
    RunOnEachRaw(&Call<std::remove_reference_t<F>>, Erase(fn));
  }

 private:
  using CallFn = void (*)(void*, int);
  template <typename Fn>
  static void Call(void* f, int t) {
    (*static_cast<Fn*>(f))(t);
  }
  template <typename Fn>
  static void* Erase(Fn& fn) {
    return const_cast<void*>(static_cast<const void*>(&fn));
  }
  // state_: the job's generation in the high half, kOpen while workers may
  // still join, the number that joined in the low bits. A worker joins only
  // the generation it woke up for, so it never runs one job's fn twice.
  static constexpr uint64_t kOpen = 1u << 31;
  void RunRaw(CallFn call, void* fn);
  void RunOnEachRaw(CallFn call, void* fn);
  // publishes a job that workers may join
  void Open(CallFn call, void* fn);
  // returns once `joined` workers have finished the job
  void WaitFinished(uint32_t joined);
  // RunOnEach's fn(t), its exception kept in error_
  static void CallCatching(void* pool, int t);
  void Work(int t);

  int n_;
  std::vector<std::thread> workers_;
  CallFn call_ = nullptr;
  void* fn_ = nullptr;
  std::atomic<uint32_t> generation_{0};  // one step per job; workers wait on it
  std::atomic<uint64_t> state_{0};
  std::atomic<uint32_t> finished_{0};    // joined workers that are done
  std::atomic<bool> stop_{false};
  // RunOnEach: the caller's fn, and the first exception of one of its calls
  CallFn each_call_ = nullptr;
  void* each_fn_ = nullptr;
  std::mutex error_mu_;
  std::exception_ptr error_;
};

}  // namespace colonsim

#endif  // COLONSIM_COMMON_THREAD_POOL_H_
