// Parsing and writing the live parameters with nlohmann-json, by the table of
// scene/live_param_table.h.
#include "http/params_json.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "scene/live_param_table.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;

// The JSON value as a value of `p`'s kind, or why it is not one.
Result<LiveValue> live_value_from_json(const LiveParamSpec& p, const json& v) {
  LiveValue value;
  switch (p.kind) {
    case LiveParamKind::mode: {
      const auto m = v.is_string() ? adapt_mode_from_string(v.get<std::string>()) : std::nullopt;
      if (!m)
        return Error{
            ErrorCode::format,
            fmt::format("'{}' must be one of \"none\", \"clamp\", \"exp\", \"asym\"", p.name)};
      value = *m;
      break;
    }
    case LiveParamKind::integer:
      if (!v.is_number_integer())
        return Error{ErrorCode::format, fmt::format("'{}' must be an integer", p.name)};
      if (v.get<int64_t>() < int64_t(p.lo) || v.get<int64_t>() > int64_t(p.hi))
        return Error{ErrorCode::format,
                     fmt::format("'{}' must be in {}", p.name, live_param_range(p))};
      value = int(v.get<int64_t>());
      break;
    case LiveParamKind::number:
      if (!v.is_number())
        return Error{ErrorCode::format, fmt::format("'{}' must be a number", p.name)};
      value = v.get<double>();
      break;
  }
  if (auto ok = check_live_value(p, value); !ok)
    return Error{ErrorCode::format, ok.error().message};
  return value;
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
  Scene s;
  current.apply_to(s);
  for (const auto& [key, v] : j.items()) {
    const LiveParamSpec* p = find_live_param(key);
    if (!p)
      return Error{ErrorCode::format,
                   fmt::format("unknown key '{}' (keys: {})", key, live_param_names())};
    auto value = live_value_from_json(*p, v);
    if (!value) return value.error();
    set_live_value(*p, s, *value);
  }
  return LiveParams::from_scene(s);
}

std::string params_to_json(const LiveParams& params) {
  Scene s;
  params.apply_to(s);
  json j = json::object();
  for (const LiveParamSpec& p : live_param_specs()) {
    const LiveValue v = live_value_of(p, s);
    if (const auto* m = std::get_if<AdaptMode>(&v))
      j[p.name] = std::string(to_string(*m));
    else if (const auto* i = std::get_if<int>(&v))
      j[p.name] = *i;
    else
      j[p.name] = std::get<double>(v);
  }
  return j.dump();
}

std::string params_schema_json() {
  json list = json::array();
  for (const LiveParamSpec& p : live_param_specs()) {
    json e = {{"name", p.name},
              {"kind", p.kind == LiveParamKind::mode      ? "mode"
                       : p.kind == LiveParamKind::integer ? "integer"
                                                          : "number"},
              {"unit", p.unit},
              {"doc", p.doc},
              {"flag", live_param_flag(p)},
              {"scene", fmt::format("{}.{}", p.section, p.scene_key)}};
    if (p.kind == LiveParamKind::mode) {
      e["choices"] = {"none", "clamp", "exp", "asym"};
    } else {
      e["min"] = p.lo;
      e["max"] = p.hi;
      e["min_open"] = p.lo_open;
      e["range"] = live_param_range(p);
      e["slider"] = {{"min", p.slider_lo}, {"max", p.slider_hi}, {"step", p.slider_step}};
    }
    list.push_back(e);
  }
  return list.dump();
}

}  // namespace hdrcast
