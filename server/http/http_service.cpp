// Routes of `serve`, one named handler each, registered from two tables: the service's
// (service_routes()) and each channel's (channel_routes(), at /c/NAME/ and at / for the default
// channel). A channel name in a path is looked up among the channels, never used as a path.
// Connections come through the ConnectionGate (a whole, bounded head before any worker sees
// them); a worker answers one request through cpp-httplib's router and gives the connection
// back. Before routing: the Host (a loopback server answers loopback names and --allow-host
// ones), credentials, and for the routes that steer the Origin and a JSON Content-Type. One
// thread sends every stream (stream_sender.h); each stream's worker only waits for it to end.
#include "http/http_service.h"

#include <fmt/format.h>
#include <httplib.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <span>
#include <thread>

#include "base/viewer_text.h"
#include "channels/channel_manager.h"
#include "http/basic_auth.h"
#include "http/connection_gate.h"
#include "http/connection_stream.h"
#include "http/lifo_thread_pool.h"
#include "http/listen_socket.h"
#include "http/params_json.h"
#include "http/request_server.h"
#include "http/state_json.h"
#include "http/stream_parts.h"
#include "http/stream_query.h"
#include "http/stream_sender.h"
#include "http/web_assets.h"
#include "pipeline/pacing.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;
using Request = httplib::Request;
using Response = httplib::Response;
constexpr const char* kAssetPattern = R"(([a-z0-9._-]+\.(js|css|svg|html)))";
constexpr const char* kChannelPrefix = "/c/([^/]+)/";

void send_error(Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(json{{"error", message}}.dump(), "application/json");
}

// The connection a worker answers now: its socket (a stream hands it to the sender), and
// whether it must close after this answer (a refusal that left a body unread).
struct Serving {
  int fd = -1;
  bool close_after = false;
  httplib::Request* request = nullptr;  // the request being answered, as parsed
};
thread_local Serving* serving = nullptr;

std::string lowercase(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// "host:port", "[v6]:port" or "host" -> the host, lowercased, without brackets.
std::string host_of(const std::string& authority) {
  if (!authority.empty() && authority.front() == '[') {
    const size_t close = authority.find(']');
    return lowercase(
        authority.substr(1, close == std::string::npos ? std::string::npos : close - 1));
  }
  return lowercase(authority.substr(0, authority.find(':')));
}

// Processes may open many connections (each stream one, each waiting head one): take every
// descriptor the hard limit allows. Returns the soft limit now in force.
size_t raise_descriptor_limit() {
  rlimit r{};
  if (getrlimit(RLIMIT_NOFILE, &r) != 0) return 1024;
  if (r.rlim_cur < r.rlim_max) {
    r.rlim_cur = std::min<rlim_t>(r.rlim_max, 1 << 20);
    setrlimit(RLIMIT_NOFILE, &r);
    getrlimit(RLIMIT_NOFILE, &r);
  }
  return size_t(r.rlim_cur);
}

}  // namespace

struct HttpService::Impl {
  ChannelManager& channels;
  HttpOptions options;
  Playlist* playlist;
  RequestServer server;
  std::atomic<int> streams{0};
  const double started = unix_seconds();  // ServiceFigures::started
  StreamSender sender;
  LifoThreadPool workers;
  ConnectionGate gate;
  ListenSocket listener;
  bool check_host = false;  // a loopback TCP server: only loopback and --allow-host names
  std::string unix_bound;   // the Unix socket's file, removed at stop()

