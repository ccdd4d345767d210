// `hdrcast soak SCENE --compare none,clamp,exp,asym`: the same frames played once per
// adaptation variant, with every stability measure per variant, as a Markdown table, a JSON
// file and an SVG of key, adapted luminance and output brightness over time.
#pragma once

#include <string>
#include <vector>

#include "base/error.h"
#include "pipeline/pipeline.h"
#include "scene/frame_sequence.h"
#include "scene/scene.h"
#include "soak_stats.h"
#include "stability/frequency_response.h"

namespace hdrcast {

// One variant: a mode and optional parameters, "exp:speed_up=3:smoothing=0", over the scene's
// settings; a mode other than the scene's starts from its own default speeds.
struct CompareVariant {
  std::string name;
  Scene scene;
};

// Parses a comma-separated list of variants over `base`; errors name the variant and field.
Result<std::vector<CompareVariant>> parse_compare_variants(const std::string& list,
                                                           const Scene& base);

// What one variant's run gave: its figures, and per frame the curves the plot draws.
struct CompareRun {
  std::string name;
  std::string unreadable;  // no_frame_read_message() when no frame could be read, else empty
  SoakStats stats;
  std::vector<FrequencyPoint> response;
  double seconds = 0;
  std::vector<double> t, key, adapted, out_log2_mean;
};

struct CompareSettings {
  KernelIsa isa = KernelIsa::scalar;
  int64_t frames = -1;  // output frames per variant (-1: the sequence once)
  bool progress = false;
};

// Plays every variant; the strobe generator's lit and unlit keys drive the frequency response.
std::vector<CompareRun> run_compare(const std::vector<CompareVariant>& variants,
                                    const std::vector<FrameRef>& frames,
                                    const CompareSettings& settings);

std::string compare_markdown(const std::string& scene, const std::vector<CompareRun>& runs);
nlohmann::json compare_json(const std::string& scene, const std::vector<CompareRun>& runs);
std::string compare_svg(const std::string& scene, const std::vector<CompareRun>& runs);

}  // namespace hdrcast
