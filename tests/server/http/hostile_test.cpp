// Hostile clients against `hdrcast serve` (loopback, bounded in time): connection storms,
// clients that never read, slowloris, oversized bodies and headers, path traversal, wrong
// methods, malformed values on every API field, and basic authentication. Throughout, a
// well-behaved client keeps receiving frames, memory stays bounded, and every refusal is a
// proper HTTP status.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "support/serve_process.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using test::ServeProcess;

using test::raw_status;

// A connection that has sent `GET path` (-1 if it could not connect); a small receive buffer
// when `small_buffer`, for a client that never reads.
int send_get(int port, const std::string& path, bool small_buffer = false) {
  const int fd = test::connect_loopback(port);
  if (fd < 0) return -1;
  if (small_buffer) {
    int small = 2048;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  }
  const std::string req = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  send(fd, req.data(), req.size(), MSG_NOSIGNAL);
  return fd;
}

// Waves of `per_wave` connections asking for path_of(i), left 150 ms, then closed, every
// second one with a reset; with `peek`, every third reads a little first.
void connection_storm(int port, int waves, int per_wave,
                      const std::function<std::string(int)>& path_of, bool peek) {
  for (int wave = 0; wave < waves; ++wave) {
    std::vector<int> fds;
    for (int i = 0; i < per_wave; ++i)
      if (const int fd = send_get(port, path_of(i)); fd >= 0) fds.push_back(fd);
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    for (size_t i = 0; i < fds.size(); ++i) {
      if (peek && i % 3 == 0) {
        char buf[256];
        recv(fds[i], buf, sizeof buf, MSG_DONTWAIT);
      }
      if (i % 2 == 0) {
        linger l{1, 0};  // close with RST
        setsockopt(fds[i], SOL_SOCKET, SO_LINGER, &l, sizeof l);
      }
      close(fds[i]);
    }
  }
}

// `count` clients that ask for `path` and never read a byte, left open.
std::vector<int> stalled_readers(int port, int count, const std::string& path) {
  std::vector<int> fds;
  for (int i = 0; i < count; ++i) fds.push_back(send_get(port, path, true));
  return fds;
}

// A client that reads the stream in the background and counts the parts it gets.
struct Watcher {
  std::atomic<int> parts{0};
  std::atomic<bool> stop{false};
  std::thread thread;
  explicit Watcher(const ServeProcess& s, std::string path = "/stream.mjpg") {
    thread = std::thread([this, port = s.port(), path] {
      httplib::Client c("127.0.0.1", port);
      c.set_read_timeout(5, 0);
      c.Get(path, [this](const char* data, size_t n) {
        const std::string_view chunk(data, n);
        for (size_t at = chunk.find("Content-Length"); at != std::string_view::npos;
             at = chunk.find("Content-Length", at + 1))
          ++parts;
        return !stop.load();
      });
    });
  }
  ~Watcher() {
    stop = true;
    thread.join();
  }
  // Parts received over the next `seconds`.
  int over(double seconds) {
    const int before = parts.load();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    return parts.load() - before;
  }
};

TEST(Hostile, ConnectionStormsAndStalledClientsDoNotStopTheStream) {
  ServeProcess s({"--max-clients", "64"});
  ASSERT_GT(s.port(), 0);
  Watcher good(s);
  ASSERT_GT(good.over(1.0), 10 / test::time_scale());
  const int64_t rss_before = s.resident_bytes();
  // Waves of connections that ask for the stream, read a little or nothing, and vanish, some
  // with a reset; then twenty that never read a byte, left open.
  connection_storm(
      s.port(), 6, 50, [](int) { return "/stream.mjpg"; }, true);
  const std::vector<int> stalled = stalled_readers(s.port(), 20, "/stream.mjpg");
  EXPECT_GT(good.over(2.0), 30 / test::time_scale()) << "the good client slowed down";
  httplib::Client c("127.0.0.1", s.port());
  const json state = test::get_json(c, "/api/state");
  EXPECT_GT(state["fps_out"].get<double>(), 20.0 / test::time_scale());
  for (int fd : stalled) close(fd);
  // Every dropped stream is let go: only the good client stays.
  int clients = 99;
  for (int i = 0; i < 40 && clients != 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    clients = test::get_json(c, "/api/state")["clients"].get<int>();
  }
  EXPECT_EQ(clients, 1);
  EXPECT_LT(s.resident_bytes() - rss_before, 64 << 20) << "memory grew";
}

