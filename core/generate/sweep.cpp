// sweep: a slow exposure sweep over one picture (--from a real HDRI, or the procedural sky),
// eight stops either way (or --stops): the key spans 2^16.
#include <cmath>
#include <numbers>

#include "generate/procedural_sky.h"
#include "generate/sequence_generator.h"
#include "rgbe/encode.h"

namespace hdrcast {
namespace {

void render_sweep(const GeneratorRequest& r, int index, RgbeImage& out) {
  FloatImage base;
  if (r.source) {
    base = *r.source;
  } else {
    SkyParams p;
    p.seed = r.seed;
    p.sun_radius_deg = std::max(0.27, 1.5 * 180.0 / r.height);
    render_sky(p, r.width, r.height, base);
  }
  const double stops =
      (r.stops > 0 ? r.stops : 8) * std::sin(2 * std::numbers::pi * index / r.frames);
  encode_rgbe_image(base, out, std::exp2(stops));
}

void configure_sweep(const GeneratorRequest&, Scene& s) {
  s.adaptation.mode = AdaptMode::exp;
}

}  // namespace

SequenceGenerator sweep_generator() {
  return {
      "sweep",
      "a slow exposure sweep, eight stops (or --stops) up and down, over --from FILE or the sky",
      512,
      256,
      240,
      30.0,
      true,
      render_sweep,
      configure_sweep};
}

}  // namespace hdrcast
