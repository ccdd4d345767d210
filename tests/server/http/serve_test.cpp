// `hdrcast serve --port 0` as a user's browser and scripts see it: the page, snapshots, the
// MJPEG stream, live parameters, control, 50 clients beside one that never reads, 503 past
// the limit, and a clean exit on SIGTERM. Each test starts its own server on a tiny sequence.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <thread>

#include "support/serve_process.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

using Server = test::ServeProcess;

using test::jpeg_size;
using test::Part;
using test::read_parts;

TEST(Serve, PageSnapshotStateAndMetrics) {
  Server s;
  ASSERT_GT(s.port(), 0);
  auto c = s.client();
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("stream"), std::string::npos);
  EXPECT_EQ(test::status_of(c.Get("/app.js")), 200);
  EXPECT_EQ(test::status_of(c.Get("/nope.js")), 404);
  auto snap = c.Get("/snapshot.jpg");
  ASSERT_TRUE(snap);
  ASSERT_EQ(snap->status, 200);
  EXPECT_EQ(snap->get_header_value("Content-Type"), "image/jpeg");
  int w = 0, h = 0;
  ASSERT_TRUE(jpeg_size(snap->body, w, h));
  EXPECT_EQ(w, 96);
  EXPECT_EQ(h, 48);
  ASSERT_TRUE(test::wait_for(
      [&] { return test::get_json(c, "/api/state").value("frames_out", int64_t(0)) > 5; }));
  const json state = test::get_json(c, "/api/state");
  EXPECT_EQ(state["scene"], "sky-day");
  EXPECT_EQ(state["stages"], json::parse(R"(["decode","key","adapt","tonemap","encode"])"));
  EXPECT_GT(state["frames_out"].get<int>(), 3);
  EXPECT_GT(state["key"].get<double>(), 0);
  EXPECT_TRUE(state["stage_ms"].contains("tonemap"));
  auto metrics_response = c.Get("/metrics");
  ASSERT_TRUE(metrics_response);
  const std::string metrics = metrics_response->body;
  for (const char* m :
       {"hdrcast_frames_in_total", "hdrcast_frames_out_total", "hdrcast_frames_dropped_total",
        "hdrcast_frames_failed_total", "hdrcast_clients", "hdrcast_adapted_luminance",
        "hdrcast_stage_duration_seconds_bucket{channel=\"sky-day\",stage=\"tonemap\",le=\"+Inf\"}"})
    EXPECT_NE(metrics.find(m), std::string::npos) << m;
  const json trace = test::get_json(c, "/api/trace?last=5");
  ASSERT_EQ(trace.size(), 5u);
  EXPECT_TRUE(trace[0].contains("adapted"));
  EXPECT_EQ(test::status_of(c.Get("/api/trace?last=-1")), 400);
}

