// The HTTP interface of `serve` (docs/SPEC.md §4) on cpp-httplib: the library page and channel
// list, and for every channel (under /c/NAME/, and at / for the default one) the page, the
// MJPEG stream, snapshots, thumbnail, state, live parameters, control and trace; Prometheus
// metrics of all.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "base/error.h"
#include "channels/channel_manager.h"
#include "channels/playlist.h"
#include "http/connection_gate.h"

namespace hdrcast {

struct HttpOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port
  // Listen on this Unix socket instead of host:port (a proxy on the same host). A socket file
  // left there by an earlier run is replaced; one a server listens on, or any other file, is
  // an error.
  std::string unix_path;
  int max_clients = 128;  // streams at once; one more gets 503
  std::string web_root;   // serve the page from this folder instead of the built-in copy
  bool kiosk = false;     // `/` shows the default channel's stream alone
  std::string auth;       // "user:password": HTTP basic authentication on every route
  // "user:password" for the routes that change state (POST api/params, POST api/control);
  // the others stay open (or under `auth`, which these credentials also pass).
  std::string control_auth;
  // CORS: Access-Control-Allow-Origin on every response, if set; also the one other origin
  // whose pages may POST (besides the server's own).
  std::string allow_origin;
  // Host names a loopback server answers besides loopback ones ("*": any); others get 403.
  std::vector<std::string> allow_hosts;
  ConnectionLimits limits;  // of each connection before and between its requests
};

// The largest request body taken (a POST of api/params or api/control), in bytes.
constexpr size_t kMaxBody = 64 * 1024;

class HttpService {
 public:
  // With a playlist, the routes at / follow it: its stream goes from channel to channel, the
  // others mean the channel on air.
  HttpService(ChannelManager& channels, HttpOptions options, Playlist* playlist = nullptr);
  ~HttpService();
  // Binds; returns the port (the chosen one for port 0; 0 on a Unix socket).
  Result<int> bind();
  void start();  // serves on a background thread
  void stop();   // closes the listener and ends every stream; idempotent (channels run on)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hdrcast
