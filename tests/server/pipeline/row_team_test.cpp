// RowTeam and LifoThreadPool, the server's two thread pools: every band and job runs exactly
// once, concurrent callers never see each other's work, and idle threads stay cold.
#include "pipeline/row_team.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>
#include <vector>

#include "http/lifo_thread_pool.h"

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

TEST(LifoThreadPool, OneJobAtATimeRunsOnOneWarmThread) {
  LifoThreadPool pool(32);
  for (int i = 0; i < 200; ++i) {
    std::promise<void> done;
    pool.enqueue([&] { done.set_value(); });
    done.get_future().wait();
    std::this_thread::sleep_for(std::chrono::microseconds(50));  // the thread is back on the stack
  }
  EXPECT_LE(pool.threads_used(), 2u);  // a thread may still be returning when the next job comes
  pool.shutdown();
}

TEST(LifoThreadPool, ABurstLargerThanThePoolWaitsAndEveryJobRuns) {
  std::atomic<int> ran{0}, running{0}, most{0};
  {
    LifoThreadPool pool(8);
    for (int i = 0; i < 100; ++i)
      pool.enqueue([&] {
        const int now = ++running;
        int m = most.load();
        while (now > m && !most.compare_exchange_weak(m, now)) {
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        --running;
        ++ran;
      });
    pool.shutdown();  // runs what is queued first
    EXPECT_EQ(pool.threads_used(), 8u);
  }
  EXPECT_EQ(ran.load(), 100);
  EXPECT_LE(most.load(), 8);
}

}  // namespace
}  // namespace hdrcast
