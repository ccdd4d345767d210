// The live parameters' one table (scene/live_param_table.h) against its three entry points: a
// scene file, the command line and POST api/params accept and refuse the same values, and
// docs/SPEC.md lists each parameter with its range.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "http/params_json.h"
#include "playback_options.h"
#include "scene/live_param_table.h"

namespace hdrcast {
namespace {

// The value as JSON and command-line text (full precision).
std::string text_of(double v) {
  return fmt::format("{:.17g}", v);
}

bool scene_file_takes(const LiveParamSpec& p, const std::string& value) {
  const std::string doc = fmt::format(R"({{"frames": "f/%04d.hdr", "{}": {{"{}": {}}}}})",
                                      p.section, p.scene_key, value);
  return parse_scene(doc, "test.json", "/tmp").ok();
}

bool command_line_takes(const LiveParamSpec& p, const std::string& value) {
  CLI::App app("test");
  PlaybackOptions o;
  add_playback_options(&app, o);
  std::vector<std::string> args = {value, live_param_flag(p)};  // CLI11 takes them reversed
  try {
    app.parse(args);
  } catch (const CLI::ParseError&) {
    return false;
  }
  Scene s;
  return apply_overrides(o, s).ok();
}

bool http_takes(const LiveParamSpec& p, const std::string& value) {
  return parse_params_update(fmt::format(R"({{"{}": {}}})", p.name, value), LiveParams{}).ok();
}

// Values at and just past each end of a numeric range, and some that are never numbers.
std::vector<std::pair<std::string, std::string>> probes(const LiveParamSpec& p) {
  std::vector<std::pair<std::string, std::string>> out;  // {json, command line}
  if (p.kind == LiveParamKind::mode) {
    for (const char* m : {"none", "clamp", "exp", "asym", "fast", "EXP", ""})
      out.emplace_back(fmt::format("\"{}\"", m), m);
    return out;
  }
  const double span = p.hi - p.lo;
  std::vector<double> values = {p.lo, p.hi, p.lo + span / 2, p.lo - span * 1e-3 - 1e-9,
                                p.hi + span * 1e-3 + 1e-9};
  if (p.kind == LiveParamKind::integer) values = {p.lo, p.hi, p.lo - 1, p.hi + 1, p.lo + 1};
  for (double v : values) out.emplace_back(text_of(v), text_of(v));
  return out;
}

TEST(LiveParamTable, TheSceneFileTheCommandLineAndHttpAcceptTheSameValues) {
  ASSERT_EQ(live_param_specs().size(), 8u);
  for (const LiveParamSpec& p : live_param_specs()) {
    for (const auto& [json_text, arg] : probes(p)) {
      const bool scene = scene_file_takes(p, json_text);
      const bool cli = command_line_takes(p, arg);
      const bool http = http_takes(p, json_text);
      EXPECT_EQ(scene, http) << p.name << " = " << json_text << ": scene file against HTTP";
      EXPECT_EQ(cli, http) << p.name << " = " << arg << ": command line against HTTP";
      // And the answer is the table's.
      auto parsed = parse_live_value(p, arg);
      EXPECT_EQ(parsed.ok(), http) << p.name << " = " << arg;
    }
  }
}

TEST(LiveParamTable, EachEndOfARangeIsInOrOutAsItSays) {
  for (const LiveParamSpec& p : live_param_specs()) {
    if (p.kind == LiveParamKind::mode) continue;
    EXPECT_EQ(http_takes(p, text_of(p.lo)), !p.lo_open) << p.name;
    EXPECT_TRUE(http_takes(p, text_of(p.hi))) << p.name;
    EXPECT_FALSE(http_takes(p, "true")) << p.name;
    EXPECT_FALSE(http_takes(p, "\"1\"")) << p.name;
    EXPECT_FALSE(command_line_takes(p, "1x")) << p.name;
    EXPECT_FALSE(command_line_takes(p, "nan")) << p.name;
    EXPECT_FALSE(command_line_takes(p, "inf")) << p.name;
    // The page's slider lies within the range.
    EXPECT_GE(p.slider_lo, p.lo) << p.name;
    EXPECT_LE(p.slider_hi, p.hi) << p.name;
    EXPECT_GT(p.slider_step, 0) << p.name;
  }
}

TEST(LiveParamTable, AValueGivenAnyWayLandsInTheSameField) {
  for (const LiveParamSpec& p : live_param_specs()) {
    if (p.kind == LiveParamKind::mode) continue;
    const double v = p.kind == LiveParamKind::integer ? p.lo + 1 : p.lo + (p.hi - p.lo) / 3;
    auto from_http = parse_params_update(fmt::format(R"({{"{}": {}}})", p.name, text_of(v)), {});
    ASSERT_TRUE(from_http.ok()) << p.name;
    Scene via_http;
    from_http->apply_to(via_http);
    auto via_file = parse_scene(fmt::format(R"({{"frames": "f/%04d.hdr", "{}": {{"{}": {}}}}})",
                                            p.section, p.scene_key, text_of(v)),
                                "t.json", "/tmp");
    ASSERT_TRUE(via_file.ok()) << via_file.error().message;
    const LiveValue a = live_value_of(p, via_http), b = live_value_of(p, *via_file);
    EXPECT_EQ(a, b) << p.name;
    // api/params writes it back under its name.
    EXPECT_NE(params_to_json(*from_http).find(fmt::format("\"{}\":", p.name)), std::string::npos);
  }
}

TEST(LiveParamTable, SpecListsEveryParameterWithItsRange) {
  std::ifstream f(std::string(HDRCAST_SOURCE_DIR) + "/docs/SPEC.md");
  ASSERT_TRUE(f) << "docs/SPEC.md";
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string spec = ss.str();
  for (const LiveParamSpec& p : live_param_specs()) {
    const std::string row =
        fmt::format("| `{}` | `{}` | `{}.{}` | {} |", p.name, live_param_flag(p), p.section,
                    p.scene_key, live_param_range(p));
    EXPECT_NE(spec.find(row), std::string::npos) << "SPEC.md lacks the row starting " << row;
  }
}

}  // namespace
}  // namespace hdrcast
