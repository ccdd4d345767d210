// LifoThreadPool: a stack of idle workers, each with its own wake-up, and a backlog for bursts.
#include "http/lifo_thread_pool.h"

namespace hdrcast {

LifoThreadPool::LifoThreadPool(size_t threads) {
  std::lock_guard lock(mutex_);
  for (size_t i = 0; i < threads; ++i) {
    workers_.push_back(std::make_unique<Worker>());
    Worker& w = *workers_.back();
    w.thread = std::thread([this, &w] { work(w); });
  }
  // Pushed in reverse so the first thread is on top.
  for (size_t i = threads; i-- > 0;) idle_.push_back(workers_[i].get());
}

LifoThreadPool::~LifoThreadPool() {
  shutdown();
}

void LifoThreadPool::enqueue(std::function<void()> job) {
  std::lock_guard lock(mutex_);
  if (idle_.empty()) {
    backlog_.push_back(std::move(job));
    return;
  }
  Worker* w = idle_.back();
  idle_.pop_back();
  w->job = std::move(job);
  w->wake.notify_one();
}

void LifoThreadPool::work(Worker& w) {
  std::unique_lock lock(mutex_);
  while (true) {
    w.wake.wait(lock, [&] { return bool(w.job) || shutdown_; });
    if (!w.job) return;  // shut down with nothing to do
    while (w.job) {
      std::function<void()> job = std::move(w.job);
      w.job = nullptr;
      w.used = true;
      lock.unlock();
      job();
      lock.lock();
      if (!backlog_.empty()) {
        w.job = std::move(backlog_.front());
        backlog_.pop_front();
      }
    }
    if (shutdown_) return;
    idle_.push_back(&w);
  }
}

void LifoThreadPool::shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (joined_) return;
    shutdown_ = joined_ = true;
    for (auto& w : workers_) w->wake.notify_one();
  }
  for (auto& w : workers_) w->thread.join();
}

size_t LifoThreadPool::idle_threads() const {
  std::lock_guard lock(mutex_);
  return idle_.size();
}

size_t LifoThreadPool::threads_used() const {
  std::lock_guard lock(mutex_);
  size_t n = 0;
  for (const auto& w : workers_) n += w->used;
  return n;
}

}  // namespace hdrcast
