// The gate's look at a request head (check_head) piece by piece and at once, and what a viewer
// may read of an error (without_folders).
#include "http/connection_gate.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <mutex>
#include <string>
#include <thread>

#include "base/viewer_text.h"
#include "http/listen_socket.h"
#include "support/serve_process.h"

namespace hdrcast {
namespace {

HeadCheck look(const std::string& bytes, ConnectionLimits limits = {}) {
  HeadScan scan;
  return check_head(bytes, limits, scan);
}

TEST(ConnectionGate, AHeadIsCompleteAtItsEmptyLineWithCrlfOrLf) {
  const std::string crlf = "GET / HTTP/1.1\r\nHost: a\r\n\r\nBODY";
  const HeadCheck h = look(crlf);
  EXPECT_EQ(h.verdict, HeadCheck::complete);
  EXPECT_EQ(h.start, 0u);
  EXPECT_EQ(crlf.substr(h.end), "BODY");
  const HeadCheck lf = look("\r\n\nGET / HTTP/1.0\nA: b\n\n");
  EXPECT_EQ(lf.verdict, HeadCheck::complete);
  EXPECT_EQ(lf.start, 3u) << "empty lines before the request line are passed over";
  EXPECT_EQ(look("GET / HTTP/1.1\r\nHost: a\r\n").verdict, HeadCheck::incomplete);
  EXPECT_EQ(look("\r\n\r\n").verdict, HeadCheck::incomplete) << "no request line yet";
}

TEST(ConnectionGate, EachLimitHasItsVerdictAndAByteAtATimeGivesTheSame) {
  ConnectionLimits limits;
  limits.head_bytes = 200;
  limits.line_bytes = 60;
  limits.headers = 3;
  const std::string ok = "GET / HTTP/1.1\r\nA: 1\r\nB: 2\r\nC: 3\r\n\r\n";
  const std::string many = "GET / HTTP/1.1\r\nA: 1\r\nB: 2\r\nC: 3\r\nD: 4\r\n\r\n";
  const std::string long_line = "GET / HTTP/1.1\r\nA: " + std::string(60, 'x') + "\r\n\r\n";
  std::string large = "GET / HTTP/1.1\r\n";
  while (large.size() < 250) large += "A: " + std::string(40, 'y') + "\r\n";
  limits.headers = 100;
  EXPECT_EQ(look(large, limits).verdict, HeadCheck::too_large);
  limits.headers = 3;
  EXPECT_EQ(look(ok, limits).verdict, HeadCheck::complete);
  EXPECT_EQ(look(many, limits).verdict, HeadCheck::too_many_headers);
  EXPECT_EQ(look(long_line, limits).verdict, HeadCheck::line_too_long);
  for (const std::string& bytes : {ok, many, long_line, large}) {
    const HeadCheck whole = look(bytes, limits);
    HeadScan scan;
    HeadCheck pieces{HeadCheck::incomplete};
    for (size_t n = 1; n <= bytes.size() && pieces.verdict == HeadCheck::incomplete; ++n)
      pieces = check_head(std::string_view(bytes).substr(0, n), limits, scan);
    EXPECT_EQ(pieces.verdict, whole.verdict) << bytes;
    EXPECT_EQ(pieces.end, whole.end) << bytes;
  }
}

ConnectionLimits limits_with_two_waiting() {
  ConnectionLimits limits;
  limits.max_waiting = 2;
  return limits;
}

// A gate of its own: at max_open the next connection waits in the kernel until a served one
// closes, and at max_waiting a new connection closes the one that has waited longest.
TEST(ConnectionGate, OpenAndWaitingConnectionsAreBounded) {
  auto listener = listen_tcp("127.0.0.1", 0);
  ASSERT_TRUE(listener) << listener.error().message;
  std::mutex mutex;
  std::vector<Connection> served;
  ConnectionLimits limits;
  limits.max_open = 2;
  ConnectionGate gate(limits, [&](Connection c) {
    std::lock_guard lock(mutex);
    served.push_back(std::move(c));
  });
  ASSERT_TRUE(gate.start(listener->fd));
  auto served_count = [&] {
    std::lock_guard lock(mutex);
    return served.size();
  };
  const std::string head = "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  std::vector<int> clients;
  auto client = [&] {
    clients.push_back(test::connect_loopback(listener->port));
    ASSERT_GE(clients.back(), 0);
    ASSERT_EQ(send(clients.back(), head.data(), head.size(), MSG_NOSIGNAL), ssize_t(head.size()));
  };
  client();
  client();
  ASSERT_TRUE(test::wait_for([&] { return served_count() == 2; }));
  client();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(served_count(), 2u) << "a third was taken past max_open";
  {
    std::lock_guard lock(mutex);
    close(served.front().fd);
  }
  gate.closed();
  EXPECT_TRUE(test::wait_for([&] { return served_count() == 3; })) << "no room was made";
  {
    std::lock_guard lock(mutex);
    for (size_t i = 1; i < served.size(); ++i) close(served[i].fd);
  }
  gate.closed();
  gate.closed();
  // With room for two waiting connections (nothing sent on them), a third closes the first.
  ConnectionGate waiting_gate(limits_with_two_waiting(), [](Connection c) { close(c.fd); });
  auto second_listener = listen_tcp("127.0.0.1", 0);
  ASSERT_TRUE(second_listener);
  ASSERT_TRUE(waiting_gate.start(second_listener->fd));
  const int first = test::connect_loopback(second_listener->port);
  ASSERT_TRUE(test::wait_for([&] { return waiting_gate.figures().waiting == 1; }, 3))
      << waiting_gate.figures().waiting << " waiting, " << waiting_gate.figures().accepted
      << " accepted, " << waiting_gate.figures().evicted << " evicted";
  const int second = test::connect_loopback(second_listener->port);
  ASSERT_TRUE(test::wait_for([&] { return waiting_gate.figures().waiting == 2; }));
  const int third = test::connect_loopback(second_listener->port);
  ASSERT_TRUE(test::wait_for([&] { return waiting_gate.figures().evicted == 1; }));
  char byte;
  EXPECT_EQ(recv(first, &byte, 1, 0), 0) << "the longest waiting was not the one closed";
  gate.stop();
  for (int fd : clients) close(fd);
  for (int fd : {first, second, third}) close(fd);
}

TEST(ViewerText, PathsLoseTheirFoldersAndTheRestStays) {
  EXPECT_EQ(without_folders("/srv/lib/shot/0003.hdr: scanline 17 (byte 40213): run of 40"),
            "0003.hdr: scanline 17 (byte 40213): run of 40");
  EXPECT_EQ(without_folders("channel x: poster: no frame of x could be read (the last: "
                            "lib/x/0000.hdr: byte 0: not a Radiance picture)"),
            "channel x: poster: no frame of x could be read (the last: 0000.hdr: byte 0: not a "
            "Radiance picture)");
  EXPECT_EQ(without_folders("'/a/bc/d.json', \"/e/f\" and x/"), "'d.json', \"f\" and /");
  // A folder with a space is cut whole when it is known (a channel's own folders).
  EXPECT_EQ(without_folders("/home/u/My Renders/shot/0001.hdr: truncated", {"/home/u/My Renders/"}),
            "0001.hdr: truncated");
  EXPECT_EQ(without_folders("no path here"), "no path here");
}

}  // namespace
}  // namespace hdrcast
