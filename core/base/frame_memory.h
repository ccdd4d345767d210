// Frame-sized buffers on transparent huge pages: one page fault per 2 MiB instead of per 4 KiB.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

namespace hdrcast {

// Blocks of at least kHugeFrom bytes are placed on 2 MiB boundaries, their length rounded up to
// whole 2 MiB pages, and marked MADV_HUGEPAGE; smaller ones come from operator new. A process
// first touches its frame buffers at start-up, and on virtual machines each 4 KiB fault costs
// some 11 us (docs/BENCHMARKS.md): a 1080p RGBE frame is 2025 faults, or 4 with huge pages.
// Where the kernel has no huge page to give, the advice is ignored and the block is ordinary.
constexpr size_t kHugePage = size_t(2) << 20;
constexpr size_t kHugeFrom = size_t(1) << 20;

// Inline, so a module loaded at run time (image_io/openimageio_module.h) that resizes a frame
// needs no symbol of the executable's.
inline void* allocate_frame_memory(size_t bytes) {
  if (bytes < kHugeFrom) return ::operator new(bytes);
  if (bytes > (size_t(1) << 47)) throw std::bad_alloc();  // more than any address space
  const size_t length = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, length);
  if (!p) throw std::bad_alloc();
  (void)::madvise(p, length, MADV_HUGEPAGE);  // advice only: a refusal leaves 4 KiB pages
  return p;
}

inline void free_frame_memory(void* p, size_t bytes) noexcept {
  if (!p) return;
  if (bytes < kHugeFrom) return ::operator delete(p);
  std::free(p);
}

template <class T>
struct FrameAllocator {
  using value_type = T;
  FrameAllocator() = default;
  template <class U>
  FrameAllocator(const FrameAllocator<U>&) noexcept {}
  T* allocate(size_t n) {
    if (n > size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(allocate_frame_memory(n * sizeof(T)));
  }
  void deallocate(T* p, size_t n) noexcept { free_frame_memory(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const FrameAllocator<U>&) const noexcept {
    return true;
  }
};

using FrameBytes = std::vector<uint8_t, FrameAllocator<uint8_t>>;
using FrameFloats = std::vector<float, FrameAllocator<float>>;

}  // namespace hdrcast
