// Soaks a CI job can gate on: --fail-if bounds (pass, fail, several, bad ones exit 2 before a
// frame is played), a scene's own soak.fail_if, --junit XML (parsed by Expat), --summary,
// --report with --compare, the worst window's place, and progress lines in a log.
#include <expat.h>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace hdrcast {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string strobe(int frames) {
  const std::string out = test::temp_path("gate-gen");
  const auto r = test::run_hdrcast_command("generate strobe --out " + out +
                                           " --size 64x36 --frames " + std::to_string(frames));
  EXPECT_EQ(r.code, 0) << r.err;
  return out + "/strobe";
}

// An element of the parsed XML: its name, attributes and text, and its parent's index.
struct XmlElement {
  std::string name, text;
  std::map<std::string, std::string> attributes;
  int parent = -1;
};

// The XML's elements in document order; empty (and a failure) unless it is well formed.
std::vector<XmlElement> parse_xml(const std::string& text) {
  struct State {
    std::vector<XmlElement> elements;
    std::vector<int> open;
  } state;
  XML_Parser parser = XML_ParserCreate("UTF-8");
  XML_SetUserData(parser, &state);
  XML_SetElementHandler(
      parser,
      [](void* user, const XML_Char* name, const XML_Char** attributes) {
        auto* s = static_cast<State*>(user);
        XmlElement e;
        e.name = name;
        e.parent = s->open.empty() ? -1 : s->open.back();
        for (int i = 0; attributes[i]; i += 2) e.attributes[attributes[i]] = attributes[i + 1];
        s->open.push_back(int(s->elements.size()));
        s->elements.push_back(std::move(e));
      },
      [](void* user, const XML_Char*) { static_cast<State*>(user)->open.pop_back(); });
  XML_SetCharacterDataHandler(parser, [](void* user, const XML_Char* chars, int length) {
    auto* s = static_cast<State*>(user);
    if (!s->open.empty()) s->elements[size_t(s->open.back())].text.append(chars, size_t(length));
  });
  const bool ok = XML_Parse(parser, text.data(), int(text.size()), 1) == XML_STATUS_OK;
  EXPECT_TRUE(ok) << XML_ErrorString(XML_GetErrorCode(parser)) << " at line "
                  << XML_GetCurrentLineNumber(parser) << "\n"
                  << text;
  XML_ParserFree(parser);
  return ok ? state.elements : std::vector<XmlElement>{};
}

std::vector<const XmlElement*> named(const std::vector<XmlElement>& all, const std::string& name) {
  std::vector<const XmlElement*> out;
  for (const XmlElement& e : all)
    if (e.name == name) out.push_back(&e);
  return out;
}

TEST(SoakGate, BoundsPassOrFailAndEveryFigureOverItsBoundIsNamed) {
  const std::string seq = strobe(30);
  // The strobe's output changes by stops from frame to frame; nothing is NaN.
  auto pass = test::run_hdrcast_command(
      "soak " + seq + " --frames 30 --fail-if \"nonfinite > 0\" --fail-if \"change_p50 < 0.5\"");
  EXPECT_EQ(pass.code, 0) << pass.err;
  EXPECT_NE(pass.err.find("soak: 2 bounds checked: passed"), std::string::npos) << pass.err;
  auto fail = test::run_hdrcast_command("soak " + seq +
                                        " --frames 30 --fail-if \"change_p50 > 0.5\" --fail-if "
                                        "\"nonfinite > 0\" --fail-if \"frames >= 30\"");
  EXPECT_EQ(fail.code, 1) << fail.err;
  EXPECT_NE(fail.err.find("soak: FAIL change_p50 > 0.5: "), std::string::npos) << fail.err;
  EXPECT_NE(fail.err.find("(stability.brightness_change_stops.p50)"), std::string::npos);
  EXPECT_NE(fail.err.find("soak: FAIL frames >= 30: 30 (frames)"), std::string::npos) << fail.err;
  EXPECT_EQ(fail.err.find("FAIL nonfinite"), std::string::npos) << "that bound holds";
  EXPECT_NE(fail.err.find("soak: 3 bounds checked: FAILED"), std::string::npos) << fail.err;
  EXPECT_TRUE(json::parse(fail.out).contains("stability")) << "the report is printed still";
}

