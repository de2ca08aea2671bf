// A thread that spins on a core for its lifetime, so a pool's workers often
// wake after the caller is done: the case a loaded machine makes common.
#ifndef COLONSIM_TESTS_COMMON_BUSY_THREAD_H_
#define COLONSIM_TESTS_COMMON_BUSY_THREAD_H_

#include <atomic>
#include <cstdint>
#include <thread>

namespace colonsim::test {

class BusyThread {
 public:
  BusyThread()
      : thread_([this] {
          for (uint64_t k = 0; !stop_.load(std::memory_order_relaxed); ++k)
            if (k % 4096 == 0) std::this_thread::yield();
        }) {}
  ~BusyThread() {
    stop_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace colonsim::test

#endif  // COLONSIM_TESTS_COMMON_BUSY_THREAD_H_
