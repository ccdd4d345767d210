// Routes of `serve`, one named handler each, registered from two tables: the service's
// (service_routes()) and each channel's (channel_routes(), at /c/NAME/ and at / for the default
// channel). A channel name in a path is looked up among the channels, never used as a path.
// One thread sends every stream (stream_sender.h); each stream's worker thread only waits for
// it to end. Every stream takes the newest frame from its channel's hub, so a slow client skips
// frames and delays no one.
#include "http/http_service.h"

#include <fmt/format.h>
#include <httplib.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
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

#include "channels/channel_manager.h"
#include "http/basic_auth.h"
#include "http/connection_socket.h"
#include "http/lifo_thread_pool.h"
#include "http/params_json.h"
#include "http/state_json.h"
#include "http/stream_parts.h"
#include "http/stream_query.h"
#include "http/stream_sender.h"
#include "http/web_assets.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;
using Request = httplib::Request;
using Response = httplib::Response;
constexpr const char* kBoundary = "hdrcastframe";
constexpr const char* kAssetPattern = R"(([a-z0-9._-]+\.(js|css|svg|html)))";
constexpr const char* kChannelPrefix = "/c/([^/]+)/";

void send_error(Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(json{{"error", message}}.dump(), "application/json");
}

}  // namespace

struct HttpService::Impl {
  ChannelManager& channels;
  HttpOptions options;
  Playlist* playlist;
  httplib::Server server;
  std::thread thread;
  std::atomic<int> streams{0};
  StreamSender sender;
  std::mutex thumbnail_mutex;  // one poster made at a time
  socket_t listen_socket = -1;
  std::string unix_bound;  // the Unix socket's file, removed at stop()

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
        {Method::post, "api/params", &Impl::post_params},
        {Method::post, "api/control", &Impl::control},
        {Method::get, "api/trace", &Impl::trace},
    };
    return table;
  }

  Impl(ChannelManager& c, HttpOptions o, Playlist* p)
      : channels(c), options(std::move(o)), playlist(p) {
    for (const auto& channel : channels.channels()) {
      sender.watch(channel->hub());
      for (int i = 0; i < kMaxRenditions; ++i) sender.watch(channel->renditions().hub(i));
    }
    if (playlist) sender.watch(playlist->hub());
    const size_t workers = size_t(options.max_clients) + 16;
    server.new_task_queue = [workers] { return new LifoThreadPool(workers); };
    server.set_write_timeout(2, 0);
    server.set_read_timeout(5, 0);
    server.set_keep_alive_timeout(2);
    server.set_payload_max_length(64 * 1024);
    // cpp-httplib listens with a backlog of 5 (compiled into Debian's library): a burst of
    // connections then waits a second per dropped SYN. Remember the socket to listen again
    // with a real backlog after binding.
    server.set_socket_options([this](socket_t sock) {
      httplib::default_socket_options(sock);
      listen_socket = sock;
    });
    require_authorization();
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

  // Basic authentication, when asked for, before routing: `--auth` on every route, and
  // `--control-auth` on the routes that steer (whose credentials also pass `--auth`).
  void require_authorization() {
    if (options.auth.empty() && options.control_auth.empty()) return;
    const std::string view = options.auth.empty() ? "" : basic_authorization(options.auth);
    const std::string control =
        options.control_auth.empty() ? "" : basic_authorization(options.control_auth);
    server.set_pre_routing_handler([view, control, this](const Request& req, Response& res) {
      if (req.method == "OPTIONS" && !options.allow_origin.empty())
        return httplib::Server::HandlerResponse::Unhandled;  // a CORS preflight has no credentials
      const std::string given = req.get_header_value("Authorization");
      const bool operator_only = !control.empty() && steers(req);
      const bool allowed =
          operator_only ? given == control
                        : view.empty() || given == view || (!control.empty() && given == control);
      if (allowed) return httplib::Server::HandlerResponse::Unhandled;
      res.status = 401;
      res.set_header("WWW-Authenticate", operator_only
                                             ? "Basic realm=\"hdrcast control\", charset=\"UTF-8\""
                                             : "Basic realm=\"hdrcast\", charset=\"UTF-8\"");
      res.set_content(json{{"error", operator_only ? "changing this needs the operator's "
                                                     "credentials (--control-auth)"
                                                   : "authentication required"}}
                          .dump(),
                      "application/json");
      return httplib::Server::HandlerResponse::Handled;  // CORS headers: allow_cross_origin()
    });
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
            .control_auth = !options.control_auth.empty()};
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
    if (!r) send_error(res, 503, r.error().message);
    return r.ok();
  }

  // A file of the page: from --web-root if given, else the copy built in.
  bool serve_asset(const std::string& name, Response& res) {
    if (!options.web_root.empty()) {
      // Only plain names of files directly in the folder: no separators, no dot-dot.
      if (name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789._-") != std::string::npos ||
          name.find("..") != std::string::npos)
        return false;
      std::ifstream f(std::filesystem::path(options.web_root) / name,
                      std::ios::binary | std::ios::ate);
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

  // `/`: the library, unless there is one channel or this is a kiosk: then the default
  // channel's page.
  void front_page(const Request& req, Response& res) {
    if (mjpg_streamer_action(nullptr, req, res)) return;
    if (options.kiosk || channels.channels().size() == 1)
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

  // The rendition slot the query asks of channel `c`, or a response that says why not (-1).
  int take_rendition(Channel& c, const StreamQuery& q, Response& res) {
    const int width = q.width, full = c.entry().width;
    if (width > 0 && full > 0 && width >= full) {
      send_error(res, 400,
                 fmt::format("'width' must be below the frame's width ({}); leave it out for the "
                             "full frame",
                             full));
      return -1;
    }
    auto slot = c.renditions().acquire(RenditionKey{width, q.hdr});
    if (!slot) {
      send_error(res, 503, slot.error().message);
      return -1;
    }
    return *slot;
  }

  void stream(Channel& c, const Request& req, Response& res) {
    const auto query = stream_query(req, res);
    if (!query) return;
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
        return send_error(res, 503, r_ok.error().message);
      }
      return send_stream(res, req, r.hub(slot), c.rendition_parts(slot), limits, [this, &c, slot] {
        channels.detach(c, c.renditions().hub(slot));
        c.renditions().release(slot);
        streams.fetch_sub(1);
      });
    }
    if (!use(c, res, true)) {
      streams.fetch_sub(1);
      return;
    }
    send_stream(res, req, c.hub(), c.parts(), limits, [this, &c] {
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

  // The playlist's stream: its parts come from whichever channel is on air.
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
    send_stream(res, req, playlist->hub(), playlist->parts(), limits_for(*query), [this] {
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
    j["playlist"] = {{"items", p.items},
                     {"on", p.on},
                     {"next", p.next},
                     {"seconds_left", p.seconds_left},
                     {"switches", p.switches}};
    res.set_content(j.dump(), "application/json");
  }

  bool take_stream_slot(Response& res) {
    if (streams.fetch_add(1) < options.max_clients) return true;
    streams.fetch_sub(1);
    send_error(res, 503, fmt::format("too many clients (at most {})", options.max_clients));
    return false;
  }

  // The MJPEG response of `hub`'s frames; `done` runs when the stream ends.
  void send_stream(Response& res, const Request& req, FrameHub& hub, StreamParts& parts,
                   StreamLimits limits, std::function<void()> done) {
    res.set_header("Cache-Control", "no-store, no-cache, must-revalidate");
    res.set_header("Pragma", "no-cache");
    res.set_header("Connection", "close");
    auto seen = std::make_shared<int64_t>(0);
    auto first = std::make_shared<bool>(true);
    res.set_content_provider(
        fmt::format("multipart/x-mixed-replace;boundary={}", kBoundary),
        [this, &hub, &parts, seen, first, limits, ip = req.remote_addr, port = req.remote_port,
         local = req.local_port](size_t, httplib::DataSink& sink) {
          if (*first) {
            *first = false;
            // The sender thread sends the stream when this connection's socket can be found;
            // once it ends, so does the connection. Otherwise this thread sends it.
            const int fd = find_connection_socket(ip, port, local);
            if (fd >= 0 && sender.run_stream(fd, hub, parts, limits)) return false;
            const std::string& opening = parts.opening();
            if (!sink.write(opening.data(), opening.size())) return false;
          } else if (limits.min_interval.count() > 0) {
            // Capped: no next part before the interval is over (in slices, to see a stop).
            const auto due = std::chrono::steady_clock::now() + limits.min_interval;
            while (!hub.stopped() && std::chrono::steady_clock::now() < due)
              std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
                  due - std::chrono::steady_clock::now(), std::chrono::milliseconds(100)));
          }
          // A new frame, or the last one again after a second without one.
          const auto frame = hub.wait_newer(*seen, std::chrono::milliseconds(1000));
          if (hub.stopped()) return false;
          if (!frame) return true;
          *seen = frame->sequence;
          // The frame's part, built once for every stream: one write.
          const auto part = parts.part_for(*frame);
          return sink.write(part->data(), part->size());
        },
        [done = std::move(done)](bool) { done(); });
  }

  // The newest frame; with no stream attached, the next one encoded (a stopped channel starts
  // and answers with its first frame).
  void snapshot(Channel& c, const Request& req, Response& res) {
    const auto query = stream_query(req, res);
    if (!query) return;
    if (!wants_rendition(*query)) return snapshot_of(c, c.hub(), res);
    const int slot = take_rendition(c, *query, res);
    if (slot < 0) return;
    snapshot_of(c, c.renditions().hub(slot), res);  // the slot is held while it waits
    c.renditions().release(slot);
  }

  void snapshot_of(Channel& c, FrameHub& hub, Response& res) {
    if (!use(c, res)) return;
    auto frame = hub.latest();
    // Nothing is being encoded (ask for the next frame), or a stream has just started: wait.
    if (hub.watchers() == 0 || !frame) {
      if (hub.watchers() == 0) hub.want_frame();
      frame = hub.wait_newer(frame ? frame->sequence : 0, std::chrono::milliseconds(3000));
    }
    if (!frame) return send_error(res, 503, "no frame yet");
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Frame", std::to_string(frame->frame));
    res.set_content(
        std::string(reinterpret_cast<const char*>(frame->jpeg.data()), frame->jpeg.size()),
        "image/jpeg");
  }

  // A small picture for the library: live while the channel streams, else its poster. Does not
  // start the channel.
  void thumbnail(Channel& c, const Request&, Response& res) {
    std::lock_guard lock(thumbnail_mutex);
    auto jpeg = c.thumbnail();
    if (!jpeg) return send_error(res, 503, jpeg.error().message);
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
  if (!m.options.unix_path.empty()) return bind_unix(m.options.unix_path);
  int port = m.options.port;
  if (port == 0)
    port = m.server.bind_to_any_port(m.options.host);
  else if (!m.server.bind_to_port(m.options.host, port))
    port = -1;
  if (port <= 0)
    return Error{ErrorCode::io,
                 fmt::format("cannot listen on {}:{}", m.options.host, m.options.port)};
  if (m.listen_socket >= 0) ::listen(m.listen_socket, 1024);
  return port;
}

Result<int> HttpService::bind_unix(const std::string& path) {
  Impl& m = *impl_;
  if (path.size() >= sizeof(sockaddr_un::sun_path))
    return Error{ErrorCode::usage, fmt::format("--unix {}: longer than a socket path may be ({})",
                                               path, sizeof(sockaddr_un::sun_path) - 1)};
  struct stat st {};
  if (lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode))
      return Error{ErrorCode::io,
                   fmt::format("--unix {}: the file exists and is not a socket", path)};
    ::unlink(path.c_str());  // left by an earlier run
  }
  m.server.set_address_family(AF_UNIX);
  if (!m.server.bind_to_port(path, 80))
    return Error{ErrorCode::io, fmt::format("cannot listen on the Unix socket {}: {}", path,
                                            std::strerror(errno))};
  // As open as a loopback port (any local user may connect): the folder it is in decides who
  // can reach it.
  ::chmod(path.c_str(), 0666);
  if (m.listen_socket >= 0) ::listen(m.listen_socket, 1024);
  m.unix_bound = path;
  return 0;
}

void HttpService::start() {
  Impl& m = *impl_;
  m.thread = std::thread([&m] { m.server.listen_after_bind(); });
  pthread_setname_np(m.thread.native_handle(), "hdrcast-http");
}

void HttpService::stop() {
  Impl& m = *impl_;
  for (const auto& channel : m.channels.channels()) {
    channel->hub().stop();
    channel->renditions().stop();
  }
  if (m.playlist) m.playlist->hub().stop();
  m.sender.stop();
  m.server.stop();
  if (m.thread.joinable()) m.thread.join();
  if (!m.unix_bound.empty()) {
    ::unlink(m.unix_bound.c_str());
    m.unix_bound.clear();
  }
}

}  // namespace hdrcast
