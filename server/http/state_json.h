// The bodies of the read-only API routes: /api/state and /api/trace as JSON, /metrics as
// Prometheus text. Pure functions of a pipeline snapshot and a few service figures.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/pipeline.h"
#include "pipeline/trace_log.h"

namespace hdrcast {

// What the service adds to the pipeline's snapshot.
struct ServiceFigures {
  int clients = 0;         // streams attached to the hub
  int max_clients = 0;     // the stream limit
  int sender_streams = 0;  // streams on the sender thread
  bool kiosk = false;
  int width = 0, height = 0;  // of the newest frame (0 before the first)
};

nlohmann::json state_json(const PipelineSnapshot& s, const ServiceFigures& service);
nlohmann::json trace_json(const std::vector<TraceRow>& rows);
std::string metrics_text(const PipelineSnapshot& s, const ServiceFigures& service);

}  // namespace hdrcast
