// Helpers shared by the tests: seeded content, hand-built RGBE files, the kernel under test.
#pragma once

#include <cstdint>
#include <ostream>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "base/image.h"
#include "rgbe/kernels.h"

namespace hdrcast {
// Test names and failure messages say "avx2", not a byte dump.
inline void PrintTo(KernelIsa isa, std::ostream* os) {
  *os << to_string(isa);
}
}  // namespace hdrcast

namespace hdrcast::test {

// The kernels the kernel families' suites use: HDRCAST_KERNEL if set (ctest runs the suites once
// per ISA), else the best. Skips the calling test when the CPU lacks the forced ISA.
const RgbeKernels* kernels_under_test();
#define HDRCAST_KERNELS_OR_SKIP(var)                                         \
  const ::hdrcast::RgbeKernels* var = ::hdrcast::test::kernels_under_test(); \
  if (var == nullptr) GTEST_SKIP() << "HDRCAST_KERNEL names an ISA this CPU lacks"

// Pixels with long runs, short literals and random bytes in every channel (seeded).
RgbeImage random_rgbe_image(int width, int height, uint32_t seed,
                            PixelFormat f = PixelFormat::rgbe);
// Random float RGB over a wide range of magnitudes (seeded).
FloatImage random_float_image(int width, int height, uint32_t seed, double log2_min = -20,
                              double log2_max = 20);

// A file: "#?RADIANCE\n" + header lines + "\n" + resolution line + "\n" + data.
std::vector<uint8_t> make_file(const std::vector<std::string>& header_lines,
                               const std::string& resolution, const std::vector<uint8_t>& data);

// A folder of `count` random frames of w x h, 0000.hdr upwards (false if a write failed).
bool write_random_sequence(const std::string& dir, int w, int h, int count);

// A string's bytes (a file read with read_file_text, a response body) as a span.
std::span<const uint8_t> bytes_of(const std::string& s);
// TurboJPEG's RGB decode of `jpeg`: empty unless it decodes whole; its size in w and h (from
// the header), its chroma subsampling (TJSAMP_*) in *sub when given.
std::vector<uint8_t> decode_jpeg_rgb(std::span<const uint8_t> jpeg, int& w, int& h,
                                     int* sub = nullptr);

// `hdrcast ARGS` run to its end (with `env` before it, e.g. "HDRCAST_KERNEL=sse2"): its exit
// status (-1 if it did not exit) and what it printed.
struct CommandRun {
  int code;
  std::string out, err;
};
CommandRun run_hdrcast_command(const std::string& args, const std::string& env = "");

std::string data_dir();                               // tests/data in the source tree
std::string read_file_text(const std::string& path);  // the whole file, empty if unreadable
std::string temp_path(const std::string& name);       // a fresh path in a per-process folder

}  // namespace hdrcast::test
