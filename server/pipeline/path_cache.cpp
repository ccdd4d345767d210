// The on-disk cache of measured path choices: one JSON file of entries keyed by machine class.
#include "pipeline/path_cache.h"

#include <fmt/format.h>
#include <link.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

namespace hdrcast {
namespace {

constexpr int kFormat = 1;

// The GNU build ID of the executable (the first object dl_iterate_phdr lists), in hex.
std::string executable_build_id() {
  std::string id;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) -> int {
        auto& out = *static_cast<std::string*>(data);
        for (int i = 0; i < info->dlpi_phnum; ++i) {
          const ElfW(Phdr)& ph = info->dlpi_phdr[i];
          if (ph.p_type != PT_NOTE) continue;
          const auto* p = reinterpret_cast<const uint8_t*>(info->dlpi_addr + ph.p_vaddr);
          const uint8_t* end = p + ph.p_memsz;
          while (p + sizeof(ElfW(Nhdr)) <= end) {
            ElfW(Nhdr) n;
            std::memcpy(&n, p, sizeof n);
            const uint8_t* name = p + sizeof n;
            const uint8_t* desc = name + ((n.n_namesz + 3) & ~3u);
            const uint8_t* next = desc + ((n.n_descsz + 3) & ~3u);
            if (next > end) break;
            if (n.n_type == NT_GNU_BUILD_ID && n.n_namesz == 4 && std::memcmp(name, "GNU", 4) == 0)
              for (uint32_t k = 0; k < n.n_descsz; ++k) out += fmt::format("{:02x}", desc[k]);
            p = next;
          }
        }
        return 1;  // the executable only
      },
      &id);
  return id.empty() ? "unknown" : id;
}

nlohmann::json to_json(const PathChoice& c, const std::string& measured) {
  return {{"tone_path", std::string(to_string(c.tone))},
          {"rgbe_frames", c.rgbe_frames},
          {"fused_ms", c.fused_ms},
          {"rgbx_ms", c.rgbx_ms},
          {"turbojpeg_ms", c.turbojpeg_ms},
          {"rgbe_frame_ms", c.rgbe_frame_ms},
          {"float_frame_ms", c.float_frame_ms},
          {"why", c.why},
          {"measured", measured}};
}

std::optional<PathChoice> from_json(const nlohmann::json& j) {
  if (!j.is_object()) return std::nullopt;
  PathChoice c;
  const std::string tone = j.value("tone_path", "");
  if (tone == to_string(TonePath::fused_yuv))
    c.tone = TonePath::fused_yuv;
  else if (tone == to_string(TonePath::rgbx_turbojpeg))
    c.tone = TonePath::rgbx_turbojpeg;
  else
    return std::nullopt;
  const auto number = [&](const char* name, double& out) {
    const auto it = j.find(name);
    if (it == j.end() || !it->is_number()) return false;
    out = it->get<double>();
    return std::isfinite(out) && out >= 0;
  };
  const auto flag = j.find("rgbe_frames");
  if (flag == j.end() || !flag->is_boolean()) return std::nullopt;
  c.rgbe_frames = flag->get<bool>();
  if (!number("fused_ms", c.fused_ms) || !number("rgbx_ms", c.rgbx_ms) ||
      !number("turbojpeg_ms", c.turbojpeg_ms) || !number("rgbe_frame_ms", c.rgbe_frame_ms) ||
      !number("float_frame_ms", c.float_frame_ms))
    return std::nullopt;
  const auto why = j.find("why");
  if (why == j.end() || !why->is_string()) return std::nullopt;
  c.why =
      fmt::format("{} (measured {}, cached)", why->get<std::string>(), j.value("measured", "?"));
  return c;
}

nlohmann::json read_cache(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return nlohmann::json::object();
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || j.value("format", 0) != kFormat || !j.contains("machines") ||
      !j["machines"].is_object())
    return nlohmann::json::object();
  return j;
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

std::optional<std::string> path_cache_dir() {
  if (const char* d = std::getenv("HDRCAST_CACHE_DIR")) {
    if (*d == '\0') return std::nullopt;
    return std::string(d);
  }
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x == '/')
    return std::string(x) + "/hdrcast";
  if (const char* h = std::getenv("HOME"); h && *h == '/')
    return std::string(h) + "/.cache/hdrcast";
  return std::nullopt;
}

std::string machine_class_key(KernelIsa isa) {
  // The machine and the build do not change while the process runs: read them once.
  static const std::string cpu = cpu_description(), build = executable_build_id();
  static const unsigned threads = std::thread::hardware_concurrency();
  return fmt::format("{} | {} threads | {} | build {}", cpu, threads, to_string(isa), build);
}

std::optional<PathChoice> load_cached_paths(const std::string& dir, const std::string& key) {
  const nlohmann::json j = read_cache(std::filesystem::path(dir) / "paths.json");
  if (!j.contains("machines")) return std::nullopt;
  const auto it = j["machines"].find(key);
  if (it == j["machines"].end()) return std::nullopt;
  return from_json(*it);
}

bool store_cached_paths(const std::string& dir, const std::string& key, const PathChoice& c) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path file = fs::path(dir) / "paths.json";
  nlohmann::json j = read_cache(file);
  if (!j.contains("machines")) j = {{"format", kFormat}, {"machines", nlohmann::json::object()}};
  nlohmann::json& machines = j["machines"];
  machines[key] = to_json(c, utc_now());
  while (int(machines.size()) > kMaxCachedMachines) {  // drop the oldest other measurement
    auto oldest = machines.end();
    for (auto it = machines.begin(); it != machines.end(); ++it)
      if (it.key() != key &&
          (oldest == machines.end() || it->value("measured", "") < oldest->value("measured", "")))
        oldest = it;
    machines.erase(oldest);
  }
  // A name of this process's own, so writers on the same folder never share a temporary.
  const fs::path tmp = fs::path(dir) / fmt::format("paths.json.{}.tmp", ::getpid());
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) return false;
    out << j.dump(1) << '\n';
    if (!out.flush()) {
      fs::remove(tmp, ec);
      return false;
    }
  }
  std::error_code renamed;
  fs::rename(tmp, file, renamed);
  if (renamed) fs::remove(tmp, ec);
  return !renamed;
}

}  // namespace hdrcast
