// The recycling heap behind Bullet (src/physics/bullet_pool.h): a freed
// block is reused by the next request of its size class, blocks are aligned
// and zeroed as Bullet's default allocator gives them, two threads can share
// it (a World may be destroyed on another thread than made it), and the
// World installs it for Bullet.
#include "bullet_pool.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include "colonsim/physics/world.h"
#include "tube_model.h"

namespace colonsim::physics {
namespace {

bool AllZero(const void* p, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i)
    if (b[i] != 0) return false;
  return true;
}

TEST(BulletPoolTest, ReusesAFreedBlockOfItsSizeClass) {
  void* p = PoolAlloc(1000, 16);
  const long made = PoolBlocksMade();
  PoolFree(p);
  void* q = PoolAlloc(600, 16);  // 513..1024 bytes: the same class
  EXPECT_EQ(q, p);
  EXPECT_EQ(PoolBlocksMade(), made);
  void* r = PoolAlloc(3000, 16);  // another class: a new block
  EXPECT_NE(r, q);
  EXPECT_EQ(PoolBlocksMade(), made + 1);
  PoolFree(q);
  PoolFree(r);
  PoolFree(nullptr);
}

TEST(BulletPoolTest, BlocksAreAlignedAndZeroedWhenReused) {
  for (int alignment : {1, 2, 4, 8, 16, 32, 64}) {
    for (std::size_t size : {0, 1, 16, 17, 100, 4096, 100000}) {
      void* p = PoolAlloc(size, alignment);
      ASSERT_NE(p, nullptr);
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % alignment, 0u) << alignment << " " << size;
      EXPECT_TRUE(AllZero(p, size)) << size;
      std::memset(p, 0xab, size);
      PoolFree(p);
      void* q = PoolAlloc(size, alignment);
      EXPECT_EQ(q, p);
      EXPECT_TRUE(AllZero(q, size)) << "reused, " << size;
      PoolFree(q);
    }
  }
}

TEST(BulletPoolTest, TwoThreadsShareIt) {
  // blocks made on one thread and freed on another
  std::vector<void*> blocks(200);
  std::thread maker([&] {
    for (std::size_t i = 0; i < blocks.size(); ++i) blocks[i] = PoolAlloc(64 + i, 16);
  });
  maker.join();
  std::thread freer([&] {
    for (void* p : blocks) PoolFree(p);
  });
  freer.join();
  // both at once, each checking that no block it holds is handed out again
  auto churn = [](unsigned char mark, bool* ok) {
    std::vector<unsigned char*> held;
    for (int k = 0; k < 20000; ++k) {
      const std::size_t size = 32 + (k * 37) % 3000;
      auto* p = static_cast<unsigned char*>(PoolAlloc(size, 16));
      if (!AllZero(p, size)) *ok = false;
      std::memset(p, mark, 32);
      held.push_back(p);
      if (held.size() > 8) {
        unsigned char* old = held.front();
        held.erase(held.begin());
        for (int i = 0; i < 32; ++i)
          if (old[i] != mark) *ok = false;
        PoolFree(old);
      }
    }
    for (unsigned char* p : held) PoolFree(p);
  };
  bool ok_a = true, ok_b = true;
  std::thread a(churn, 0x11, &ok_a), b(churn, 0x22, &ok_b);
  a.join();
  b.join();
  EXPECT_TRUE(ok_a);
  EXPECT_TRUE(ok_b);
  // everything is back on the free lists: the same requests again make nothing
  const long made = PoolBlocksMade();
  for (std::size_t i = 0; i < blocks.size(); ++i) blocks[i] = PoolAlloc(64 + i, 16);
  for (void* p : blocks) PoolFree(p);
  EXPECT_EQ(PoolBlocksMade(), made);
}

TEST(BulletPoolTest, TheWorldRoutesBulletThroughIt) {
  const geometry::ColonModel model = testing::StraightTube(300, 20);
  const long before = PoolBlocksMade();
  { World w(model, WorldConfig{}); }
  const long made = PoolBlocksMade() - before;
  EXPECT_GT(made, 0) << "Bullet's objects come from the pool";
  // a second one, made on another thread and destroyed here, reuses the
  // first one's blocks
  std::unique_ptr<World> w;
  std::thread([&] { w = std::make_unique<World>(model, WorldConfig{}); }).join();
  w.reset();
  EXPECT_EQ(PoolBlocksMade() - before, made);
}

}  // namespace
}  // namespace colonsim::physics
