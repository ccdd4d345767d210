// What one connection can make the server hold or wait for, against `hdrcast serve` (loopback,
// bounded in time and count): request heads over 16 KiB or 100 lines get 431 and cost no
// memory, with or without credentials; a head sent too slowly gets 408 and an idle connection
// is closed; a thousand idle and 250 slowloris connections leave a good client answered;
// streams that never read give back their slots; SIGTERM and SIGHUP end the process within a
// second whatever the clients do; other hosts and origins cannot steer; a live Unix socket is
// not taken; credentials' scheme in any case; the web root's dot files and links; answers that
// name no folder.
#include <gtest/gtest.h>
#include <httplib.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "http/basic_auth.h"
#include "support/serve_process.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using test::raw_status;
using test::ServeProcess;
namespace fs = std::filesystem;

// What the connection gets within `seconds`: its bytes until the server closes it (or time).
std::string read_until_closed(int fd, double seconds) {
  std::string got;
  const auto t0 = Clock::now();
  timeval tv{0, 100'000};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  char buf[4096];
  while (test::seconds_since(t0) < seconds) {
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n == 0) break;
    if (n > 0) got.append(buf, size_t(n));
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) break;
  }
  return got;
}

bool closed_within(int fd, double seconds) {
  const auto t0 = Clock::now();
  read_until_closed(fd, seconds);
  return test::seconds_since(t0) < seconds;
}

int status_in(const std::string& response) {
  return response.size() > 12 ? std::atoi(response.c_str() + 9) : 0;
}

std::string get(const std::string& path, const std::string& more_headers = "") {
  return "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + more_headers + "\r\n";
}

void raise_descriptor_limit() {
  rlimit r{};
  getrlimit(RLIMIT_NOFILE, &r);
  r.rlim_cur = r.rlim_max;
  setrlimit(RLIMIT_NOFILE, &r);
}

TEST(Hostile, HeadsOverTheLimitsGet431WithOrWithoutCredentials) {
  for (bool auth : {false, true}) {
    ServeProcess s(auth ? std::vector<std::string>{"--auth", "u:p"} : std::vector<std::string>{});
    std::string headers;
    for (int i = 0; i < 98; ++i) headers += "X-" + std::to_string(i) + ": v\r\n";
    // 100 header lines (Host, 98, one more) pass the gate; 101 do not.
    EXPECT_EQ(raw_status(s.port(), get("/api/state", headers + "X-last: v\r\n")), auth ? 401 : 200);
    EXPECT_EQ(raw_status(s.port(), get("/api/state", headers + "X-a: v\r\nX-b: v\r\n")), 431);
    EXPECT_EQ(raw_status(s.port(), get("/api/state", "X-Big: " + std::string(17000, 'b') + "\r\n")),
              431);
    // One line over 8 KiB (cpp-httplib's limit of a line) is 431 too; two lines of 7 KB pass.
    EXPECT_EQ(raw_status(s.port(), get("/api/state", "X-Big: " + std::string(9000, 'b') + "\r\n")),
              431);
    const std::string seven(7000, 's');
    EXPECT_EQ(
        raw_status(s.port(), get("/api/state", "X-A: " + seven + "\r\nX-B: " + seven + "\r\n")),
        auth ? 401 : 200);
    EXPECT_EQ(raw_status(s.port(), "\r\n\r\n" + get("/api/state")), auth ? 401 : 200)
        << "empty lines before the request line are passed over";
  }
}