// The same against the renditions: waves of HDR and smaller-width clients that vanish (some
// with a reset) and HDR readers that never read. The SDR and the HDR watcher keep their
// frames; afterwards only the HDR watcher's rendition is held, and none once it goes.
TEST(Hostile, HdrConnectionStormsAndStalledReadersAreLetGo) {
  ServeProcess s({"--max-clients", "64"});
  Watcher sdr(s);
  Watcher hdr(s, "/stream.mjpg?hdr=1");
  ASSERT_GT(hdr.over(1.0), 10 / test::time_scale());
  const int64_t rss_before = s.resident_bytes();
  const char* paths[] = {"/stream.mjpg?hdr=1", "/stream.mjpg?hdr=1&width=48",
                         "/snapshot.jpg?hdr=1&width=40", "/stream.mjpg?width=40&fps=2"};
  connection_storm(
      s.port(), 4, 30, [&](int i) { return paths[i % 4]; }, false);
  const std::vector<int> stalled = stalled_readers(s.port(), 10, "/stream.mjpg?hdr=1");
  EXPECT_GT(sdr.over(2.0), 30 / test::time_scale()) << "the SDR watcher slowed down";
  EXPECT_GT(hdr.over(2.0), 30 / test::time_scale()) << "the HDR watcher slowed down";
  for (int fd : stalled) close(fd);
  httplib::Client c("127.0.0.1", s.port());
  EXPECT_TRUE(test::wait_for([&] {
    const json st = test::get_json(c, "/api/state");
    return st["clients"] == 2 &&
           st["rendition_list"] == json::parse(R"([{"width":null,"hdr":true}])");
  })) << test::get_json(c, "/api/state").dump();
  hdr.stop = true;
  EXPECT_TRUE(test::wait_for([&] { return test::get_json(c, "/api/state")["renditions"] == 0; }));
  EXPECT_LT(s.resident_bytes() - rss_before, 64 << 20) << "memory grew";
}

// Clients sending a header byte a second wait in the connection gate, not on a worker: 30 of
// them keep nobody else out, and the head time (10 s for the whole head) cuts them off.
TEST(Hostile, SlowlorisDoesNotKeepOthersOutAndIsCutOffWhenItPauses) {
  ServeProcess s;
  Watcher good(s);
  std::vector<int> slow;
  for (int i = 0; i < 30; ++i) {
    const int fd = test::connect_loopback(s.port());
    send(fd, "GET / HTTP/1.1\r\n", 16, MSG_NOSIGNAL);
    slow.push_back(fd);
  }
  std::atomic<bool> done{false};
  std::thread dribble([&] {  // one header byte a second each, for 4 s
    for (int t = 0; t < 4 && !done; ++t) {
      for (int fd : slow) send(fd, "X", 1, MSG_NOSIGNAL);
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
  });
  httplib::Client c("127.0.0.1", s.port());
  c.set_read_timeout(2, 0);
  const auto t0 = Clock::now();
  auto r = c.Get("/api/state");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 1.0 * test::time_scale());
  EXPECT_GT(good.over(2.0), 30 / test::time_scale()) << "the stream slowed down";
  dribble.join();
  // Paused: the head time (10 s from each connection's start) closes every one of them.
  std::vector<bool> ended(slow.size(), false);
  int closed = 0;
  test::wait_for(
      [&] {
        for (size_t i = 0; i < slow.size(); ++i) {
          char buf[64];
          if (ended[i] || recv(slow[i], buf, sizeof buf, MSG_DONTWAIT) < 0) continue;
          ended[i] = true;  // 0: closed; > 0: an error status, then closed
          ++closed;
        }
        return closed == int(slow.size());
      },
      20);
  done = true;
  for (int fd : slow) close(fd);
  EXPECT_EQ(closed, 30);
}

