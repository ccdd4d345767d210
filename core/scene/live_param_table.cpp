// The live parameters' table, and checking and moving their values in and out of a Scene.
#include "scene/live_param_table.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace hdrcast {
namespace {

// One range per parameter, chosen on purpose: the widest the arithmetic stays exact and stable
// in (docs/design/tone_mapping.md), not what a slider offers.
const LiveParamSpec kLiveParams[] = {
    {"middle_grey", "tonemap", "middle_grey", LiveParamKind::number, 0, 100, true, "",
     "the key value: the display luminance the adapted luminance maps to (Reinhard's a)", 0.01, 1,
     0.01, [](Scene& s) { return &s.tonemap.middle_grey; }, nullptr, nullptr},
    {"white", "tonemap", "white", LiveParamKind::number, 0, 1e6, false, "",
     "the scaled luminance mapped to white (Reinhard 2002 eq. 4); 0: none, L / (1 + L)", 0, 32, 0.1,
     [](Scene& s) { return &s.tonemap.white; }, nullptr, nullptr},
    {"exposure_bias", "tonemap", "exposure_bias", LiveParamKind::number, -40, 40, false, "stops",
     "more or less exposure than the adaptation gives", -6, 6, 0.1,
     [](Scene& s) { return &s.tonemap.exposure_bias; }, nullptr, nullptr},
    {"adapt", "adaptation", "mode", LiveParamKind::mode, 0, 0, false, "",
     "how the adapted luminance follows the key: none, clamp, exp or asym", 0, 0, 0, nullptr,
     nullptr, [](Scene& s) { return &s.adaptation.mode; }},
    {"speed_up", "adaptation", "speed_up", LiveParamKind::number, 0, 1e4, true, "1/s",
     "how fast the adaptation follows a brighter key", 0.05, 20, 0.05,
     [](Scene& s) { return &s.adaptation.speed_up; }, nullptr, nullptr},
    {"speed_down", "adaptation", "speed_down", LiveParamKind::number, 0, 1e4, true, "1/s",
     "how fast the adaptation follows a darker key", 0.05, 20, 0.05,
     [](Scene& s) { return &s.adaptation.speed_down; }, nullptr, nullptr},
    {"quality", "encode", "quality", LiveParamKind::integer, 1, 100, false, "", "JPEG quality", 10,
     100, 1, nullptr, [](Scene& s) { return &s.quality; }, nullptr},
    {"hdr_max_stops", "encode", "hdr_max_stops", LiveParamKind::number, 1.0 / 64, 16, false,
     "stops", "the most an HDR screen is told to brighten a highlight above SDR white", 0.25, 16,
     0.25, [](Scene& s) { return &s.hdr_max_stops; }, nullptr, nullptr},
};

}  // namespace

std::span<const LiveParamSpec> live_param_specs() {
  return kLiveParams;
}

const LiveParamSpec* find_live_param(std::string_view name) {
  for (const LiveParamSpec& p : kLiveParams)
    if (name == p.name) return &p;
  return nullptr;
}

std::string live_param_flag(const LiveParamSpec& p) {
  std::string flag = std::string("--") + p.name;
  for (char& c : flag)
    if (c == '_') c = '-';
  return flag;
}

std::string live_param_range(const LiveParamSpec& p) {
  if (p.kind == LiveParamKind::mode) return "none, clamp, exp or asym";
  return fmt::format("{}{:g}, {:g}]", p.lo_open ? "(" : "[", p.lo, p.hi);
}

std::string live_param_names() {
  std::string out;
  for (const LiveParamSpec& p : kLiveParams) out += (out.empty() ? "" : ", ") + std::string(p.name);
  return out;
}

Result<void> check_live_value(const LiveParamSpec& p, const LiveValue& v) {
  auto wrong = [&](const char* what) {
    return Error{ErrorCode::usage, fmt::format("'{}' must be {}", p.name, what)};
  };
  switch (p.kind) {
    case LiveParamKind::mode:
      if (!std::holds_alternative<AdaptMode>(v)) return wrong("one of none, clamp, exp, asym");
      return {};
    case LiveParamKind::integer:
      if (!std::holds_alternative<int>(v)) return wrong("an integer");
      break;
    case LiveParamKind::number:
      if (std::holds_alternative<AdaptMode>(v)) return wrong("a number");
      break;
  }
  const double x = std::holds_alternative<int>(v) ? double(std::get<int>(v)) : std::get<double>(v);
  if (!std::isfinite(x) || x > p.hi || (p.lo_open ? x <= p.lo : x < p.lo))
    return Error{ErrorCode::usage, fmt::format("'{}' must be in {}", p.name, live_param_range(p))};
  return {};
}

Result<LiveValue> parse_live_value(const LiveParamSpec& p, std::string_view text) {
  LiveValue v;
  if (p.kind == LiveParamKind::mode) {
    const auto m = adapt_mode_from_string(text);
    if (!m)
      return Error{ErrorCode::usage,
                   fmt::format("'{}' must be one of none, clamp, exp, asym", p.name)};
    v = *m;
  } else if (p.kind == LiveParamKind::integer) {
    int x = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
    if (ec != std::errc() || end != text.data() + text.size() || text.empty())
      return Error{ErrorCode::usage, fmt::format("'{}' must be an integer", p.name)};
    v = x;
  } else {
    const std::string s(text);
    char* end = nullptr;
    const double x = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size())
      return Error{ErrorCode::usage, fmt::format("'{}' must be a number", p.name)};
    v = x;
  }
  if (auto ok = check_live_value(p, v); !ok) return ok.error();
  return v;
}

LiveValue live_value_of(const LiveParamSpec& p, Scene& s) {
  switch (p.kind) {
    case LiveParamKind::mode:
      return *p.mode_in(s);
    case LiveParamKind::integer:
      return *p.integer_in(s);
    case LiveParamKind::number:
      break;
  }
  return *p.number_in(s);
}

void set_live_value(const LiveParamSpec& p, Scene& s, const LiveValue& v) {
  switch (p.kind) {
    case LiveParamKind::mode:
      *p.mode_in(s) = std::get<AdaptMode>(v);
      return;
    case LiveParamKind::integer:
      *p.integer_in(s) = std::get<int>(v);
      return;
    case LiveParamKind::number:
      *p.number_in(s) =
          std::holds_alternative<int>(v) ? double(std::get<int>(v)) : std::get<double>(v);
      return;
  }
}

}  // namespace hdrcast
