// soak --compare: variants, their runs, and the table, JSON and plot of the results.
#include "soak_compare.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "generate/sequence_generator.h"
#include "key/key_meter.h"
#include "pipeline/frame_hub.h"

namespace hdrcast {

namespace {

// "speed_up=3" as a JSON value: a number, true or false, else a string.
nlohmann::json value_of(const std::string& text) {
  if (text == "true") return true;
  if (text == "false") return false;
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  return text;
}

// The strobe generator's lit and unlit keys (its frames 0 and 2 at 30 fps).
std::pair<double, double> strobe_keys(KernelIsa isa, const Scene& scene) {
  const SequenceGenerator* g = find_sequence_generator("strobe");
  const GeneratorRequest r = resolve_request(*g, {});
  KeyMeter meter(key_kernels(isa));
  KeyOptions o;
  o.delta = scene.key.delta;
  double keys[2] = {0, 0};
  for (int i = 0; i < 2; ++i) {
    RgbeImage frame;
    g->render(r, 2 * i, frame);
    keys[i] = meter.measure(frame, RgbeToFloatParams{}, o);
  }
  return {keys[0], keys[1]};
}

std::string progress_bar(double done, int width = 30) {
  const int filled = std::clamp(int(done * width + 0.5), 0, width);
  return std::string(size_t(filled), '#') + std::string(size_t(width - filled), '.');
}

std::string number(double v, const char* format = "{:.4f}") {
  if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
  return fmt::format(fmt::runtime(format), v);
}

}  // namespace

Result<std::vector<CompareVariant>> parse_compare_variants(const std::string& list,
                                                           const Scene& base) {
  std::vector<CompareVariant> out;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t end = std::min(list.find(',', start), list.size());
    const std::string item = list.substr(start, end - start);
    start = end + 1;
    if (item.empty()) return Error{ErrorCode::usage, "--compare: an empty variant"};
    nlohmann::json adaptation = nlohmann::json::object();
    size_t at = 0;
    bool first = true;
    while (at <= item.size()) {
      const size_t stop = std::min(item.find(':', at), item.size());
      const std::string part = item.substr(at, stop - at);
      at = stop + 1;
      if (first) {
        if (!adapt_mode_from_string(part))
          return Error{ErrorCode::usage,
                       fmt::format("--compare: variant '{}': '{}' is not one of none, clamp, exp, "
                                   "asym",
                                   item, part)};
        adaptation["mode"] = part;
        first = false;
        continue;
      }
      const size_t eq = part.find('=');
      if (eq == std::string::npos || eq == 0)
        return Error{
            ErrorCode::usage,
            fmt::format("--compare: variant '{}': expected name=value, got '{}'", item, part)};
      adaptation[part.substr(0, eq)] = value_of(part.substr(eq + 1));
    }
    CompareVariant v{item, base};
    // Another mode starts from its own speeds (exp's are 1/s, asym's stops/s), not the scene's.
    if (adapt_mode_from_string(adaptation["mode"].get<std::string>()) != base.adaptation.mode) {
      v.scene.adaptation.speed_up = AdaptationSettings{}.speed_up;
      v.scene.adaptation.speed_down = AdaptationSettings{}.speed_down;
    }
    const nlohmann::json patch = {{"adaptation", adaptation}};
    if (auto r = apply_scene_json(v.scene, patch.dump(), "--compare variant '" + item + "'"); !r)
      return Error{ErrorCode::usage, r.error().message};
    out.push_back(std::move(v));
    if (end == list.size()) break;
  }
  return out;
}

