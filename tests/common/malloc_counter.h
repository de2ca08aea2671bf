// Counts heap allocations for the no-allocation tests: include it from
// exactly one file of a test executable. glibc lets an executable interpose
// malloc, calloc and realloc; free stays glibc's. Bullet's default allocator
// uses calloc (Debian's 3.24 btAlignedAlloc), which MallocCount alone does not
// see; the physics module's pool (src/physics/bullet_pool.h) takes its blocks
// from malloc.
#ifndef COLONSIM_TESTS_COMMON_MALLOC_COUNTER_H_
#define COLONSIM_TESTS_COMMON_MALLOC_COUNTER_H_

#include <atomic>
#include <cstdlib>

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);

namespace colonsim::testing {
inline std::atomic<long> g_mallocs{0};
inline std::atomic<long> g_other_allocs{0};  // calloc and realloc
// mallocs so far in this process
inline long MallocCount() { return g_mallocs.load(); }
// malloc, calloc and realloc calls so far (aligned_alloc and friends are not
// counted: nothing here uses them)
inline long AllocCount() { return g_mallocs.load() + g_other_allocs.load(); }
}  // namespace colonsim::testing

extern "C" void* malloc(size_t n) {
  colonsim::testing::g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}

extern "C" void* calloc(size_t n, size_t size) {
  colonsim::testing::g_other_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}

extern "C" void* realloc(void* p, size_t n) {
  colonsim::testing::g_other_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}

#endif  // COLONSIM_TESTS_COMMON_MALLOC_COUNTER_H_
