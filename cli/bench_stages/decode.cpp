// Decode measurements: every kernel and output of ours, the peers, and memcpy of the same bytes.
#include "bench_stages/decode.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "base/file_bytes.h"
#include "bench_stages/peers.h"
#include "generate/procedural_sky.h"
#include "image_io/float_image_io.h"
#include "rgbe/decoder.h"
#include "rgbe/writer.h"

namespace hdrcast {
namespace {

// The double-precision reference of the stage: the exact value of each channel.
double reference_value(int m, int e, RgbeConvention c, double scale) {
  if (e == 0) return 0;
  const double mantissa = c == RgbeConvention::radiance ? m + 0.5 : m;
  return std::ldexp(mantissa / 256.0, e - 128) * scale;
}

// Largest relative error of `out` against the reference of convention `c`; 1 where the
// reference is 0 and the value is not.
double max_rel_error(const RgbeImage& rgbe, const RgbeHeader& h, const FloatImage& out,
                     RgbeConvention c) {
  double worst = 0;
  for (size_t i = 0; i < rgbe.pixel_count(); ++i) {
    const uint8_t* p = &rgbe.bytes[4 * i];
    for (int k = 0; k < 3; ++k) {
      const double ref = reference_value(p[k], p[3], c, 1.0 / (h.exposure * h.color_correction[k]));
      const double v = out.rgb[3 * i + k];
      const double err = ref == 0 ? (v == 0 ? 0 : 1) : std::abs(v - ref) / ref;
      worst = std::max(worst, err);
    }
  }
  return worst;
}

std::string tmpfs_path(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
  return (dir / fmt::format("hdrcast-bench-{}-{}.hdr", ::getpid(), name)).string();
}

// A frame's bytes from a page-cached file to the decoder, three ways, each decoded to RGBE by
// the best kernels: read() into the decoder's reused buffer (what the pipeline does); mmap with
// MAP_POPULATE; mmap faulted in as the decoder goes. On tmpfs and in the temporary folder.
template <class MakeRow>
void add_file_access_rows(const DecodeBenchInput& in, const RgbeImage& expected,
                          const DecodeBenchSettings& settings, std::vector<BenchRow>& rows,
                          MakeRow row) {
  const KernelIsa isa = best_kernel_isa();
  RgbeDecoder decoder(rgbe_kernels(isa));
  RgbeImage out;
  const std::filesystem::path tmp = std::filesystem::temp_directory_path();
  for (const auto& [where, dir] :
       {std::pair<std::string, std::filesystem::path>{"tmpfs", "/dev/shm"}, {"tmp", tmp}}) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) continue;
    std::string safe = in.name;  // a FILE argument's path, made a file name
    std::replace(safe.begin(), safe.end(), '/', '_');
    // Copies enough for 128 MiB (at least 4): each call takes the next, so the page cache's
    // pages come from memory, not from a cache that held the last call's, as a sequence's do.
    const size_t copies =
        std::clamp<size_t>((size_t(128) << 20) / std::max<size_t>(in.bytes.size(), 1), 4, 64);
    std::vector<std::string> paths;
    for (size_t i = 0; i < copies; ++i) {
      paths.push_back(
          (dir / fmt::format("hdrcast-bench-{}-{}-access-{}.hdr", ::getpid(), safe, i)).string());
      if (!write_file_bytes(paths.back(), in.bytes)) {
        paths.pop_back();
        break;
      }
    }
    if (paths.size() < copies) {
      for (const std::string& p : paths) std::filesystem::remove(p, ec);
      continue;
    }
    size_t next = 0;
    const auto take = [&] { return paths[next++ % paths.size()]; };
    const auto mapped = [&](bool populate) {
      const std::string path = take();
      const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0) return;
      struct stat st {};
      ::fstat(fd, &st);
      void* p = ::mmap(nullptr, size_t(st.st_size), PROT_READ,
                       MAP_PRIVATE | (populate ? MAP_POPULATE : 0), fd, 0);
      ::close(fd);
      if (p == MAP_FAILED) return;
      (void)decoder.decode(
          std::span<const uint8_t>(static_cast<const uint8_t*>(p), size_t(st.st_size)), path, out);
      ::munmap(p, size_t(st.st_size));
    };
    const double read_ms =
        median_ms([&] { (void)decoder.decode_file(take(), out); }, 7, settings.min_seconds);
    const bool read_ok = out.bytes == expected.bytes;
    const double populate_ms = median_ms([&] { mapped(true); }, 7, settings.min_seconds);
    const double lazy_ms = median_ms([&] { mapped(false); }, 7, settings.min_seconds);
    for (const auto& [name, ms] :
         {std::pair{"read", read_ms}, std::pair{"mmap-populate", populate_ms},
          std::pair{"mmap-lazy", lazy_ms}}) {
      BenchRow r = row(fmt::format("{}-{}-{}", where, name, to_string(isa)), "rgbe", ms);
      r.error = read_ok ? 0.0 : 1.0;
      r.error_kind = "bytes_differ";
      r.extra["x_read"] = read_ms / ms;  // above 1: faster than read()
      r.extra["files"] = paths.size();
      r.extra["note"] = "file to RGBE, a different page-cached file each time";
      rows.push_back(r);
    }
    for (const std::string& p : paths) std::filesystem::remove(p, ec);
  }
}

}  // namespace

