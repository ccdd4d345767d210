// The stability measures frame by frame, as the frames are made: the output's mean log2 display
// luminance, the global and local temporal incoherence and the brightness change. Made only
// when a report asks for them (soak, render --trace, a page that shows them).
#pragma once

#include <cstdint>
#include <vector>

#include "base/image.h"
#include "rgbe/kernels.h"
#include "stability/brightness_change.h"
#include "stability/temporal_incoherence.h"

namespace hdrcast {

// The output as the encoder gets it: a plane of JFIF Y codes, or RGBX codes.
struct DisplayFrame {
  const uint8_t* y = nullptr;     // width * height codes, or
  const uint8_t* rgbx = nullptr;  // width * height * 4
  int width = 0, height = 0;
};

// The input as the tone map got it: RGBE bytes with their decode, or float RGB.
struct SourceFrame {
  const RgbeImage* rgbe = nullptr;
  RgbeToFloatParams decode;
  const FloatImage* rgb = nullptr;
};

// Mean over the frame of log2 T, T = (Y / 255)^2.2 (the codes decoded with gamma 2.2, as the
// measure's definition does); code 0 counts as half a code (log 0 has no value).
double mean_log2_display(const DisplayFrame& f);
// The same and the mean code (out_mean) from one histogram of the frame.
struct DisplayMeans {
  double mean_code = 0, mean_log2 = 0;
};
DisplayMeans display_means(const DisplayFrame& f);

struct StabilityRow {
  double out_mean = 0;  // the mean code, as mean_luma gives it
  double out_log2_mean = 0;
  double incoherence = -1;        // global, the window ending with this frame; < 0 before one
  double local_incoherence = -1;  // the same, local
  double key_incoherence = -1;    // global, with the key as the input series
};

class StabilityMeter {
 public:
  // `delta` is the key's: input luminance below it is "no signal" for the local measure, and
  // log10(L + delta) is its input series, as the frame's mean of log2(L + delta) is the
  // global one's. The local measure samples a grid of at most `grid_columns` columns (the
  // same pixel spacing down), so its cost does not grow with the frame.
  explicit StabilityMeter(double delta, const float weights[3], int grid_columns = 128);
  // `in_log2_mean` is the input frame's mean over every pixel of log2(L + delta) (the global
  // measure's and the brightness change's input series); `key` the key the adaptation got,
  // which is exp2 of it when the key is exact, and an estimate of it otherwise (subsampled or
  // robust metering): its own incoherence is key_incoherence, the estimator's view.
  StabilityRow add(double in_log2_mean, double key, const SourceFrame& in, const DisplayFrame& out);

  const GlobalIncoherence& global() const { return global_; }
  const GlobalIncoherence& global_of_key() const { return key_global_; }
  const LocalIncoherence& local() const { return local_; }
  BrightnessChange::Summary brightness() const { return brightness_.summary(); }
  int grid_step() const { return step_; }

 private:
  void sample(const SourceFrame& in, const DisplayFrame& out);
  double delta_;
  float weights_[3];
  int grid_columns_, step_ = 1;
  GlobalIncoherence global_, key_global_;
  LocalIncoherence local_;
  BrightnessChange brightness_;
  std::vector<float> in_log10_, out_log10_, out_root_;
  std::vector<uint8_t> codes_;
  std::vector<uint8_t> in_signal_;  // 1 where the input is at or above delta
};

}  // namespace hdrcast