TEST(SoakGate, ABadBoundIsExit2NamingItBeforeAFrameIsPlayed) {
  const std::string seq = strobe(4);
  const std::string report = test::temp_path("gate-bad.json");
  for (const char* bad : {"incoherence >> 1", "incoherenc > 1", "incoherence > x", "> 1"}) {
    auto r = test::run_hdrcast_command("soak " + seq + " --report " + report + " --fail-if \"" +
                                       bad + "\"");
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find(std::string("--fail-if \"") + bad + "\""), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(report)) << "refused before the run";
  }
  auto unmeasured =
      test::run_hdrcast_command("soak " + seq + " --no-measures --fail-if \"incoherence > 1\"");
  EXPECT_EQ(unmeasured.code, 2);
  EXPECT_NE(unmeasured.err.find("--no-measures"), std::string::npos) << unmeasured.err;
  // A dotted path is looked up in the report the run made.
  auto missing =
      test::run_hdrcast_command("soak " + seq + " --fail-if \"stage_ms.nope.p99_ms > 1\"");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("no number at 'stage_ms.nope.p99_ms'"), std::string::npos)
      << missing.err;
  auto good_path =
      test::run_hdrcast_command("soak " + seq + " --fail-if \"stage_ms.encode.p50_ms < 0\"");
  EXPECT_EQ(good_path.code, 0) << good_path.err;
}

TEST(SoakGate, JunitHasACasePerBoundWithTheFigureAndTheBoundInEachFailure) {
  const std::string seq = strobe(30);
  const std::string xml_path = test::temp_path("gate.xml"), md_path = test::temp_path("gate.md");
  auto r = test::run_hdrcast_command("soak " + seq +
                                     " --frames 30 --fail-if \"change_p50 > 0.5\" --fail-if "
                                     "\"nonfinite > 0\" --junit " +
                                     xml_path + " --summary " + md_path);
  EXPECT_EQ(r.code, 1) << r.err;
  const auto xml = parse_xml(test::read_file_text(xml_path));
  ASSERT_FALSE(xml.empty());
  EXPECT_EQ(xml[0].name, "testsuites");
  EXPECT_EQ(xml[0].attributes.at("tests"), "3");
  EXPECT_EQ(xml[0].attributes.at("failures"), "1");
  ASSERT_EQ(named(xml, "testsuite").size(), 1u);
  const auto cases = named(xml, "testcase");
  ASSERT_EQ(cases.size(), 3u);
  EXPECT_EQ(cases[0]->attributes.at("name"), "run: frames made, every value finite");
  EXPECT_EQ(cases[1]->attributes.at("name"), "fail if change_p50 > 0.5");
  EXPECT_EQ(cases[2]->attributes.at("name"), "fail if nonfinite > 0");
  const auto failures = named(xml, "failure");
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_EQ(&xml[size_t(failures[0]->parent)], cases[1]);
  const std::string& message = failures[0]->attributes.at("message");
  EXPECT_NE(message.find("change_p50 is "), std::string::npos) << message;
  EXPECT_NE(message.find("fails if > 0.5"), std::string::npos) << message;
  const std::string md = test::read_file_text(md_path);
  EXPECT_NE(md.find(": FAILED"), std::string::npos) << md;
  EXPECT_NE(md.find("| fail if `change_p50 > 0.5` |"), std::string::npos) << md;
  // Appended, as a job summary is.
  auto again = test::run_hdrcast_command("soak " + seq + " --frames 12 --summary " + md_path);
  EXPECT_EQ(again.code, 0);
  EXPECT_EQ(test::read_file_text(md_path).rfind(md, 0), 0u);
  EXPECT_GT(test::read_file_text(md_path).size(), md.size());
}

