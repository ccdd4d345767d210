// FrameCacheBudget: a compare-and-swap on the bytes held, so a take never passes the capacity.
#include "pipeline/frame_cache_budget.h"

namespace hdrcast {

bool FrameCacheBudget::take(size_t bytes) {
  size_t held = held_.load(std::memory_order_relaxed);
  do {
    if (bytes > capacity_ || held > capacity_ - bytes) {
      refused_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
  } while (!held_.compare_exchange_weak(held, held + bytes, std::memory_order_relaxed));
  return true;
}

void FrameCacheBudget::give_back(size_t bytes) {
  held_.fetch_sub(bytes, std::memory_order_relaxed);
}

}  // namespace hdrcast
