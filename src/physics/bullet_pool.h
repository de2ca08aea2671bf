// A recycling heap for Bullet (issue 3: no allocation in a step). Bullet
// 3.24's btSoftBody::applyClusters allocates and frees two node-sized
// scratch arrays twice per substep, even with no clusters; routed through
// this pool, a freed block serves the next request of its size class, so a
// steady-state step reaches malloc no more. Blocks are kept for the process's
// life. Private to physics; exposed here for its unit test.
#ifndef COLONSIM_PHYSICS_BULLET_POOL_H_
#define COLONSIM_PHYSICS_BULLET_POOL_H_

#include <cstddef>

namespace colonsim::physics {

// Makes the pool Bullet's aligned allocator (btAlignedAllocSetCustomAligned).
// Thread-safe and idempotent; call it before creating any Bullet object (the
// World does, first thing). A block Bullet got before, from its default
// allocator, is still freed correctly.
void InstallBulletPool();

// `size` bytes aligned to `alignment` (a power of two, at most 64), zeroed
// as Bullet's default allocator zeroes them. Any thread.
void* PoolAlloc(std::size_t size, int alignment);
// gives a block of PoolAlloc back to its free list; any thread; null is a no-op
void PoolFree(void* p);
// blocks taken from malloc so far (for tests: reuse leaves it unchanged)
long PoolBlocksMade();

}  // namespace colonsim::physics

#endif  // COLONSIM_PHYSICS_BULLET_POOL_H_
