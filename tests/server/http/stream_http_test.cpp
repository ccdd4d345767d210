// HTTP as the stream clients people use expect it (VLC, OpenCV, GStreamer, ffmpeg, one-frame
// grabbers): a Range gets the whole stream with a 200, one Connection header, a first part made
// after the client asked (also after the channel ran unwatched), and a width at or above the
// frame's own is the frame as it is.
#include <gtest/gtest.h>
#include <httplib.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

#include "support/serve_process.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;
using test::ServeProcess;

// Sends `request` on a new connection and returns what came until `enough` says so, the
// connection closed or 10 s (times the time scale) passed.
std::string raw_exchange(int port, const std::string& request,
                         const std::function<bool(const std::string&)>& enough) {
  const int fd = test::connect_loopback(port);
  if (fd < 0) return {};
  test::send_all(fd, request);
  std::string got;
  const auto t0 = std::chrono::steady_clock::now();
  char buf[4096];
  while (!enough(got) && test::seconds_since(t0) < 10 * test::time_scale()) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 200) <= 0) continue;
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    got.append(buf, size_t(n));
  }
  close(fd);
  return got;
}

// The head of a response (up to the blank line), lowercased names kept as sent.
std::string head_of(const std::string& response) {
  return response.substr(0, response.find("\r\n\r\n"));
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::string get_request(const std::string& path, const std::string& extra) {
  return "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra + "\r\n";
}

TEST(Clients, ARangeOnAStreamGetsTheWholeStreamWithOneConnectionHeader) {
  ServeProcess s;
  // What VLC sends first, and ranges no stream can honour: each a 200 whose body is the
  // stream from its first part, never a 206 without Content-Range.
  for (const char* range : {"Range: bytes=0-\r\n", "Range: bytes=100-200\r\n", ""}) {
    const std::string got =
        raw_exchange(s.port(), get_request("/stream.mjpg", range), [](const std::string& r) {
          const size_t body = r.find("\r\n\r\n");
          return body != std::string::npos && r.find("\r\n\r\n", body + 4) != std::string::npos;
        });
    const std::string head = head_of(got);
    EXPECT_EQ(head.rfind("HTTP/1.1 200 ", 0), 0u) << range << head;
    EXPECT_EQ(head.find("Content-Range"), std::string::npos) << head;
    EXPECT_EQ(head.find("Keep-Alive"), std::string::npos) << head;
    EXPECT_EQ(count_of(head, "Connection: "), 1) << head;
    EXPECT_NE(head.find("Connection: close"), std::string::npos) << head;
    EXPECT_EQ(head.find("Accept-Ranges: bytes"), std::string::npos) << head;
    EXPECT_NE(head.find("multipart/x-mixed-replace"), std::string::npos) << head;
    // The body opens with a whole part's head.
    EXPECT_NE(got.find("--hdrcastframe\r\nContent-Type: image/jpeg"), std::string::npos);
  }
  // HEAD says nothing of byte ranges either.
  const std::string head =
      raw_exchange(s.port(), "HEAD /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n",
                   [](const std::string& r) { return r.find("\r\n\r\n") != std::string::npos; });
  EXPECT_EQ(head.rfind("HTTP/1.1 200 ", 0), 0u) << head;
  EXPECT_EQ(head.find("Accept-Ranges: bytes"), std::string::npos) << head;
  // A snapshot asked for in part is whole: a JPEG from its start.
  auto c = s.client();
  auto snap = c.Get("/snapshot.jpg", {{"Range", "bytes=10-20"}});
  ASSERT_TRUE(snap);
  EXPECT_EQ(snap->status, 200);
  EXPECT_FALSE(snap->has_header("Content-Range"));
  int w = 0, h = 0;
  EXPECT_TRUE(test::jpeg_size(snap->body, w, h));
  // A kept connection still answers page requests with Keep-Alive, and no Connection: close.
  const std::string kept =
      raw_exchange(s.port(), get_request("/api/state", ""),
                   [](const std::string& r) { return r.find("\r\n\r\n") != std::string::npos; });
  EXPECT_EQ(head_of(kept).find("Connection: close"), std::string::npos) << head_of(kept);
}

// The channel runs on unwatched (--idle-stop 0) while no stream is attached: the next client's
// first part, and a snapshot, are frames made after they asked, not the last one encoded.
TEST(Clients, AStreamsFirstPartAndASnapshotAreMadeAfterTheyAsked) {
  ServeProcess s({"--idle-stop", "0"});
  auto c = s.client();
  const auto first = test::read_parts(s, 2);
  ASSERT_EQ(first.size(), 2u);
  const int64_t last_sent = std::stoll(test::part_header(first.back(), "X-Frame"));
  // Unwatched for a while: frames go on being made (counted), none encoded.
  ASSERT_TRUE(test::wait_for([&] {
    const json st = test::get_json(c, "/api/state");
    return st.value("clients", -1) == 0 && st.value("frame", int64_t(0)) > last_sent + 30;
  }));
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int64_t asked_at = test::get_json(c, "/api/state")["frame"].get<int64_t>();
    const auto parts = test::read_parts(s, 1);
    ASSERT_EQ(parts.size(), 1u);
    EXPECT_GE(std::stoll(test::part_header(parts[0], "X-Frame")), asked_at)
        << "the first part is older than the stream";
    const int64_t snap_asked = test::get_json(c, "/api/state")["frame"].get<int64_t>();
    auto snap = c.Get("/snapshot.jpg");
    ASSERT_TRUE(snap);
    ASSERT_EQ(snap->status, 200);
    EXPECT_GE(std::stoll(snap->get_header_value("X-Frame")), snap_asked);
    // And again after the channel ran on unwatched.
    const int64_t now = test::get_json(c, "/api/state")["frame"].get<int64_t>();
    ASSERT_TRUE(test::wait_for(
        [&] { return test::get_json(c, "/api/state").value("frame", int64_t(0)) > now + 30; }));
  }
}

TEST(Clients, AWidthAtOrAboveTheFramesIsTheFrameAsItIs) {
  ServeProcess s;  // 96 wide
  auto c = s.client();
  for (const char* path :
       {"/snapshot.jpg?width=96", "/snapshot.jpg?width=4000", "/?action=snapshot&width=1920"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    ASSERT_EQ(r->status, 200) << path << ": " << r->body;
    int w = 0, h = 0;
    ASSERT_TRUE(test::jpeg_size(r->body, w, h)) << path;
    EXPECT_EQ(w, 96) << path;
    EXPECT_EQ(h, 48) << path;
  }
  const auto parts = test::read_parts(s, 2, 10, "/stream.mjpg?width=1280");
  ASSERT_EQ(parts.size(), 2u);
  int w = 0, h = 0;
  ASSERT_TRUE(test::jpeg_size(parts[1].jpeg, w, h));
  EXPECT_EQ(w, 96);
  // No rendition was made for them: the channel's own stream served them.
  EXPECT_EQ(test::get_json(c, "/api/state")["renditions"], 0);
  // Below the frame's width it is still a rendition of that width.
  auto small = c.Get("/snapshot.jpg?width=64");
  ASSERT_TRUE(small);
  ASSERT_TRUE(test::jpeg_size(small->body, w, h));
  EXPECT_EQ(w, 64);
}

}  // namespace
}  // namespace hdrcast