std::vector<DecodeBenchInput> default_decode_inputs() {
  std::vector<DecodeBenchInput> inputs;
  struct Spec {
    int w, h;
    bool flat;
  };
  for (Spec s : {Spec{1024, 768, false}, Spec{1920, 1080, false}, Spec{3840, 2160, false},
                 Spec{1920, 1080, true}}) {
    FloatImage sky;
    SkyParams params;
    params.sun_elevation_deg = 30;
    render_sky(params, s.w, s.h, sky);
    RgbeWriteOptions options;
    options.force_flat = s.flat;
    DecodeBenchInput in;
    in.name = fmt::format("sky-{}-{}x{}", s.flat ? "flat" : "rle", s.w, s.h);
    write_rgbe(sky, options, in.bytes);
    inputs.push_back(std::move(in));
  }
  return inputs;
}

std::vector<BenchRow> bench_decode(const std::vector<DecodeBenchInput>& inputs,
                                   const DecodeBenchSettings& settings) {
  std::vector<BenchRow> rows;
  for (const DecodeBenchInput& in : inputs) {
    RgbeDecoder reference_decoder(rgbe_kernels(KernelIsa::scalar));
    RgbeImage rgbe;
    ScanlineCounts counts;
    auto header = reference_decoder.decode(in.bytes, in.name, rgbe, &counts);
    if (!header) {
      fmt::print(stderr, "hdrcast bench: {}\n", header.error().message);
      continue;
    }
    const int w = header->width, h = header->height;
    auto row = [&](std::string method, std::string output, double ms) {
      BenchRow r =
          BenchRow::make("decode", std::move(method), std::move(output), in.name, w, h, ms);
      r.extra["file_bytes"] = in.bytes.size();
      r.extra["scanlines"] = {{"rle", counts.rle},
                              {"flat", counts.flat},
                              {"old_rle", counts.old_rle},
                              {"literal_markers", counts.literal_markers}};
      return r;
    };
    auto float_row = [&](std::string method, double ms, const FloatImage& out, RgbeConvention own) {
      BenchRow r = row(std::move(method), "float", ms);
      r.error = max_rel_error(rgbe, *header, out, RgbeConvention::radiance);
      r.extra["convention"] = std::string(to_string(own));
      r.extra["error_own_convention"] = max_rel_error(rgbe, *header, out, own);
      return r;
    };

    // memcpy of the output bytes: the bandwidth floor on this machine, now.
    {
      std::vector<uint8_t> a(rgbe.bytes.size()), b(rgbe.bytes.size());
      std::memcpy(a.data(), rgbe.bytes.data(), a.size());
      rows.push_back(row(
          "memcpy", "rgbe",
          median_ms([&] { std::memcpy(b.data(), a.data(), a.size()); }, 7, settings.min_seconds)));
      std::vector<float> fa(rgbe.pixel_count() * 3, 1.0f), fb(fa.size());
      rows.push_back(
          row("memcpy", "float",
              median_ms([&] { std::memcpy(fb.data(), fa.data(), fa.size() * sizeof(float)); }, 7,
                        settings.min_seconds)));
    }
    for (KernelIsa isa : supported_kernel_isas()) {
      RgbeDecoder decoder(rgbe_kernels(isa));
      RgbeImage out_rgbe;
      const double ms_rgbe = median_ms([&] { (void)decoder.decode(in.bytes, in.name, out_rgbe); },
                                       7, settings.min_seconds);
      BenchRow r = row(std::string(to_string(isa)), "rgbe", ms_rgbe);
      r.error = out_rgbe.bytes == rgbe.bytes ? 0.0 : 1.0;
      r.error_kind = "bytes_differ";
      rows.push_back(r);
      for (RgbeConvention c : {RgbeConvention::radiance, RgbeConvention::rgbe}) {
        FloatImage out;
        FloatDecodeOptions options;
        options.convention = c;
        const double ms = median_ms([&] { (void)decoder.decode(in.bytes, in.name, out, options); },
                                    7, settings.min_seconds);
        const std::string method = c == RgbeConvention::radiance
                                       ? std::string(to_string(isa))
                                       : fmt::format("{}-rgbe-convention", to_string(isa));
        rows.push_back(float_row(method, ms, out, c));
      }
    }
    add_file_access_rows(in, rgbe, settings, rows, row);
    if (!settings.peers) continue;
    FloatImage stb_out;
    if (stb_image_decode(in.bytes.data(), in.bytes.size(), &stb_out)) {
      const double ms =
          median_ms([&] { stb_image_decode(in.bytes.data(), in.bytes.size(), nullptr); }, 7,
                    settings.min_seconds);
      rows.push_back(float_row("stb_image", ms, stb_out, RgbeConvention::rgbe));
    }
    // OpenImageIO reads from a file: put it in tmpfs so the read is a page-cache copy.
    const std::string path = tmpfs_path(in.name);
    if (write_file_bytes(path, in.bytes)) {
      FloatImage oiio_out;
      if (read_float_image(path, oiio_out)) {
        const double ms =
            median_ms([&] { (void)read_float_image(path, oiio_out); }, 7, settings.min_seconds);
        BenchRow r = float_row("openimageio", ms, oiio_out, RgbeConvention::rgbe);
        r.extra["version"] = openimageio_version();
        rows.push_back(r);
      }
      std::filesystem::remove(path);
    }
  }
  add_speedups(rows, {"stb_image", "openimageio"});
  return rows;
}

}  // namespace hdrcast
