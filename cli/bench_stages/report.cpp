// Timing, ratios and the three renderings of bench rows.
#include "bench_stages/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace hdrcast {

BenchRow BenchRow::make(std::string stage, std::string method, std::string output,
                        std::string input, int width, int height, double ms) {
  BenchRow r;
  r.stage = std::move(stage);
  r.method = std::move(method);
  r.output = std::move(output);
  r.input = std::move(input);
  r.width = width;
  r.height = height;
  r.ms = ms;
  return r;
}

nlohmann::json BenchRow::to_json() const {
  nlohmann::json j = {
      {"stage", stage}, {"method", method},        {"output", output}, {"input", input},
      {"width", width}, {"height", height},        {"ms", ms},         {"mpx_s", mpx_s()},
      {"error", error}, {"error_kind", error_kind}};
  for (auto& [k, v] : extra.items()) j[k] = v;
  return j;
}

double median_ms(const std::function<void()>& fn, int min_runs, double min_seconds, int max_runs) {
  using clock = std::chrono::steady_clock;
  fn();  // warm-up: caches, page faults of reused buffers
  std::vector<double> times;
  const auto start = clock::now();
  while (int(times.size()) < max_runs) {
    const auto t0 = clock::now();
    fn();
    const auto t1 = clock::now();
    times.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (int(times.size()) >= min_runs &&
        std::chrono::duration<double>(t1 - start).count() >= min_seconds)
      break;
  }
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  return times[times.size() / 2];
}

void add_speedups(std::vector<BenchRow>& rows, const std::vector<std::string>& baselines) {
  for (const std::string& base : baselines) {
    for (BenchRow& row : rows) {
      if (row.method == base) continue;
      for (const BenchRow& b : rows)
        if (b.method == base && b.stage == row.stage && b.input == row.input && row.ms > 0)
          row.extra["x_" + base] = std::round(b.ms / row.ms * 100) / 100;
    }
  }
}

ByteDiff diff_rgbx8(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  ByteDiff d;
  uint64_t sum = 0, n = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (i % 4 == 3) continue;  // X
    const int k = std::abs(int(a[i]) - int(b[i]));
    d.max = std::max(d.max, k);
    sum += uint64_t(k);
    ++n;
  }
  d.mean = n ? double(sum) / double(n) : 0.0;
  return d;
}

std::string bench_markdown(const std::vector<BenchRow>& rows) {
  std::vector<std::string> ratio_keys;
  for (const BenchRow& r : rows)
    for (auto& [k, v] : r.extra.items())
      if (k.rfind("x_", 0) == 0 &&
          std::find(ratio_keys.begin(), ratio_keys.end(), k) == ratio_keys.end())
        ratio_keys.push_back(k);
  std::string out = "| stage | input | method | output | ms | Mpx/s | error | kind |";
  for (const auto& k : ratio_keys) out += fmt::format(" {} |", k);
  out += "\n|---|---|---|---|---:|---:|---:|---|";
  for (size_t i = 0; i < ratio_keys.size(); ++i) out += "---:|";
  out += "\n";
  for (const BenchRow& r : rows) {
    out += fmt::format("| {} | {} | {} | {} | {:.3f} | {:.0f} | {:.3g} | {} |", r.stage, r.input,
                       r.method, r.output, r.ms, r.mpx_s(), r.error, r.error_kind);
    for (const auto& k : ratio_keys)
      out += r.extra.contains(k) ? fmt::format(" {:.2f} |", r.extra[k].get<double>()) : " |";
    out += "\n";
  }
  return out;
}

