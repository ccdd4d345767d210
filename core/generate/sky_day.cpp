// sky-day: an equirectangular sky whose sun climbs from dawn to noon over the sequence.
#include <algorithm>

#include "generate/procedural_sky.h"
#include "generate/sequence_generator.h"
#include "rgbe/encode.h"

namespace hdrcast {
namespace {

void render_sky_day(const GeneratorRequest& r, int index, RgbeImage& out) {
  SkyParams p;
  const double t = r.frames > 1 ? double(index) / (r.frames - 1) : 1.0;
  p.sun_elevation_deg = -4 + 84 * t;  // dawn (just below the horizon) to near noon
  p.seed = r.seed;
  p.sun_radius_deg = std::max(0.27, 1.5 * 180.0 / r.height);  // a few pixels at any size
  FloatImage sky;
  render_sky(p, r.width, r.height, sky);
  encode_rgbe_image(sky, out);
}

void configure_sky_day(const GeneratorRequest&, Scene& s) {
  s.adaptation.mode = AdaptMode::exp;
  s.tonemap.white = 4.0;
}

}  // namespace

SequenceGenerator sky_day_generator() {
  return {"sky-day",
          "equirectangular sky, sun climbing from dawn to noon; direct view or environment",
          512,
          256,
          120,
          30.0,
          false,
          render_sky_day,
          configure_sky_day};
}

}  // namespace hdrcast
