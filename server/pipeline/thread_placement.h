// Names a thread (as top and gdb show it) and, when asked and there are two CPUs or more, pins
// it to one of them.
#pragma once

#include <pthread.h>
#include <sched.h>

#include <thread>

namespace hdrcast {

inline void name_and_pin(std::thread& t, const char* name, int cpu, bool pin) {
  pthread_setname_np(t.native_handle(), name);
  if (!pin) return;
  const int cpus = int(std::thread::hardware_concurrency());
  if (cpus < 2) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu % cpus, &set);
  pthread_setaffinity_np(t.native_handle(), sizeof(set), &set);
}

}  // namespace hdrcast
