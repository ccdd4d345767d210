// /api/state, /api/trace and /metrics bodies from a pipeline snapshot.
#include "http/state_json.h"

#include <fmt/format.h>

namespace hdrcast {

using json = nlohmann::json;

json state_json(const PipelineSnapshot& s, const ServiceFigures& service) {
  json stages = json::object();
  for (const auto& [name, st] : s.stages)
    stages[name] = {{"p50", st.p50}, {"p99", st.p99}, {"mean", st.mean}, {"count", st.count}};
  json stage_names = json::array();
  for (Stage stage : s.plan.stages) stage_names.push_back(std::string(to_string(stage)));
  int64_t failed_total = 0;
  for (const auto& [k, v] : s.failed) failed_total += v;
  return {{"scene", s.scene},
          {"stages", stage_names},
          {"pipeline", s.plan.describe()},
          {"frame", s.frame},
          {"src_frame", s.src_frame},
          {"source_frames", s.source_frames},
          {"fps", s.fps},
          {"fps_in", s.fps_in},
          {"fps_out", s.fps_out},
          {"stage_ms", stages},
          {"key", s.key},
          {"target", s.target},
          {"adapted", s.adapted},
          {"exposure", s.exposure},
          {"out_mean", s.out_mean},
          {"clients", service.clients},
          {"max_clients", service.max_clients},
          {"frames_in", s.frames_in},
          {"frames_out", s.frames_out},
          {"encoded", s.encoded},
          {"dropped", s.dropped},
          {"failed", {{"total", failed_total}, {"reasons", s.failed}}},
          {"nonfinite", s.nonfinite},
          {"paused", s.paused},
          {"kiosk", service.kiosk},
          {"width", service.width},
          {"height", service.height}};
}

json trace_json(const std::vector<TraceRow>& rows) {
  json out = json::array();
  for (const TraceRow& r : rows)
    out.push_back({{"frame", r.frame},
                   {"t", r.t},
                   {"src_frame", r.src_frame},
                   {"key", r.key},
                   {"target", r.target},
                   {"adapted", r.adapted},
                   {"exposure", r.exposure},
                   {"out_mean", r.out_mean},
                   {"decode_ms", r.decode_ms},
                   {"key_ms", r.key_ms},
                   {"tonemap_ms", r.tonemap_ms},
                   {"render_ms", r.render_ms},
                   {"encode_ms", r.encode_ms}});
  return out;
}

std::string metrics_text(const PipelineSnapshot& s, const ServiceFigures& service) {
  std::string out;
  auto counter = [&](const char* name, const char* help, int64_t v) {
    out += fmt::format("# HELP {0} {1}\n# TYPE {0} counter\n{0} {2}\n", name, help, v);
  };
  auto gauge = [&](const char* name, const char* help, double v) {
    out += fmt::format("# HELP {0} {1}\n# TYPE {0} gauge\n{0} {2}\n", name, help, v);
  };
  counter("hdrcast_frames_in_total", "Frames decoded.", s.frames_in);
  counter("hdrcast_frames_out_total", "Frames mapped and handed to the encoder.", s.frames_out);
  counter("hdrcast_frames_encoded_total", "Frames encoded to JPEG.", s.encoded);
  counter("hdrcast_frames_dropped_total", "Frames dropped for being late.", s.dropped);
  out +=
      "# HELP hdrcast_frames_failed_total Frames skipped as unreadable, by reason.\n# TYPE "
      "hdrcast_frames_failed_total counter\n";
  if (s.failed.empty()) out += "hdrcast_frames_failed_total{reason=\"none\"} 0\n";
  for (const auto& [k, v] : s.failed)
    out += fmt::format("hdrcast_frames_failed_total{{reason=\"{}\"}} {}\n", k, v);
  gauge("hdrcast_clients", "Streams attached.", service.clients);
  gauge("hdrcast_sender_streams",
        "Streams the sender thread sends (any others send from their own thread).",
        service.sender_streams);
  gauge("hdrcast_key", "Log-average luminance of the newest frame.", s.key);
  gauge("hdrcast_adapted_luminance", "Temporally adapted luminance.", s.adapted);
  gauge("hdrcast_exposure", "Scale applied by the tone map.", s.exposure);
  gauge("hdrcast_fps_out", "Output frames per second (smoothed).", s.fps_out);
  out +=
      "# HELP hdrcast_stage_duration_ms Time per frame in each stage.\n# TYPE "
      "hdrcast_stage_duration_ms histogram\n";
  for (const auto& [name, st] : s.stages) {
    for (size_t i = 0; i < StageStats::kBucketsMs.size(); ++i)
      out += fmt::format("hdrcast_stage_duration_ms_bucket{{stage=\"{}\",le=\"{:g}\"}} {}\n", name,
                         StageStats::kBucketsMs[i], st.buckets[i]);
    out += fmt::format("hdrcast_stage_duration_ms_bucket{{stage=\"{}\",le=\"+Inf\"}} {}\n", name,
                       st.count);
    out += fmt::format("hdrcast_stage_duration_ms_sum{{stage=\"{}\"}} {}\n", name, st.sum_ms);
    out += fmt::format("hdrcast_stage_duration_ms_count{{stage=\"{}\"}} {}\n", name, st.count);
  }
  return out;
}

}  // namespace hdrcast
