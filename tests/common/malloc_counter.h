// Counts heap allocations for the no-allocation tests: include it from
// exactly one file of a test executable. glibc lets an executable interpose
// malloc; free and realloc stay glibc's.
#ifndef COLONSIM_TESTS_COMMON_MALLOC_COUNTER_H_
#define COLONSIM_TESTS_COMMON_MALLOC_COUNTER_H_

#include <atomic>
#include <cstdlib>

extern "C" void* __libc_malloc(size_t);

namespace colonsim::testing {
inline std::atomic<long> g_mallocs{0};
// mallocs so far in this process
inline long MallocCount() { return g_mallocs.load(); }
}  // namespace colonsim::testing

extern "C" void* malloc(size_t n) {
  colonsim::testing::g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}

#endif  // COLONSIM_TESTS_COMMON_MALLOC_COUNTER_H_
