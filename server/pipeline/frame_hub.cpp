// FrameHub: one mutex around one shared pointer, and a condition variable.
#include "pipeline/frame_hub.h"

namespace hdrcast {

void FrameHub::publish(std::shared_ptr<const EncodedFrame> frame) {
  {
    std::lock_guard lock(mutex_);
    // Under this hub's lock, so set_relay(nullptr) returning means no relay is under way. The
    // locks are always taken in the direction of the relay.
    if (relay_ && frame) {
      auto copy = std::make_shared<EncodedFrame>(*frame);
      copy->sequence = relay_->next_sequence();
      relay_->publish(std::move(copy));
    }
    latest_ = std::move(frame);
    stale_ = false;
    if (listener_) listener_();
  }
  changed_.notify_all();
}

void FrameHub::set_relay(FrameHub* to) {
  std::lock_guard lock(mutex_);
  relay_ = to;
}

std::shared_ptr<const EncodedFrame> FrameHub::latest() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

std::shared_ptr<const EncodedFrame> FrameHub::current() const {
  std::lock_guard lock(mutex_);
  return stale_ ? nullptr : latest_;
}

void FrameHub::mark_stale() {
  std::lock_guard lock(mutex_);
  stale_ = latest_ != nullptr;
}

std::shared_ptr<const EncodedFrame> FrameHub::wait_newer(int64_t seen,
                                                         std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout,
                    [&] { return stopped_.load() || (latest_ && latest_->sequence > seen); });
  if (stopped_.load()) return nullptr;
  return latest_;
}

void FrameHub::clear() {
  std::lock_guard lock(mutex_);
  latest_.reset();
  stale_ = false;
}

void FrameHub::stop() {
  {
    std::lock_guard lock(mutex_);
    stopped_.store(true);
    if (listener_) listener_();
  }
  changed_.notify_all();
}

void FrameHub::set_listener(std::function<void()> listener) {
  std::lock_guard lock(mutex_);
  listener_ = std::move(listener);
}

}  // namespace hdrcast
