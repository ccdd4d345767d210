// Routes of `serve`, one named handler each, registered from one table (routes()). One thread
// sends every stream (stream_sender.h); each stream's worker thread only waits for it to end.
// Every stream takes the newest frame from the hub, so a slow client skips frames and delays
// no one.
#include "http/http_service.h"

#include <fmt/format.h>
#include <httplib.h>
#include <sys/socket.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <span>
#include <thread>

#include "http/basic_auth.h"
#include "http/connection_socket.h"
#include "http/lifo_thread_pool.h"
#include "http/params_json.h"
#include "http/state_json.h"
#include "http/stream_parts.h"
#include "http/stream_sender.h"
#include "http/web_assets.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;
using Request = httplib::Request;
using Response = httplib::Response;
constexpr const char* kBoundary = "hdrcastframe";
constexpr const char* kAssetPattern = R"(/([a-z0-9._-]+\.(js|css|svg|html)))";

void send_error(Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(json{{"error", message}}.dump(), "application/json");
}

}  // namespace

struct HttpService::Impl {
  Pipeline& pipeline;
  FrameHub& hub;
  LiveParamsStore& params;
  HttpOptions options;
  httplib::Server server;
  std::thread thread;
  std::atomic<int> streams{0};
  StreamParts parts{kBoundary};
  StreamSender sender{hub, parts};
  std::mutex params_mutex;  // read-modify-write of the live parameters
  socket_t listen_socket = -1;

  enum class Method { get, post };
  struct Route {
    Method method;
    const char* pattern;
    void (Impl::*handle)(const Request&, Response&);
  };
  // Every route of the service. A known path asked with a method it does not take gets 405
  // with the methods it does (refuse_other_methods).
  static std::span<const Route> routes() {
    static const Route table[] = {
        {Method::get, "/", &Impl::page},
        {Method::get, kAssetPattern, &Impl::asset},
        {Method::get, "/stream.mjpg", &Impl::stream},
        {Method::get, "/snapshot.jpg", &Impl::snapshot},
        {Method::get, "/api/state", &Impl::state},
        {Method::get, "/api/params", &Impl::get_params},
        {Method::post, "/api/params", &Impl::post_params},
        {Method::post, "/api/control", &Impl::control},
        {Method::get, "/api/trace", &Impl::trace},
        {Method::get, "/metrics", &Impl::metrics},
    };
    return table;
  }

  Impl(Pipeline& p, FrameHub& h, LiveParamsStore& lp, HttpOptions o)
      : pipeline(p), hub(h), params(lp), options(std::move(o)) {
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
    for (const Route& r : routes()) {
      auto handler = [this, handle = r.handle](const Request& req, Response& res) {
        (this->*handle)(req, res);
      };
      if (r.method == Method::get)
        server.Get(r.pattern, handler);
      else
        server.Post(r.pattern, handler);
    }
    refuse_other_methods();
    server.set_error_handler([](const Request&, Response& res) {
      if (res.body.empty())
        res.set_content(json{{"error", fmt::format("HTTP {}", res.status)}}.dump(),
                        "application/json");
    });
  }

  // Basic authentication, when asked for: every route, before routing.
  void require_authorization() {
    if (options.auth.empty()) return;
    server.set_pre_routing_handler(
        [expected = basic_authorization(options.auth)](const Request& req, Response& res) {
          if (req.get_header_value("Authorization") == expected)
            return httplib::Server::HandlerResponse::Unhandled;
          res.status = 401;
          res.set_header("WWW-Authenticate", "Basic realm=\"hdrcast\", charset=\"UTF-8\"");
          res.set_content(json{{"error", "authentication required"}}.dump(), "application/json");
          return httplib::Server::HandlerResponse::Handled;
        });
  }