// The attack that took the server to 1.3 GB: many connections, each sending header lines of
// under 8 KB for ever. Each is cut off at 16 KiB, so the server's memory does not follow.
TEST(Hostile, EndlessHeaderLinesCostTheServerNoMemory) {
  ServeProcess s({"--auth", "u:p"});
  httplib::Client c = s.client();
  c.set_basic_auth("u", "p");
  ASSERT_EQ(test::status_of(c.Get("/api/state")), 200);
  const int64_t before = s.resident_bytes();
  std::vector<std::thread> floods;
  std::atomic<int64_t> sent_total{0};
  for (int i = 0; i < 8; ++i)
    floods.emplace_back([&] {
      const int fd = test::connect_loopback(s.port());
      if (fd < 0) return;
      test::send_all(fd, "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\n");
      std::string line = "X-Flood: ";  // built in steps: GCC 12 warns wrongly on a + b + c
      line.append(4000, 'f').append("\r\n");
      const auto t0 = Clock::now();
      for (int64_t sent = 0; sent < (int64_t(100) << 20) && test::seconds_since(t0) < 10;) {
        const ssize_t n = send(fd, line.data(), line.size(), MSG_NOSIGNAL);
        if (n <= 0) break;  // cut off
        sent += n;
        sent_total += n;
      }
      close(fd);
    });
  for (auto& t : floods) t.join();
  const int64_t after = s.resident_bytes();
  EXPECT_LT(after - before, int64_t(32) << 20)
      << "resident " << before << " -> " << after << " after " << sent_total << " bytes sent";
  EXPECT_EQ(test::status_of(c.Get("/api/state")), 200) << "the server answers";
}

TEST(Hostile, AHeadSentTooSlowlyGets408AndAnIdleConnectionIsClosed) {
  ServeProcess s({"--head-timeout", "1", "--keep-alive", "1"});
  const double scale = test::time_scale();
  // One byte every 200 ms: the head is not complete 1 s after its first byte.
  const int slow = test::connect_loopback(s.port());
  ASSERT_GE(slow, 0);
  std::string answer;
  const auto t0 = Clock::now();
  for (char ch : std::string("GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: abcdefgh")) {
    if (send(slow, &ch, 1, MSG_NOSIGNAL) <= 0) break;
    answer += read_until_closed(slow, 0.2);
    if (!answer.empty()) break;
  }
  answer += read_until_closed(slow, 3 * scale);
  EXPECT_EQ(status_in(answer), 408) << answer;
  EXPECT_LT(test::seconds_since(t0), 3 * scale);
  close(slow);
  // Connected, nothing sent: closed after the keep-alive time.
  const int idle = test::connect_loopback(s.port());
  EXPECT_TRUE(closed_within(idle, 4 * scale));
  close(idle);
  // After an answer: kept for the next request, then closed when none comes.
  const int kept = test::connect_loopback(s.port());
  test::send_all(kept, get("/api/state"));
  char buf[8192];
  EXPECT_GT(recv(kept, buf, sizeof buf, 0), 12);
  test::send_all(kept, get("/api/params"));  // the same connection answers again
  EXPECT_GT(recv(kept, buf, sizeof buf, 0), 12);
  EXPECT_TRUE(closed_within(kept, 4 * scale));
  close(kept);
}

