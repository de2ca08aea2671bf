// The heap buffers of the net, its workspace and the optimiser.
#ifndef COLONSIM_NN_BUFFER_H_
#define COLONSIM_NN_BUFFER_H_

#include <cstdlib>
#include <new>
#include <vector>

namespace colonsim::nn {

// allocates at kBufferAlign bytes: Eigen peels a buffer's unaligned head off
// its vectorised loops, so at malloc's 16 bytes the order of a sum (and its
// last bits) followed the heap layout, and a training run's numbers changed
// with, e.g., the length of its --out path
inline constexpr std::size_t kBufferAlign = 64;

template <typename T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <typename U>
  AlignedAllocator(const AlignedAllocator<U>&) {}
  T* allocate(std::size_t n) {
    const std::size_t bytes = (n * sizeof(T) + kBufferAlign - 1) / kBufferAlign * kBufferAlign;
    if (void* p = std::aligned_alloc(kBufferAlign, bytes)) return static_cast<T*>(p);
    throw std::bad_alloc();
  }
  void deallocate(T* p, std::size_t) { std::free(p); }
  template <typename U>
  bool operator==(const AlignedAllocator<U>&) const { return true; }
};

template <typename T>
using Buffer = std::vector<T, AlignedAllocator<T>>;

}  // namespace colonsim::nn

#endif  // COLONSIM_NN_BUFFER_H_
