// /api/state, /api/trace, /api/channels and /metrics bodies from channel reports.
#include "http/state_json.h"

#include <fmt/format.h>

#include <functional>

namespace hdrcast {

using json = nlohmann::json;

namespace {

// A channel's fault (cut for viewers by the caller, as ChannelReport says).
json fault_json(const std::optional<Channel::Fault>& f) {
  if (!f) return nullptr;
  return {{"what", f->what}, {"message", f->message}, {"file", f->file}, {"since", f->unix_time}};
}

}  // namespace

json frame_cache_json(const PipelineSnapshot& s) {
  return {{"hits", s.cache_hits},
          {"misses", s.cache_misses},
          {"entries", s.cache_entries},
          {"bytes", s.cache_bytes},
          {"capacity_bytes", s.cache_capacity},
          {"decodes_left", s.cache_decodes_left}};
}

json state_json(const ChannelReport& c, const ServiceFigures& service) {
  const PipelineSnapshot& s = c.snapshot;
  json stages = json::object();
  for (const auto& [name, st] : s.stages)
    stages[name] = {{"p50", st.p50}, {"p99", st.p99}, {"mean", st.mean}, {"count", st.count}};
  json stage_names = json::array();
  for (Stage stage : s.plan.stages) stage_names.push_back(std::string(to_string(stage)));
  int64_t failed_total = 0;
  for (const auto& [k, v] : s.failed) failed_total += v;
  json rendition_list = json::array();
  for (const RenditionKey& k : c.renditions)
    rendition_list.push_back(
        {{"width", k.width > 0 ? json(k.width) : json(nullptr)}, {"hdr", k.hdr}});
  return {{"channel", c.name},
          {"running", c.running},
          {"scene", s.scene},
          {"stages", stage_names},
          {"pipeline", s.plan.describe()},
          {"tone_path", s.tone_path},
          {"rgbe_frames", s.rgbe_frames},
          {"frame_format", s.frame_format},
          {"frame_form", s.frame_form},
          {"frame_samples", s.frame_samples},
          {"frame", s.frame},
          {"src_frame", s.src_frame},
          {"source_frames", s.source_frames},
          {"live", s.live},
          {"fps", s.fps},
          {"fps_in", s.fps_in},
          {"fps_out", s.fps_out},
          {"stage_ms", stages},
          {"key", s.key},
          {"target", s.target},
          {"adapted", s.adapted},
          {"exposure", s.exposure},
          {"out_mean", s.out_mean},
          {"clients", c.viewers},
          {"renditions", c.renditions.size()},
          {"rendition_list", rendition_list},
          {"max_clients", service.max_clients},
          {"frames_in", s.frames_in},
          {"frames_out", s.frames_out},
          {"encoded", s.encoded},
          {"dropped", s.dropped},
          {"unchanged", s.unchanged},
          {"frame_cache", frame_cache_json(s)},
          {"service_frame_cache",
           {{"bytes", service.frame_cache_bytes},
            {"capacity_bytes", service.frame_cache_capacity},
            {"refused", service.frame_cache_refused}}},
          {"failed", {{"total", failed_total}, {"reasons", s.failed}}},
          {"nonfinite", s.nonfinite},
          {"paused", s.paused},
          {"kiosk", service.kiosk},
          {"started", service.started},
          {"control", service.control_auth ? "credentials" : "open"},
          {"width", c.width},
          {"height", c.height},
          {"unreadable", s.unreadable},
          {"fault", fault_json(c.fault)}};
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
                   {"encode_ms", r.encode_ms},
                   {"out_log2_mean", r.out_log2_mean},
                   {"incoherence", r.incoherence},
                   {"local_incoherence", r.local_incoherence}});
  return out;
}

json channels_json(const std::vector<ChannelReport>& channels, const std::string& default_channel,
                   const ServiceFigures& service) {
  json list = json::array();
  for (const ChannelReport& c : channels)
    list.push_back({{"name", c.name},
                    {"scene", c.snapshot.scene},
                    {"width", c.width},
                    {"height", c.height},
                    {"fps", c.snapshot.fps},
                    {"frames", c.snapshot.source_frames},
                    {"live", c.snapshot.live},
                    {"running", c.running},
                    {"viewers", c.viewers},
                    {"fault", fault_json(c.fault)},
                    {"url", fmt::format("/c/{}/", c.name)},
                    {"thumbnail", fmt::format("/c/{}/thumbnail.jpg", c.name)}});
  return {{"default", default_channel},
          {"active", service.active},
          {"max_active", service.max_active},
          {"channels", list}};
}

