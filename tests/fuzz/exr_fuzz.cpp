// libFuzzer target `exr`: the OpenEXR frame reader (our module: the header check, the chunk
// reader with libdeflate, OpenEXR's own APIs underneath) on arbitrary bytes as a .exr file. A
// bad file must be an error naming it, never a crash, a hang or a large allocation; a good one
// a whole picture within the limit.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "image_io/float_image_io.h"

using namespace hdrcast;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/hdrcast-fuzz-exr-" + std::to_string(::getpid()) + ".exr";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  FloatReadOptions options;
  options.max_pixels = size_t(1) << 20;
  options.layer = size % 2 ? "" : "ViewLayer.Combined";
  FloatImage image;
  const auto r = read_float_frame(path, options, image);
  if (r.ok()) {
    if (image.width <= 0 || image.height <= 0) __builtin_trap();
    if (image.pixel_count() > options.max_pixels) __builtin_trap();
    if (image.rgb.size() != image.pixel_count() * 3) __builtin_trap();
  } else if (r.error().message.find(path) == std::string::npos) {
    __builtin_trap();  // every error names the file
  }
  return 0;
}