  enum class Method { get, post };
  using ServiceHandler = void (Impl::*)(const Request&, Response&);
  using ChannelHandler = void (Impl::*)(Channel&, const Request&, Response&);
  struct ServiceRoute {
    Method method;
    const char* pattern;
    ServiceHandler handle;
  };
  struct ChannelRoute {
    Method method;
    const char* path;  // after "/" (the default channel) or "/c/NAME/"
    ChannelHandler handle;
  };
  // The routes of the service as a whole.
  static std::span<const ServiceRoute> service_routes() {
    static const ServiceRoute table[] = {
        {Method::get, "/", &Impl::front_page},
        {Method::get, "/api/channels", &Impl::channel_list},
        {Method::get, "/metrics", &Impl::metrics},
        {Method::get, "/c/([^/]+)", &Impl::to_channel_page},
    };
    return table;
  }
  // The routes of each channel. A known path asked with a method it does not take gets 405
  // with the methods it does (refuse_other_methods).
  static std::span<const ChannelRoute> channel_routes() {
    static const ChannelRoute table[] = {
        {Method::get, "", &Impl::channel_page},
        {Method::get, kAssetPattern, &Impl::asset},
        {Method::get, "stream.mjpg", &Impl::stream},
        {Method::get, "snapshot.jpg", &Impl::snapshot},
        // ustreamer's names (Home Assistant, OctoPrint, Frigate are set up with these).
        {Method::get, "stream", &Impl::stream},
        {Method::get, "snapshot", &Impl::snapshot},
        {Method::get, "thumbnail.jpg", &Impl::thumbnail},
        {Method::get, "api/state", &Impl::state},
        {Method::get, "api/params", &Impl::get_params},
        {Method::get, "api/schema", &Impl::params_schema},
        {Method::post, "api/params", &Impl::post_params},
        {Method::post, "api/control", &Impl::control},
        {Method::get, "api/trace", &Impl::trace},
    };
    return table;
  }

  Impl(ChannelManager& c, HttpOptions o, Playlist* p)
      : channels(c),
        options(std::move(o)),
        playlist(p),
        workers(size_t(options.max_clients) + 16),
        gate(gate_limits(options), [this](Connection conn) { dispatch(std::move(conn)); }) {
    for (const auto& channel : channels.channels()) {
      sender.watch(channel->hub());
      for (int i = 0; i < kMaxRenditions; ++i) sender.watch(channel->renditions().hub(i));
    }
    if (playlist) sender.watch(playlist->hub());
    // What the answers' Keep-Alive header announces: the gate's idle time and request count.
    server.set_keep_alive_timeout(time_t(options.limits.idle.count() / 1000));
    server.set_keep_alive_max_count(size_t(options.limits.requests_per_connection));
    server.set_payload_max_length(kMaxBody);
    check_before_routing();
    allow_cross_origin();
    std::vector<std::pair<std::string, Method>> registered;
    auto add = [&](Method method, const std::string& pattern, httplib::Server::Handler handler) {
      if (method == Method::get)
        server.Get(pattern, std::move(handler));
      else
        server.Post(pattern, std::move(handler));
      registered.emplace_back(pattern, method);
    };
    for (const ServiceRoute& r : service_routes())
      add(r.method, r.pattern, [this, handle = r.handle](const Request& req, Response& res) {
        (this->*handle)(req, res);
      });
    for (const ChannelRoute& r : channel_routes()) {
      add(r.method, std::string("/") + r.path,
          [this, handle = r.handle](const Request& req, Response& res) {
            if (playlist && handle == &Impl::stream) return playlist_stream(req, res);
            if (playlist && handle == &Impl::state) return playlist_state(req, res);
            (this->*handle)(root_channel(), req, res);
          });
      add(r.method, std::string(kChannelPrefix) + r.path,
          [this, handle = r.handle](const Request& req, Response& res) {
            Channel* channel = channels.find(std::string(req.matches[1]));
            if (!channel)
              return send_error(res, 404, "no such channel (GET /api/channels lists them)");
            (this->*handle)(*channel, req, res);
          });
    }
    refuse_other_methods(registered);
    server.set_error_handler([](const Request&, Response& res) {
      if (res.body.empty())
        res.set_content(json{{"error", fmt::format("HTTP {}", res.status)}}.dump(),
                        "application/json");
    });
  }

  // A request that changes state: a POST to api/params or api/control, of any channel.
  static bool steers(const Request& req) {
    if (req.method != "POST") return false;
    for (const char* tail : {"/api/params", "/api/control"}) {
      const std::string_view t(tail);
      if (req.path.size() >= t.size() &&
          req.path.compare(req.path.size() - t.size(), t.size(), t) == 0)
        return true;
    }
    return false;
  }

  static ConnectionLimits gate_limits(const HttpOptions& o) {
    ConnectionLimits limits = o.limits;
    // Room for the streams, their workers and the files the pipelines read, beside the heads.
    const size_t descriptors = raise_descriptor_limit();
    const size_t reserved = size_t(o.max_clients) * 2 + 256;
    const size_t room = descriptors > reserved + 64 ? descriptors - reserved : 64;
    limits.max_waiting = std::min(limits.max_waiting, room);
    limits.max_open = std::min(limits.max_open, room + size_t(o.max_clients) + 16);
    return limits;
  }

