// What a benchmark ran on: the CPU, its instruction sets, and the memory bandwidth one core gets.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace hdrcast {

struct MachineInfo {
  std::string cpu;       // /proc/cpuinfo's model name, with family and model
  std::string isas;      // the kernels' instruction sets this CPU runs, e.g. "sse2 avx2"
  int threads = 0;       // hardware threads
  double read_gb_s = 0;  // one core reading a 256 MiB buffer (best of 3 passes)
  double copy_gb_s = 0;  // one core's memcpy of 128 MiB (bytes copied per second)
  nlohmann::json to_json() const;
  std::string describe() const;  // one line for the Markdown report
};

// Measures the bandwidths (about a second); the rest is read from the system.
MachineInfo measure_machine();

}  // namespace hdrcast
