// The bytes that all running channels' frame caches may hold together: a bound for the whole
// service beside each cache's own, so that max_active channels cannot hold max_active times a
// cache's budget. Lock-free; shared by the caches that draw on it.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

namespace hdrcast {

class FrameCacheBudget {
 public:
  explicit FrameCacheBudget(size_t capacity_bytes) : capacity_(capacity_bytes) {}

  // Takes `bytes` if they fit under the capacity with what is held; otherwise takes nothing,
  // counts a refusal and returns false.
  bool take(size_t bytes);
  // Gives back bytes taken before.
  void give_back(size_t bytes);

  size_t capacity() const { return capacity_; }
  size_t held() const { return held_.load(std::memory_order_relaxed); }
  int64_t refused() const { return refused_.load(std::memory_order_relaxed); }

 private:
  const size_t capacity_;
  std::atomic<size_t> held_{0};
  std::atomic<int64_t> refused_{0};
};

}  // namespace hdrcast
