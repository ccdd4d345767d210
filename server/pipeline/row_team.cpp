// RowTeam: band claims by compare-and-swap on an epoch-tagged counter; the caller waits only for
// bands a helper has claimed.
#include "pipeline/row_team.h"

#include "pipeline/thread_placement.h"

namespace hdrcast {

RowTeam::RowTeam(int helpers, int cpu, bool pin) {
  for (int i = 0; i < helpers; ++i) {
    threads_.emplace_back([this, i] { helper_loop(i + 1); });
    name_and_pin(threads_.back(), "hdrcast-rows", cpu, pin);
  }
}

RowTeam::~RowTeam() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
}

bool RowTeam::claim(uint64_t epoch, int& index, int& bands) {
  uint64_t v = claims_.load();
  while (true) {
    bands = bands_.load();
    if ((v >> 32) != epoch || int(v & 0xffffffffu) >= bands) return false;
    if (claims_.compare_exchange_weak(v, v + 1)) {
      index = int(v & 0xffffffffu);
      return true;
    }
  }
}

void RowTeam::run_band(int index, int bands, int worker) {
  const int begin = index * band_;
  const int end = begin + band_ < count_ ? begin + band_ : count_;
  (*body_)(begin, end, worker);
  if (finished_.fetch_add(1) + 1 == bands) {
    std::lock_guard lock(mutex_);  // the caller checks under the mutex: no lost wake-up
    done_.notify_all();
  }
}

void RowTeam::run(int count, int band, const Body& body) {
  if (count <= 0) return;
  if (band < 1) band = 1;
  const int bands = (count + band - 1) / band;
  uint64_t epoch;
  {
    std::lock_guard lock(mutex_);
    // Close the claims first: a helper still in claim() for the last run holds a stale value
    // that must not succeed its compare-and-swap once the job below has changed (it would
    // run a band of this job under the old count, and the finished count would overshoot).
    epoch = (claims_.load() >> 32) + 1;
    claims_ = (epoch << 32) | kClosed;
    body_ = &body;
    count_ = count;
    band_ = band;
    bands_ = bands;
    finished_ = 0;
    claims_ = epoch << 32;  // open
  }
  if (bands > 1) wake_.notify_all();
  int index, claimed_bands;
  while (claim(epoch, index, claimed_bands)) run_band(index, claimed_bands, 0);
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return finished_.load() == bands; });
  total_bands_ += bands;
}

void RowTeam::helper_loop(int worker) {
  uint64_t seen = 0;
  while (true) {
    uint64_t epoch;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || (claims_.load() >> 32) != seen; });
      if (stop_) return;
      epoch = claims_.load() >> 32;
      seen = epoch;
    }
    int index, bands, ran = 0;
    while (claim(epoch, index, bands)) {
      run_band(index, bands, worker);
      ++ran;
    }
    helper_bands_ += ran;
  }
}

}  // namespace hdrcast
