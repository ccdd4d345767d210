// LifoThreadPool: cpp-httplib's task queue, handing each connection to the thread that went
// idle last. Short requests then keep running on a few warm threads, and the resident memory
// of a server with a large pool (one thread per possible stream) stays flat.
#pragma once

#include <httplib.h>

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace hdrcast {

class LifoThreadPool final : public httplib::TaskQueue {
 public:
  explicit LifoThreadPool(size_t threads);
  ~LifoThreadPool() override;
  void enqueue(std::function<void()> job) override;
  // Runs what is queued, then joins every thread.
  void shutdown() override;
  // Threads that have run at least one job (the warm set).
  size_t threads_used() const;
  // Threads waiting for a job now.
  size_t idle_threads() const;

 private:
  struct Worker {
    std::condition_variable wake;
    std::function<void()> job;
    bool used = false;
    std::thread thread;
  };
  void work(Worker& w);

  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<Worker*> idle_;                  // a stack: the most recently idle on top
  std::deque<std::function<void()>> backlog_;  // jobs waiting for a thread
  bool shutdown_ = false, joined_ = false;
};

}  // namespace hdrcast
