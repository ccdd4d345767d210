// The soak bounds of soak_bounds.h: the figure table, the parser and the check.
#include "scene/soak_bounds.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdlib>

namespace hdrcast {

const std::vector<SoakFigure>& soak_figures() {
  static const std::vector<SoakFigure> figures = {
      {"incoherence", "stability.temporal_incoherence.global", true,
       "global temporal incoherence, mean over the windows (0 to 1)"},
      {"incoherence_worst", "stability.temporal_incoherence.global_worst_window", true,
       "global temporal incoherence of the worst window"},
      {"local_incoherence", "stability.temporal_incoherence.local", true,
       "local temporal incoherence, mean over the windows"},
      {"local_incoherence_worst", "stability.temporal_incoherence.local_worst_window", true,
       "local temporal incoherence of the worst window"},
      {"key_incoherence", "stability.temporal_incoherence.global_of_key", true,
       "global incoherence with the key as input (only with an estimated key)"},
      {"change_p50", "stability.brightness_change_stops.p50", true,
       "output brightness change frame to frame, median, stops"},
      {"change_p99", "stability.brightness_change_stops.p99", true, "the same, 99th percentile"},
      {"change_max", "stability.brightness_change_stops.max", true, "the same, largest"},
      {"explained_by_input", "stability.brightness_change_stops.explained_by_input", true,
       "share of the output's changes the input's explain (0 to 1)"},
      {"nonfinite", "nonfinite_values", true, "NaN or Inf values in the trace"},
      {"worst_step", "worst_out_mean_step", true, "largest frame-to-frame change of out_mean"},
      {"adapted_min", "adapted_min", true, "smallest adapted luminance"},
      {"adapted_max", "adapted_max", true, "largest adapted luminance"},
      {"frames", "frames", true, "output frames made"},
      {"fps", "fps", false, "frames a second"},
      {"dropped", "dropped", false, "frames dropped (--realtime)"},
      {"decode_errors", "decode_errors", false, "frames that could not be read"},
      {"rss_growth", "rss_growth_second_half_bytes", false,
       "resident memory growth over the second half, bytes"},
      {"peak_rss", "peak_rss_bytes", false, "peak resident memory, bytes"},
      {"threads_left", "threads_left", false, "threads left after the run"},
  };
  return figures;
}

std::string_view to_string(BoundOp op) {
  switch (op) {
    case BoundOp::greater:
      return ">";
    case BoundOp::greater_or_equal:
      return ">=";
    case BoundOp::less:
      return "<";
    case BoundOp::less_or_equal:
      return "<=";
  }
  return "?";
}

namespace {

Error bad_bound(const std::string& text, const std::string& why) {
  return Error{ErrorCode::usage, fmt::format("\"{}\": {}", text, why)};
}

bool is_figure_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.';
}

bool is_past(double value, BoundOp op, double bound) {
  switch (op) {
    case BoundOp::greater:
      return value > bound;
    case BoundOp::greater_or_equal:
      return value >= bound;
    case BoundOp::less:
      return value < bound;
    case BoundOp::less_or_equal:
      return value <= bound;
  }
  return false;
}

}  // namespace

Result<FigureBound> parse_figure_bound(const std::string& text) {
  FigureBound b;
  b.text = text;
  size_t at = 0;
  const auto skip_spaces = [&] {
    while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) ++at;
  };
  skip_spaces();
  const size_t name_start = at;
  while (at < text.size() && is_figure_name_char(text[at])) ++at;
  b.name = text.substr(name_start, at - name_start);
  if (b.name.empty() || b.name.front() == '.' || b.name.back() == '.' ||
      b.name.find("..") != std::string::npos)
    return bad_bound(text, "expected NAME OP BOUND, e.g. \"incoherence > 0.01\"");
  skip_spaces();
  static constexpr std::pair<std::string_view, BoundOp> kOps[] = {{">=", BoundOp::greater_or_equal},
                                                                  {"<=", BoundOp::less_or_equal},
                                                                  {">", BoundOp::greater},
                                                                  {"<", BoundOp::less}};
  bool found = false;
  for (const auto& [symbol, op] : kOps)
    if (text.compare(at, symbol.size(), symbol) == 0) {
      b.op = op;
      at += symbol.size();
      found = true;
      break;
    }
  if (!found)
    return bad_bound(text, fmt::format("expected one of >, >=, <, <= after '{}'", b.name));
  skip_spaces();
  const std::string number = text.substr(at);
  char* end = nullptr;
  b.bound = std::strtod(number.c_str(), &end);
  const std::string rest = end ? std::string(end) : number;
  if (number.empty() || end == number.c_str() ||
      rest.find_first_not_of(" \t") != std::string::npos || !std::isfinite(b.bound))
    return bad_bound(text, fmt::format("expected a finite number as the bound, got '{}'", number));
  if (b.name.find('.') != std::string::npos) {
    b.path = b.name;
    return b;
  }
  for (const SoakFigure& f : soak_figures())
    if (f.name == b.name) {
      b.path = std::string(f.path);
      b.per_variant = f.per_variant;
      return b;
    }
  std::string known;
  for (const SoakFigure& f : soak_figures())
    known += (known.empty() ? "" : ", ") + std::string(f.name);
  return bad_bound(text, fmt::format("no figure is named '{}' (short names: {}; or a dotted path "
                                     "in the report, as stability.temporal_incoherence.global)",
                                     b.name, known));
}

Result<std::vector<BoundCheck>> check_bounds(const std::vector<FigureBound>& bounds,
                                             const nlohmann::json& report) {
  std::vector<BoundCheck> checks;
  for (const FigureBound& b : bounds) {
    const nlohmann::json* v = &report;
    size_t from = 0;
    while (v && from <= b.path.size()) {
      const size_t dot = std::min(b.path.find('.', from), b.path.size());
      const std::string key = b.path.substr(from, dot - from);
      const auto it = v->is_object() ? v->find(key) : v->end();
      v = v->is_object() && it != v->end() ? &*it : nullptr;
      from = dot + 1;
    }
    if (!v || !(v->is_number() || v->is_null()))
      return Error{ErrorCode::usage,
                   fmt::format("\"{}\": this run's report has no number at '{}'{}", b.text, b.path,
                               b.path.rfind("stability.", 0) == 0
                                   ? " (the stability measures are left out with --no-measures; "
                                     "global_of_key is there only with an estimated key)"
                                   : "")};
    BoundCheck c{b, v->is_number() ? v->get<double>() : double(NAN), false};
    c.failed = !std::isfinite(c.value) || is_past(c.value, b.op, b.bound);
    checks.push_back(std::move(c));
  }
  return checks;
}

}  // namespace hdrcast