  // A complete head from the gate: answered on a worker.
  void dispatch(Connection conn) {
    workers.enqueue([this, c = std::make_shared<Connection>(std::move(conn))]() mutable {
      serve_connection(std::move(*c));
    });
  }

  // One request of the connection; then it goes back to the gate to wait for the next, or is
  // closed.
  void serve_connection(Connection c) {
    if (gate.stopping()) {
      ::close(c.fd);
      gate.closed();
      return;
    }
    ConnectionStream stream(c, gate.stop_fd(), gate.limits().head_time, {});
    ++c.served;
    const bool last = c.served >= gate.limits().requests_per_connection;
    Serving now{c.fd};
    serving = &now;
    bool closed = false;
    const bool answered = server.serve(stream, last, closed, [&now](httplib::Request& req) {
      // No route answers with a part of a body (a stream has no length; pages and pictures are
      // small): a Range is ignored, as RFC 9110 allows, and the answer is a 200 with it all.
      req.ranges.clear();
      now.request = &req;
    });
    serving = nullptr;
    if (answered && !closed && !last && !now.close_after && !stream.failed()) {
      stream.keep_unread();
      gate.give_back(std::move(c));
    } else {
      ::close(c.fd);
      gate.closed();
    }
  }

  // A refusal before routing: the answer, and the connection closed after it (a body the
  // client sent is not read).
  static httplib::Server::HandlerResponse refuse(Response& res, int status,
                                                 const std::string& message) {
    send_error(res, status, message);
    if (serving) serving->close_after = true;
    return httplib::Server::HandlerResponse::Handled;  // CORS headers: allow_cross_origin()
  }

  // Whether the request's Host names this server: any, unless it listens on loopback; then a
  // loopback name or address, or one of --allow-host (a page on another name that resolves to
  // 127.0.0.1, DNS rebinding, is refused). A request without Host (HTTP/1.0) passes.
  bool host_allowed(const Request& req) const {
    if (!check_host || !req.has_header("Host")) return true;
    const std::string host = host_of(req.get_header_value("Host"));
    if (is_loopback_host(host)) return true;
    for (const std::string& allowed : options.allow_hosts)
      if (allowed == "*" || lowercase(allowed) == host) return true;
    return false;
  }

  // Whether a request that steers may come from its page: one with no Origin (not a browser's
  // cross-origin request), the server's own, or --allow-origin's.
  bool origin_allowed(const Request& req) const {
    if (!req.has_header("Origin")) return true;
    const std::string origin = req.get_header_value("Origin");
    if (!options.allow_origin.empty() &&
        (options.allow_origin == "*" || origin == options.allow_origin))
      return true;
    const size_t scheme = origin.find("://");
    if (scheme == std::string::npos || !req.has_header("Host")) return false;
    return lowercase(origin.substr(scheme + 3)) == lowercase(req.get_header_value("Host"));
  }

  // Before routing, in order: the Host, the credentials (`--auth` on every route,
  // `--control-auth` on the routes that steer, whose credentials also pass `--auth`), and for
  // a route that steers its Origin and a JSON body (a cross-origin form or no-cors fetch can
  // send no such body without a preflight, which is refused).
  void check_before_routing() {
    const std::string view = options.auth.empty() ? "" : basic_credentials(options.auth);
    const std::string control =
        options.control_auth.empty() ? "" : basic_credentials(options.control_auth);
    server.set_pre_routing_handler([view, control, this](const Request& req, Response& res) {
      if (!host_allowed(req))
        return refuse(res, 403,
                      fmt::format("this server does not answer for the host '{}' (--allow-host "
                                  "names the ones it may)",
                                  host_of(req.get_header_value("Host"))));
      if (req.method == "OPTIONS" && !options.allow_origin.empty())
        return httplib::Server::HandlerResponse::Unhandled;  // a CORS preflight has no credentials
      if (const auto denied = authorize(req, res, view, control)) return *denied;
      if (!steers(req)) return httplib::Server::HandlerResponse::Unhandled;
      if (!origin_allowed(req))
        return refuse(res, 403,
                      fmt::format("changes are not taken from pages of {} (--allow-origin)",
                                  req.get_header_value("Origin")));
      const std::string type = req.get_header_value("Content-Type");
      std::string media = lowercase(type.substr(0, type.find(';')));
      while (!media.empty() && media.back() == ' ') media.pop_back();
      if (media != "application/json")
        return refuse(res, 415, "the body must be JSON, sent with Content-Type: application/json");
      return httplib::Server::HandlerResponse::Unhandled;
    });
  }