std::string metrics_text(const std::vector<ChannelReport>& channels,
                         const ServiceFigures& service) {
  std::string out;
  auto family = [&](const char* name, const char* type, const char* help) {
    out += fmt::format("# HELP {0} {1}\n# TYPE {0} {2}\n", name, help, type);
  };
  // One sample per channel (running channels only, for the pipeline's series).
  auto per_channel = [&](const char* name, const char* type, const char* help, bool running_only,
                         const std::function<double(const ChannelReport&)>& value) {
    family(name, type, help);
    for (const ChannelReport& c : channels)
      if (c.running || !running_only)
        out += fmt::format("{}{{channel=\"{}\"}} {}\n", name, c.name, value(c));
  };
  auto total = [&](const char* name, const char* type, const char* help, double v) {
    family(name, type, help);
    out += fmt::format("{} {}\n", name, v);
  };
  using R = const ChannelReport&;
  per_channel("hdrcast_channel_running", "gauge", "1 while the channel's pipeline runs.", false,
              [](R c) { return c.running ? 1.0 : 0.0; });
  per_channel("hdrcast_channel_faulty", "gauge",
              "1 while the channel cannot show its frames (its state's fault says why).", false,
              [](R c) { return c.fault ? 1.0 : 0.0; });
  per_channel("hdrcast_clients", "gauge", "Streams attached, by channel.", false,
              [](R c) { return double(c.viewers); });
  per_channel("hdrcast_renditions", "gauge", "Renditions (?width=, ?hdr=) in use, by channel.",
              false, [](R c) { return double(c.renditions.size()); });
  per_channel("hdrcast_frames_in_total", "counter", "Frames decoded in this run.", true,
              [](R c) { return double(c.snapshot.frames_in); });
  per_channel("hdrcast_frames_out_total", "counter",
              "Frames mapped and handed to the encoder in this run.", true,
              [](R c) { return double(c.snapshot.frames_out); });
  per_channel("hdrcast_frames_encoded_total", "counter", "Frames encoded to JPEG in this run.",
              true, [](R c) { return double(c.snapshot.encoded); });
  per_channel("hdrcast_frames_dropped_total", "counter", "Frames dropped for being late.", true,
              [](R c) { return double(c.snapshot.dropped); });
  per_channel("hdrcast_frames_unchanged_total", "counter",
              "Held frames not mapped or encoded again: nothing had changed.", true,
              [](R c) { return double(c.snapshot.unchanged); });
  per_channel("hdrcast_frame_cache_hits_total", "counter",
              "Frames the frame cache held, neither tone mapped nor encoded again.", true,
              [](R c) { return double(c.snapshot.cache_hits); });
  per_channel("hdrcast_frame_cache_misses_total", "counter",
              "Frames looked up in the frame cache and made.", true,
              [](R c) { return double(c.snapshot.cache_misses); });
  per_channel("hdrcast_frame_cache_bytes", "gauge", "JPEG bytes the frame cache holds.", true,
              [](R c) { return double(c.snapshot.cache_bytes); });
  // A series per reason that has happened (none before the first failure).
  family("hdrcast_frames_failed_total", "counter", "Frames skipped as unreadable, by reason.");
  for (const ChannelReport& c : channels) {
    if (!c.running) continue;
    for (const auto& [k, v] : c.snapshot.failed)
      out += fmt::format("hdrcast_frames_failed_total{{channel=\"{}\",reason=\"{}\"}} {}\n", c.name,
                         k, v);
  }
  per_channel("hdrcast_key", "gauge", "Log-average luminance of the newest frame.", true,
              [](R c) { return c.snapshot.key; });
  per_channel("hdrcast_adapted_luminance", "gauge", "Temporally adapted luminance.", true,
              [](R c) { return c.snapshot.adapted; });
  per_channel("hdrcast_exposure", "gauge", "Scale applied by the tone map.", true,
              [](R c) { return c.snapshot.exposure; });
  per_channel("hdrcast_fps_out", "gauge", "Output frames per second (smoothed).", true,
              [](R c) { return c.snapshot.fps_out; });
  // In seconds, Prometheus' base unit (the stages keep milliseconds).
  family("hdrcast_stage_duration_seconds", "histogram", "Time per frame in each stage.");
  for (const ChannelReport& c : channels) {
    if (!c.running) continue;
    for (const auto& [name, st] : c.snapshot.stages) {
      const std::string labels = fmt::format("channel=\"{}\",stage=\"{}\"", c.name, name);
      for (size_t i = 0; i < StageStats::kBucketsMs.size(); ++i)
        out += fmt::format("hdrcast_stage_duration_seconds_bucket{{{},le=\"{:g}\"}} {}\n", labels,
                           StageStats::kBucketsMs[i] / 1000, st.buckets[i]);
      out += fmt::format("hdrcast_stage_duration_seconds_bucket{{{},le=\"+Inf\"}} {}\n", labels,
                         st.count);
      out += fmt::format("hdrcast_stage_duration_seconds_sum{{{}}} {}\n", labels, st.sum_ms / 1000);
      out += fmt::format("hdrcast_stage_duration_seconds_count{{{}}} {}\n", labels, st.count);
    }
  }
  total("hdrcast_channels_active", "gauge", "Channels running.", service.active);
  total("hdrcast_sender_streams", "gauge",
        "Streams the sender thread sends (any others send from their own thread).",
        service.sender_streams);
  total("hdrcast_service_frame_cache_bytes", "gauge",
        "JPEG bytes all running channels' frame caches hold together.",
        double(service.frame_cache_bytes));
  total("hdrcast_service_frame_cache_capacity_bytes", "gauge",
        "The most all running channels' frame caches may hold together.",
        double(service.frame_cache_capacity));
  total("hdrcast_service_frame_cache_refused_total", "counter",
        "Frames not kept because the service's frame cache budget was spent.",
        double(service.frame_cache_refused));
  return out;
}

}  // namespace hdrcast
