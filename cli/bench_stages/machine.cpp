// CPU identification from /proc/cpuinfo and a single-core memory bandwidth measurement.
#include "bench_stages/machine.h"

#include <emmintrin.h>
#include <fmt/format.h>

#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

#include "base/kernel_isa.h"

namespace hdrcast {
namespace {

// Sum of 16-byte lanes over the buffer: loads the core can issue as fast as memory feeds them.
uint64_t sum_bytes(const uint8_t* p, size_t n) {
  __m128i a = _mm_setzero_si128(), b = a, c = a, d = a;
  for (size_t i = 0; i + 64 <= n; i += 64) {
    a = _mm_add_epi64(a, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i)));
    b = _mm_add_epi64(b, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i + 16)));
    c = _mm_add_epi64(c, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i + 32)));
    d = _mm_add_epi64(d, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i + 48)));
  }
  const __m128i s = _mm_add_epi64(_mm_add_epi64(a, b), _mm_add_epi64(c, d));
  uint64_t lanes[2];
  _mm_storeu_si128(reinterpret_cast<__m128i*>(lanes), s);
  return lanes[0] + lanes[1];
}

template <class F>
double best_seconds(int passes, F&& f) {
  double best = 1e9;
  for (int i = 0; i < passes; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace

nlohmann::json MachineInfo::to_json() const {
  return {{"cpu", cpu},
          {"isas", isas},
          {"threads", threads},
          {"memory_read_gb_s", read_gb_s},
          {"memory_copy_gb_s", copy_gb_s}};
}

std::string MachineInfo::describe() const {
  return fmt::format(
      "{}; kernels {}; {} hardware threads; one core reads memory at {:.1f} GB/s "
      "and copies at {:.1f} GB/s",
      cpu, isas, threads, read_gb_s, copy_gb_s);
}

MachineInfo measure_machine() {
  MachineInfo m;
  m.cpu = cpu_description();
  for (KernelIsa isa : supported_kernel_isas()) {
    if (isa == KernelIsa::scalar) continue;
    if (!m.isas.empty()) m.isas += ' ';
    m.isas += to_string(isa);
  }
  m.threads = int(std::thread::hardware_concurrency());
  // Far larger than any cache; touched once first so page faults are not timed.
  const size_t read_bytes = size_t(256) << 20, copy_bytes = size_t(128) << 20;
  std::vector<uint8_t> a(read_bytes, 1), b(copy_bytes, 2);
  volatile uint64_t sink = 0;
  const double read_s = best_seconds(3, [&] { sink = sink + sum_bytes(a.data(), read_bytes); });
  const double copy_s = best_seconds(3, [&] { std::memcpy(b.data(), a.data(), copy_bytes); });
  m.read_gb_s = double(read_bytes) / read_s / 1e9;
  m.copy_gb_s = double(copy_bytes) / copy_s / 1e9;
  return m;
}

}  // namespace hdrcast
