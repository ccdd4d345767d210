// RowTeam, the map stage's row helpers: every band runs exactly once, on a worker in range,
// and concurrent callers never see each other's work.
#include "pipeline/row_team.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>
#include <vector>

namespace hdrcast {
namespace {

TEST(RowTeam, EveryBandRunsOnceAndWorkersAreInRange) {
  RowTeam team(1, 0, false);
  ASSERT_EQ(team.workers(), 2);
  for (int round = 0; round < 5000; ++round) {  // many runs back to back: a stale claim from the
                                                // last run must never land in the next
    const int count = 1 + round % 97, band = 1 + round % 7;
    const size_t n = size_t(count);
    std::vector<std::atomic<int>> hits(n);
    std::atomic<int> bad_worker{0};
    team.run(count, band, [&](int b, int e, int worker) {
      if (worker < 0 || worker >= 2) ++bad_worker;
      EXPECT_LE(e - b, band);
      for (int k = b; k < e; ++k) ++hits[size_t(k)];
    });
    for (int k = 0; k < count; ++k)
      ASSERT_EQ(hits[size_t(k)].load(), 1) << "round " << round << " item " << k;
    ASSERT_EQ(bad_worker.load(), 0);
  }
  EXPECT_EQ(team.total_bands() > 0, true);
}

TEST(RowTeam, HelperTakesBandsWhenItHasACoreAndNoWorkerRunsTwoBandsAtOnce) {
  RowTeam team(1, 0, false);
  std::atomic<int> busy[2] = {0, 0};
  std::atomic<int> overlap{0};
  for (int round = 0; round < 50; ++round)
    team.run(64, 1, [&](int, int, int worker) {
      if (busy[worker].fetch_add(1) != 0) ++overlap;
      std::this_thread::sleep_for(
          std::chrono::microseconds(200));  // long enough for the helper to join in
      busy[worker].fetch_sub(1);
    });
  EXPECT_EQ(overlap.load(), 0);
  EXPECT_GT(team.helper_bands(), 0);
  EXPECT_EQ(team.total_bands(), 50 * 64);
}

TEST(RowTeam, NoHelpersMeansTheCallerRunsEverything) {
  RowTeam team(0, 0, false);
  int sum = 0;
  team.run(10, 3, [&](int b, int e, int worker) {
    EXPECT_EQ(worker, 0);
    for (int k = b; k < e; ++k) sum += k;
  });
  EXPECT_EQ(sum, 45);
  team.run(0, 3, [&](int, int, int) { ADD_FAILURE() << "no items, no bands"; });
}

}  // namespace
}  // namespace hdrcast
