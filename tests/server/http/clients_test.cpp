// What the clients people already run expect of an MJPEG server: mjpg-streamer's and ustreamer's
// URLs, X-Timestamp on each part, CORS for pages elsewhere, and watching apart from steering
// (--control-auth), each route with and without each credential.
#include <gtest/gtest.h>
#include <httplib.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/serve_process.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;
using test::Part;
using test::ServeProcess;

double now_unix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

TEST(Clients, MjpgStreamerAndUstreamerUrlsGiveTheSnapshotAndTheStream) {
  ServeProcess s;
  auto c = s.client();
  for (const char* path :
       {"/?action=snapshot", "/snapshot", "/c/sky-day/?action=snapshot", "/c/sky-day/snapshot"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 200) << path;
    EXPECT_EQ(r->get_header_value("Content-Type"), "image/jpeg") << path;
    int w = 0, h = 0;
    EXPECT_TRUE(test::jpeg_size(r->body, w, h)) << path;
    EXPECT_EQ(w, 96) << path;
  }
  for (const char* path : {"/?action=stream", "/stream", "/c/sky-day/?action=stream"}) {
    const auto parts = test::read_parts(s, 2, 10, path);
    ASSERT_EQ(parts.size(), 2u) << path;
    int w = 0, h = 0;
    EXPECT_TRUE(test::jpeg_size(parts[1].jpeg, w, h)) << path;
  }
  EXPECT_EQ(test::status_of(c.Get("/?action=record")), 400);
  EXPECT_EQ(test::status_of(c.Get("/c/sky-day/?action=")), 400);
  // Without an action, / is still the page.
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_NE(page->body.find("<img id=\"stream\""), std::string::npos);
}

TEST(Clients, EveryPartCarriesXTimestampOfWhenItWasMade) {
  ServeProcess s;
  const double before = now_unix();
  const auto parts = test::read_parts(s, 3);
  const double after = now_unix();
  ASSERT_EQ(parts.size(), 3u);
  double last = 0;
  for (const Part& p : parts) {
    const size_t at = p.headers.find("X-Timestamp: ");
    ASSERT_NE(at, std::string::npos) << p.headers;
    const double t = std::stod(p.headers.substr(at + 13));
    // Made while the test ran (the first part may be the frame made just before it asked).
    EXPECT_GT(t, before - 5 * test::time_scale());
    EXPECT_LE(t, after + 0.001);
    EXPECT_GE(t, last);
    last = t;
  }
}

TEST(Clients, AllowOriginSendsCorsHeadersAndAnswersPreflights) {
  ServeProcess plain;
  auto p = plain.client();
  auto r = p.Get("/api/state");
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->has_header("Access-Control-Allow-Origin"));
  ServeProcess s({"--allow-origin", "https://wall.example"});
  auto c = s.client();
  for (const char* path : {"/api/state", "/api/params", "/snapshot.jpg", "/nope"}) {
    auto g = c.Get(path);
    ASSERT_TRUE(g) << path;
    EXPECT_EQ(g->get_header_value("Access-Control-Allow-Origin"), "https://wall.example") << path;
  }
  httplib::Headers h = {{"Origin", "https://wall.example"},
                        {"Access-Control-Request-Method", "POST"},
                        {"Access-Control-Request-Headers", "content-type"}};
  auto pre = c.Options("/api/params", h);
  ASSERT_TRUE(pre);
  EXPECT_EQ(pre->status, 204);
  EXPECT_NE(pre->get_header_value("Access-Control-Allow-Methods").find("POST"), std::string::npos);
  EXPECT_NE(pre->get_header_value("Access-Control-Allow-Headers").find("Content-Type"),
            std::string::npos);
  // A refusal carries it once (two copies make a browser reject it), as do the errors.
  ServeProcess guarded({"--allow-origin", "https://wall.example", "--control-auth", "op:pw"});
  auto g = guarded.client();
  auto refused = g.Post("/api/params", "{}", "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 401);
  EXPECT_EQ(refused->headers.count("Access-Control-Allow-Origin"), 1u);
  EXPECT_EQ(refused->get_header_value("Access-Control-Allow-Origin"), "https://wall.example");
  // The stream's headers carry it too.
  std::string headers;
  auto stream = c.Get(
      "/stream.mjpg",
      [&](const httplib::Response& res) {
        headers = res.get_header_value("Access-Control-Allow-Origin");
        return true;
      },
      [](const char*, size_t) { return false; });
  EXPECT_EQ(headers, "https://wall.example");
}

int post_with(const ServeProcess& s, const std::string& path, const std::string& body,
              const char* user = nullptr, const char* password = nullptr) {
  auto c = s.client();
  if (user) c.set_basic_auth(user, password);
  return test::status_of(c.Post(path, body, "application/json"));
}

int get_with(const ServeProcess& s, const std::string& path, const char* user = nullptr,
             const char* password = nullptr) {
  auto c = s.client();
  if (user) c.set_basic_auth(user, password);
  return test::status_of(c.Get(path));
}

