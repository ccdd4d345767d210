// What a CI job reads from a soak: the bounds checked (--fail-if, a scene's soak.fail_if), a
// JUnit XML file (--junit) and a Markdown job summary (--summary).
#pragma once

#include <string>
#include <vector>

#include "scene/soak_bounds.h"

namespace hdrcast {

// One run's checks: a single soak's, or one --compare variant's.
struct SoakVerdict {
  std::string variant;   // empty for a single soak
  bool run_ok = true;    // at least one frame, and every value finite (SoakStats::passed)
  std::string run_note;  // what the run case says (frames, nonfinite values)
  std::vector<BoundCheck> checks;
  double seconds = 0;
  bool failed() const;
};

// "incoherence > 0.01: 0.0234 (stability.temporal_incoherence.global)".
std::string describe_check(const BoundCheck& c);

// JUnit XML: a test suite per verdict (per variant with --compare), a case for the run and
// one per bound, the figure and the bound in a failure's message.
std::string junit_xml(const std::string& scene, const std::vector<SoakVerdict>& verdicts);

// The bounds as a Markdown table with a line saying whether the soak passed.
std::string bounds_markdown(const std::string& scene, const std::vector<SoakVerdict>& verdicts);

// The soak's bounds: the scene's, then --fail-if's, parsed; with --compare only those that
// each variant's report has (a usage error names one that is not).
Result<std::vector<FigureBound>> soak_bounds_of(const std::vector<std::string>& scene_bounds,
                                                const std::vector<std::string>& options,
                                                bool compare);

}  // namespace hdrcast