  // Basic authentication, when asked for: nothing if the request may go on, else the 401.
  std::optional<httplib::Server::HandlerResponse> authorize(const Request& req, Response& res,
                                                            const std::string& view,
                                                            const std::string& control) const {
    if (view.empty() && control.empty()) return std::nullopt;
    const std::string given = req.get_header_value("Authorization");
    const bool operator_only = !control.empty() && steers(req);
    const bool is_control = !control.empty() && authorization_matches(given, control);
    const bool allowed = operator_only
                             ? is_control
                             : view.empty() || authorization_matches(given, view) || is_control;
    if (allowed) return std::nullopt;
    res.set_header("WWW-Authenticate", operator_only
                                           ? "Basic realm=\"hdrcast control\", charset=\"UTF-8\""
                                           : "Basic realm=\"hdrcast\", charset=\"UTF-8\"");
    return refuse(res, 401,
                  operator_only ? "changing this needs the operator's credentials (--control-auth)"
                                : "authentication required");
  }

  // --allow-origin: the header on every response, and preflights answered for any path.
  void allow_cross_origin() {
    if (options.allow_origin.empty()) return;
    server.set_post_routing_handler([origin = options.allow_origin](const Request&, Response& res) {
      res.set_header("Access-Control-Allow-Origin", origin);
      if (origin != "*") res.set_header("Vary", "Origin");
    });
    server.Options(".*", [origin = options.allow_origin](const Request&, Response& res) {
      res.status = 204;
      res.set_header("Access-Control-Allow-Methods", "GET, POST, OPTIONS");
      res.set_header("Access-Control-Allow-Headers", "Content-Type, Authorization");
      res.set_header("Access-Control-Max-Age", "600");
    });
  }

  // 405 with an Allow header for each registered path asked with a method it does not take.
  void refuse_other_methods(const std::vector<std::pair<std::string, Method>>& registered) {
    std::vector<std::pair<std::string, std::string>> allowed;  // pattern, "GET, POST"
    for (const auto& [pattern, method] : registered) {
      const char* name = method == Method::get ? "GET" : "POST";
      auto it = std::find_if(allowed.begin(), allowed.end(),
                             [&](const auto& a) { return a.first == pattern; });
      if (it == allowed.end())
        allowed.emplace_back(pattern, name);
      else
        it->second += std::string(", ") + name;
    }
    for (const auto& [pattern, allow] : allowed) {
      auto refuse = [allow = allow](const Request& req, Response& res) {
        res.set_header("Allow", allow);
        send_error(res, 405,
                   fmt::format("{} is not allowed here (allowed: {})", req.method, allow));
      };
      if (allow.find("POST") == std::string::npos) server.Post(pattern, refuse);
      if (allow.find("GET") == std::string::npos) server.Get(pattern, refuse);
      server.Put(pattern, refuse);
      server.Delete(pattern, refuse);
      server.Patch(pattern, refuse);
    }
  }

  ServiceFigures service_figures() const {
    return {.max_clients = options.max_clients,
            .sender_streams = sender.streams(),
            .kiosk = options.kiosk,
            .active = channels.active(),
            .max_active = channels.options().max_active,
            .control_auth = !options.control_auth.empty(),
            .started = started,
            .frame_cache_bytes = int64_t(channels.frame_cache_budget().held()),
            .frame_cache_capacity = int64_t(channels.frame_cache_budget().capacity()),
            .frame_cache_refused = channels.frame_cache_budget().refused()};
  }

  // The channel the routes at / mean: the playlist's on air, else the default.
  Channel& root_channel() const {
    return playlist ? playlist->on_air() : channels.default_channel();
  }