TEST(Clients, ControlAuthGuardsOnlyTheRoutesThatSteer) {
  ServeProcess s({"--control-auth", "operator:steer"});
  for (const char* path : {"/", "/api/state", "/api/params", "/snapshot.jpg", "/api/trace?last=2",
                           "/metrics", "/c/sky-day/api/state"})
    EXPECT_EQ(get_with(s, path), 200) << path << ": watching stays open";
  auto watcher = s.client();
  EXPECT_EQ(test::get_json(watcher, "/api/state")["control"], "credentials");
  const std::string pause = R"({"action": "pause"})", params = R"({"middle_grey": 0.25})";
  for (const std::string& path :
       {std::string("/api/control"), std::string("/c/sky-day/api/control")}) {
    EXPECT_EQ(post_with(s, path, pause), 401) << path;
    EXPECT_EQ(post_with(s, path, pause, "operator", "guess"), 401) << path;
    EXPECT_EQ(post_with(s, path, pause, "operator", "steer"), 200) << path;
  }
  EXPECT_EQ(post_with(s, "/api/params", params), 401);
  EXPECT_EQ(post_with(s, "/api/params", "{}"), 401) << "the page's sign-in probe";
  EXPECT_EQ(post_with(s, "/api/params", params, "operator", "steer"), 200);
  EXPECT_EQ(post_with(s, "/api/params", "{}", "operator", "steer"), 200);
  auto c = s.client();
  auto refused = c.Post("/api/params", params, "application/json");
  ASSERT_TRUE(refused);
  EXPECT_NE(refused->get_header_value("WWW-Authenticate").find("Basic"), std::string::npos);
  EXPECT_NE(refused->body.find("--control-auth"), std::string::npos);
  // Only the operator's change took.
  EXPECT_DOUBLE_EQ(test::get_json(c, "/api/params")["middle_grey"].get<double>(), 0.25);
}

TEST(Clients, ControlAuthWithAuthViewersWatchOperatorsSteer) {
  ServeProcess s({"--auth", "viewer:watch", "--control-auth", "operator:steer"});
  EXPECT_EQ(get_with(s, "/api/state"), 401);
  EXPECT_EQ(get_with(s, "/api/state", "viewer", "watch"), 200);
  EXPECT_EQ(get_with(s, "/api/state", "operator", "steer"), 200) << "the operator watches too";
  EXPECT_EQ(get_with(s, "/snapshot.jpg", "viewer", "nope"), 401);
  const std::string pause = R"({"action": "pause"})";
  EXPECT_EQ(post_with(s, "/api/control", pause), 401);
  EXPECT_EQ(post_with(s, "/api/control", pause, "viewer", "watch"), 401) << "viewers only watch";
  EXPECT_EQ(post_with(s, "/api/control", pause, "operator", "steer"), 200);
  EXPECT_EQ(post_with(s, "/api/params", R"({"quality": 70})", "viewer", "watch"), 401);
  EXPECT_EQ(post_with(s, "/api/params", R"({"quality": 70})", "operator", "steer"), 200);
}

// /metrics as Prometheus' own checker reads it: promtool check metrics (its lint: base units,
// counters ending in _total, help on every family). scripts/test fetches promtool.
TEST(Clients, MetricsPassPromtool) {
  const char* promtool = std::getenv("HDRCAST_PROMTOOL");
  if (!promtool || !*promtool) {
    if (std::getenv("HDRCAST_REQUIRE_PROMTOOL")) FAIL() << "HDRCAST_PROMTOOL is not set";
    GTEST_SKIP() << "no promtool (scripts/test fetches it; or set HDRCAST_PROMTOOL)";
  }
  ServeProcess s;
  auto c = s.client();
  ASSERT_EQ(test::status_of(c.Get("/snapshot.jpg")), 200);  // a running channel: every family
  auto r = c.Get("/metrics");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("hdrcast_stage_duration_seconds_bucket"), std::string::npos);
  const std::string in = test::temp_path("metrics.txt"), out = test::temp_path("promtool.out");
  std::ofstream(in) << r->body;
  const int status = std::system(
      (std::string(promtool) + " check metrics < " + in + " > " + out + " 2>&1").c_str());
  const std::string said = test::read_file_text(out);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << said;
  EXPECT_EQ(said, "") << "promtool's lint found something";
}

TEST(Clients, WithoutControlAuthEveryoneSteersAsBefore) {
  ServeProcess s;
  auto c = s.client();
  EXPECT_EQ(test::get_json(c, "/api/state")["control"], "open");
  EXPECT_EQ(post_with(s, "/api/control", R"({"action": "play"})"), 200);
}

TEST(Clients, UnixSocketServesThePageTheApiAndTheStream) {
  const std::string path = test::temp_path("hdrcast.sock");
  std::ofstream(path) << "left by an earlier run";
  {  // a file that is no socket is left alone and named
    const std::string out = test::temp_path("unix-refused.txt");
    const int status = std::system((std::string(HDRCAST_EXE) + " serve " + test::tiny_scene() +
                                    " --unix " + path + " > " + out + " 2>&1")
                                       .c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0);
    EXPECT_NE(test::read_file_text(out).find("is not a socket"), std::string::npos)
        << test::read_file_text(out);
    EXPECT_EQ(test::read_file_text(path), "left by an earlier run");
  }
  std::remove(path.c_str());
  {
    ServeProcess s({"--unix", path});
    httplib::Client c(path, 80);
    c.set_address_family(AF_UNIX);
    c.set_read_timeout(5, 0);
    EXPECT_EQ(test::get_json(c, "/api/state")["scene"], "sky-day");
    auto page = c.Get("/");
    ASSERT_TRUE(page);
    EXPECT_EQ(page->status, 200);
    // Two parts of the stream (sent by the connection's own thread: a Unix peer has no address
    // to find its socket by).
    std::string body;
    c.Get("/stream.mjpg", [&](const char* data, size_t n) {
      body.append(data, n);
      size_t parts = 0;
      for (size_t at = 0; (at = body.find("Content-Type: image/jpeg", at)) != std::string::npos;
           ++at)
        ++parts;
      return parts < 3;
    });
    EXPECT_NE(body.find("X-Frame: "), std::string::npos);
    const auto [status, seconds] = s.terminate();
    EXPECT_EQ(status, 0);
  }
  struct stat st {};
  EXPECT_NE(lstat(path.c_str(), &st), 0) << "the socket file is removed at the stop";
}

}  // namespace
}  // namespace hdrcast
