// CPU feature detection and the HDRCAST_KERNEL override.
#include "base/kernel_isa.h"

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>

namespace hdrcast {

namespace {
constexpr KernelIsa kAllIsas[] = {KernelIsa::scalar, KernelIsa::sse2, KernelIsa::avx2,
                                  KernelIsa::avx512};
}  // namespace

std::string_view to_string(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::scalar:
      return "scalar";
    case KernelIsa::sse2:
      return "sse2";
    case KernelIsa::avx2:
      return "avx2";
    case KernelIsa::avx512:
      return "avx512";
  }
  return "unknown";
}

std::optional<KernelIsa> kernel_isa_from_string(std::string_view name) {
  for (KernelIsa isa : kAllIsas)
    if (name == to_string(isa)) return isa;
  return std::nullopt;
}

bool cpu_supports(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::scalar:
      return true;
    case KernelIsa::sse2:
      return __builtin_cpu_supports("sse2");
    case KernelIsa::avx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case KernelIsa::avx512:  // libgcc also checks that the OS saves the ZMM and mask state
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512dq");
  }
  return false;
}

std::vector<KernelIsa> supported_kernel_isas() {
  std::vector<KernelIsa> out;
  for (KernelIsa isa : kAllIsas)
    if (cpu_supports(isa)) out.push_back(isa);
  return out;
}

KernelIsa best_kernel_isa() {
  return supported_kernel_isas().back();
}

Result<KernelIsa> resolve_kernel_isa(std::string_view name) {
  if (name.empty() || name == "auto") return best_kernel_isa();
  auto isa = kernel_isa_from_string(name);
  if (!isa)
    return Error{ErrorCode::usage,
                 fmt::format("kernel '{}' is not one of auto, scalar, sse2, avx2, avx512", name)};
  if (!cpu_supports(*isa))
    return Error{ErrorCode::unsupported,
                 fmt::format("kernel '{}' is not supported by this CPU", name)};
  return *isa;
}

Result<KernelIsa> default_kernel_isa() {
  const char* env = std::getenv("HDRCAST_KERNEL");
  if (env == nullptr) return best_kernel_isa();
  auto r = resolve_kernel_isa(env);
  if (!r) return Error{r.error().code, "HDRCAST_KERNEL: " + r.error().message};
  return r;
}

std::string cpu_description() {
  // One pass over /proc/cpuinfo: the first "model name", "cpu family" and "model" lines (the
  // key before the colon matched whole, so "model" is not "model name").
  std::ifstream in("/proc/cpuinfo");
  std::string name, family, model, line;
  while (std::getline(in, line) && (name.empty() || family.empty() || model.empty())) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string_view key =
        std::string_view(line).substr(0, line.find_last_not_of(" \t", colon - 1) + 1);
    const size_t start = line.find_first_not_of(' ', colon + 1);
    const std::string value = start == std::string::npos ? "" : line.substr(start);
    std::string* field = key == "model name"   ? &name
                         : key == "cpu family" ? &family
                         : key == "model"      ? &model
                                               : nullptr;
    if (field && field->empty()) *field = value;
  }
  return fmt::format("{} (family {}, model {})", name.empty() ? "unknown CPU" : name, family,
                     model);
}

}  // namespace hdrcast
