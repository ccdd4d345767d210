// Reads /proc/self.
#include "process_stats.h"

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>

namespace hdrcast {
namespace {
int64_t status_kib(const char* field) {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return 0;
  char line[256];
  int64_t v = 0;
  const size_t n = std::strlen(field);
  while (std::fgets(line, sizeof line, f))
    if (std::strncmp(line, field, n) == 0) v = std::atoll(line + n);
  std::fclose(f);
  return v;
}
}  // namespace

int64_t resident_bytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  long long pages = 0, resident = 0;
  if (std::fscanf(f, "%lld %lld", &pages, &resident) != 2) resident = 0;
  std::fclose(f);
  return int64_t(resident) * int64_t(sysconf(_SC_PAGESIZE));
}

int64_t peak_resident_bytes() {
  return status_kib("VmHWM:") * 1024;
}
int thread_count() {
  return int(status_kib("Threads:"));
}

int open_descriptors() {
  std::error_code ec;
  int n = 0;
  for (auto it = std::filesystem::directory_iterator("/proc/self/fd", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec))
    ++n;
  return n;
}

}  // namespace hdrcast