TEST(SoakGate, CompareChecksEachVariantAndWritesItsJsonToReport) {
  const std::string seq = strobe(30);
  const std::string prefix = test::temp_path("gate-compare"),
                    report = test::temp_path("gate-compare-report.json");
  auto first = test::run_hdrcast_command("soak " + seq + " --compare none,exp --compare-out " +
                                         prefix + " --report " + report);
  ASSERT_EQ(first.code, 0) << first.err;
  EXPECT_FALSE(fs::exists(prefix + ".json")) << "--report takes the comparison's JSON";
  const json j = json::parse(test::read_file_text(report));
  ASSERT_EQ(j["variants"].size(), 2u);
  const double none = j["variants"][0]["stability"]["brightness_change_stops"]["p50"];
  const double exp = j["variants"][1]["stability"]["brightness_change_stops"]["p50"];
  ASSERT_NE(none, exp);
  // A bound between the two fails one variant only.
  const double between = (none + exp) / 2;
  const std::string xml_path = test::temp_path("gate-compare.xml");
  auto gated = test::run_hdrcast_command(
      fmt::format("soak {} --compare none,exp --compare-out {} --fail-if \"change_p50 > {}\" "
                  "--junit {}",
                  seq, prefix, between, xml_path));
  EXPECT_EQ(gated.code, 1) << gated.err;
  const std::string failing = none > exp ? "none" : "exp", passing = none > exp ? "exp" : "none";
  EXPECT_NE(gated.err.find("soak: FAIL " + failing + ": change_p50 > "), std::string::npos)
      << gated.err;
  EXPECT_EQ(gated.err.find("soak: FAIL " + passing + ":"), std::string::npos) << gated.err;
  const auto xml = parse_xml(test::read_file_text(xml_path));
  const auto suites = named(xml, "testsuite");
  ASSERT_EQ(suites.size(), 2u);
  EXPECT_EQ(suites[0]->attributes.at("name"), "hdrcast soak strobe none");
  EXPECT_EQ(suites[failing == "none" ? 0 : 1]->attributes.at("failures"), "1");
  EXPECT_EQ(suites[failing == "none" ? 1 : 0]->attributes.at("failures"), "0");
  // A figure of a single run has no per-variant value.
  auto fps = test::run_hdrcast_command("soak " + seq + " --compare none --compare-out " + prefix +
                                       " --fail-if \"fps < 1\"");
  EXPECT_EQ(fps.code, 2);
  EXPECT_NE(fps.err.find("not of each --compare variant"), std::string::npos) << fps.err;
}

TEST(SoakGate, ASceneCarriesItsOwnBounds) {
  const std::string seq = strobe(20);
  const std::string scene = test::temp_path("gate-scene.json");
  std::ofstream(scene)
      << json{{"frames", seq + "/%04d.hdr"}, {"soak", {{"fail_if", {"change_p50 > 0.5"}}}}}.dump();
  auto r = test::run_hdrcast_command("soak " + scene + " --frames 20");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("soak: FAIL change_p50 > 0.5"), std::string::npos) << r.err;
  // --fail-if adds to them.
  auto both = test::run_hdrcast_command("soak " + scene + " --frames 20 --fail-if \"frames > 5\"");
  EXPECT_NE(both.err.find("soak: 2 bounds checked: FAILED"), std::string::npos) << both.err;
  std::ofstream(scene)
      << json{{"frames", seq + "/%04d.hdr"}, {"soak", {{"fail_if", {"flicker > 1"}}}}}.dump();
  auto bad = test::run_hdrcast_command("soak " + scene);
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_NE(bad.err.find("field 'soak.fail_if[0]'"), std::string::npos) << bad.err;
}

TEST(SoakGate, TheReportPlacesTheWorstWindowAndALogGetsProgressLines) {
  const std::string seq = strobe(30);
  auto r = test::run_hdrcast_command("soak " + seq + " --frames 30 --log-every 0.001");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  const json& ti = j["stability"]["temporal_incoherence"];
  const auto frames = ti["global_worst_window_frames"].get<std::vector<int64_t>>();
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1] - frames[0], 10) << "11 frames";
  EXPECT_GE(frames[0], 0);
  EXPECT_LE(frames[1], 29);
  const auto seconds = ti["global_worst_window_seconds"].get<std::vector<double>>();
  EXPECT_NEAR(seconds[1] - seconds[0], 10.0 / 30.0, 1e-9) << "the scene's 30 fps";
  EXPECT_EQ(ti["input_series"], "the key (exact)");
  EXPECT_FALSE(ti.contains("global_of_key"));
  // Not a terminal: whole lines, each with the running figures.
  EXPECT_NE(r.err.find("soak: frame "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" of 30, "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("incoherence "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);
  // An estimated key: the frames' own mean is the input, and the key's view is reported too.
  const std::string scene = test::temp_path("gate-subsampled.json");
  std::ofstream(scene) << json{{"frames", seq + "/%04d.hdr"}, {"key", {{"subsample", 2}}}}.dump();
  auto sub =
      test::run_hdrcast_command("soak " + scene + " --frames 20 --fail-if \"key_incoherence > 1\"");
  ASSERT_EQ(sub.code, 0) << sub.err;
  const json sub_report = json::parse(sub.out);
  const json& st = sub_report["stability"]["temporal_incoherence"];
  EXPECT_NE(st["input_series"].get<std::string>().find("estimated"), std::string::npos);
  EXPECT_TRUE(st.contains("global_of_key"));
}

}  // namespace
}  // namespace hdrcast
