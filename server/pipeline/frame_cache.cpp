// The frame cache of frame_cache.h: entries by source frame, a byte budget, counts.
#include "pipeline/frame_cache.h"

namespace hdrcast {

std::shared_ptr<const CachedFrame> FrameCache::find(const FrameCacheKey& key) {
  std::lock_guard lock(mutex_);
  const auto it = by_src_.find(key.src);
  const bool found = it != by_src_.end() && it->second.key == key;
  if (it != by_src_.end()) it->second.found_last = found;
  ++(found ? hits_ : misses_);
  return found ? it->second.frame : nullptr;
}

void FrameCache::insert(const FrameCacheKey& key, std::shared_ptr<const CachedFrame> frame) {
  if (!frame) return;
  std::lock_guard lock(mutex_);
  // One frame a source: the newest replaces the one before, made under another curve (an
  // adaptation still converging) or from the file before it changed.
  if (const auto it = by_src_.find(key.src); it != by_src_.end()) {
    if (it->second.key == key) return;  // two encoders made the same frame
    forget(it->second.frame->jpeg.size());
    by_src_.erase(it);
  }
  const size_t size = frame->jpeg.size();
  if (bytes_ + size > capacity_) return;
  if (budget_ && !budget_->take(size)) return;
  by_src_.emplace(key.src, Entry{key, std::move(frame)});
  bytes_ += size;
}

void FrameCache::forget(size_t bytes) {
  bytes_ -= bytes;
  if (budget_) budget_->give_back(bytes);
}

FrameCache::~FrameCache() {
  forget(bytes_);
}

bool FrameCache::holds(int64_t src, const FrameList::FileStamp& file, bool after_a_hit) const {
  std::lock_guard lock(mutex_);
  const auto it = by_src_.find(src);
  return it != by_src_.end() && it->second.key.file == file &&
         (!after_a_hit || it->second.found_last);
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
  forget(bytes_);
}

FrameCache::Counts FrameCache::counts() const {
  std::lock_guard lock(mutex_);
  return {hits_, misses_, int64_t(by_src_.size()), int64_t(bytes_), int64_t(capacity_)};
}

}  // namespace hdrcast
