// extremes: black frames, 1e-30, the largest RGBE value, a lone hot pixel, zero mantissas
// with nonzero exponents, subnormal exponents, and alternations of these.
#include <cstring>

#include "generate/procedural_sky.h"
#include "generate/sequence_generator.h"
#include "rgbe/encode.h"

namespace hdrcast {
namespace {

enum class Kind { black, tiny, largest, hot_pixel, zero_mantissa, subnormal, quadrants };

// The order of frames; the sequence repeats it when asked for more.
constexpr Kind kOrder[] = {Kind::black,         Kind::tiny,      Kind::largest, Kind::hot_pixel,
                           Kind::zero_mantissa, Kind::black,     Kind::largest, Kind::black,
                           Kind::largest,       Kind::tiny,      Kind::largest, Kind::tiny,
                           Kind::subnormal,     Kind::hot_pixel, Kind::black,   Kind::quadrants};

void fill(RgbeImage& img, int x0, int y0, int x1, int y1, Kind kind, uint64_t seed) {
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      uint8_t* p = img.row(y) + 4 * x;
      const double h = hash_unit(uint64_t(x), uint64_t(y), seed);
      switch (kind) {
        case Kind::black:
        case Kind::hot_pixel:
          std::memset(p, 0, 4);
          break;
        case Kind::tiny: {
          const float v = float(1e-30 * (0.5 + h));
          float_to_rgbe(v, v * 0.9f, v * 1.1f, p);
          break;
        }
        case Kind::largest:
          std::memset(p, 255, 4);
          break;
        case Kind::zero_mantissa:
          p[0] = p[1] = p[2] = 0;
          p[3] = uint8_t(1 + int(h * 254));
          break;
        case Kind::subnormal:  // exponent bytes 1..9: float subnormals after decoding
          p[0] = uint8_t(128 + int(h * 127));
          p[1] = uint8_t(int(h * 255));
          p[2] = 200;
          p[3] = uint8_t(1 + int(h * 9));
          break;
        case Kind::quadrants:
          break;
      }
    }
}

void render_extremes(const GeneratorRequest& r, int index, RgbeImage& out) {
  out.resize(r.width, r.height);
  out.format = PixelFormat::rgbe;
  const Kind kind = kOrder[size_t(index) % std::size(kOrder)];
  if (kind == Kind::quadrants) {
    const int mx = r.width / 2, my = r.height / 2;
    fill(out, 0, 0, mx, my, Kind::black, r.seed);
    fill(out, mx, 0, r.width, my, Kind::tiny, r.seed);
    fill(out, 0, my, mx, r.height, Kind::largest, r.seed);
    fill(out, mx, my, r.width, r.height, Kind::zero_mantissa, r.seed);
    return;
  }
  fill(out, 0, 0, r.width, r.height, kind, r.seed + uint64_t(index));
  if (kind == Kind::hot_pixel) std::memset(out.row(r.height / 2) + 4 * (r.width / 2), 255, 4);
}

void configure_extremes(const GeneratorRequest&, Scene& s) {
  s.adaptation.mode = AdaptMode::exp;
}

}  // namespace

SequenceGenerator extremes_generator() {
  return {
      "extremes",
      "black, 1e-30, the largest value, a lone hot pixel, zero mantissas, subnormals, alternating",
      64,
      32,
      16,
      30.0,
      false,
      render_extremes,
      configure_extremes};
}

}  // namespace hdrcast
