// JUnit XML and Markdown for a soak's bounds (soak_reports.h).
#include "soak_reports.h"

#include <fmt/format.h>

namespace hdrcast {
namespace {

std::string xml_escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        // XML 1.0 has no other control characters than tab, newline and return.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r')
          out += ' ';
        else
          out += c;
    }
  }
  return out;
}

std::string figure_value(double v) {
  return fmt::format("{:.6g}", v);
}

}  // namespace

bool SoakVerdict::failed() const {
  if (!run_ok) return true;
  for (const BoundCheck& c : checks)
    if (c.failed) return true;
  return false;
}

std::string describe_check(const BoundCheck& c) {
  return fmt::format("{}: {} ({})", c.bound.text, figure_value(c.value), c.bound.path);
}

std::string junit_xml(const std::string& scene, const std::vector<SoakVerdict>& verdicts) {
  int tests = 0, failures = 0;
  double seconds = 0;
  for (const SoakVerdict& v : verdicts) {
    tests += 1 + int(v.checks.size());
    failures += !v.run_ok;
    for (const BoundCheck& c : v.checks) failures += c.failed;
    seconds += v.seconds;
  }
  std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  xml += fmt::format(
      "<testsuites name=\"hdrcast soak\" tests=\"{}\" failures=\"{}\" time=\"{:.3f}\">\n", tests,
      failures, seconds);
  for (const SoakVerdict& v : verdicts) {
    const std::string suite = v.variant.empty() ? scene : scene + " " + v.variant;
    const std::string classname =
        xml_escaped("soak." + scene + (v.variant.empty() ? "" : "." + v.variant));
    int suite_failures = !v.run_ok;
    for (const BoundCheck& c : v.checks) suite_failures += c.failed;
    xml += fmt::format(
        "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"0\" time=\"{:.3f}\">\n",
        xml_escaped("hdrcast soak " + suite), 1 + v.checks.size(), suite_failures, v.seconds);
    xml += fmt::format(
        "    <testcase classname=\"{}\" name=\"run: frames made, every value finite\" "
        "time=\"{:.3f}\"",
        classname, v.seconds);
    if (v.run_ok)
      xml += "/>\n";
    else
      xml += fmt::format(">\n      <failure message=\"{}\" type=\"run\"/>\n    </testcase>\n",
                         xml_escaped(v.run_note));
    for (const BoundCheck& c : v.checks) {
      xml += fmt::format("    <testcase classname=\"{}\" name=\"{}\" time=\"0\"", classname,
                         xml_escaped("fail if " + c.bound.text));
      if (!c.failed) {
        xml += "/>\n";
        continue;
      }
      const std::string message =
          fmt::format("{} is {}, past the bound: fails if {} {}", c.bound.name,
                      figure_value(c.value), to_string(c.bound.op), figure_value(c.bound.bound));
      xml += fmt::format(
          ">\n      <failure message=\"{}\" type=\"bound\">{}</failure>\n    </testcase>\n",
          xml_escaped(message), xml_escaped(describe_check(c)));
    }
    xml += "  </testsuite>\n";
  }
  xml += "</testsuites>\n";
  return xml;
}

std::string bounds_markdown(const std::string& scene, const std::vector<SoakVerdict>& verdicts) {
  bool failed = false;
  for (const SoakVerdict& v : verdicts) failed = failed || v.failed();
  std::string md = fmt::format("### hdrcast soak {}: {}\n\n", scene, failed ? "FAILED" : "passed");
  const bool variants = !verdicts.empty() && !verdicts.front().variant.empty();
  md += variants ? "| variant | check | value | result |\n|---|---|---:|---|\n"
                 : "| check | value | result |\n|---|---:|---|\n";
  for (const SoakVerdict& v : verdicts) {
    const std::string lead = variants ? "| " + v.variant + " " : "";
    md += fmt::format("{}| run: frames made, every value finite | {} | {} |\n", lead, v.run_note,
                      v.run_ok ? "pass" : "**FAIL**");
    for (const BoundCheck& c : v.checks)
      md += fmt::format("{}| fail if `{}` | {} | {} |\n", lead, c.bound.text, figure_value(c.value),
                        c.failed ? "**FAIL**" : "pass");
  }
  return md + "\n";
}

Result<std::vector<FigureBound>> soak_bounds_of(const std::vector<std::string>& scene_bounds,
                                                const std::vector<std::string>& options,
                                                bool compare) {
  std::vector<FigureBound> bounds;
  for (const auto* list : {&scene_bounds, &options})
    for (const std::string& text : *list) {
      const char* where = list == &options ? "--fail-if" : "the scene's soak.fail_if";
      auto b = parse_figure_bound(text);
      if (!b) return Error{ErrorCode::usage, fmt::format("{} {}", where, b.error().message)};
      if (compare && !b->per_variant)
        return Error{ErrorCode::usage,
                     fmt::format("{} \"{}\": '{}' is a figure of a single soak, not of each "
                                 "--compare variant",
                                 where, text, b->name)};
      bounds.push_back(std::move(*b));
    }
  return bounds;
}

}  // namespace hdrcast