namespace {

// One panel: error against time for the rows of one stage, log-log, with the Pareto front
// (no other method both faster and more accurate) drawn and labelled.
std::string svg_panel(const std::vector<const BenchRow*>& rows, double top, double w, double h) {
  const double left = 80, right = 20, bottom = 45;
  double tmin = 1e9, tmax = 0, emin = 1e9, emax = 0;
  for (const BenchRow* r : rows) {
    tmin = std::min(tmin, r->ms);
    tmax = std::max(tmax, r->ms);
    if (r->error > 0) {
      emin = std::min(emin, r->error);
      emax = std::max(emax, r->error);
    }
  }
  if (emax <= 0) emin = emax = 1e-7;
  const double lt0 = std::floor(std::log10(tmin)),
               lt1 = std::ceil(std::log10(tmax)) + (tmin == tmax);
  const double le0 = std::floor(std::log10(emin)) - 1, le1 = std::ceil(std::log10(emax)) + 0.5;
  auto px = [&](double ms) {
    return left + (std::log10(ms) - lt0) / (lt1 - lt0) * (w - left - right);
  };
  auto py = [&](double e) {
    const double l = e > 0 ? std::log10(e) : le0;
    return top + 20 + (le1 - l) / (le1 - le0) * (h - 20 - bottom);
  };
  std::string s =
      fmt::format("<text x=\"{}\" y=\"{}\" font-weight=\"bold\">{} ({}, {}x{})</text>\n", left,
                  top + 12, rows[0]->stage, rows[0]->error_kind, rows[0]->width, rows[0]->height);
  for (double l = lt0; l <= lt1; ++l)
    s += fmt::format(
        "<line x1=\"{0}\" x2=\"{0}\" y1=\"{1}\" y2=\"{2}\" stroke=\"#ddd\"/><text x=\"{0}\" "
        "y=\"{3}\" text-anchor=\"middle\">{4:g} ms</text>\n",
        px(std::pow(10, l)), top + 20, top + h - bottom, top + h - bottom + 15, std::pow(10, l));
  for (double l = le0; l <= le1; ++l)
    s += fmt::format(
        "<line x1=\"{0}\" x2=\"{1}\" y1=\"{2}\" y2=\"{2}\" stroke=\"#ddd\"/><text x=\"{3}\" "
        "y=\"{2}\" text-anchor=\"end\">{4}</text>\n",
        left, w - right, py(std::pow(10, l)), left - 5,
        l == le0 ? "exact" : fmt::format("1e{}", int(l)));
  // The front: sorted by time, each point more accurate than every faster one.
  std::vector<const BenchRow*> sorted = rows;
  std::sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->ms < b->ms; });
  std::vector<const BenchRow*> front;
  double best = 1e300;
  for (const BenchRow* r : sorted)
    if (r->error < best) {
      front.push_back(r);
      best = r->error;
    }
  std::string path;
  for (const BenchRow* r : front)
    path += fmt::format("{}{:.1f},{:.1f} ", path.empty() ? "M" : "L", px(r->ms), py(r->error));
  s += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"#36c\" stroke-width=\"1.5\"/>\n", path);
  for (const BenchRow* r : rows) {
    const bool on_front = std::find(front.begin(), front.end(), r) != front.end();
    s +=
        fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3.5\" fill=\"{}\" stroke=\"#36c\"/>\n",
                    px(r->ms), py(r->error), on_front ? "#36c" : "white");
    if (on_front)
      s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{} {}</text>\n", px(r->ms) + 6,
                       py(r->error) - 5, r->method, r->output);
  }
  return s;
}

}  // namespace

std::string bench_svg(const std::vector<BenchRow>& rows) {
  std::vector<std::string> stages;
  for (const BenchRow& r : rows)
    if (r.ms > 0 && std::find(stages.begin(), stages.end(), r.stage) == stages.end())
      stages.push_back(r.stage);
  const double w = 760, panel = 330;
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" "
      "font-family=\"sans-serif\" "
      "font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      w, std::max(1.0, double(stages.size())) * panel);
  for (size_t k = 0; k < stages.size(); ++k) {
    // Only rows whose error means the same as the stage's first row's (its reference).
    std::vector<const BenchRow*> mine;
    const BenchRow* first = nullptr;
    for (const BenchRow& r : rows)
      if (r.stage == stages[k] && r.ms > 0 && (!first || r.error_kind == first->error_kind)) {
        if (!first) first = &r;
        mine.push_back(&r);
      }
    s += svg_panel(mine, double(k) * panel, w, panel);
  }
  return s + "</svg>\n";
}

}  // namespace hdrcast
