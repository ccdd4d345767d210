// RowTeam: the calling thread and helper threads share a frame's row bands (RowRunner), so the
// map stage's key and tone map also use the decode core's idle time.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "base/row_runner.h"

namespace hdrcast {

class RowTeam final : public RowRunner {
 public:
  // `helpers` threads named hdrcast-rows, each pinned to `cpu` when `pin`.
  RowTeam(int helpers, int cpu, bool pin);
  ~RowTeam() override;
  RowTeam(const RowTeam&) = delete;
  RowTeam& operator=(const RowTeam&) = delete;

  int workers() const override { return 1 + int(threads_.size()); }
  // The caller takes bands too, and never waits for a helper that has not begun one: a helper
  // the scheduler has not run yet simply finds no band left.
  void run(int count, int band, const Body& body) override;
  // Bands the helpers ran, of all bands so far (how much the team helped).
  int64_t helper_bands() const { return helper_bands_.load(); }
  int64_t total_bands() const { return total_bands_.load(); }

 private:
  void helper_loop(int worker);
  // A band of the run `epoch`, and that run's band count; false when none is left.
  bool claim(uint64_t epoch, int& index, int& bands);
  void run_band(int index, int bands, int worker);
  static constexpr uint64_t kClosed = 0x7fffffff;  // an index no run reaches

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> threads_;
  bool stop_ = false;
  // The job, written under the mutex before its epoch is published.
  const Body* body_ = nullptr;
  int count_ = 0, band_ = 1;
  std::atomic<int> bands_{0};  // read by claim() outside the mutex
  // Claims: the epoch in the high 32 bits, the next band in the low 32.
  std::atomic<uint64_t> claims_{0};
  std::atomic<int> finished_{0};
  std::atomic<int64_t> helper_bands_{0}, total_bands_{0};
};

}  // namespace hdrcast