// 1000 idle connections and 250 sending a byte of their head every half second: the gate holds
// them all, and a good client's state and stream come at once.
TEST(Hostile, AThousandIdleAndSlowlorisConnectionsLeaveAGoodClientAnswered) {
  raise_descriptor_limit();
  ServeProcess s;
  std::vector<int> idle, slow;
  for (int i = 0; i < 1000; ++i)
    if (const int fd = test::connect_loopback(s.port()); fd >= 0) idle.push_back(fd);
  for (int i = 0; i < 250; ++i)
    if (const int fd = test::connect_loopback(s.port()); fd >= 0) {
      test::send_all(fd, "GET / HTTP/1.1\r\n");
      slow.push_back(fd);
    }
  ASSERT_GT(idle.size() + slow.size(), 1200u);
  std::atomic<bool> done{false};
  std::thread drip([&] {
    while (!done) {
      for (int fd : slow) send(fd, "X", 1, MSG_NOSIGNAL | MSG_DONTWAIT);
      for (int i = 0; i < 5 && !done; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  const double scale = test::time_scale();
  double worst_state = 0;
  for (int i = 0; i < 5; ++i) {
    httplib::Client c("127.0.0.1", s.port());
    c.set_read_timeout(5, 0);
    const auto t0 = Clock::now();
    EXPECT_EQ(test::status_of(c.Get("/api/state")), 200);
    worst_state = std::max(worst_state, test::seconds_since(t0));
  }
  EXPECT_LT(worst_state, 1.0 * scale);
  const auto t0 = Clock::now();
  const auto parts = test::read_parts(s, 1, 10);
  EXPECT_EQ(parts.size(), 1u);
  EXPECT_LT(test::seconds_since(t0), 2.0 * scale) << "the stream's first part";
  done = true;
  drip.join();
  for (int fd : idle) close(fd);
  for (int fd : slow) close(fd);
}

// Streams whose clients read nothing: each slot comes back within a few seconds, so a new
// viewer gets the stream instead of 503.
TEST(Hostile, StreamsThatNeverReadGiveBackTheirSlots) {
  ServeProcess s({"--max-clients", "4"});
  std::vector<int> stuck;
  for (int i = 0; i < 4; ++i) {
    const int fd = test::connect_loopback(s.port());
    int small = 4096;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    test::send_all(fd, get("/stream.mjpg"));
    stuck.push_back(fd);
  }
  httplib::Client c = s.client();
  ASSERT_TRUE(test::wait_for([&] { return test::get_json(c, "/api/state")["clients"] == 4; }));
  const auto t0 = Clock::now();
  EXPECT_TRUE(test::wait_for([&] { return test::get_json(c, "/api/state")["clients"] == 0; }, 15))
      << "the stuck streams kept their slots";
  EXPECT_LT(test::seconds_since(t0), 8 * test::time_scale());
  EXPECT_EQ(test::read_parts(s, 2, 10).size(), 2u) << "a new viewer gets the stream";
  for (int fd : stuck) close(fd);
}

TEST(Hostile, SigtermEndsTheProcessWithinASecondWhateverClientsDo) {
  ServeProcess s;
  ASSERT_EQ(test::read_parts(s, 1, 10).size(), 1u);
  const int drip = test::connect_loopback(s.port());
  test::send_all(drip, "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Drip: ");
  const int half = test::connect_loopback(s.port());
  test::send_all(
      half,
      "POST /api/params HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
      "Content-Length: 1000\r\n\r\n{\"middle_grey\": ");
  const int stream = test::connect_loopback(s.port());
  test::send_all(stream, get("/stream.mjpg"));
  std::atomic<bool> done{false};
  std::thread dripping([&] {
    while (!done) {
      send(drip, "x", 1, MSG_NOSIGNAL | MSG_DONTWAIT);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the body's worker waits
  const auto [status, seconds] = s.terminate();
  done = true;
  dripping.join();
  EXPECT_EQ(status, 0);
  EXPECT_LT(seconds, 1.0 * test::time_scale());
  for (int fd : {drip, half, stream}) close(fd);
}

TEST(Hostile, SighupStopsCleanlyLogsAndRemovesTheUnixSocket) {
  const std::string path = test::temp_path("hup.sock");
  ServeProcess s({"--unix", path});
  struct stat st {};
  ASSERT_EQ(lstat(path.c_str(), &st), 0);
  const auto [status, seconds] = s.terminate(SIGHUP);
  EXPECT_EQ(status, 0);
  EXPECT_LT(seconds, 1.0 * test::time_scale());
  EXPECT_NE(s.log().find("SIGHUP: stopping"), std::string::npos) << s.log();
  EXPECT_NE(lstat(path.c_str(), &st), 0) << "the socket file is left behind";
}

TEST(Hostile, ALiveUnixSocketIsNotTakenAndAStaleOneIs) {
  const std::string path = test::temp_path("live.sock");
  ServeProcess first({"--unix", path});
  const std::string out = test::temp_path("second.txt");
  const int second = std::system((std::string(HDRCAST_EXE) + " serve " + test::tiny_scene() +
                                  " --unix " + path + " > " + out + " 2>&1")
                                     .c_str());
  EXPECT_TRUE(WIFEXITED(second) && WEXITSTATUS(second) == 1) << test::read_file_text(out);
  EXPECT_NE(test::read_file_text(out).find("a server is listening there already"),
            std::string::npos)
      << test::read_file_text(out);
  httplib::Client c(path, 80);
  c.set_address_family(AF_UNIX);
  c.set_read_timeout(5, 0);
  EXPECT_EQ(test::status_of(c.Get("/api/state")), 200) << "the first server lost its socket";
  EXPECT_EQ(first.terminate().first, 0);
  // A socket file nobody listens on (a killed run's) is replaced.
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  close(fd);
  ServeProcess again({"--unix", path});
  httplib::Client c2(path, 80);
  c2.set_address_family(AF_UNIX);
  c2.set_read_timeout(5, 0);
  EXPECT_EQ(test::status_of(c2.Get("/api/state")), 200);
}

// DNS rebinding and cross-origin pages: a loopback server answers loopback names only (and
// --allow-host ones), and takes changes only as JSON from its own origin or --allow-origin's.
TEST(Hostile, OtherHostsAndOriginsCannotSteer) {
  ServeProcess s({"--allow-origin", "http://ok.example"});
  const int port = s.port();
  EXPECT_EQ(raw_status(port, "GET /api/state HTTP/1.1\r\nHost: attacker.example\r\n\r\n"), 403);
  EXPECT_EQ(raw_status(port, "GET /api/state HTTP/1.1\r\nHost: localhost:" + std::to_string(port) +
                                 "\r\n\r\n"),
            200);
  EXPECT_EQ(raw_status(port, "GET /api/state HTTP/1.1\r\nHost: [::1]\r\n\r\n"), 200);
  EXPECT_EQ(raw_status(port, "GET /api/state HTTP/1.0\r\n\r\n"), 200) << "no Host: HTTP/1.0";
  httplib::Client c = s.client();
  const std::string before = c.Get("/api/params")->body;
  auto post = [&](const std::string& type, const std::string& origin, const std::string& path) {
    httplib::Headers h;
    if (!origin.empty()) h.emplace("Origin", origin);
    return test::status_of(c.Post(path.c_str(), h, R"({"middle_grey": 0.42})", type.c_str()));
  };
  // A no-cors fetch or a form can only send these types: refused, nothing changed.
  for (const char* type :
       {"text/plain", "application/x-www-form-urlencoded", "multipart/form-data"})
    EXPECT_EQ(post(type, "", "/api/params"), 415) << type;
  EXPECT_EQ(post("text/plain", "", "/api/control"), 415);
  EXPECT_EQ(c.Get("/api/params")->body, before);
  EXPECT_EQ(post("application/json", "http://evil.example", "/api/params"), 403);
  EXPECT_EQ(post("application/json", "null", "/api/params"), 403);
  EXPECT_EQ(c.Get("/api/params")->body, before);
  EXPECT_EQ(post("application/json", "http://127.0.0.1:" + std::to_string(port), "/api/params"),
            200)
      << "its own page";
  EXPECT_EQ(post("application/json; charset=utf-8", "http://ok.example", "/api/params"), 200);
  EXPECT_EQ(post("application/json", "", "/api/params"), 200) << "curl: no Origin";
  ServeProcess named({"--allow-host", "kiosk.lan,Screen.Example"});
  EXPECT_EQ(raw_status(named.port(), "GET /api/state HTTP/1.1\r\nHost: screen.example\r\n\r\n"),
            200);
  EXPECT_EQ(raw_status(named.port(), "GET /api/state HTTP/1.1\r\nHost: kiosk.lan:8080\r\n\r\n"),
            200);
  EXPECT_EQ(raw_status(named.port(), "GET /api/state HTTP/1.1\r\nHost: other.lan\r\n\r\n"), 403);
}

TEST(Hostile, CredentialsAreCheckedWholeWithTheSchemeInAnyCase) {
  const std::string token = basic_credentials("u:p");
  EXPECT_TRUE(authorization_matches("Basic " + token, token));
  EXPECT_TRUE(authorization_matches("basic " + token, token));
  EXPECT_TRUE(authorization_matches("  BASIC   " + token + " ", token));
  EXPECT_FALSE(authorization_matches("Basic " + token + "x", token));
  EXPECT_FALSE(authorization_matches("Basic " + token.substr(1), token));
  EXPECT_FALSE(authorization_matches("Bearer " + token, token));
  EXPECT_FALSE(authorization_matches("Basic", token));
  EXPECT_FALSE(authorization_matches("", token));
  ServeProcess s({"--auth", "u:p"});
  EXPECT_EQ(raw_status(s.port(), get("/api/state", "Authorization: basic " + token + "\r\n")), 200);
  EXPECT_EQ(raw_status(s.port(), get("/api/state", "Authorization: Basic dTpx\r\n")), 401);
}

TEST(Hostile, TheWebRootServesNoDotFilesAndNothingOutsideIt) {
  const std::string root = test::temp_path("webroot-links");
  fs::create_directories(root);
  std::ofstream(root + "/index.html") << "<html>page</html>";
  std::ofstream(root + "/style.css") << "body {}";
  std::ofstream(root + "/.env") << "SECRET=1";
  std::ofstream(test::temp_path("outside.css")) << "SECRET";
  fs::create_symlink("/etc/passwd", root + "/passwd.css");
  fs::create_symlink(test::temp_path("outside.css"), root + "/outside.css");
  ServeProcess s({"--web-root", root});
  EXPECT_EQ(raw_status(s.port(), get("/style.css")), 200);
  for (const char* path : {"/passwd.css", "/outside.css", "/.env", "/c/sky-day/passwd.css"})
    EXPECT_EQ(raw_status(s.port(), get(path)), 404) << path;
}

// The reproduction of the first report: one undecodable one-frame channel. Its thumbnail
// answers (503, saying why, naming no folder), every route answers within a second before and
// after its idle stop, and SIGTERM ends the process.
TEST(Hostile, AnUndecodableChannelIsItsOwnFailureOnly) {
  const std::string dir = test::temp_path("undecodable");
  fs::create_directories(dir);
  std::ofstream(dir + "/bad.hdr", std::ios::binary) << std::string(4000, '\x7f');
  ServeProcess s({"--idle-stop", "1"}, dir + "/bad.hdr");
  httplib::Client c = s.client();
  const double scale = test::time_scale();
  auto answered_quickly = [&](const char* path) {
    const auto t0 = Clock::now();
    auto r = c.Get(path);
    EXPECT_TRUE(r) << path;
    EXPECT_LT(test::seconds_since(t0), 1.0 * scale) << path;
    return r ? r->status : -1;
  };
  const auto t0 = Clock::now();
  auto thumb = c.Get("/thumbnail.jpg");
  ASSERT_TRUE(thumb);
  EXPECT_LT(test::seconds_since(t0), 10 * scale);
  EXPECT_EQ(thumb->status, 503);
  EXPECT_NE(thumb->body.find("bad.hdr"), std::string::npos) << thumb->body;
  EXPECT_EQ(thumb->body.find(dir), std::string::npos) << "a folder in the answer: " << thumb->body;
  EXPECT_TRUE(test::wait_for([&] { return !test::get_json(c, "/api/state")["running"]; }));
  for (const char* path : {"/api/state", "/metrics", "/", "/api/channels", "/thumbnail.jpg"})
    answered_quickly(path);
  const json state = test::get_json(c, "/api/state");
  ASSERT_TRUE(state["fault"].is_object()) << state.dump();
  EXPECT_EQ(state["fault"]["file"], "bad.hdr");
  EXPECT_EQ(state["fault"]["message"].get<std::string>().find(dir), std::string::npos);
  EXPECT_NE(c.Get("/metrics")->body.find("hdrcast_channel_faulty{channel=\"bad\"} 1"),
            std::string::npos);
  const auto [status, seconds] = s.terminate();
  EXPECT_EQ(status, 0);
  EXPECT_LT(seconds, 1.0 * scale);
}

}  // namespace
}  // namespace hdrcast
