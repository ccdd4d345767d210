// Routes of `serve`. One thread sends every stream (stream_sender.h); each stream's worker
// thread only waits for it to end. Every stream takes the newest frame from the hub, so a slow
// client skips frames and delays no one.
#include "http/http_service.h"

#include <fmt/format.h>
#include <httplib.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "http/connection_socket.h"
#include "http/lifo_thread_pool.h"
#include "http/params_json.h"
#include "http/stream_parts.h"
#include "http/stream_sender.h"
#include "http/web_assets.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;
constexpr const char* kBoundary = "hdrcastframe";

void send_error(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(json{{"error", message}}.dump(), "application/json");
}

// RFC 4648 base64, for comparing a Basic Authorization header.
std::string base64(const std::string& in) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v =
        uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 | uint8_t(in[i + 2]);
    for (int k = 18; k >= 0; k -= 6) out += kAlphabet[(v >> k) & 63];
  }
  if (i < in.size()) {
    const bool two = i + 1 < in.size();
    const uint32_t v =
        uint32_t(uint8_t(in[i])) << 16 | (two ? uint32_t(uint8_t(in[i + 1])) << 8 : 0);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += two ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string stage_names_json(const StagePlan& plan) {
  json a = json::array();
  for (Stage s : plan.stages) a.push_back(std::string(to_string(s)));
  return a.dump();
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
    routes();
  }

  bool serve_asset(const std::string& name, httplib::Response& res) {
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

  json state_json() const {
    const PipelineSnapshot s = pipeline.snapshot();
    json stages = json::object();
    for (const auto& [name, st] : s.stages)
      stages[name] = {{"p50", st.p50}, {"p99", st.p99}, {"mean", st.mean}, {"count", st.count}};
    int64_t failed_total = 0;
    for (const auto& [k, v] : s.failed) failed_total += v;
    const auto frame = hub.latest();
    return {{"scene", s.scene},
            {"stages", json::parse(stage_names_json(s.plan))},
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
            {"clients", hub.watchers()},
            {"max_clients", options.max_clients},
            {"frames_in", s.frames_in},
            {"frames_out", s.frames_out},
            {"encoded", s.encoded},
            {"dropped", s.dropped},
            {"failed", {{"total", failed_total}, {"reasons", s.failed}}},
            {"nonfinite", s.nonfinite},
            {"paused", s.paused},
            {"kiosk", options.kiosk},
            {"width", frame ? frame->width : 0},
            {"height", frame ? frame->height : 0}};
  }

  std::string metrics_text() const {
    const PipelineSnapshot s = pipeline.snapshot();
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
    gauge("hdrcast_clients", "Streams attached.", hub.watchers());
    gauge("hdrcast_sender_streams",
          "Streams the sender thread sends (any others send from their own thread).",
          sender.streams());
    gauge("hdrcast_key", "Log-average luminance of the newest frame.", s.key);
    gauge("hdrcast_adapted_luminance", "Temporally adapted luminance.", s.adapted);
    gauge("hdrcast_exposure", "Scale applied by the tone map.", s.exposure);
    gauge("hdrcast_fps_out", "Output frames per second (smoothed).", s.fps_out);
    out +=
        "# HELP hdrcast_stage_duration_ms Time per frame in each stage.\n# TYPE "
        "hdrcast_stage_duration_ms histogram\n";
    for (const auto& [name, st] : s.stages) {
      for (size_t i = 0; i < StageStats::kBucketsMs.size(); ++i)
        out += fmt::format("hdrcast_stage_duration_ms_bucket{{stage=\"{}\",le=\"{:g}\"}} {}\n",
                           name, StageStats::kBucketsMs[i], st.buckets[i]);
      out += fmt::format("hdrcast_stage_duration_ms_bucket{{stage=\"{}\",le=\"+Inf\"}} {}\n", name,
                         st.count);
      out += fmt::format("hdrcast_stage_duration_ms_sum{{stage=\"{}\"}} {}\n", name, st.sum_ms);
      out += fmt::format("hdrcast_stage_duration_ms_count{{stage=\"{}\"}} {}\n", name, st.count);
    }
    return out;
  }

  // Basic authentication, when asked for: every route, before routing.
  void guard() {
    if (options.auth.empty()) return;
    const std::string expected = "Basic " + base64(options.auth);
    server.set_pre_routing_handler([expected](const httplib::Request& req, httplib::Response& res) {
      if (req.get_header_value("Authorization") == expected)
        return httplib::Server::HandlerResponse::Unhandled;
      res.status = 401;
      res.set_header("WWW-Authenticate", "Basic realm=\"hdrcast\", charset=\"UTF-8\"");
      res.set_content(json{{"error", "authentication required"}}.dump(), "application/json");
      return httplib::Server::HandlerResponse::Handled;
    });
  }

  // Known paths asked with a method they do not take: 405 with the methods they do.
  void wrong_methods() {
    struct Allowed {
      const char* pattern;
      const char* allow;
    };
    static const Allowed paths[] = {{"/", "GET"},
                                    {"/stream.mjpg", "GET"},
                                    {"/snapshot.jpg", "GET"},
                                    {"/api/state", "GET"},
                                    {"/api/params", "GET, POST"},
                                    {"/api/control", "POST"},
                                    {"/api/trace", "GET"},
                                    {"/metrics", "GET"},
                                    {R"(/[a-z0-9._-]+\.(js|css|svg|html))", "GET"}};
    for (const Allowed& a : paths) {
      const std::string allow = a.allow;
      auto refuse = [allow](const httplib::Request& req, httplib::Response& res) {
        res.status = 405;
        res.set_header("Allow", allow);
        res.set_content(
            json{{"error", fmt::format("{} is not allowed here (allowed: {})", req.method, allow)}}
                .dump(),
            "application/json");
      };
      if (allow.find("POST") == std::string::npos) server.Post(a.pattern, refuse);
      if (allow.find("GET") == std::string::npos) server.Get(a.pattern, refuse);
      server.Put(a.pattern, refuse);
      server.Delete(a.pattern, refuse);
      server.Patch(a.pattern, refuse);
    }
  }

  void routes() {
    guard();
    server.Get("/", [this](const httplib::Request&, httplib::Response& res) {
      if (!serve_asset("index.html", res)) send_error(res, 500, "the page is missing");
    });
    server.Get(R"(/([a-z0-9._-]+\.(js|css|svg|html)))",
               [this](const httplib::Request& req, httplib::Response& res) {
                 if (!serve_asset(req.matches[1], res)) send_error(res, 404, "no such file");
               });
    server.Get("/stream.mjpg", [this](const httplib::Request& req, httplib::Response& res) {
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
    });
    server.Get("/snapshot.jpg", [this](const httplib::Request&, httplib::Response& res) {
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
    });
    server.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(state_json().dump(), "application/json");
    });
    server.Get("/api/params", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(params_to_json(*params.snapshot()), "application/json");
    });
    server.Post("/api/params", [this](const httplib::Request& req, httplib::Response& res) {
      std::lock_guard lock(params_mutex);
      auto next = parse_params_update(req.body, *params.snapshot());
      if (!next) return send_error(res, 400, next.error().message);
      params.publish(*next);
      res.set_content(params_to_json(*next), "application/json");
    });
    server.Post("/api/control", [this](const httplib::Request& req, httplib::Response& res) {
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
      if (action == "pause")
        pipeline.pause();
      else if (action == "play")
        pipeline.play();
      else if (action == "seek") {
        if (!j.contains("frame") || !j["frame"].is_number_integer() ||
            j["frame"].get<int64_t>() < 0)
          return send_error(res, 400, "'seek' needs \"frame\": a source frame index >= 0");
        pipeline.seek(j["frame"].get<int64_t>());
      } else {
        return send_error(res, 400, fmt::format("unknown action '{}' (pause, play, seek)", action));
      }
      res.set_content(json{{"ok", true}, {"action", action}}.dump(), "application/json");
    });
    server.Get("/api/trace", [this](const httplib::Request& req, httplib::Response& res) {
      size_t last = 600;
      if (req.has_param("last")) {
        const std::string v = req.get_param_value("last");
        if (v.empty() || v.size() > 7 || v.find_first_not_of("0123456789") != std::string::npos)
          return send_error(res, 400, "'last' must be a whole number up to 9999999");
        last = std::stoul(v);
      }
      json rows = json::array();
      for (const TraceRow& r : pipeline.trace().last(last))
        rows.push_back({{"frame", r.frame},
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
      res.set_content(rows.dump(), "application/json");
    });
    server.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(metrics_text(), "text/plain; version=0.0.4");
    });
    wrong_methods();
    server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
      if (res.body.empty()) {
        res.set_content(json{{"error", fmt::format("HTTP {}", res.status)}}.dump(),
                        "application/json");
      }
    });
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
