// Names a thread (as top and gdb show it) and, when asked and there are two CPUs or more, pins
// it to one of them; lowers the calling thread's priority.
#pragma once

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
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

// Whether name_and_pin pins threads on this machine when asked.
inline bool pins_threads(bool pin) {
  return pin && std::thread::hardware_concurrency() >= 2;
}

// Lowers the calling thread's scheduling priority by `steps` nice levels from what it has (at
// most to 19): on Linux, nice is a property of each thread. No privilege is needed to lower it.
inline void lower_own_priority(int steps) {
  const id_t self = id_t(gettid());
  errno = 0;
  const int now = getpriority(PRIO_PROCESS, self);
  if (now == -1 && errno != 0) return;
  setpriority(PRIO_PROCESS, self, std::min(19, now + steps));
}

}  // namespace hdrcast
