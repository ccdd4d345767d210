// The frame cache of frame_cache.h: entries by source frame, a byte budget, counts.
#include "pipeline/frame_cache.h"

#include <algorithm>

namespace hdrcast {

std::shared_ptr<const CachedFrame> FrameCache::find(const FrameCacheKey& key) {
  std::lock_guard lock(mutex_);
  const auto it = by_src_.find(key.src);
  if (it != by_src_.end())
    for (const Entry& e : it->second)
      if (e.key == key) {
        ++hits_;
        return e.frame;
      }
  ++misses_;
  return nullptr;
}

void FrameCache::erase_stale(int64_t src, const FrameList::FileStamp& file) {
  const auto it = by_src_.find(src);
  if (it == by_src_.end()) return;
  auto& entries = it->second;
  for (auto e = entries.begin(); e != entries.end();)
    if (!(e->key.file == file)) {
      bytes_ -= e->frame->jpeg.size();
      --entries_;
      e = entries.erase(e);
    } else {
      ++e;
    }
  if (entries.empty()) by_src_.erase(it);
}

void FrameCache::insert(const FrameCacheKey& key, std::shared_ptr<const CachedFrame> frame) {
  if (!frame) return;
  std::lock_guard lock(mutex_);
  erase_stale(key.src, key.file);
  const size_t size = frame->jpeg.size();
  if (bytes_ + size > capacity_) return;
  auto& entries = by_src_[key.src];
  if (std::any_of(entries.begin(), entries.end(), [&](const Entry& e) { return e.key == key; }))
    return;  // two encoders made the same frame
  entries.push_back({key, std::move(frame)});
  bytes_ += size;
  ++entries_;
}

void FrameCache::clear() {
  std::lock_guard lock(mutex_);
  by_src_.clear();
  bytes_ = 0;
  entries_ = 0;
}

FrameCache::Counts FrameCache::counts() const {
  std::lock_guard lock(mutex_);
  return {hits_, misses_, entries_, int64_t(bytes_), int64_t(capacity_)};
}

}  // namespace hdrcast