std::vector<CompareRun> run_compare(const std::vector<CompareVariant>& variants,
                                    const std::vector<FrameRef>& frames,
                                    const CompareSettings& settings) {
  std::vector<CompareRun> runs;
  if (variants.empty()) return runs;
  const auto [lit, unlit] = strobe_keys(settings.isa, variants.front().scene);
  const int64_t total = settings.frames > 0 ? settings.frames : int64_t(frames.size());
  for (size_t i = 0; i < variants.size(); ++i) {
    const CompareVariant& v = variants[i];
    CompareRun run;
    run.name = v.name;
    run.stats.set_key_estimated(v.scene.key.estimated());
    FrameHub hub;
    LiveParamsStore params(LiveParams::from_scene(v.scene));
    PipelineOptions o;
    o.realtime = false;
    o.encode_always = true;
    o.isa = settings.isa;
    o.max_frames = total;
    o.stability = true;
    o.end_when_unreadable = true;
    auto last = std::chrono::steady_clock::now();
    o.on_frame = [&](const EncodedFrame&, const TraceRow& r) {
      run.stats.add(r);
      run.t.push_back(r.t);
      run.key.push_back(r.key);
      run.adapted.push_back(r.adapted);
      run.out_log2_mean.push_back(r.out_log2_mean);
      const auto now = std::chrono::steady_clock::now();
      if (settings.progress && now - last > std::chrono::milliseconds(200)) {
        last = now;
        const double done = (double(i) + double(run.t.size()) / double(total)) / variants.size();
        fmt::print(stderr, "\r[{}] {} ({} of {}): frame {} of {}   ", progress_bar(done), v.name,
                   i + 1, variants.size(), run.t.size(), total);
      }
    };
    const auto t0 = std::chrono::steady_clock::now();
    Pipeline pipeline(v.scene, frames, o, hub, params);
    pipeline.start();
    pipeline.wait();
    pipeline.stop();
    if (const PipelineSnapshot s = pipeline.snapshot(); s.unreadable) {
      run.unreadable = no_frame_read_message(s);
      runs.push_back(std::move(run));
      break;
    }
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.response = frequency_response(v.scene, lit, unlit, standard_strobe_rates());
    runs.push_back(std::move(run));
  }
  if (settings.progress)
    fmt::print(stderr, "\r[{}] {} variants done{:30}\n", progress_bar(1), variants.size(), "");
  return runs;
}

std::string compare_markdown(const std::string& scene, const std::vector<CompareRun>& runs) {
  std::string rates;
  std::string rule;
  if (!runs.empty())
    for (const FrequencyPoint& p : runs.front().response) {
      rates += fmt::format(" | {:g} Hz dB", p.hz);
      rule += "|---:";
    }
  std::string s = fmt::format(
      "Scene {}: every variant played on the same frames (temporal incoherence over 11-frame "
      "windows, mean and worst; brightness change of the output in stops; the exposure's "
      "modulation against a strobe key's).\n\n"
      "| variant | frames | incoherence | worst window | local | local worst | change p50 | "
      "change p99 | change max | explained by input | nonfinite{} |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:{}|\n",
      scene, rates, rule);
  for (const CompareRun& r : runs) {
    const auto g = r.stats.global_incoherence(), l = r.stats.local_incoherence();
    const auto b = r.stats.brightness_change();
    s += fmt::format(
        "| {} | {} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | "
        "{:.3f} | {} |",
        r.name, r.stats.frames(), g.mean, g.max, l.mean, l.max, b.p50, b.p99, b.max, b.explained,
        r.stats.nonfinite_values());
    for (const FrequencyPoint& p : r.response)
      s += fmt::format(" {} |", number(p.gain_db, "{:.1f}"));
    s += "\n";
  }
  return s;
}

nlohmann::json compare_json(const std::string& scene, const std::vector<CompareRun>& runs) {
  nlohmann::json variants = nlohmann::json::array();
  for (const CompareRun& r : runs) {
    nlohmann::json response = nlohmann::json::array();
    for (const FrequencyPoint& p : r.response)
      response.push_back({{"hz", p.hz},
                          {"key_stops", p.key_stops},
                          {"exposure_stops", p.exposure_stops},
                          {"gain_db", std::isfinite(p.gain_db) ? nlohmann::json(p.gain_db)
                                                               : nlohmann::json(nullptr)}});
    nlohmann::json j = r.stats.to_json();
    j["variant"] = r.name;
    j["seconds"] = r.seconds;
    j["frequency_response"] = response;
    variants.push_back(j);
  }
  return {{"scene", scene}, {"variants", variants}};
}

}  // namespace hdrcast