  // 405 with an Allow header for each path of routes() asked with a method it does not take.
  void refuse_other_methods() {
    std::vector<std::pair<std::string, std::string>> allowed;  // pattern, "GET, POST"
    for (const Route& r : routes()) {
      const char* name = r.method == Method::get ? "GET" : "POST";
      auto it = std::find_if(allowed.begin(), allowed.end(),
                             [&](const auto& a) { return a.first == r.pattern; });
      if (it == allowed.end())
        allowed.emplace_back(r.pattern, name);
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
    const auto frame = hub.latest();
    return {.clients = hub.watchers(),
            .max_clients = options.max_clients,
            .sender_streams = sender.streams(),
            .kiosk = options.kiosk,
            .width = frame ? frame->width : 0,
            .height = frame ? frame->height : 0};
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

  void page(const Request&, Response& res) {
    if (!serve_asset("index.html", res)) send_error(res, 500, "the page is missing");
  }

  void asset(const Request& req, Response& res) {
    if (!serve_asset(req.matches[1], res)) send_error(res, 404, "no such file");
  }

  void stream(const Request& req, Response& res) {
    if (streams.fetch_add(1) >= options.max_clients) {
      streams.fetch_sub(1);
      send_error(res, 503, fmt::format("too many clients (at most {})", options.max_clients));
      return;
    }
    hub.attach();
    res.set_header("Cache-Control", "no-store, no-cache, must-revalidate");
    res.set_header("Pragma", "no-cache");
    res.set_header("Connection", "close");
    auto seen = std::make_shared<int64_t>(0);
    auto first = std::make_shared<bool>(true);
    res.set_content_provider(
        fmt::format("multipart/x-mixed-replace;boundary={}", kBoundary),
        [this, seen, first, ip = req.remote_addr, port = req.remote_port, local = req.local_port](
            size_t, httplib::DataSink& sink) {
          if (*first) {
            *first = false;
            // The sender thread sends the stream when this connection's socket can be found;
            // once it ends, so does the connection. Otherwise this thread sends it.
            const int fd = find_connection_socket(ip, port, local);
            if (fd >= 0 && sender.run_stream(fd)) return false;
            if (!sink.write(parts.opening().data(), parts.opening().size())) return false;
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
        [this](bool) {
          hub.detach();
          streams.fetch_sub(1);
        });
  }

  void snapshot(const Request&, Response& res) {
    auto frame = hub.latest();
    if (hub.watchers() == 0) {  // nothing is being encoded: ask for the next frame
      hub.want_frame();
      frame = hub.wait_newer(frame ? frame->sequence : 0, std::chrono::milliseconds(1500));
    }
    if (!frame) return send_error(res, 503, "no frame yet");
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Frame", std::to_string(frame->frame));
    res.set_content(
        std::string(reinterpret_cast<const char*>(frame->jpeg.data()), frame->jpeg.size()),
        "image/jpeg");
  }

  void state(const Request&, Response& res) {
    res.set_content(state_json(pipeline.snapshot(), service_figures()).dump(), "application/json");
  }

  void get_params(const Request&, Response& res) {
    res.set_content(params_to_json(*params.snapshot()), "application/json");
  }

  void post_params(const Request& req, Response& res) {
    std::lock_guard lock(params_mutex);
    auto next = parse_params_update(req.body, *params.snapshot());
    if (!next) return send_error(res, 400, next.error().message);
    params.publish(*next);
    res.set_content(params_to_json(*next), "application/json");
  }

  void control(const Request& req, Response& res) {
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
    if (action == "pause") {
      pipeline.pause();
    } else if (action == "play") {
      pipeline.play();
    } else if (action == "seek") {
      if (!j.contains("frame") || !j["frame"].is_number_integer() || j["frame"].get<int64_t>() < 0)
        return send_error(res, 400, "'seek' needs \"frame\": a source frame index >= 0");
      pipeline.seek(j["frame"].get<int64_t>());
    } else {
      return send_error(res, 400, fmt::format("unknown action '{}' (pause, play, seek)", action));
    }
    res.set_content(json{{"ok", true}, {"action", action}}.dump(), "application/json");
  }

  void trace(const Request& req, Response& res) {
    size_t last = 600;
    if (req.has_param("last")) {
      const std::string v = req.get_param_value("last");
      if (v.empty() || v.size() > 7 || v.find_first_not_of("0123456789") != std::string::npos)
        return send_error(res, 400, "'last' must be a whole number up to 9999999");
      last = std::stoul(v);
    }
    res.set_content(trace_json(pipeline.trace().last(last)).dump(), "application/json");
  }

  void metrics(const Request&, Response& res) {
    res.set_content(metrics_text(pipeline.snapshot(), service_figures()),
                    "text/plain; version=0.0.4");
  }
};

HttpService::HttpService(Pipeline& pipeline, FrameHub& hub, LiveParamsStore& params,
                         HttpOptions options)
    : impl_(std::make_unique<Impl>(pipeline, hub, params, std::move(options))) {}

HttpService::~HttpService() {
  stop();
}

Result<int> HttpService::bind() {
  Impl& m = *impl_;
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

void HttpService::start() {
  Impl& m = *impl_;
  m.thread = std::thread([&m] { m.server.listen_after_bind(); });
  pthread_setname_np(m.thread.native_handle(), "hdrcast-http");
}

void HttpService::stop() {
  Impl& m = *impl_;
  m.hub.stop();
  m.sender.stop();
  m.server.stop();
  if (m.thread.joinable()) m.thread.join();
}

}  // namespace hdrcast