TEST(Hostile, OversizedBodiesAndHeadersGetAStatus) {
  ServeProcess s;
  const std::string big(1 << 20, 'a');
  const int body = raw_status(
      s.port(),
      "POST /api/params HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
      "Content-Length: " +
          std::to_string(big.size()) + "\r\n\r\n" + big);
  EXPECT_EQ(body, 413);
  const int header = raw_status(s.port(), "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " +
                                              std::string(100000, 'b') + "\r\n\r\n");
  EXPECT_TRUE(header == 400 || header == 431 || header == 0)
      << header;  // httplib answers 400 or closes
  const int uri = raw_status(
      s.port(), "GET /" + std::string(20000, 'c') + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  EXPECT_TRUE(uri == 414 || uri == 431) << uri;  // past the head limit (16 KiB): 431
  EXPECT_EQ(raw_status(s.port(), "BLAH\r\n\r\n"), 400);
  httplib::Client c("127.0.0.1", s.port());
  EXPECT_EQ(test::status_of(c.Get("/api/state")), 200) << "the server survived";
}

TEST(Hostile, PathTraversalFindsNothing) {
  const std::string root = test::temp_path("webroot");
  std::filesystem::create_directories(root);
  std::ofstream(root + "/index.html") << "<html>page</html>";
  std::ofstream(test::temp_path("secret.txt")) << "SECRET";
  for (bool from_disk : {false, true}) {
    ServeProcess s(from_disk ? std::vector<std::string>{"--web-root", root}
                             : std::vector<std::string>{});
    for (const char* path :
         {"/../secret.txt", "/%2e%2e/secret.txt", "/..%2fsecret.txt", "/%2e%2e%2fsecret.txt",
          "/web/../../secret.txt", "/....//secret.txt", "/..\\secret.txt", "/%252e%252e/secret.txt",
          "//etc/passwd", "/index.html/../../secret.txt", "/.hidden.js"}) {
      const int status =
          raw_status(s.port(), std::string("GET ") + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
      EXPECT_TRUE(status == 404 || status == 400) << path << " gave " << status;
    }
    httplib::Client c("127.0.0.1", s.port());
    auto page = c.Get("/");
    ASSERT_TRUE(page);
    EXPECT_EQ(page->status, 200);
    if (from_disk) {
      EXPECT_EQ(page->body, "<html>page</html>");
    }
  }
}

TEST(Hostile, WrongMethodsGet405WithAllow) {
  ServeProcess s;
  httplib::Client c("127.0.0.1", s.port());
  auto put = c.Put("/api/params", "{}", "application/json");
  ASSERT_TRUE(put);
  EXPECT_EQ(put->status, 405);
  EXPECT_EQ(put->get_header_value("Allow"), "GET, POST");
  EXPECT_EQ(test::status_of(c.Delete("/")), 405);
  EXPECT_EQ(test::status_of(c.Post("/snapshot.jpg", "", "text/plain")), 405);
  EXPECT_EQ(test::status_of(c.Get("/api/control")), 405);
  EXPECT_EQ(test::status_of(c.Patch("/metrics", "", "text/plain")), 405);
  EXPECT_EQ(test::status_of(c.Get("/no/such/route")), 404);
}

TEST(Hostile, EveryApiFieldRefusesMalformedValues) {
  ServeProcess s;
  httplib::Client c("127.0.0.1", s.port());
  auto first = c.Get("/api/params");
  ASSERT_TRUE(first);
  const std::string before = first->body;
  const char* fields[] = {"middle_grey", "white",      "exposure_bias", "adapt",
                          "speed_up",    "speed_down", "quality",       "hdr_max_stops"};
  const char* values[] = {"null", "true", "\"\"", "[]",       "{}",  "-1e400", "1e400",
                          "-1",   "0",    "1e9",  "\"exp \"", "NaN", "0.5.5"};
  int refused = 0, total = 0;
  for (const char* f : fields)
    for (const char* v : values) {
      const std::string body = std::string("{\"") + f + "\": " + v + "}";
      auto r = c.Post("/api/params", body, "application/json");
      ASSERT_TRUE(r) << body;
      ++total;
      if (r->status == 400) {
        ++refused;
        EXPECT_TRUE(json::parse(r->body).contains("error")) << body;
      } else {
        EXPECT_EQ(r->status, 200) << body;  // a few are valid for some fields (0 for exposure_bias)
        c.Post("/api/params", before, "application/json");
      }
    }
  EXPECT_GT(refused, total * 8 / 10);
  for (const char* body : {"{\"action\": 5}", "{\"action\": \"seek\", \"frame\": -3}",
                           "{\"action\": \"seek\", \"frame\": \"x\"}",
                           "{\"action\": \"pause\", \"extra\": 1}", "\"pause\"", "{"})
    EXPECT_EQ(test::status_of(c.Post("/api/control", body, "application/json")), 400) << body;
  for (const char* q : {"/?action=%00", "/?action=STREAM", "/?action=stream%20", "/?action=../x",
                        "/c/sky-day/?action=record", "/stream.mjpg?hdr=%00",
                        "/snapshot.jpg?hdr=1%20", "/stream.mjpg?hdr=01", "/?action=stream&hdr=on"})
    EXPECT_EQ(test::status_of(c.Get(q)), 400) << q;
  for (const char* q : {"?last=abc", "?last=", "?last=99999999999", "?last=-5", "?stability=2",
                        "?stability=", "?last=3&stability=yes"})
    EXPECT_EQ(test::status_of(c.Get(std::string("/api/trace") + q)), 400) << q;
  auto last = c.Get("/api/params");
  ASSERT_TRUE(last);
  EXPECT_EQ(last->body, before);
}

// Frames going bad while they play: one rewritten in place over and over (readers see it
// half-written), one deleted and restored, one truncated to nothing. Each is counted by
// reason and skipped; the stream goes on.
TEST(Hostile, FramesChangingOnDiskDuringPlaybackAreSkippedAndCounted) {
  const std::string out = test::temp_path("changing");
  ASSERT_EQ(std::system((std::string(HDRCAST_EXE) + " generate sky-day --out " + out +
                         " --size 320x160 --frames 12 > /dev/null 2>&1")
                            .c_str()),
            0);
  const std::string dir = out + "/sky-day";
  auto frame = [&](int i) {
    char n[16];
    std::snprintf(n, sizeof n, "/%04d.hdr", i);
    return dir + n;
  };
  const std::string good5 = test::read_file_text(frame(5)), good8 = test::read_file_text(frame(8));
  ServeProcess s({}, dir);
  ASSERT_GT(s.port(), 0);
  Watcher watcher(s);
  std::atomic<bool> stop{false};
  std::thread vandal([&] {
    for (int k = 0; !stop; ++k) {
      {  // rewritten in place, a few bytes at a time
        std::ofstream f(frame(5), std::ios::binary | std::ios::trunc);
        for (size_t at = 0; at < good5.size() && !stop; at += 4096) {
          f.write(good5.data() + at, std::streamsize(std::min<size_t>(4096, good5.size() - at)));
          f.flush();
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
      }
      if (k % 2)
        std::filesystem::remove(frame(8));
      else
        std::ofstream(frame(8), std::ios::binary) << good8;
      std::ofstream(frame(10), std::ios::trunc).close();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const int parts = watcher.over(4.0);
  stop = true;
  vandal.join();
  EXPECT_GT(parts, 60 / test::time_scale()) << "the stream stalled";
  httplib::Client c("127.0.0.1", s.port());
  const json state = test::get_json(c, "/api/state");
  const json& reasons = state["failed"]["reasons"];
  EXPECT_GT(state["failed"]["total"].get<int>(), 0) << state.dump();
  EXPECT_TRUE(reasons.contains("empty")) << reasons.dump();
  EXPECT_TRUE(reasons.contains("missing") || reasons.contains("truncated")) << reasons.dump();
  EXPECT_EQ(state["nonfinite"], 0);
}

TEST(Hostile, BasicAuthGuardsEveryRoute) {
  ServeProcess s({"--auth", "viewer:s3cret"});
  httplib::Client anon("127.0.0.1", s.port());
  for (const char* path : {"/", "/api/state", "/snapshot.jpg", "/metrics", "/stream.mjpg"}) {
    auto r = anon.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 401) << path;
    EXPECT_NE(r->get_header_value("WWW-Authenticate").find("Basic"), std::string::npos);
  }
  httplib::Client wrong("127.0.0.1", s.port());
  wrong.set_basic_auth("viewer", "guess");
  EXPECT_EQ(test::status_of(wrong.Get("/api/state")), 401);
  httplib::Client right("127.0.0.1", s.port());
  right.set_basic_auth("viewer", "s3cret");
  EXPECT_EQ(test::status_of(right.Get("/api/state")), 200);
  EXPECT_EQ(test::status_of(right.Post("/api/params", R"({"white": 3})", "application/json")), 200);
}

}  // namespace
}  // namespace hdrcast
