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

bool FrameCache::holds(int64_t src, const FrameList::FileStamp& file) const {
  std::lock_guard lock(mutex_);
  const auto it = by_src_.find(src);
  return it != by_src_.end() && std::any_of(it->second.begin(), it->second.end(),
                                            [&](const Entry& e) { return e.key.file == file; });
}

void FrameCache::note_key(int64_t src, const FrameList::FileStamp& file,
                          const KeySettings& settings, double key) {
  constexpr size_t kKeysPerFrame = 4;  // a few key settings tried live, at most
  std::lock_guard lock(mutex_);
  auto& keys = keys_[src];
  std::erase_if(keys, [&](const MeteredKey& k) { return !(k.file == file); });
  for (MeteredKey& k : keys)
    if (k.settings == settings) {
      k.key = key;
      return;
    }
  if (keys.size() >= kKeysPerFrame) keys.erase(keys.begin());
  keys.push_back({file, settings, key});
}

std::optional<double> FrameCache::key_of(int64_t src, const FrameList::FileStamp& file,
                                         const KeySettings& settings) const {
  std::lock_guard lock(mutex_);
  const auto it = keys_.find(src);
  if (it != keys_.end())
    for (const MeteredKey& k : it->second)
      if (k.file == file && k.settings == settings) return k.key;
  return std::nullopt;
}

void FrameCache::clear() {
  std::lock_guard lock(mutex_);
  keys_.clear();
  by_src_.clear();
  bytes_ = 0;
  entries_ = 0;
}

FrameCache::Counts FrameCache::counts() const {
  std::lock_guard lock(mutex_);
  return {hits_, misses_, entries_, int64_t(bytes_), int64_t(capacity_)};
}

}  // namespace hdrcast
