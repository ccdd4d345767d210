// shrink_jpeg: decompress scaled to RGB, compress 4:2:0.
#include "channels/thumbnail.h"

#include <fmt/format.h>
#include <turbojpeg.h>

#include <memory>

namespace hdrcast {

Result<std::vector<uint8_t>> shrink_jpeg(std::span<const uint8_t> jpeg, int max_width,
                                         int quality) {
  auto fail = [](const char* what, tjhandle h) {
    return Error{ErrorCode::corrupt, fmt::format("thumbnail: {}: {}", what, tjGetErrorStr2(h))};
  };
  std::unique_ptr<void, int (*)(tjhandle)> d(tjInitDecompress(), tjDestroy);
  int w = 0, h = 0, sub = 0, colorspace = 0;
  if (!d || tjDecompressHeader3(d.get(), jpeg.data(), jpeg.size(), &w, &h, &sub, &colorspace) != 0)
    return fail("not a JPEG", d.get());
  if (w <= max_width) return std::vector<uint8_t>(jpeg.begin(), jpeg.end());
  int count = 0;
  const tjscalingfactor* factors = tjGetScalingFactors(&count);
  tjscalingfactor best{1, 8};
  for (int i = 0; i < count; ++i) {
    const tjscalingfactor f = factors[i];
    if (f.num > f.denom || TJSCALED(w, f) > max_width) continue;
    if (f.num * best.denom > best.num * f.denom) best = f;
  }
  const int sw = TJSCALED(w, best), sh = TJSCALED(h, best);
  std::vector<uint8_t> rgb(size_t(sw) * size_t(sh) * 3);
  if (tjDecompress2(d.get(), jpeg.data(), jpeg.size(), rgb.data(), sw, 0, sh, TJPF_RGB, 0) != 0)
    return fail("decode", d.get());
  std::unique_ptr<void, int (*)(tjhandle)> c(tjInitCompress(), tjDestroy);
  unsigned char* out = nullptr;
  unsigned long size = 0;
  if (!c || tjCompress2(c.get(), rgb.data(), sw, 0, sh, TJPF_RGB, &out, &size, TJSAMP_420, quality,
                        0) != 0) {
    tjFree(out);
    return fail("encode", c.get());
  }
  std::vector<uint8_t> result(out, out + size);
  tjFree(out);
  return result;
}

}  // namespace hdrcast
