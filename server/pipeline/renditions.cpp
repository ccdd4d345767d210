// Renditions: slots taken by key under one mutex; a slot no client holds keeps its key (and
// its last frame) until another key needs the place.
#include "pipeline/renditions.h"

#include <fmt/format.h>

namespace hdrcast {

Result<int> Renditions::acquire(RenditionKey key) {
  std::lock_guard lock(mutex_);
  int free_slot = -1;
  for (int i = 0; i < kMaxRenditions; ++i) {
    Slot& s = slots_[size_t(i)];
    if (s.taken && s.key == key) {
      ++s.users;
      return i;
    }
    if (s.users == 0 && (free_slot < 0 || slots_[size_t(free_slot)].taken)) free_slot = i;
  }
  if (free_slot < 0)
    return Error{ErrorCode::limit,
                 fmt::format("at most {} renditions (widths, HDR) at a time are made, and as many "
                             "are in use",
                             kMaxRenditions)};
  Slot& s = slots_[size_t(free_slot)];
  s.taken = true;
  s.key = key;
  s.users = 1;
  ++s.generation;
  s.hub.clear();  // the last frame was of another width
  return free_slot;
}

void Renditions::release(int slot) {
  std::lock_guard lock(mutex_);
  --slots_[size_t(slot)].users;
}

int Renditions::watchers() const {
  int n = 0;
  for (const Slot& s : slots_) n += s.hub.watchers();
  return n;
}

int64_t Renditions::demand() const {
  int64_t n = 0;
  for (const Slot& s : slots_) n += s.hub.demand();
  return n;
}

int Renditions::needed(std::array<RenditionTarget, kMaxRenditions>& out) {
  std::lock_guard lock(mutex_);
  int n = 0;
  for (int i = 0; i < kMaxRenditions; ++i) {
    Slot& s = slots_[size_t(i)];
    if (!s.taken) continue;
    if (s.hub.frame_needed())
      out[size_t(n++)] = {i, s.key, s.generation};
    else
      s.hub.mark_stale();  // this frame goes by without it
  }
  return n;
}

bool Renditions::in_use() const {
  std::lock_guard lock(mutex_);
  for (const Slot& s : slots_)
    if (s.users > 0) return true;
  return false;
}

bool Renditions::hdr_wanted() const {
  std::lock_guard lock(mutex_);
  for (const Slot& s : slots_)
    if (s.taken && s.key.hdr && s.hub.frame_wanted()) return true;
  return false;
}

void Renditions::publish(const RenditionTarget& target, std::shared_ptr<EncodedFrame> frame) {
  std::lock_guard lock(mutex_);
  Slot& s = slots_[size_t(target.slot)];
  if (s.generation != target.generation) return;
  frame->sequence = s.hub.next_sequence();
  s.hub.publish(std::move(frame));
}

std::vector<RenditionKey> Renditions::keys() const {
  std::lock_guard lock(mutex_);
  std::vector<RenditionKey> out;
  for (const Slot& s : slots_)
    if (s.users > 0) out.push_back(s.key);
  return out;
}

void Renditions::clear() {
  for (Slot& s : slots_) s.hub.clear();
}

void Renditions::stop() {
  for (Slot& s : slots_) s.hub.stop();
}

}  // namespace hdrcast
