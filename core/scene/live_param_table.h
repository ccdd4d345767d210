// The parameters a viewer may change while a sequence plays, defined once: name, kind, unit,
// range, one line of doc, where a scene file keeps it and where a Scene holds it, and the page's
// slider. The scene-file parser, the command-line flags, POST api/params, api/params and
// api/schema, and the page's sliders all come from this table.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "base/error.h"
#include "scene/scene.h"

namespace hdrcast {

enum class LiveParamKind { number, integer, mode };

struct LiveParamSpec {
  const char* name;       // in POST api/params and api/params; the flag is --name-with-dashes
  const char* section;    // the scene file's object that holds it
  const char* scene_key;  // its key there
  LiveParamKind kind;
  double lo, hi;                             // the range (number, integer); one range everywhere
  bool lo_open;                              // (lo, hi] rather than [lo, hi]
  const char* unit;                          // "" when it has none
  const char* doc;                           // one line
  double slider_lo, slider_hi, slider_step;  // the page's slider (within the range)
  // Where a Scene holds it (the one that fits its kind).
  double* (*number_in)(Scene&);
  int* (*integer_in)(Scene&);
  AdaptMode* (*mode_in)(Scene&);
};

std::span<const LiveParamSpec> live_param_specs();
const LiveParamSpec* find_live_param(std::string_view name);
// "--middle-grey" for "middle_grey".
std::string live_param_flag(const LiveParamSpec& p);
// "(0, 100]", "[1, 100]", or the modes: "none, clamp, exp or asym".
std::string live_param_range(const LiveParamSpec& p);
// "middle_grey, white, ...": every name, for messages.
std::string live_param_names();

using LiveValue = std::variant<double, int, AdaptMode>;
// Whether `v` is a value of `p` (of its kind and in its range); the message says what is
// expected ("'middle_grey' must be in (0, 100]").
Result<void> check_live_value(const LiveParamSpec& p, const LiveValue& v);
// The value of `p` written as text (a command-line argument), checked.
Result<LiveValue> parse_live_value(const LiveParamSpec& p, std::string_view text);
LiveValue live_value_of(const LiveParamSpec& p, Scene& s);  // reads only
void set_live_value(const LiveParamSpec& p, Scene& s, const LiveValue& v);

}  // namespace hdrcast
