// Parsing and writing the live parameters with nlohmann-json.
#include "http/params_json.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

namespace hdrcast {
namespace {

using json = nlohmann::json;

// A number field in [lo, hi] (open at lo when lo_open).
std::optional<std::string> take_number(const json& v, const char* key, double lo, double hi,
                                       bool lo_open, double& out) {
  if (!v.is_number()) return fmt::format("'{}' must be a number", key);
  const double x = v.get<double>();
  if (!std::isfinite(x) || x > hi || (lo_open ? x <= lo : x < lo))
    return fmt::format("'{}' must be in {}{:g}, {:g}]", key, lo_open ? "(" : "[", lo, hi);
  out = x;
  return std::nullopt;
}

}  // namespace

Result<LiveParams> parse_params_update(const std::string& body, const LiveParams& current) {
  json j;
  try {
    j = json::parse(body);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers like 1e400
    return Error{ErrorCode::format, fmt::format("the body is not JSON: {}", e.what())};
  }
  if (!j.is_object()) return Error{ErrorCode::format, "the body must be a JSON object"};
  LiveParams p = current;
  for (const auto& [key, v] : j.items()) {
    std::optional<std::string> bad;
    if (key == "middle_grey")
      bad = take_number(v, "middle_grey", 0, 100, true, p.middle_grey);
    else if (key == "white")
      bad = take_number(v, "white", 0, 1e6, false, p.white);
    else if (key == "exposure_bias")
      bad = take_number(v, "exposure_bias", -20, 20, false, p.exposure_bias);
    else if (key == "speed_up")
      bad = take_number(v, "speed_up", 0, 10000, true, p.speed_up);
    else if (key == "speed_down")
      bad = take_number(v, "speed_down", 0, 10000, true, p.speed_down);
    else if (key == "hdr_max_stops")
      bad = take_number(v, "hdr_max_stops", 1.0 / 64, 16, false, p.hdr_max_stops);
    else if (key == "quality") {
      if (!v.is_number_integer())
        bad = "'quality' must be an integer";
      else if (v.get<int64_t>() < 1 || v.get<int64_t>() > 100)
        bad = "'quality' must be in [1, 100]";
      else
        p.quality = v.get<int>();
    } else if (key == "adapt") {
      const auto m = v.is_string() ? adapt_mode_from_string(v.get<std::string>()) : std::nullopt;
      if (!m)
        bad = "'adapt' must be one of \"none\", \"clamp\", \"exp\", \"asym\"";
      else
        p.mode = *m;
    } else {
      bad = fmt::format(
          "unknown key '{}' (keys: middle_grey, white, exposure_bias, adapt, speed_up, speed_down, "
          "quality, hdr_max_stops)",
          key);
    }
    if (bad) return Error{ErrorCode::format, *bad};
  }
  return p;
}

std::string params_to_json(const LiveParams& p) {
  return json{{"middle_grey", p.middle_grey},
              {"white", p.white},
              {"exposure_bias", p.exposure_bias},
              {"adapt", std::string(to_string(p.mode))},
              {"speed_up", p.speed_up},
              {"speed_down", p.speed_down},
              {"quality", p.quality},
              {"hdr_max_stops", p.hdr_max_stops}}
      .dump();
}

}  // namespace hdrcast
