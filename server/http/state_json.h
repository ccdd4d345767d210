// The bodies of the read-only API routes: a channel's /api/state and /api/trace and the
// service's /api/channels as JSON, /metrics as Prometheus text with every series labelled by
// channel. Pure functions of pipeline snapshots and a few service figures.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "channels/channel.h"
#include "pipeline/pipeline.h"
#include "pipeline/renditions.h"
#include "pipeline/trace_log.h"

namespace hdrcast {

// One channel as the routes report it.
struct ChannelReport {
  std::string name;
  bool running = false;
  int viewers = 0;                       // streams attached to its hub and its renditions
  std::vector<RenditionKey> renditions;  // of ?width= and ?hdr= in use (kMaxRenditions at most)
  int width = 0, height = 0;             // output size (0 when unknown)
  PipelineSnapshot snapshot;  // a stopped channel's holds its scene, plan and frame count
  // Why it cannot show its frames, if it cannot: as a viewer may read it (no folder in the
  // message, the file's name alone).
  std::optional<Channel::Fault> fault;
};

// What the service adds.
struct ServiceFigures {
  int max_clients = 0;     // the stream limit
  int sender_streams = 0;  // streams on the sender thread
  bool kiosk = false;
  int active = 0;             // channels running
  int max_active = 0;         // at most
  bool control_auth = false;  // steering needs the operator's credentials
  // When this server process started, seconds since the Unix epoch: a page that sees it change
  // knows the server restarted (and that its stream's connection is gone).
  double started = 0;
  // All running channels' frame caches together (FrameCacheBudget): bytes held, the bound, and
  // the frames not kept for want of room under it.
  int64_t frame_cache_bytes = 0, frame_cache_capacity = 0, frame_cache_refused = 0;
};

nlohmann::json state_json(const ChannelReport& c, const ServiceFigures& service);
// A pipeline's frame cache: hits, misses, entries, bytes, capacity_bytes, decodes_left (in
// /api/state and soak's report).
nlohmann::json frame_cache_json(const PipelineSnapshot& s);
nlohmann::json trace_json(const std::vector<TraceRow>& rows);
// Each channel's name, scene, size, fps, frames, state, viewers and URLs.
nlohmann::json channels_json(const std::vector<ChannelReport>& channels,
                             const std::string& default_channel, const ServiceFigures& service);
std::string metrics_text(const std::vector<ChannelReport>& channels, const ServiceFigures& service);

}  // namespace hdrcast
