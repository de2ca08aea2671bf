// The recycling heap behind Bullet's btAlignedAlloc: power-of-two size
// classes, each a free list linked through its free blocks' first word, so
// recycling itself never allocates. One mutex: Bullet allocates only a few
// times per step, and a World may be made on one worker thread and destroyed
// on another.
#include "bullet_pool.h"

#include <LinearMath/btAlignedAllocator.h>

#include <atomic>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <type_traits>

namespace colonsim::physics {
namespace {

constexpr std::size_t kAlign = 64;  // of every block: serves any alignment up to it
constexpr int kMinClass = 4;        // 16 bytes: room for the free-list link
constexpr int kClasses = 48;        // blocks up to 2^47 bytes
// marks our blocks; Bullet's default allocator keeps the malloc'ed address
// in the same word, which is never its block's address xor this
constexpr std::uintptr_t kTag = 0x5eb1'b0b0'c0de'0000;

// just below each block; `tag` last, so reading it is in bounds for a block
// of Bullet's default allocator too
struct Header {
  std::size_t size_class;
  std::uintptr_t tag;
};

struct Pool {
  std::mutex mu;
  void* free_list[kClasses] = {};
  std::atomic<long> blocks_made{0};
};
// constant-initialised and never destroyed: safe whatever the order of
// static initialisers, and for Bullet objects freed at exit
static_assert(std::is_trivially_destructible_v<Pool>);
constinit Pool g_pool;

Header* HeaderOf(void* p) { return static_cast<Header*>(p) - 1; }
std::uintptr_t Tag(void* p) { return reinterpret_cast<std::uintptr_t>(p) ^ kTag; }

int ClassOf(std::size_t size) {
  return size <= (std::size_t{1} << kMinClass) ? kMinClass : std::bit_width(size - 1);
}

}  // namespace

void* PoolAlloc(std::size_t size, int alignment) {
  if (alignment <= 0 || static_cast<std::size_t>(alignment) > kAlign ||
      !std::has_single_bit(static_cast<unsigned>(alignment))) {
    std::fprintf(stderr, "colonsim bullet pool: unsupported alignment %d\n", alignment);
    std::abort();
  }
  const int c = ClassOf(size);
  if (c >= kClasses) return nullptr;  // as malloc would fail
  void* p = nullptr;
  {
    std::lock_guard<std::mutex> lock(g_pool.mu);
    p = g_pool.free_list[c];
    if (p) g_pool.free_list[c] = *static_cast<void**>(p);
  }
  if (!p) {
    const std::size_t bytes = (std::size_t{1} << c) + sizeof(Header) + kAlign - 1;
    const auto raw = reinterpret_cast<std::uintptr_t>(std::malloc(bytes));
    if (!raw) return nullptr;  // as Bullet's default allocator does
    p = reinterpret_cast<void*>((raw + sizeof(Header) + kAlign - 1) & ~(kAlign - 1));
    HeaderOf(p)->size_class = c;
    HeaderOf(p)->tag = Tag(p);
    g_pool.blocks_made.fetch_add(1, std::memory_order_relaxed);
  }
  // Bullet's default allocator zeroes the bytes asked for: so do we, so that
  // every number stays bitwise what it was without the pool
  std::memset(p, 0, size);
  return p;
}

void PoolFree(void* p) {
  if (!p) return;
  Header* h = HeaderOf(p);
  if (h->tag != Tag(p)) {
    // made by Bullet's default allocator before the pool was installed: it
    // keeps the malloc'ed address just below the block
    std::free(static_cast<void**>(p)[-1]);
    return;
  }
  std::lock_guard<std::mutex> lock(g_pool.mu);
  *static_cast<void**>(p) = g_pool.free_list[h->size_class];
  g_pool.free_list[h->size_class] = p;
}

long PoolBlocksMade() { return g_pool.blocks_made.load(std::memory_order_relaxed); }

void InstallBulletPool() {
  // a function-local static: installed once, and every thread that makes a
  // World sees it installed before it makes its Bullet objects
  static const bool installed = [] {
    btAlignedAllocSetCustomAligned(&PoolAlloc, &PoolFree);
    return true;
  }();
  (void)installed;
}

}  // namespace colonsim::physics
