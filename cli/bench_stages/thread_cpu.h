// CPU time of this process and of each of its threads by name, to split a pipeline's CPU by stage.
#pragma once

#include <map>
#include <string>

namespace hdrcast {

// Nanoseconds on a CPU so far: each live thread's, summed by thread name (/proc/self/task/*:
// comm and schedstat), and the whole process's (CLOCK_PROCESS_CPUTIME_ID, exited threads
// included).
struct CpuSample {
  std::map<std::string, double> by_thread;
  double process = 0;
};
CpuSample sample_cpu();

// b - a per thread name (names missing from either side count as 0 there) and for the process.
CpuSample cpu_between(const CpuSample& a, const CpuSample& b);

// Nanoseconds the calling thread has run.
double thread_cpu_ns();

}  // namespace hdrcast
