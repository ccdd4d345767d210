// LifoThreadPool, the HTTP workers: every job runs once, a burst waits for a thread, and one job
// at a time keeps to one warm thread.
#include "http/lifo_thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>

#include "support/serve_process.h"

namespace hdrcast {
namespace {

TEST(LifoThreadPool, OneJobAtATimeRunsOnOneWarmThread) {
  LifoThreadPool pool(32);
  for (int i = 0; i < 200; ++i) {
    std::promise<void> done;
    pool.enqueue([&] { done.set_value(); });
    done.get_future().wait();
    // The thread is back on top of the stack before the next job comes (waited for, not
    // slept for: a loaded or sanitised machine may take long to get it there).
    ASSERT_TRUE(test::wait_for([&] { return pool.idle_threads() == 32; }, 20));
  }
  EXPECT_EQ(pool.threads_used(), 1u);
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
