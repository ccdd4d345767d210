// orbit: one environment frame and a camera orbiting a mirror sphere (view "envmap"): the
// pipeline decodes once and renders every frame.
#include "generate/procedural_sky.h"
#include "generate/sequence_generator.h"
#include "rgbe/encode.h"

namespace hdrcast {
namespace {

void render_orbit(const GeneratorRequest& r, int, RgbeImage& out) {
  if (r.source) {  // a real environment (--from)
    encode_rgbe_image(*r.source, out);
    return;
  }
  SkyParams p;
  p.sun_elevation_deg = 35;
  p.seed = r.seed;
  p.sun_radius_deg = std::max(0.27, 1.5 * 180.0 / r.height);
  FloatImage sky;
  render_sky(p, r.width, r.height, sky);
  encode_rgbe_image(sky, out);
}

void configure_orbit(const GeneratorRequest&, Scene& s) {
  s.view = ViewKind::envmap;
  s.adaptation.mode = AdaptMode::exp;
  s.envmap.object.shape = ShapeKind::sphere;
  s.envmap.object.reflectivity = 1.0;  // a mirror sphere
  s.envmap.camera.degrees_per_second = 24;
  s.envmap.camera.elevation_deg = 10;
  s.envmap.face_size = 256;
}

}  // namespace

SequenceGenerator orbit_generator() {
  return {"orbit",
          "one environment frame (procedural or --from) and a camera orbiting a mirror sphere",
          1024,
          512,
          1,
          30.0,
          true,
          render_orbit,
          configure_orbit};
}

}  // namespace hdrcast
