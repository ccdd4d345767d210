// SoakStats: the per-frame stability figures of `hdrcast soak` and `render --trace`.
#include "soak_stats.h"

#include <fmt/format.h>

#include <algorithm>

namespace hdrcast {

void SoakStats::add_window(Incoherence& s, double c) const {
  if (!std::isfinite(c)) return;
  s.mean = (s.mean * double(s.windows) + c) / double(s.windows + 1);
  if (s.windows == 0 || c > s.max) {
    s.max = c;
    s.worst_first = window_.front().first;
    s.worst_last = window_.back().first;
    s.worst_t0 = window_.front().second;
    s.worst_t1 = window_.back().second;
  }
  ++s.windows;
}

void SoakStats::add(const TraceRow& r) {
  ++frames_;
  for (double v : {r.key, r.target, r.adapted, r.exposure, r.out_mean})
    nonfinite_ += !std::isfinite(v);
  if (std::isfinite(r.adapted)) {
    adapted_min_ = std::min(adapted_min_, r.adapted);
    adapted_max_ = std::max(adapted_max_, r.adapted);
  }
  if (std::isfinite(last_mean_) && std::isfinite(r.out_mean))
    worst_step_ = std::max(worst_step_, std::fabs(r.out_mean - last_mean_));
  last_mean_ = r.out_mean;
  window_.emplace_back(r.frame, r.t);
  if (window_.size() > size_t(kIncoherenceWindow)) window_.pop_front();
  if (std::isfinite(r.out_log2_mean)) {
    measured_ = true;
    const double in_log2 = std::isfinite(r.in_log2_mean) ? r.in_log2_mean
                           : r.key > 0                   ? std::log2(r.key)
                                                         : double(NAN);
    brightness_.add(in_log2, r.out_log2_mean);
    add_window(global_, r.incoherence);
    add_window(local_, r.local_incoherence);
    add_window(key_, r.key_incoherence);
  }
}

nlohmann::json SoakStats::to_json() const {
  nlohmann::json j = {{"frames", frames_},
                      {"nonfinite_values", nonfinite_},
                      {"adapted_min", adapted_min()},
                      {"adapted_max", adapted_max()},
                      {"worst_out_mean_step", worst_step_}};
  if (!measured_) return j;
  const BrightnessChange::Summary b = brightness_.summary();
  const auto frames_of = [](const Incoherence& i) {
    return i.windows ? nlohmann::json{i.worst_first, i.worst_last} : nlohmann::json(nullptr);
  };
  const auto times_of = [](const Incoherence& i) {
    return i.windows ? nlohmann::json{i.worst_t0, i.worst_t1} : nlohmann::json(nullptr);
  };
  nlohmann::json incoherence = {{"global", global_.mean},
                                {"global_worst_window", global_.max},
                                {"global_worst_window_frames", frames_of(global_)},
                                {"global_worst_window_seconds", times_of(global_)},
                                {"local", local_.mean},
                                {"local_worst_window", local_.max},
                                {"local_worst_window_frames", frames_of(local_)},
                                {"local_worst_window_seconds", times_of(local_)},
                                {"windows", global_.windows},
                                {"window_frames", kIncoherenceWindow},
                                {"input_series", key_estimated_ ? "the frames' exact mean log "
                                                                  "luminance (the key is estimated)"
                                                                : "the key (exact)"}};
  if (key_estimated_) {
    incoherence["global_of_key"] = key_.mean;
    incoherence["global_of_key_worst_window"] = key_.max;
  }
  j["stability"] = {{"temporal_incoherence", incoherence},
                    {"brightness_change_stops",
                     {{"p50", b.p50},
                      {"p99", b.p99},
                      {"max", b.max},
                      {"input_p99", b.input_p99},
                      {"input_max", b.input_max},
                      {"explained_by_input", b.explained},
                      {"gain_on_input", b.gain},
                      {"steps", b.steps}}}};
  return j;
}

std::string SoakStats::progress_words() const {
  if (!measured_) return {};
  return fmt::format("incoherence {:.3g} (worst {:.3g}), local {:.3g}, change p99 {:.3g} stops",
                     global_.mean, global_.max, local_.mean, brightness_.summary().p99);
}

std::string SoakStats::summary_line() const {
  if (!measured_) return {};
  const BrightnessChange::Summary b = brightness_.summary();
  return fmt::format(
      "temporal incoherence global {:.4f} (worst window {:.4f}), local {:.4f} (worst {:.4f}) over "
      "{} windows; brightness change p50 {:.4f} p99 {:.4f} max {:.4f} stops, {:.0f} % explained "
      "by the input",
      global_.mean, global_.max, local_.mean, local_.max, global_.windows, b.p50, b.p99, b.max,
      100 * b.explained);
}

}  // namespace hdrcast
