// Tone mapping of whole frames: Reinhard 2002 on luminance (hue kept) to sRGB RGBX8 or to
// JPEG-ready YUV 4:2:0 planes, from float RGB or straight from RGBE bytes; and the double
// reference every method's error is measured against.
#pragma once

#include <cstdint>
#include <vector>

#include "base/image.h"
#include "base/row_runner.h"
#include "scene/scene.h"
#include "tonemap/kernels.h"

namespace hdrcast {

// Planar 8-bit YCbCr 4:2:0 (JFIF), chroma (w + 1) / 2 x (h + 1) / 2.
struct Yuv420Image {
  int width = 0, height = 0;
  FrameBytes y, u, v;
  int chroma_width() const { return (width + 1) / 2; }
  int chroma_height() const { return (height + 1) / 2; }
  void resize(int w, int h);
};

// The exposure the trace reports and the kernels apply: middle_grey / adapted * 2^bias
// (mirror: the SDK's middle_grey / (adapted + 0.001) * 2^bias).
double exposure_for(const ToneSettings& tone, double adapted);
// Exposures below kInputShiftBelow are applied as 2^kInputShiftLog2 on the input times the
// exposure over it (ToneKernelParams::input_scale_log2).
constexpr double kInputShiftBelow = 0x1p-64;
constexpr int kInputShiftLog2 = -64;
ToneKernelParams tone_kernel_params(const ToneSettings& tone, double adapted,
                                    SrgbQuality quality = SrgbQuality::exact);

class Bloom;

// Maps frames with reused scratch; `bloom`, when given, is added after the curve.
class ToneMapper {
 public:
  explicit ToneMapper(const ToneKernels& kernels) : kernels_(kernels) {}
  // `rows`, when given, shares the rows among its workers (same output; not with bloom).
  void to_rgbx(const FloatImage& in, const ToneKernelParams& p, std::vector<uint8_t>& out,
               const Bloom* bloom = nullptr, RowRunner* rows = nullptr);
  void to_rgbx(const RgbeImage& in, const RgbeToFloatParams& decode, const ToneKernelParams& p,
               std::vector<uint8_t>& out, RowRunner* rows = nullptr);
  // `rows`, when given, shares the frame's row pairs among its workers (same output).
  void to_yuv420(const FloatImage& in, const ToneKernelParams& p, Yuv420Image& out,
                 const Bloom* bloom = nullptr, RowRunner* rows = nullptr);
  // Straight from RGBE bytes (a third of the float frame's memory traffic), decoded as
  // `decode` says; the same planes as decoding to float first, but for values below 2^-126,
  // taken as 0. RGBE only: XYZE needs the float path.
  void to_yuv420(const RgbeImage& in, const RgbeToFloatParams& decode, const ToneKernelParams& p,
                 Yuv420Image& out, RowRunner* rows = nullptr);
  const ToneKernels& kernels() const { return kernels_; }

 private:
  struct Worker {  // scratch of one RowRunner worker
    std::vector<int32_t> scratch;
    std::vector<float> bloom_rows, blend;
    std::vector<float> shifted_rows;  // float rows times 2^input_scale_log2
  };
  Worker& worker(int k);
  template <class Row>
  void rgbx_rows(int height, RowRunner* rows, Row row);
  template <class Image, class RowPair>
  void yuv420_rows(const Image& in, Yuv420Image& out, const Bloom* bloom, RowRunner* rows,
                   bool shift_rows, RowPair pair_kernel);
  const ToneKernels& kernels_;
  std::vector<Worker> workers_;
};

// Mean 8-bit luma (JFIF Y, libjpeg's fixed point) of the output, over every pixel.
double mean_luma(const Yuv420Image& frame);
double mean_luma_rgbx(const uint8_t* rgbx, int width, int height);

// The same mapping in double with the exact sRGB curve: the reference of the stage.
void reference_tonemap_rgbx(const FloatImage& in, const ToneKernelParams& p,
                            std::vector<uint8_t>& out);

}  // namespace hdrcast