  static ChannelReport report(Channel& c) {
    ChannelReport r;
    r.name = c.name();
    r.snapshot = c.snapshot();
    r.running = c.running();
    r.viewers = c.viewers();
    r.renditions = c.renditions().keys();
    r.fault = c.fault();
    if (r.fault) {  // as a viewer may read it
      r.fault->message = c.viewer_text(r.fault->message);
      r.fault->file = std::filesystem::path(r.fault->file).filename().string();
    }
    r.width = c.entry().width;
    r.height = c.entry().height;
    if (const auto frame = c.hub().latest()) {
      r.width = frame->width;
      r.height = frame->height;
    }
    return r;
  }

  std::vector<ChannelReport> reports() const {
    std::vector<ChannelReport> out;
    for (const auto& c : channels.channels()) out.push_back(report(*c));
    return out;
  }

  // Starts the channel for a viewer; false (and 503 with the reason) if it cannot start.
  bool use(Channel& c, Response& res, bool attach = false) {
    auto r = channels.use(c, attach);
    if (!r) send_error(res, 503, c.viewer_text(r.error().message));
    return r.ok();
  }

  // A file of the page: from --web-root if given, else the copy built in.
  bool serve_asset(const std::string& name, Response& res) {
    if (!options.web_root.empty()) {
      // Only plain names of files directly in the folder: no separators, no dot-dot, no dot
      // files; and the file, links resolved, must be a regular file inside the folder.
      if (name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789._-") != std::string::npos ||
          name.find("..") != std::string::npos || name.front() == '.')
        return false;
      std::error_code ec;
      const auto root = std::filesystem::canonical(options.web_root, ec);
      if (ec) return false;
      const auto file = std::filesystem::canonical(root / name, ec);
      if (ec || file.parent_path() != root || !std::filesystem::is_regular_file(file, ec))
        return false;
      std::ifstream f(file, std::ios::binary | std::ios::ate);
      if (!f) return false;
      std::string body(size_t(f.tellg()), '\0');
      f.seekg(0);
      f.read(body.data(), std::streamsize(body.size()));
      const WebAsset* known = find_web_asset(name);
      res.set_content(body, known ? std::string(known->content_type) : "application/octet-stream");
      return true;
    }
    const WebAsset* a = find_web_asset(name);
    if (!a) return false;
    res.set_content(std::string(a->body), std::string(a->content_type));
    return true;
  }

  // `/`: the library, unless there is one channel or this is a kiosk (--kiosk, or `?kiosk=1`
  // asked of any server): then the page of the default channel or the playlist on air.
  void front_page(const Request& req, Response& res) {
    if (mjpg_streamer_action(nullptr, req, res)) return;
    if (options.kiosk || channels.channels().size() == 1 || req.get_param_value("kiosk") == "1")
      return channel_page(root_channel(), req, res);
    if (!serve_asset("library.html", res)) send_error(res, 500, "the library page is missing");
  }

  // mjpg-streamer's /?action=stream and /?action=snapshot (VLC, ffmpeg, OctoPrint, Home
  // Assistant are set up with these): of `c`, or at / of the channel the routes there mean.
  bool mjpg_streamer_action(Channel* c, const Request& req, Response& res) {
    if (!req.has_param("action")) return false;
    const std::string action = req.get_param_value("action");
    if (action == "stream") {
      if (!c && playlist) {
        playlist_stream(req, res);
      } else {
        stream(c ? *c : root_channel(), req, res);
      }
    } else if (action == "snapshot") {
      snapshot(c ? *c : root_channel(), req, res);
    } else {
      send_error(res, 400, "'action' must be stream or snapshot (mjpg-streamer's names)");
    }
    return true;
  }

  void to_channel_page(const Request& req, Response& res) {
    if (!channels.find(std::string(req.matches[1])))
      return send_error(res, 404, "no such channel (GET /api/channels lists them)");
    res.set_redirect(fmt::format("/c/{}/", std::string(req.matches[1])), 301);
  }

  void channel_list(const Request&, Response& res) {
    res.set_content(
        channels_json(reports(), channels.default_channel().name(), service_figures()).dump(),
        "application/json");
  }

  // The channel's page starts it (a viewer is coming); a channel that cannot start still gets
  // its page, whose stream then says why.
  void channel_page(Channel& c, const Request& req, Response& res) {
    if (mjpg_streamer_action(&c, req, res)) return;
    (void)channels.use(c);
    if (!serve_asset("index.html", res)) send_error(res, 500, "the page is missing");
  }

