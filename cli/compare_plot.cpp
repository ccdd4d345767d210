// soak --compare's SVG: the key and each variant's adapted luminance over time, and each
// variant's output brightness, with its temporal incoherence in the legend.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "soak_compare.h"

namespace hdrcast {

namespace {

constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                    "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
constexpr double kWidth = 900, kPanel = 260, kLeft = 70, kRight = 20, kTop = 60, kGap = 50;

struct Range {
  double lo = INFINITY, hi = -INFINITY;
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void settle() {
    if (!(hi > lo)) {
      lo = std::isfinite(lo) ? lo - 1 : -1;
      hi = lo + 2;
    }
  }
};

double log2_or_nan(double v) {
  return v > 0 ? std::log2(v) : double(NAN);
}

// One polyline of at most ~1500 points (every k-th frame) in a panel's box.
std::string line(const std::vector<double>& t, const std::vector<double>& y, double t_max,
                 const Range& r, double top, const char* colour, bool log_values, double width) {
  const size_t step = std::max<size_t>(1, t.size() / 1500);
  std::string pts;
  for (size_t i = 0; i < t.size() && i < y.size(); i += step) {
    const double v = log_values ? log2_or_nan(y[i]) : y[i];
    if (!std::isfinite(v)) continue;
    const double x = kLeft + (kWidth - kLeft - kRight) * (t_max > 0 ? t[i] / t_max : 0);
    const double py = top + kPanel * (1 - (v - r.lo) / (r.hi - r.lo));
    pts += fmt::format("{:.1f},{:.1f} ", x, py);
  }
  return fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" points=\"{}\"/>\n",
                     colour, width, pts);
}

std::string axes(double top, const Range& r, double t_max, const std::string& title) {
  std::string s = fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#999\"/>\n"
      "<text x=\"{}\" y=\"{}\" font-size=\"13\">{}</text>\n",
      kLeft, top, kWidth - kLeft - kRight, kPanel, kLeft, top - 8, title);
  for (int k = 0; k <= 4; ++k) {
    const double v = r.lo + (r.hi - r.lo) * k / 4;
    const double y = top + kPanel * (1 - double(k) / 4);
    s += fmt::format(
        "<text x=\"{}\" y=\"{:.1f}\" font-size=\"11\" text-anchor=\"end\">{:.1f}</text>\n",
        kLeft - 6, y + 4, v);
  }
  for (int k = 0; k <= 5; ++k) {
    const double x = kLeft + (kWidth - kLeft - kRight) * k / 5;
    s += fmt::format(
        "<text x=\"{:.1f}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\">{:.1f} s</text>\n", x,
        top + kPanel + 15, t_max * k / 5);
  }
  return s;
}

}  // namespace

std::string compare_svg(const std::string& scene, const std::vector<CompareRun>& runs) {
  double t_max = 0;
  Range lum, out;
  for (const CompareRun& r : runs) {
    if (!r.t.empty()) t_max = std::max(t_max, r.t.back());
    for (double v : r.key) lum.add(log2_or_nan(v));
    for (double v : r.adapted) lum.add(log2_or_nan(v));
    for (double v : r.out_log2_mean) out.add(v);
  }
  lum.settle();
  out.settle();
  const double legend_top = kTop + 2 * kPanel + 2 * kGap;
  const double height = legend_top + 22 * double(runs.size() + 1) + 10;
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{:.0f}\" "
      "font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<text x=\"{}\" y=\"20\" font-size=\"15\">{}: adaptation variants on the same "
      "frames</text>\n",
      kWidth, height, kLeft, scene);
  const double top2 = kTop + kPanel + kGap;
  s += axes(kTop, lum, t_max, "log2 key (grey) and adapted luminance per variant");
  s += axes(top2, out, t_max, "output: mean log2 display luminance (stops)");
  if (!runs.empty()) s += line(runs[0].t, runs[0].key, t_max, lum, kTop, "#aaa", true, 2.5);
  for (size_t i = 0; i < runs.size(); ++i) {
    const char* c = kColours[i % std::size(kColours)];
    s += line(runs[i].t, runs[i].adapted, t_max, lum, kTop, c, true, 1.4);
    s += line(runs[i].t, runs[i].out_log2_mean, t_max, out, top2, c, false, 1.4);
  }
  s += fmt::format(
      "<text x=\"{}\" y=\"{}\" font-size=\"12\" fill=\"#777\">key (input, log2)</text>\n", kLeft,
      legend_top);
  for (size_t i = 0; i < runs.size(); ++i) {
    const auto g = runs[i].stats.global_incoherence(), l = runs[i].stats.local_incoherence();
    const double y = legend_top + 22 * double(i + 1);
    s += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"14\" height=\"4\" fill=\"{}\"/>\n"
        "<text x=\"{}\" y=\"{}\" font-size=\"12\">{}: temporal incoherence {:.4f} (worst "
        "window {:.4f}), local {:.4f}</text>\n",
        kLeft, y - 5, kColours[i % std::size(kColours)], kLeft + 20, y, runs[i].name, g.mean, g.max,
        l.mean);
  }
  return s + "</svg>\n";
}

}  // namespace hdrcast
