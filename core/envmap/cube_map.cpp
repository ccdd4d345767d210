// Cube map construction: the face geometry, the equirectangular mapping and the texel table.
#include "envmap/cube_map.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "rgbe/decoder.h"
#include "rgbe/encode.h"

namespace hdrcast {

void cube_face_direction(int face, double sc, double tc, double d[3]) {
  switch (face) {
    case 0:
      d[0] = 1, d[1] = -tc, d[2] = -sc;
      break;
    case 1:
      d[0] = -1, d[1] = -tc, d[2] = sc;
      break;
    case 2:
      d[0] = sc, d[1] = 1, d[2] = tc;
      break;
    case 3:
      d[0] = sc, d[1] = -1, d[2] = -tc;
      break;
    case 4:
      d[0] = sc, d[1] = -tc, d[2] = 1;
      break;
    default:
      d[0] = -sc, d[1] = -tc, d[2] = -1;
      break;
  }
}

void cube_face_coords(const double d[3], int& face, double& u, double& v) {
  const double ax = std::fabs(d[0]), ay = std::fabs(d[1]), az = std::fabs(d[2]);
  double ma, sc, tc;
  if (ax >= ay && ax >= az) {
    face = d[0] >= 0 ? 0 : 1;
    ma = ax, sc = d[0] >= 0 ? -d[2] : d[2], tc = -d[1];
  } else if (ay >= az) {
    face = d[1] >= 0 ? 2 : 3;
    ma = ay, sc = d[0], tc = d[1] >= 0 ? d[2] : -d[2];
  } else {
    face = d[2] >= 0 ? 4 : 5;
    ma = az, sc = d[2] >= 0 ? d[0] : -d[0], tc = -d[1];
  }
  u = 0.5 * (sc / ma + 1);
  v = 0.5 * (tc / ma + 1);
}

void equirect_direction(double x, double y, int w, int h, double d[3]) {
  constexpr double pi = std::numbers::pi;
  const double theta = (y + 0.5) / h * pi, phi = (x + 0.5) / w * 2 * pi;
  d[0] = std::sin(theta) * std::cos(phi);
  d[1] = std::cos(theta);
  d[2] = std::sin(theta) * std::sin(phi);
}

void equirect_pixel(const double d[3], int w, int h, int& x, int& y) {
  constexpr double pi = std::numbers::pi;
  const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  const double theta = std::acos(std::clamp(d[1] / len, -1.0, 1.0));
  double phi = std::atan2(d[2], d[0]);
  if (phi < 0) phi += 2 * pi;
  x = std::clamp(int(std::floor(phi / (2 * pi) * w)), 0, w - 1);
  y = std::clamp(int(std::floor(theta / pi * h)), 0, h - 1);
}

void CubeMapBuilder::build(const RgbeImage& env, int face, const RgbeToFloatParams& decode,
                           bool linear, CubeMap& out) {
  const RgbeImage* src = &env;
  RgbeToFloatParams params = decode;
  if (env.format == PixelFormat::xyze) {  // point sampling needs RGB texels: convert, re-encode
    rgbe_image_to_float(env, decode, kernels_, scratch_);
    encode_rgbe_image(scratch_, rgb_);
    src = &rgb_;
    params = RgbeToFloatParams{decode.mantissa_offset};
  }
  const int w = src->width, h = src->height, stride = face + 2;
  if (w != table_width_ || h != table_height_ || face != table_face_) {
    table_.resize(size_t(kCubeFaces) * size_t(stride) * size_t(stride));
    size_t k = 0;
    for (int f = 0; f < kCubeFaces; ++f)
      for (int ty = -1; ty <= face; ++ty)
        for (int tx = -1; tx <= face; ++tx) {
          double d[3];
          cube_face_direction(f, (tx + 0.5) / face * 2 - 1, (ty + 0.5) / face * 2 - 1, d);
          int x, y;
          equirect_pixel(d, w, h, x, y);
          table_[k++] = uint32_t(size_t(y) * size_t(w) + size_t(x));
        }
    table_width_ = w, table_height_ = h, table_face_ = face;
  }
  out.face = face;
  out.stride = stride;
  out.rgbe.resize(table_.size());
  const uint8_t* bytes = src->bytes.data();
  for (size_t k = 0; k < table_.size(); ++k)
    std::memcpy(&out.rgbe[k], bytes + 4 * size_t(table_[k]), 4);
  if (linear) {
    out.linear.resize(3 * out.rgbe.size());
    kernels_.rgbe_to_float(reinterpret_cast<const uint8_t*>(out.rgbe.data()), out.linear.data(),
                           int(out.rgbe.size()), params);
  } else {
    out.linear.clear();
  }
}

}  // namespace hdrcast
