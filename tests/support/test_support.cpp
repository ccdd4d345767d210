// Implementation of the shared test helpers.
#include "support/test_support.h"

#include <sys/wait.h>
#include <turbojpeg.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "base/kernel_isa.h"
#include "rgbe/writer.h"

namespace hdrcast::test {

const RgbeKernels* kernels_under_test() {
  const char* env = std::getenv("HDRCAST_KERNEL");
  if (env == nullptr) return &rgbe_kernels(best_kernel_isa());
  auto isa = kernel_isa_from_string(env);
  if (!isa || !cpu_supports(*isa)) return nullptr;
  return &rgbe_kernels(*isa);
}

RgbeImage random_rgbe_image(int width, int height, uint32_t seed, PixelFormat f) {
  std::mt19937 rng(seed);
  RgbeImage img;
  img.resize(width, height);
  img.format = f;
  for (int c = 0; c < 4; ++c) {
    // Each channel alternates runs (1..300 long, so some pass 127) and literals.
    size_t i = 0;
    const size_t n = img.pixel_count();
    while (i < n) {
      const size_t len = 1 + rng() % (rng() % 4 == 0 ? 300 : 6);
      const bool run = rng() % 2 == 0;
      const uint8_t v = uint8_t(rng());
      for (size_t k = 0; k < len && i < n; ++k, ++i)
        img.bytes[4 * i + c] = run ? v : uint8_t(rng());
    }
  }
  return img;
}

FloatImage random_float_image(int width, int height, uint32_t seed, double log2_min,
                              double log2_max) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> exponent(log2_min, log2_max), unit(0.0, 1.0);
  FloatImage img;
  img.resize(width, height);
  for (size_t i = 0; i < img.pixel_count(); ++i) {
    const double level = std::exp2(exponent(rng));
    for (int c = 0; c < 3; ++c) img.rgb[3 * i + c] = float(level * (0.05 + unit(rng)));
  }
  return img;
}

std::vector<uint8_t> make_file(const std::vector<std::string>& header_lines,
                               const std::string& resolution, const std::vector<uint8_t>& data) {
  std::string head = "#?RADIANCE\n";
  for (const auto& l : header_lines) head += l + "\n";
  head += "\n" + resolution + "\n";
  std::vector<uint8_t> out(head.begin(), head.end());
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

std::span<const uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

std::vector<uint8_t> decode_jpeg_rgb(std::span<const uint8_t> jpeg, int& w, int& h, int* sub) {
  tjhandle tj = tjInitDecompress();
  int subsampling = 0, colourspace = 0;
  std::vector<uint8_t> rgb;
  if (tjDecompressHeader3(tj, jpeg.data(), (unsigned long)jpeg.size(), &w, &h, &subsampling,
                          &colourspace) == 0) {
    rgb.resize(size_t(w) * size_t(h) * 3);
    if (tjDecompress2(tj, jpeg.data(), (unsigned long)jpeg.size(), rgb.data(), w, 0, h, TJPF_RGB,
                      0) != 0)
      rgb.clear();
  }
  tjDestroy(tj);
  if (sub) *sub = subsampling;
  return rgb;
}

std::string data_dir() {
  return HDRCAST_TEST_DATA_DIR;
}

bool write_random_sequence(const std::string& dir, int w, int h, int count) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  for (int i = 0; i < count; ++i) {
    char name[24];  // room for any int: no truncation warning
    std::snprintf(name, sizeof name, "/%04d.hdr", i);
    if (!write_rgbe_file(dir + name, random_rgbe_image(w, h, uint32_t(i)), {}).ok()) return false;
  }
  return true;
}

std::string temp_path(const std::string& name) {
  // One folder per process, made fresh by mkdtemp: a process id alone is reused once the
  // build's thousands of processes wrap the id space, and a folder an earlier test left
  // behind would then hand the next one its old files. Kept alive to the end on purpose
  // (never destroyed) so the exit handler can remove it; only the process that made it
  // does (a forked child exiting must not).
  static const std::filesystem::path* const dir = [] {
    std::string pattern = (std::filesystem::temp_directory_path() /
                           ("hdrcast-test-" + std::to_string(::getpid()) + "-XXXXXX"))
                              .string();
    if (::mkdtemp(pattern.data()) == nullptr) std::abort();
    static const pid_t owner = ::getpid();
    auto* made = new std::filesystem::path(pattern);
    std::atexit([] {
      std::error_code ec;
      if (::getpid() == owner) std::filesystem::remove_all(*dir, ec);
    });
    return made;
  }();
  return (*dir / name).string();
}

std::string read_file_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return {};
  // Read to the end rather than by the size: files under /proc say they are empty.
  std::string text;
  char chunk[4096];
  while (f.read(chunk, sizeof chunk) || f.gcount() > 0) text.append(chunk, size_t(f.gcount()));
  return text;
}

CommandRun run_hdrcast_command(const std::string& args, const std::string& env) {
  const std::string out = temp_path("command.out"), err = temp_path("command.err");
  const std::string cmd = env + " " + HDRCAST_EXE + " " + args + " >" + out + " 2>" + err;
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file_text(out), read_file_text(err)};
}

}  // namespace hdrcast::test
