// Temporal incoherence of a tone-mapped sequence (Eilertsen, Mantiuk and Unger, Eurographics
// 2017 STAR; as evaluated with Eilertsen by Teutsch et al., CVPR Workshops 2020): how far the
// output's changes in brightness fail to follow the input's, over windows of 11 frames.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

namespace hdrcast {

// Windows of 2 * 5 + 1 frames, frame offsets x = -5 .. 5 about the centre.
constexpr int kIncoherenceRadius = 5;
constexpr int kIncoherenceWindow = 2 * kIncoherenceRadius + 1;
// The slope (log10 units per frame) put back on both detrended series, so a window whose
// residuals are pure noise still correlates through the common trend.
constexpr double kIncoherenceSlope = 0.25;
// The local measure's mask on the output's display value T (codes decoded with gamma 2.2):
// only pixels with 0.2 < sqrt(T) < 1 - 1/255 count (not under- or overexposed), and only
// per-pixel incoherences above 0.05 are summed.
constexpr double kLocalMaskLow = 0.2, kLocalMaskHigh = 1.0 - 1.0 / 255.0;
constexpr double kLocalFloor = 0.05;

using IncoherenceSeries = std::array<double, kIncoherenceWindow>;

// The global measure of one window from each frame's mean log10 luminance, input and output,
// as the definition goes, step by step in double: the least-squares line of each series taken
// out, the input's residual scaled to the output's variance, the slope put back on both, and
// C = 1 - max(0, Pearson correlation). The specification the closed form is tested against.
double window_incoherence_reference(const IncoherenceSeries& in, const IncoherenceSeries& out);

// The same from the window's sums (residual variances and covariance): the slope's cross
// terms vanish because residuals of a least-squares line are orthogonal to x, so
//   C = 1 - max(0, (s + a cov) / sqrt((s + var_in a^2) (s + var_out))),  s = 0.25^2 mean(x^2),
// with a = sqrt(var_out / var_in) (var_in taken as 1e-5 when its root is below float epsilon).
double window_incoherence(const IncoherenceSeries& in, const IncoherenceSeries& out);

// The global measure frame by frame: the window of the last 11 frames, reported for its centre
// frame (5 frames back), and the mean over every window so far.
class GlobalIncoherence {
 public:
  // One frame's mean log10 luminance of the input and of the output. Returns the incoherence of
  // the window that ends with it, or a negative value before the first full window.
  double add(double in_log10, double out_log10);
  size_t windows() const { return windows_; }
  double mean() const { return windows_ ? sum_ / double(windows_) : 0.0; }
  double max() const { return max_; }
  void reset() { *this = GlobalIncoherence(); }

 private:
  std::deque<std::pair<double, double>> last_;
  size_t windows_ = 0;
  double sum_ = 0, max_ = 0;
};

// The local measure on a fixed grid of sample pixels: per pixel, the same window statistics
// over its own log10 luminances, weighted by the output's local variance and mean display
// value (normalised by their means over the grid), masked and floored as the definition does.
class LocalIncoherence {
 public:
  // One frame's samples, `count` of each (the same pixels every frame): log10 of the input's
  // luminance, whether the input has signal there (at or above the key's delta: where it has
  // none the pixel counts as coherent), and log10 and sqrt of the output's display value T in
  // (0, 1]. Returns the window's measure, or a negative value before the first full window.
  double add(const float* in_log10, const uint8_t* in_signal, const float* out_log10,
             const float* out_root, size_t count);
  size_t windows() const { return windows_; }
  double mean() const { return windows_ ? sum_ / double(windows_) : 0.0; }
  double max() const { return max_; }

 private:
  struct Frame {
    std::vector<float> in_log10, out_log10, out_root;
    std::vector<uint8_t> in_signal;
  };
  double measure();
  std::deque<Frame> frames_;
  std::vector<Frame> spare_;  // frames out of the window, reused
  // Per pixel (reused): its incoherence, output variance, mean sqrt(T), and the frames of its
  // window the mask keeps.
  std::vector<double> incoherence_, var_out_, root_mean_;
  std::vector<int> kept_;
  size_t windows_ = 0;
  double sum_ = 0, max_ = 0;
};

// The local measure of one window of whole frames, step by step in double (the specification
// LocalIncoherence is tested against): frames[i] holds each pixel's (in_log10, in_signal, T).
struct LocalSample {
  double in_log10 = 0;
  bool in_signal = true;
  double out_t = 0;
};
double local_window_reference(const std::vector<std::vector<LocalSample>>& frames);

}  // namespace hdrcast