// The live temporal incoherence: measured only while a page asks (stability=1), so the rows of
// a stream nobody inspects carry none, and those after the request do.
TEST(Serve, TraceCarriesTheIncoherenceOnlyWhileAskedFor) {
  Server s;
  auto c = s.client();
  auto measured = [](const json& row) { return row["incoherence"].is_number(); };
  const auto start = Clock::now();
  while (test::get_json(c, "/api/trace?last=20").size() < 20) {
    ASSERT_LT(Clock::now() - start, std::chrono::seconds(int(60 * test::time_scale())));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (const json& row : test::get_json(c, "/api/trace?last=20"))
    EXPECT_FALSE(measured(row)) << "nobody asked: " << row.dump();
  // Ask, and keep asking (as the page does) until the newest row carries a measured window.
  bool seen = false;
  while (!seen) {
    ASSERT_LT(Clock::now() - start, std::chrono::seconds(int(120 * test::time_scale())));
    const json rows = test::get_json(c, "/api/trace?last=1&stability=1");
    seen = !rows.empty() && measured(rows.back());
    if (seen) {
      EXPECT_GE(rows.back()["incoherence"].get<double>(), 0.0);
      EXPECT_LE(rows.back()["incoherence"].get<double>(), 1.0);
      EXPECT_TRUE(rows.back()["out_log2_mean"].is_number());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

// OpenImageIO's 260 libraries are loaded only by what reads or writes another format: a server
// playing RGBE frames never maps them.
TEST(Serve, DoesNotLoadOpenImageIO) {
  Server s;
  auto c = s.client();
  ASSERT_EQ(test::status_of(c.Get("/snapshot.jpg")), 200);
  EXPECT_TRUE(s.maps_file("libturbojpeg"));  // the check sees the libraries it does load
  EXPECT_FALSE(s.maps_file("libOpenImageIO"));
  EXPECT_FALSE(s.maps_file("hdrcast-openimageio"));
}

TEST(Serve, StreamPartsHaveHeadersAndValidJpegs) {
  Server s;
  ASSERT_GT(s.port(), 0);
  auto c = s.client();
  auto head = c.Get("/stream.mjpg", [](const char*, size_t) { return false; });
  const auto parts = read_parts(s, 4);
  ASSERT_EQ(parts.size(), 4u);
  for (const Part& p : parts) {
    EXPECT_NE(p.headers.find("Content-Type: image/jpeg"), std::string::npos);
    EXPECT_NE(p.headers.find("X-Frame: "), std::string::npos);
    int w = 0, h = 0;
    EXPECT_TRUE(jpeg_size(p.jpeg, w, h));
    EXPECT_EQ(w, 96);
  }
}

TEST(Serve, TheSenderThreadSendsTheStream) {
  Server s;
  ASSERT_GT(s.port(), 0);
  std::vector<Part> parts;
  std::thread reader([&] { parts = read_parts(s, 1000, 3); });
  auto c = s.client();
  bool on_sender = false;
  const auto deadline = Clock::now() + std::chrono::duration<double>(2.5 * test::time_scale());
  while (!on_sender && Clock::now() < deadline) {
    auto m = c.Get("/metrics");
    on_sender = m && m->body.find("\nhdrcast_sender_streams 1\n") != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  reader.join();
  EXPECT_TRUE(on_sender) << "the stream was not handed to the sender thread";
  EXPECT_GE(parts.size(), 10u);
}

TEST(Serve, ParamsRoundTripAndBadInputChangesNothing) {
  Server s;
  auto c = s.client();
  const json before = test::get_json(c, "/api/params");
  for (const char* k :
       {"middle_grey", "white", "exposure_bias", "adapt", "speed_up", "speed_down", "quality"})
    EXPECT_TRUE(before.contains(k)) << k;
  auto ok = c.Post("/api/params", R"({"middle_grey": 0.36, "adapt": "asym", "quality": 70})",
                   "application/json");
  ASSERT_TRUE(ok);
  ASSERT_EQ(ok->status, 200);
  const json after = test::get_json(c, "/api/params");
  EXPECT_DOUBLE_EQ(after["middle_grey"].get<double>(), 0.36);
  EXPECT_EQ(after["adapt"], "asym");
  EXPECT_EQ(after["quality"], 70);
  for (const char* bad :
       {R"({"middle_grey": "bright"})", R"({"white": -1})", R"({"adapt": "fast"})",
        R"({"quality": 7.5})", R"({"colour": 1})", R"([1, 2])", "{not json",
        R"({"middle_grey": 1e400})", R"({"middle_grey": 0.5, "speed_up": 0})"}) {
    auto r = c.Post("/api/params", bad, "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << bad;
    EXPECT_TRUE(json::parse(r->body).contains("error")) << bad;
  }
  EXPECT_EQ(test::get_json(c, "/api/params"), after) << "a refused update changed something";
  EXPECT_EQ(test::status_of(c.Post("/api/control", R"({"action": "jump"})", "application/json")),
            400);
  EXPECT_EQ(test::status_of(c.Post("/api/control", R"({"action": "seek"})", "application/json")),
            400);
  EXPECT_EQ(test::status_of(
                c.Post("/api/control", R"({"action": "seek", "frame": 5})", "application/json")),
            200);
}

TEST(Serve, PausedStreamStillResendsAboutOnceASecond) {
  Server s;
  auto c = s.client();
  ASSERT_EQ(test::status_of(c.Post("/api/control", R"({"action": "pause"})", "application/json")),
            200);
  EXPECT_TRUE(test::get_json(c, "/api/state")["paused"].get<bool>());  // at once
  const auto t0 = Clock::now();
  const auto parts = read_parts(s, 3, 8);
  EXPECT_GE(parts.size(), 3u);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 6.0 * test::time_scale());
  ASSERT_EQ(test::status_of(c.Post("/api/control", R"({"action": "play"})", "application/json")),
            200);
  EXPECT_FALSE(test::get_json(c, "/api/state")["paused"].get<bool>());
}

TEST(Serve, FiftyClientsReceiveFramesBesideOneThatNeverReads) {
  Server s({"--fps", "30"});
  ASSERT_GT(s.port(), 0);
  // A client that asks for the stream and never reads a byte.
  const int stalled = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(uint16_t(s.port()));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  int small = 4096;
  setsockopt(stalled, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  ASSERT_EQ(connect(stalled, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::string req = "GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ASSERT_EQ(send(stalled, req.data(), req.size(), 0), ssize_t(req.size()));
  std::atomic<int> satisfied{0};
  std::vector<std::thread> clients;
  const auto t0 = Clock::now();
  for (int i = 0; i < 50; ++i)
    clients.emplace_back([&] {
      if (read_parts(s, 5, 15).size() == 5) ++satisfied;
    });
  for (auto& t : clients) t.join();
  const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(satisfied.load(), 50);
  EXPECT_LT(secs, 10.0 * test::time_scale());
  auto c = s.client();
  const json state = test::get_json(c, "/api/state");
  EXPECT_GT(state["fps_out"].get<double>(), 20.0 / test::time_scale())
      << "the pipeline slowed down";
  close(stalled);
}

TEST(Serve, ClientsPastTheLimitGet503) {
  Server s({"--max-clients", "2"});
  std::atomic<bool> stop{false};
  std::vector<std::thread> holders;
  for (int i = 0; i < 2; ++i)
    holders.emplace_back([&] {
      auto c = s.client();
      c.Get("/stream.mjpg", [&](const char*, size_t) { return !stop.load(); });
    });
  // Both streams attached before the third asks (a fixed wait was too short once under TSan).
  auto c = s.client();
  const auto deadline = Clock::now() + std::chrono::duration<double>(10.0 * test::time_scale());
  while (test::get_json(c, "/api/state")["clients"].get<int>() < 2 && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(test::get_json(c, "/api/state")["clients"].get<int>(), 2);
  auto r = c.Get("/stream.mjpg");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503);
  stop = true;
  for (auto& t : holders) t.join();
}

TEST(Serve, SigtermStopsCleanlyWithinASecond) {
  Server s;
  ASSERT_GT(s.port(), 0);
  std::thread watcher([&] { read_parts(s, 1000, 5); });  // a stream is open while it stops
  auto c = s.client();
  EXPECT_TRUE(
      test::wait_for([&] { return test::get_json(c, "/api/state").value("clients", 0) > 0; }));
  const auto [status, secs] = s.terminate();
  watcher.join();
  EXPECT_EQ(status, 0);
  EXPECT_LT(secs, 1.0 * test::time_scale())
      << "docs/SPEC.md §3: within a second (scaled for sanitizer builds)";
}

}  // namespace
}  // namespace hdrcast
