// Reads per-thread run time from /proc/self/task and the process's from the CPU-time clock.
#include "bench_stages/thread_cpu.h"

#include <time.h>

#include <filesystem>
#include <fstream>

namespace hdrcast {
namespace {

double clock_ns(clockid_t id) {
  timespec t{};
  clock_gettime(id, &t);
  return double(t.tv_sec) * 1e9 + double(t.tv_nsec);
}

}  // namespace

CpuSample sample_cpu() {
  CpuSample s;
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    std::ifstream comm(task.path() / "comm"), stat(task.path() / "schedstat");
    std::string name;
    double ns = 0;
    if (std::getline(comm, name) && (stat >> ns)) s.by_thread[name] += ns;
  }
  s.process = clock_ns(CLOCK_PROCESS_CPUTIME_ID);
  return s;
}

CpuSample cpu_between(const CpuSample& a, const CpuSample& b) {
  CpuSample d;
  for (const auto& [name, ns] : b.by_thread) {
    const auto it = a.by_thread.find(name);
    d.by_thread[name] = ns - (it == a.by_thread.end() ? 0.0 : it->second);
  }
  d.process = b.process - a.process;
  return d;
}

double thread_cpu_ns() {
  return clock_ns(CLOCK_THREAD_CPUTIME_ID);
}

}  // namespace hdrcast
