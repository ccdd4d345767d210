// Bands of rows handed to whoever runs them: the interface the key and the tone map split a
// frame by. Core has no threads; the serial runner here, a threaded one in server/row_team.h.
#pragma once

#include <functional>

namespace hdrcast {

class RowRunner {
 public:
  // body(begin, end, worker) for bands [begin, end) covering [0, count), `band` items each
  // (the last one shorter). Bands may run at once on different workers, in any order; each
  // worker index in [0, workers()) runs one band at a time, so per-worker scratch is safe.
  // Returns when every band has run.
  using Body = std::function<void(int begin, int end, int worker)>;
  virtual ~RowRunner() = default;
  virtual int workers() const = 0;
  virtual void run(int count, int band, const Body& body) = 0;
};

// Every band in order on the calling thread.
class SerialRows final : public RowRunner {
 public:
  int workers() const override { return 1; }
  void run(int count, int band, const Body& body) override {
    for (int b = 0; b < count; b += band) body(b, b + band < count ? b + band : count, 0);
  }
};

}  // namespace hdrcast