  void asset(Channel&, const Request& req, Response& res) {
    if (!serve_asset(req.matches[req.matches.size() - 2], res))
      send_error(res, 404, "no such file");
  }

  // `?fps=` and `?width=` of a stream or snapshot; a 400 that says why when malformed.
  static std::optional<StreamQuery> stream_query(const Request& req, Response& res) {
    auto value = [&req](const char* name) -> std::optional<std::string_view> {
      if (!req.has_param(name)) return std::nullopt;
      return std::string_view(req.params.find(name)->second);
    };
    auto q = parse_stream_query(value("fps"), value("width"), value("hdr"));
    if (!q) {
      send_error(res, 400, q.error().message);
      return std::nullopt;
    }
    return *q;
  }

  // Whether the query asks for another rendition than the channel's own stream.
  static bool wants_rendition(const StreamQuery& q) { return q.width > 0 || q.hdr; }

  // `?width=` at or above channel `c`'s own width asks for the frame as it is: a client set up
  // with one width for every channel gets the small ones whole.
  static StreamQuery for_channel(StreamQuery q, const Channel& c) {
    if (q.width > 0 && c.entry().width > 0 && q.width >= c.entry().width) q.width = 0;
    return q;
  }

  // The rendition slot the query asks of channel `c`, or a response that says why not (-1).
  // (A width the frame turns out to be narrower than is encoded at the frame's own.)
  int take_rendition(Channel& c, const StreamQuery& q, Response& res) {
    auto slot = c.renditions().acquire(RenditionKey{.width = q.width, .hdr = q.hdr});
    if (!slot) {
      send_error(res, 503, slot.error().message);
      return -1;
    }
    return *slot;
  }

  void stream(Channel& c, const Request& req, Response& res) {
    auto query = stream_query(req, res);
    if (!query) return;
    query = for_channel(*query, c);
    if (!take_stream_slot(res)) return;
    const StreamLimits limits = limits_for(*query);
    if (wants_rendition(*query)) {
      const int slot = take_rendition(c, *query, res);
      if (slot < 0) {
        streams.fetch_sub(1);
        return;
      }
      Renditions& r = c.renditions();
      auto r_ok = channels.use(c, r.hub(slot));
      if (!r_ok) {
        r.release(slot);
        streams.fetch_sub(1);
        return send_error(res, 503, c.viewer_text(r_ok.error().message));
      }
      return send_stream(res, r.hub(slot), limits, [this, &c, slot] {
        channels.detach(c, c.renditions().hub(slot));
        c.renditions().release(slot);
        streams.fetch_sub(1);
      });
    }
    if (!use(c, res, true)) {
      streams.fetch_sub(1);
      return;
    }
    send_stream(res, c.hub(), limits, [this, &c] {
      channels.detach(c);
      streams.fetch_sub(1);
    });
  }

