// The global and local temporal incoherence: the step-by-step definitions and the closed forms
// the meters use.
#include "stability/temporal_incoherence.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace hdrcast {

namespace {

constexpr int kN = kIncoherenceWindow;
// sum of x^2 over x = -5 .. 5 (110), and s = slope^2 mean(x^2), the slope's part of every
// second moment once it is put back.
constexpr double kSumX2 = 110.0;
constexpr double kSlopeMoment = kIncoherenceSlope * kIncoherenceSlope * kSumX2 / kN;

double offset(int i) {
  return double(i - kIncoherenceRadius);
}

// The residuals of a series about its least-squares line in x.
template <class Series>
void residuals(const Series& m, double* r) {
  double mean = 0, slope = 0;
  for (int i = 0; i < kN; ++i) {
    mean += m[i];
    slope += m[i] * offset(i);
  }
  mean /= kN;
  slope /= kSumX2;
  for (int i = 0; i < kN; ++i) r[i] = m[i] - (slope * offset(i) + mean);
}

// Residual variances and covariance of one window (means over the window).
struct Moments {
  double var_in = 0, var_out = 0, cov = 0;
};

template <class In, class Out>
Moments moments(const In& in, const Out& out) {
  double ri[kN], ro[kN];
  residuals(in, ri);
  residuals(out, ro);
  Moments m;
  for (int i = 0; i < kN; ++i) {
    m.var_in += ri[i] * ri[i];
    m.var_out += ro[i] * ro[i];
    m.cov += ri[i] * ro[i];
  }
  m.var_in /= kN;
  m.var_out /= kN;
  m.cov /= kN;
  return m;
}

// 1 - max(0, correlation) of the slope-restored series, from the moments: `scale` is the
// factor the input's residual is multiplied by to match the output's spread.
double incoherence_of(const Moments& m, double scale, double floor_of_root) {
  const double q1 = kSlopeMoment + m.var_in * scale * scale;
  const double q2 = kSlopeMoment + m.var_out;
  const double q3 = kSlopeMoment + scale * m.cov;
  return 1.0 - std::max(0.0, q3 / std::max(std::sqrt(q1 * q2), floor_of_root));
}

}  // namespace

double window_incoherence_reference(const IncoherenceSeries& in, const IncoherenceSeries& out) {
  double t_in[kN], t_out[kN];
  residuals(in, t_in);
  residuals(out, t_out);
  double var_in = 0, var_out = 0;
  for (int i = 0; i < kN; ++i) {
    var_in += t_in[i] * t_in[i] / kN;
    var_out += t_out[i] * t_out[i] / kN;
  }
  if (std::sqrt(var_in) < double(FLT_EPSILON)) var_in = 1e-5;  // a flat input: no division by zero
  double q1 = 0, q2 = 0, q3 = 0;
  for (int i = 0; i < kN; ++i) {
    const double a = kIncoherenceSlope * offset(i) + t_in[i] * std::sqrt(var_out / var_in);
    const double b = kIncoherenceSlope * offset(i) + t_out[i];
    q1 += a * a / kN;
    q2 += b * b / kN;
    q3 += a * b / kN;
  }
  return 1.0 - std::max(0.0, q3 / std::sqrt(q1 * q2));
}

double window_incoherence(const IncoherenceSeries& in, const IncoherenceSeries& out) {
  const Moments m = moments(in, out);
  const double var_in = std::sqrt(m.var_in) < double(FLT_EPSILON) ? 1e-5 : m.var_in;
  return incoherence_of(m, std::sqrt(m.var_out / var_in), 0.0);
}

double GlobalIncoherence::add(double in_log10, double out_log10) {
  last_.emplace_back(in_log10, out_log10);
  if (last_.size() > size_t(kN)) last_.pop_front();
  if (last_.size() < size_t(kN)) return -1.0;
  IncoherenceSeries in{}, out{};
  for (int i = 0; i < kN; ++i) {
    in[size_t(i)] = last_[size_t(i)].first;
    out[size_t(i)] = last_[size_t(i)].second;
  }
  const double c = window_incoherence(in, out);
  ++windows_;
  sum_ += c;
  max_ = std::max(max_, c);
  return c;
}

double LocalIncoherence::add(const float* in_log10, const uint8_t* in_signal,
                             const float* out_log10, const float* out_root, size_t count) {
  Frame f;
  if (!spare_.empty()) {
    f = std::move(spare_.back());
    spare_.pop_back();
  }
  f.in_log10.assign(in_log10, in_log10 + count);
  f.in_signal.assign(in_signal, in_signal + count);
  f.out_log10.assign(out_log10, out_log10 + count);
  f.out_root.assign(out_root, out_root + count);
  if (!frames_.empty() && frames_.front().out_root.size() != count) frames_.clear();  // new grid
  frames_.push_back(std::move(f));
  if (frames_.size() > size_t(kN)) {
    spare_.push_back(std::move(frames_.front()));
    frames_.pop_front();
  }
  if (frames_.size() < size_t(kN)) return -1.0;
  const double c = measure();
  ++windows_;
  sum_ += c;
  max_ = std::max(max_, c);
  return c;
}

