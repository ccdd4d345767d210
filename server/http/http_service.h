// The HTTP interface of `serve` (docs/SPEC.md §4) on cpp-httplib: the page, the MJPEG stream,
// snapshots, state, live parameters, control, trace and Prometheus metrics.
#pragma once

#include <memory>
#include <string>

#include "base/error.h"
#include "exposure/live_params.h"
#include "pipeline/frame_hub.h"
#include "pipeline/pipeline.h"

namespace hdrcast {

struct HttpOptions {
  std::string host = "127.0.0.1";
  int port = 8080;        // 0: any free port
  int max_clients = 128;  // streams at once; one more gets 503
  std::string web_root;   // serve the page from this folder instead of the built-in copy
  bool kiosk = false;     // `/` shows the stream alone
  std::string auth;       // "user:password": HTTP basic authentication on every route
};

class HttpService {
 public:
  HttpService(Pipeline& pipeline, FrameHub& hub, LiveParamsStore& params, HttpOptions options);
  ~HttpService();
  // Binds; returns the port (the chosen one for port 0).
  Result<int> bind();
  void start();  // serves on a background thread
  void stop();   // closes the listener and ends every stream; idempotent

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hdrcast
