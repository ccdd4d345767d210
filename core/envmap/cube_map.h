// Environment cube maps: an equirectangular RGBE frame resampled onto six faces of RGBE8
// texels, what a ps_2_0 shader samples, plus the same texels decoded to float for the exact
// mode's bilinear filter. Each face has a one-texel border taken from the source, so
// bilinear taps never cross to another face and the faces meet without seams.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/image.h"
#include "rgbe/kernels.h"

namespace hdrcast {

// Faces in Direct3D / OpenGL order: +X, -X, +Y, -Y, +Z, -Z (y up).
constexpr int kCubeFaces = 6;

struct CubeMap {
  int face = 0;                // texels along a face edge
  int stride = 0;              // face + 2: a face's rows with their border
  std::vector<uint32_t> rgbe;  // kCubeFaces * stride * stride texel words, bytes r, g, b, E
  std::vector<float> linear;   // 3 floats a texel, the same layout; empty unless asked for

  // Word index of texel (tx, ty) of face f; tx and ty run from -1 to face (the border).
  size_t index(int f, int tx, int ty) const {
    return (size_t(f) * size_t(stride) + size_t(ty + 1)) * size_t(stride) + size_t(tx + 1);
  }
};

// The direction (not normalised) through face coordinates (sc, tc), [-1, 1] on the face.
void cube_face_direction(int face, double sc, double tc, double d[3]);
// The face a direction falls on and its coordinates u, v in [0, 1] (the texCUBE rule:
// the largest component picks the face, ties in the order x, y, z).
void cube_face_coords(const double d[3], int& face, double& u, double& v);

// The generators' equirectangular convention (procedural_sky.h): pixel centre (x + 0.5,
// y + 0.5) of a w x h image looks along (sin t cos p, cos t, sin t sin p) with
// t = (y + 0.5) / h * pi from the zenith and p = (x + 0.5) / w * 2 pi.
void equirect_direction(double x, double y, int w, int h, double d[3]);
// The pixel whose area contains direction d (unit length or not).
void equirect_pixel(const double d[3], int w, int h, int& x, int& y);

// Builds cube maps frame after frame: the texel-to-source table is computed once per source
// size and face size, so a frame costs one gather of texel words (and one decode for exact).
class CubeMapBuilder {
 public:
  explicit CubeMapBuilder(const RgbeKernels& kernels) : kernels_(kernels) {}
  // Each texel is the source pixel its centre direction falls in, copied bit for bit (no
  // re-encoding). XYZE sources are converted to RGB first. `linear` also decodes every
  // texel with `decode` (the exact mode).
  void build(const RgbeImage& env, int face, const RgbeToFloatParams& decode, bool linear,
             CubeMap& out);

 private:
  const RgbeKernels& kernels_;
  std::vector<uint32_t> table_;  // source pixel of each texel
  int table_width_ = 0, table_height_ = 0, table_face_ = 0;
  RgbeImage rgb_;  // an XYZE source converted
  FloatImage scratch_;
};

}  // namespace hdrcast
