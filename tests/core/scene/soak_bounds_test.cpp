// Soak bounds: "NAME OP BOUND" parsed with every operator, short names and dotted paths; bad
// expressions refused with what is wrong; the check against a report, at and around the bound;
// a scene file's soak.fail_if.
#include "scene/soak_bounds.h"

#include <gtest/gtest.h>

#include <cmath>

#include "scene/scene.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;

TEST(SoakBounds, EveryOperatorShortNamesAndDottedPaths) {
  const std::pair<const char*, BoundOp> ops[] = {{"incoherence > 0.01", BoundOp::greater},
                                                 {"incoherence>=0.01", BoundOp::greater_or_equal},
                                                 {"  incoherence <  0.01 ", BoundOp::less},
                                                 {"incoherence <= 1e-2", BoundOp::less_or_equal}};
  for (const auto& [text, op] : ops) {
    auto b = parse_figure_bound(text);
    ASSERT_TRUE(b.ok()) << text << ": " << b.error().message;
    EXPECT_EQ(b->op, op) << text;
    EXPECT_EQ(b->bound, 0.01) << text;
    EXPECT_EQ(b->path, "stability.temporal_incoherence.global") << text;
    EXPECT_EQ(b->name, "incoherence");
  }
  auto dotted = parse_figure_bound("stage_ms.tonemap.p99_ms > 12.5");
  ASSERT_TRUE(dotted.ok());
  EXPECT_EQ(dotted->path, "stage_ms.tonemap.p99_ms");
  EXPECT_TRUE(dotted->per_variant);
  auto fps = parse_figure_bound("fps < 30");
  ASSERT_TRUE(fps.ok());
  EXPECT_FALSE(fps->per_variant) << "a --compare variant has no rate of its own";
  // Every short name in the table parses to its own path.
  for (const SoakFigure& f : soak_figures()) {
    auto b = parse_figure_bound(std::string(f.name) + " > 1");
    ASSERT_TRUE(b.ok()) << f.name;
    EXPECT_EQ(b->path, f.path);
  }
}

TEST(SoakBounds, ABadExpressionSaysWhatIsWrong) {
  const std::pair<const char*, const char*> bad[] = {
      {"", "expected NAME OP BOUND"},
      {"incoherence", "expected one of >, >=, <, <="},
      {"incoherence = 0.1", "expected one of >, >=, <, <="},
      {"incoherence >", "expected a finite number"},
      {"incoherence > x", "expected a finite number"},
      {"incoherence > 0.1x", "expected a finite number"},
      {"incoherence >> 0.1", "expected a finite number"},
      {"incoherence > nan", "expected a finite number"},
      {"incoherence > 1e999", "expected a finite number"},
      {"> 0.1", "expected NAME OP BOUND"},
      {"stability..global > 1", "expected NAME OP BOUND"},
      {"incoherenc > 0.1", "no figure is named 'incoherenc' (short names: incoherence,"}};
  for (const auto& [text, why] : bad) {
    auto b = parse_figure_bound(text);
    ASSERT_FALSE(b.ok()) << text;
    EXPECT_EQ(b.error().code, ErrorCode::usage);
    EXPECT_NE(b.error().message.find(why), std::string::npos) << text << ": " << b.error().message;
    EXPECT_NE(b.error().message.find(std::string("\"") + text + "\""), std::string::npos)
        << b.error().message;
  }
}

TEST(SoakBounds, AFigurePastItsBoundFailsAndOneAtItPassesUnlessTheBoundIncludesIt) {
  const json report = {{"frames", 40},
                       {"fps", 120.5},
                       {"stability", {{"temporal_incoherence", {{"global", 0.02}}}}},
                       {"stage_ms", {{"tonemap", {{"p99_ms", 3.0}}}}},
                       {"nothing", {{"value", nullptr}}}};
  const auto failed = [&](const char* text) {
    auto b = parse_figure_bound(text);
    EXPECT_TRUE(b.ok()) << text;
    auto checks = check_bounds({*b}, report);
    EXPECT_TRUE(checks.ok()) << checks.error().message;
    return checks->at(0).failed;
  };
  EXPECT_TRUE(failed("incoherence > 0.01"));
  EXPECT_FALSE(failed("incoherence > 0.02"));
  EXPECT_TRUE(failed("incoherence >= 0.02"));
  EXPECT_FALSE(failed("incoherence < 0.02"));
  EXPECT_TRUE(failed("incoherence <= 0.02"));
  EXPECT_TRUE(failed("fps < 200"));
  EXPECT_FALSE(failed("frames < 40"));
  EXPECT_TRUE(failed("stage_ms.tonemap.p99_ms > 2.5"));
  EXPECT_TRUE(failed("nothing.value > 0")) << "a figure that is no number (NaN) cannot pass";
  auto b = parse_figure_bound("stage_ms.render.p99_ms > 1");
  ASSERT_TRUE(b.ok());
  auto missing = check_bounds({*b}, report);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::usage);
  EXPECT_NE(missing.error().message.find("no number at 'stage_ms.render.p99_ms'"),
            std::string::npos)
      << missing.error().message;
  auto local = parse_figure_bound("local_incoherence > 1");
  ASSERT_TRUE(local.ok());
  auto absent = check_bounds({*local}, report);
  ASSERT_FALSE(absent.ok());
  EXPECT_NE(absent.error().message.find("--no-measures"), std::string::npos);
}

TEST(SoakBounds, ASceneCarriesItsBoundsAndABadOneNamesTheField) {
  auto s = parse_scene(R"({"soak": {"fail_if": ["incoherence > 0.01", "change_p99 > 1.5"]}})",
                       "s.json", "/base");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->soak_fail_if, (std::vector<std::string>{"incoherence > 0.01", "change_p99 > 1.5"}));
  auto again = parse_scene(scene_to_json(*s), "again.json", "/base");
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->soak_fail_if, s->soak_fail_if) << "written back as read";
  const std::pair<const char*, const char*> bad[] = {
      {R"({"soak": {"fail_if": ["incoherence > 0.01", "flicker > 1"]}})",
       "s.json: field 'soak.fail_if[1]': \"flicker > 1\": no figure is named 'flicker'"},
      {R"({"soak": {"fail_if": "incoherence > 0.01"}})",
       "s.json: field 'soak.fail_if': expected an array of strings"},
      {R"({"soak": {"fail_if": [3]}})", "s.json: field 'soak.fail_if[0]': expected a string"},
      {R"({"soak": {"fail-if": []}})", "unknown field 'soak.fail-if'"}};
  for (const auto& [text, why] : bad) {
    auto r = parse_scene(text, "s.json", "/base");
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.error().message.find(why), std::string::npos) << r.error().message;
  }
}

}  // namespace
}  // namespace hdrcast