  static StreamLimits limits_for(const StreamQuery& q) {
    StreamLimits limits;
    if (q.fps > 0)
      limits.min_interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(1.0 / q.fps));
    return limits;
  }

  // The playlist's stream: its frames come from whichever channel is on air.
  void playlist_stream(const Request& req, Response& res) {
    const auto query = stream_query(req, res);
    if (!query) return;
    if (wants_rendition(*query))
      return send_error(res, 400,
                        fmt::format("'{}' is offered on each channel's stream "
                                    "(/c/NAME/stream.mjpg), not on the playlist's",
                                    query->width > 0 ? "width" : "hdr"));
    if (!take_stream_slot(res)) return;
    playlist->hub().attach();
    send_stream(res, playlist->hub(), limits_for(*query), [this] {
      playlist->hub().detach();
      streams.fetch_sub(1);
    });
  }

  void playlist_state(const Request&, Response& res) {
    // The status first, and the state of the channel it says is on: one consistent view even
    // when a switch comes between the two reads.
    const PlaylistStatus p = playlist->status();
    Channel* on = channels.find(p.on);
    json j = state_json(report(on ? *on : playlist->on_air()), service_figures());
    if (p.width > 0) {  // the playlist's stream has one size, whichever channel is on air
      j["width"] = p.width;
      j["height"] = p.height;
    }
    j["playlist"] = {
        {"items", p.items},
        {"on", p.on},
        {"next", p.next},
        {"seconds_left", p.seconds_left},
        {"switches", p.switches},
        {"width", p.width},
        {"height", p.height},
        {"letterboxed", p.letterboxed},
        {"cannot_switch",
         p.cannot_switch.empty() ? json(nullptr) : json(without_folders(p.cannot_switch))}};
    res.set_content(j.dump(), "application/json");
  }

  bool take_stream_slot(Response& res) {
    if (streams.fetch_add(1) < options.max_clients) return true;
    streams.fetch_sub(1);
    send_error(res, 503, fmt::format("too many clients (at most {})", options.max_clients));
    return false;
  }

  // This answer ends its connection (a stream's does). cpp-httplib writes its one Connection
  // header from the request's: `Connection: close`, and no Keep-Alive beside it.
  static void close_after_answer() {
    if (!serving) return;
    serving->close_after = true;
    if (httplib::Request* req = serving->request) {
      req->headers.erase("Connection");
      req->headers.emplace("Connection", "close");
    }
  }

  // The MJPEG response of `hub`'s frames; `done` runs when the stream ends.
  void send_stream(Response& res, FrameHub& hub, StreamLimits limits, std::function<void()> done) {
    res.set_header("Cache-Control", "no-store, no-cache, must-revalidate");
    res.set_header("Pragma", "no-cache");
    res.set_header("Accept-Ranges", "none");  // a stream has no byte ranges to ask for
    close_after_answer();
    res.set_content_provider(
        fmt::format("multipart/x-mixed-replace;boundary={}", kMjpegBoundary),
        [this, &hub, limits](size_t, httplib::DataSink&) {
          // The headers are out: the sender thread sends the stream on this connection's
          // socket, and this worker waits for it to end (then so does the connection).
          if (serving) (void)sender.run_stream(serving->fd, hub, limits);
          return false;
        },
        [done = std::move(done)](bool) { done(); });
  }

  // The newest frame; with no stream attached, the next one encoded (a stopped channel starts
  // and answers with its first frame).
  void snapshot(Channel& c, const Request& req, Response& res) {
    auto query = stream_query(req, res);
    if (!query) return;
    query = for_channel(*query, c);
    if (!wants_rendition(*query)) return snapshot_of(c, c.hub(), res);
    const int slot = take_rendition(c, *query, res);
    if (slot < 0) return;
    snapshot_of(c, c.renditions().hub(slot), res);  // the slot is held while it waits
    c.renditions().release(slot);
  }

  void snapshot_of(Channel& c, FrameHub& hub, Response& res) {
    if (!use(c, res)) return;
    auto frame = hub.current();
    // Nothing is being encoded (ask for the next frame), or a stream has just started, or the
    // hub's frame is older than the newest one made: wait for a new one.
    if (hub.watchers() == 0 || !frame) {
      const auto old = hub.latest();
      if (hub.watchers() == 0) hub.want_frame();
      const int64_t seen = old ? old->sequence : 0;
      frame = hub.wait_newer(seen, std::chrono::milliseconds(3000));
      if (frame && frame->sequence <= seen) frame.reset();  // only an old picture
    }
    if (!frame) return send_error(res, 503, "no new frame within 3 s");
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Frame", std::to_string(frame->frame));
    res.set_content(
        std::string(reinterpret_cast<const char*>(frame->jpeg.data()), frame->jpeg.size()),
        "image/jpeg");
  }

  // A small picture for the library: live while the channel streams, else its poster. Does not
  // start the channel.
  void thumbnail(Channel& c, const Request&, Response& res) {
    auto jpeg = c.thumbnail();
    if (!jpeg) return send_error(res, 503, c.viewer_text(jpeg.error().message));
    res.set_header("Cache-Control", "no-cache");
    res.set_content(std::string(reinterpret_cast<const char*>((*jpeg)->data()), (*jpeg)->size()),
                    "image/jpeg");
  }

  void state(Channel& c, const Request&, Response& res) {
    res.set_content(state_json(report(c), service_figures()).dump(), "application/json");
  }

  void get_params(Channel& c, const Request&, Response& res) {
    res.set_content(params_to_json(*c.params().snapshot()), "application/json");
  }

  void params_schema(Channel&, const Request&, Response& res) {
    res.set_content(params_schema_json(), "application/json");
  }

  void post_params(Channel& c, const Request& req, Response& res) {
    std::lock_guard lock(c.params_mutex());
    auto next = parse_params_update(req.body, *c.params().snapshot());
    if (!next) return send_error(res, 400, next.error().message);
    c.params().publish(*next);
    res.set_content(params_to_json(*next), "application/json");
  }

  void control(Channel& c, const Request& req, Response& res) {
    json j;
    try {
      j = json::parse(req.body);
    } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers like 1e400
      return send_error(res, 400, fmt::format("the body is not JSON: {}", e.what()));
    }
    if (!j.is_object() || !j.contains("action") || !j["action"].is_string())
      return send_error(res, 400,
                        "expected {\"action\": \"pause\" | \"play\" | \"seek\", \"frame\": N}");
    for (const auto& [k, v] : j.items())
      if (k != "action" && k != "frame")
        return send_error(res, 400, fmt::format("unknown key '{}'", k));
    const std::string action = j["action"];
    if (action != "pause" && action != "play" && action != "seek")
      return send_error(res, 400, fmt::format("unknown action '{}' (pause, play, seek)", action));
    if (action == "seek" &&
        (!j.contains("frame") || !j["frame"].is_number_integer() || j["frame"].get<int64_t>() < 0))
      return send_error(res, 400, "'seek' needs \"frame\": a source frame index >= 0");
    if (!use(c, res)) return;
    if (action == "pause")
      c.pause();
    else if (action == "play")
      c.play();
    else
      c.seek(j["frame"].get<int64_t>());
    res.set_content(json{{"ok", true}, {"action", action}}.dump(), "application/json");
  }

  void trace(Channel& c, const Request& req, Response& res) {
    size_t last = 600;
    if (req.has_param("last")) {
      const std::string v = req.get_param_value("last");
      if (v.empty() || v.size() > 7 || v.find_first_not_of("0123456789") != std::string::npos)
        return send_error(res, 400, "'last' must be a whole number up to 9999999");
      last = std::stoul(v);
    }
    if (req.has_param("stability")) {  // the page shows the live incoherence: measure it
      const std::string v = req.get_param_value("stability");
      if (v != "0" && v != "1") return send_error(res, 400, "'stability' must be 0 or 1");
      if (v == "1") c.want_stability();
    }
    res.set_content(trace_json(c.trace(last)).dump(), "application/json");
  }

  void metrics(const Request&, Response& res) {
    res.set_content(metrics_text(reports(), service_figures()), "text/plain; version=0.0.4");
  }
};