double LocalIncoherence::measure() {
  const size_t n = frames_.front().out_root.size();
  if (n == 0) return 0.0;
  incoherence_.resize(n);
  var_out_.resize(n);
  root_mean_.resize(n);
  kept_.resize(n);
  const float *in[kN], *out[kN], *root[kN];
  for (int i = 0; i < kN; ++i) {
    in[i] = frames_[size_t(i)].in_log10.data();
    out[i] = frames_[size_t(i)].out_log10.data();
    root[i] = frames_[size_t(i)].out_root.data();
  }
  const uint8_t* signal = frames_[size_t(kIncoherenceRadius)].in_signal.data();
  // First pass, pixel by pixel: the sums over its window, then its residual moments (about
  // the least-squares line: sum of r^2 = sum of v^2 - n mean^2 - sum(x^2) slope^2), its
  // incoherence and its output variance.
  double root_sum = 0, var_sum = 0;
  for (size_t p = 0; p < n; ++p) {
    double sl = 0, sxl = 0, sll = 0, st = 0, sxt = 0, stt = 0, slt = 0, sr = 0;
    int k = 0;
    for (int i = 0; i < kN; ++i) {
      const double x = offset(i), l = in[i][p], t = out[i][p], r = root[i][p];
      sl += l;
      sxl += x * l;
      sll += l * l;
      st += t;
      sxt += x * t;
      stt += t * t;
      slt += l * t;
      sr += r;
      k += r > kLocalMaskLow && r < kLocalMaskHigh;
    }
    const double ml = sl / kN, wl = sxl / kSumX2, mt = st / kN, wt = sxt / kSumX2;
    Moments m;
    m.var_in = std::max(0.0, sll / kN - ml * ml - kSumX2 / kN * wl * wl);
    m.var_out = std::max(0.0, stt / kN - mt * mt - kSumX2 / kN * wt * wt);
    m.cov = slt / kN - ml * mt - kSumX2 / kN * wl * wt;
    const double scale = std::sqrt(m.var_out) / std::max(std::sqrt(m.var_in), double(FLT_EPSILON));
    incoherence_[p] = signal[p] ? incoherence_of(m, scale, double(FLT_EPSILON)) : 0.0;
    var_out_[p] = m.var_out;
    root_mean_[p] = sr / kN;
    kept_[p] = k;
    root_sum += sr;
    var_sum += m.var_out;
  }
  // Second pass: weighted by the output's local spread and brightness against their means.
  const double norm = (root_sum / double(n * kN)) * (var_sum / double(n));
  double sum = 0, masked = 0;
  for (size_t p = 0; p < n; ++p) {
    masked += kept_[p];
    if (norm <= 0 || kept_[p] == 0) continue;  // nothing varies anywhere: weight 0
    const double c = incoherence_[p] * root_mean_[p] * var_out_[p] / norm;
    if (c > kLocalFloor) sum += c * kept_[p];
  }
  return sum / (masked + DBL_EPSILON);
}

double local_window_reference(const std::vector<std::vector<LocalSample>>& frames) {
  const size_t n = frames.empty() ? 0 : frames[0].size();
  std::vector<double> cf(n), var_t(n), mean_root(n);
  double all_roots = 0;
  for (size_t p = 0; p < n; ++p) {
    double l[kN], t[kN];
    for (int i = 0; i < kN; ++i) {
      l[i] = frames[size_t(i)][p].in_log10;
      t[i] = std::log10(frames[size_t(i)][p].out_t);
    }
    double w_l = 0, w_t = 0, m_l = 0, m_t = 0;
    for (int i = 0; i < kN; ++i) {
      w_l += offset(i) * l[i] / kSumX2;
      w_t += offset(i) * t[i] / kSumX2;
      m_l += l[i] / kN;
      m_t += t[i] / kN;
    }
    double hat_l[kN], hat_t[kN], var_l = 0;
    for (int i = 0; i < kN; ++i) {
      hat_l[i] = l[i] - (w_l * offset(i) + m_l);
      hat_t[i] = t[i] - (w_t * offset(i) + m_t);
      var_l += hat_l[i] * hat_l[i] / kN;
      var_t[p] += hat_t[i] * hat_t[i] / kN;
    }
    const double divisor = std::max(std::sqrt(var_l), double(FLT_EPSILON));
    double q1 = 0, q2 = 0, q3 = 0;
    for (int i = 0; i < kN; ++i) {
      const double a = kIncoherenceSlope * offset(i) + hat_l[i] * std::sqrt(var_t[p]) / divisor;
      const double b = kIncoherenceSlope * offset(i) + hat_t[i];
      q1 += a * a / kN;
      q2 += b * b / kN;
      q3 += a * b / kN;
    }
    double c = std::max(0.0, q3 / std::max(std::sqrt(q1 * q2), double(FLT_EPSILON)));
    if (!frames[size_t(kIncoherenceRadius)][p].in_signal) c = 1.0;
    cf[p] = 1.0 - c;
    for (int i = 0; i < kN; ++i) {
      mean_root[p] += std::sqrt(frames[size_t(i)][p].out_t) / kN;
      all_roots += std::sqrt(frames[size_t(i)][p].out_t);
    }
  }
  double mean_var = 0;
  for (size_t p = 0; p < n; ++p) mean_var += var_t[p] / double(n);
  const double norm = all_roots / double(n * kN) * mean_var;
  double sum = 0, masked = 0;
  for (int i = 0; i < kN; ++i)
    for (size_t p = 0; p < n; ++p) {
      const double r = std::sqrt(frames[size_t(i)][p].out_t);
      if (!(r > kLocalMaskLow && r < kLocalMaskHigh)) continue;
      masked += 1;
      const double w = norm > 0 ? cf[p] * mean_root[p] * var_t[p] / norm : 0.0;
      if (w > kLocalFloor) sum += w;
    }
  return sum / (masked + DBL_EPSILON);
}

}  // namespace hdrcast
