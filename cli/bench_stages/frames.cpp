// Builds the shared benchmark frame.
#include "bench_stages/frames.h"

#include "generate/procedural_sky.h"
#include "rgbe/encode.h"

namespace hdrcast {

const BenchFrame& bench_frame_1080p() {
  static const BenchFrame frame = [] {
    BenchFrame f;
    f.name = "sky-1920x1080";
    FloatImage sky;
    SkyParams p;
    p.sun_elevation_deg = 30;
    p.sun_radius_deg = 1.0;
    render_sky(p, 1920, 1080, sky);
    encode_rgbe_image(sky, f.rgbe);
    f.decode = rgbe_float_params(RgbeHeader{}, {});
    rgbe_image_to_float(f.rgbe, f.decode, rgbe_kernels(KernelIsa::scalar), f.rgb);
    return f;
  }();
  return frame;
}

}  // namespace hdrcast