HttpService::HttpService(ChannelManager& channels, HttpOptions options, Playlist* playlist)
    : impl_(std::make_unique<Impl>(channels, std::move(options), playlist)) {}

HttpService::~HttpService() {
  stop();
}

Result<int> HttpService::bind() {
  Impl& m = *impl_;
  auto listener = m.options.unix_path.empty() ? listen_tcp(m.options.host, m.options.port)
                                              : listen_unix(m.options.unix_path);
  if (!listener) return listener.error();
  m.listener = *listener;
  if (m.options.unix_path.empty())
    m.check_host = is_loopback_host(m.options.host);
  else
    m.unix_bound = m.options.unix_path;
  return m.listener.port;
}

void HttpService::start() {
  Impl& m = *impl_;
  m.server.set_running(m.gate.stop_fd());
  if (auto r = m.gate.start(m.listener.fd); !r) spdlog::error("{}", r.error().message);
  m.listener.fd = -1;  // the gate's now
}

void HttpService::stop() {
  Impl& m = *impl_;
  for (const auto& channel : m.channels.channels()) {
    channel->hub().stop();
    channel->renditions().stop();
    channel->cancel_poster();
  }
  if (m.playlist) m.playlist->hub().stop();
  m.server.set_running(-1);
  m.gate.stop();  // no new connection; every worker's wait on a socket ends
  m.sender.stop();
  m.workers.shutdown();
  if (m.listener.fd >= 0) ::close(m.listener.fd);
  m.listener.fd = -1;
  if (!m.unix_bound.empty()) {
    ::unlink(m.unix_bound.c_str());
    m.unix_bound.clear();
  }
}

}  // namespace hdrcast
