// StreamSender on socket pairs: whole parts in order, newest first, a stalled reader ended
// without delaying the others, the paused re-send, and stop (also under ThreadSanitizer).
#include "http/stream_sender.h"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "support/serve_process.h"

namespace hdrcast {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::shared_ptr<const EncodedFrame> shared_frame_of(int64_t sequence, size_t bytes) {
  auto f = std::make_shared<EncodedFrame>();
  f->sequence = sequence;
  f->frame = 1000 + sequence;
  f->jpeg.resize(bytes);
  for (size_t i = 0; i < bytes; ++i) f->jpeg[i] = uint8_t(sequence * 7 + int64_t(i) * 13);
  return f;
}

std::chrono::milliseconds scaled(std::chrono::milliseconds t) {
  return std::chrono::milliseconds(int64_t(double(t.count()) * test::time_scale()));
}

// Both ends of a stream socket; the sender gets `server`, the test reads `client`.
struct SocketPair {
  int server = -1, client = -1;
  SocketPair() {
    int fds[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) == 0) {
      server = fds[0];
      client = fds[1];
    }
  }
  ~SocketPair() {
    close_client();
    if (server >= 0) close(server);
  }
  void close_client() {
    if (client >= 0) close(client);
    client = -1;
  }
};

// What a client read, parsed: the opening, then parts of frame number and JPEG bytes.
struct Received {
  std::string bytes;
  size_t parsed = 0;  // bytes of `bytes` taken into `parts`
  bool opening_ok = false;
  bool malformed = false;
  std::vector<std::pair<int64_t, std::string>> parts;

  void parse() {
    const std::string opening = "--b0undary\r\n";
    if (!opening_ok) {
      if (bytes.size() < opening.size()) return;
      if (bytes.compare(0, opening.size(), opening) != 0) malformed = true;
      opening_ok = true;
      parsed = opening.size();
    }
    while (!malformed) {
      const size_t end = bytes.find("\r\n\r\n", parsed);
      if (end == std::string::npos) return;
      const std::string head = bytes.substr(parsed, end - parsed);
      long long length = -1, frame = -1;
      if (std::sscanf(head.c_str(),
                      "Content-Type: image/jpeg\r\nContent-Length: %lld\r\nX-Frame: %lld", &length,
                      &frame) != 2 ||
          length < 0) {
        malformed = true;
        return;
      }
      const std::string tail = "\r\n" + opening;
      const size_t body = end + 4;
      if (bytes.size() < body + size_t(length) + tail.size()) return;
      if (bytes.compare(body + size_t(length), tail.size(), tail) != 0) {
        malformed = true;
        return;
      }
      parts.emplace_back(frame, bytes.substr(body, size_t(length)));
      parsed = body + size_t(length) + tail.size();
    }
  }
};

// Reads from `fd` into `r` until `done(r)` or the deadline; false on the deadline or EOF.
template <class Done>
bool read_until(int fd, Received& r, Done done, std::chrono::milliseconds limit) {
  const auto deadline = Clock::now() + limit;
  char buffer[1 << 16];
  while (!done(r)) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, int(left.count())) <= 0) continue;
    const ssize_t n = read(fd, buffer, sizeof buffer);
    if (n <= 0) return false;
    r.bytes.append(buffer, size_t(n));
    r.parse();
    if (r.malformed) return false;
  }
  return true;
}

// Stops the sender when a test ends, before the futures of its streams wait for them: a failed
// assertion then fails the test instead of hanging it.
// The boundary the parser above expects.
StreamSenderOptions test_options() {
  StreamSenderOptions o;
  o.boundary = "b0undary";
  return o;
}

struct StopAtEnd {
  StreamSender& sender;
  ~StopAtEnd() { sender.stop(); }
};

// `count` streams handed to `sender`, each on a thread of its own until it ends.
struct Streams {
  std::vector<std::unique_ptr<SocketPair>> pairs;
  std::vector<std::future<bool>> runs;
  Streams(StreamSender& sender, int count, FrameHub& hub) {
    for (int i = 0; i < count; ++i) {
      pairs.push_back(std::make_unique<SocketPair>());
      runs.push_back(std::async(std::launch::async, [&, fd = pairs.back()->server] {
        return sender.run_stream(fd, hub);
      }));
    }
  }
};

std::string jpeg_of(const EncodedFrame& f) {
  return std::string(f.jpeg.begin(), f.jpeg.end());
}

TEST(StreamSender, AStreamGetsTheOpeningTheNewestFrameThenEachNewOneAndEndsWhenTheClientCloses) {
  FrameHub hub;
  StreamSender sender(test_options());
  sender.watch(hub);
  SocketPair pair;
  ASSERT_GE(pair.server, 0);
  const auto f1 = shared_frame_of(1, 300000);  // larger than the socket buffer: sent in pieces
  hub.publish(f1);
  auto running =
      std::async(std::launch::async, [&] { return sender.run_stream(pair.server, hub); });
  StopAtEnd stop_at_end{sender};

  Received r;
  ASSERT_TRUE(read_until(
      pair.client, r, [](const Received& x) { return x.parts.size() >= 1; }, scaled(5000ms)));
  EXPECT_EQ(r.parts[0].first, f1->frame);
  EXPECT_EQ(r.parts[0].second, jpeg_of(*f1));
  EXPECT_EQ(sender.streams(), 1);

  const auto f2 = shared_frame_of(2, 5000);
  hub.publish(f2);
  ASSERT_TRUE(read_until(
      pair.client, r, [](const Received& x) { return x.parts.size() >= 2; }, scaled(5000ms)));
  EXPECT_EQ(r.parts[1].first, f2->frame);
  EXPECT_EQ(r.parts[1].second, jpeg_of(*f2));

  pair.close_client();
  // The sender notices at once, as the socket hangs up, not at the next send a second later.
  ASSERT_EQ(running.wait_for(scaled(500ms)), std::future_status::ready);
  EXPECT_TRUE(running.get());
  EXPECT_EQ(sender.streams(), 0);
}

TEST(StreamSender, AStalledClientIsEndedAndDoesNotDelayAnother) {
  FrameHub hub;
  StreamSender sender({.resend = 1000ms, .stall = scaled(400ms), .boundary = "b0undary"});
  sender.watch(hub);
  SocketPair stalled, reading;
  ASSERT_GE(stalled.server, 0);
  ASSERT_GE(reading.server, 0);
  auto stalled_run =
      std::async(std::launch::async, [&] { return sender.run_stream(stalled.server, hub); });
  auto reading_run =
      std::async(std::launch::async, [&] { return sender.run_stream(reading.server, hub); });
  StopAtEnd stop_at_end{sender};

  // Frames of 1 MB, far more than a socket buffer: the stalled stream is stuck on its first.
  std::atomic<bool> publishing{true};
  std::thread publisher([&] {
    for (int64_t seq = 1; publishing.load(); ++seq) {
      hub.publish(shared_frame_of(seq, 1 << 20));
      std::this_thread::sleep_for(10ms);
    }
  });
  // The reading client reads on until the stalled stream has been ended: a reader that stopped
  // at its 20th part would stall too and race the stalled one to the timeout.
  auto stalled_ended = [&] { return stalled_run.wait_for(0ms) == std::future_status::ready; };
  Received r;
  const bool got = read_until(
      reading.client, r, [&](const Received& x) { return x.parts.size() >= 20 && stalled_ended(); },
      scaled(15000ms));
  // Counted before anything slow: once no one reads it, the reading stream stalls as well.
  const int streams_left = sender.streams();
  publishing.store(false);
  publisher.join();
  ASSERT_TRUE(got) << "the reading client got " << r.parts.size() << " parts; the stalled stream "
                   << (stalled_ended() ? "was" : "was not") << " ended";
  for (size_t i = 1; i < r.parts.size(); ++i)
    EXPECT_GT(r.parts[i].first, r.parts[i - 1].first);  // newer each time
  for (const auto& [frame, jpeg] : r.parts)
    EXPECT_EQ(jpeg, jpeg_of(*shared_frame_of(frame - 1000, 1 << 20)));
  EXPECT_EQ(streams_left, 1);  // the reading one
  reading.close_client();
  EXPECT_EQ(reading_run.wait_for(scaled(3000ms)), std::future_status::ready);
}

TEST(StreamSender, WithoutANewFrameTheLastOneGoesOutAgain) {
  FrameHub hub;
  StreamSender sender({.resend = 200ms, .stall = 2000ms, .boundary = "b0undary"});
  sender.watch(hub);
  SocketPair pair;
  const auto f = shared_frame_of(1, 2000);
  hub.publish(f);
  auto running =
      std::async(std::launch::async, [&] { return sender.run_stream(pair.server, hub); });
  StopAtEnd stop_at_end{sender};
  Received r;
  const auto t0 = Clock::now();
  ASSERT_TRUE(read_until(
      pair.client, r, [](const Received& x) { return x.parts.size() >= 3; }, scaled(5000ms)));
  const auto took = Clock::now() - t0;
  EXPECT_GE(took, 350ms);  // two re-sends, 200 ms apart, after the first
  for (const auto& [frame, jpeg] : r.parts) {
    EXPECT_EQ(frame, f->frame);
    EXPECT_EQ(jpeg, jpeg_of(*f));
  }
  sender.stop();
  EXPECT_EQ(running.wait_for(scaled(2000ms)), std::future_status::ready);
}

TEST(StreamSender, StopEndsEveryStreamAndRefusesNewOnes) {
  FrameHub hub;
  StreamSender sender(test_options());
  sender.watch(hub);
  hub.publish(shared_frame_of(1, 1000));
  Streams streams(sender, 5, hub);
  StopAtEnd stop_at_end{sender};
  const auto t0 = Clock::now();
  while (sender.streams() < 5 && Clock::now() - t0 < scaled(5000ms))
    std::this_thread::sleep_for(5ms);
  ASSERT_EQ(sender.streams(), 5);
  sender.stop();
  for (auto& run : streams.runs) {
    ASSERT_EQ(run.wait_for(scaled(1000ms)), std::future_status::ready);
    EXPECT_TRUE(run.get());
  }
  SocketPair late;
  EXPECT_FALSE(sender.run_stream(late.server, hub));  // at once: the stream ends
}

TEST(StreamSender, AHubItDoesNotWatchIsRefusedAtOnce) {
  FrameHub watched, other;
  StreamSender sender(test_options());
  sender.watch(watched);
  StopAtEnd stop_at_end{sender};
  SocketPair pair;
  EXPECT_FALSE(sender.run_stream(pair.server, other));  // it has no parts for that hub
  EXPECT_EQ(sender.streams(), 0);
}

TEST(StreamSender, TheHubStoppingEndsTheStreams) {
  FrameHub hub;
  StreamSender sender(test_options());
  sender.watch(hub);
  SocketPair pair;
  auto running =
      std::async(std::launch::async, [&] { return sender.run_stream(pair.server, hub); });
  StopAtEnd stop_at_end{sender};
  Received r;
  ASSERT_TRUE(read_until(
      pair.client, r, [](const Received& x) { return x.opening_ok; }, scaled(5000ms)));
  hub.stop();
  EXPECT_EQ(running.wait_for(scaled(1000ms)), std::future_status::ready);
}

// Streams of two channels' hubs on one sender: each gets its own hub's frames, and one hub
// stopping ends its streams alone.
TEST(StreamSender, StreamsOfTwoHubsGetTheirOwnFramesAndEndWithTheirHub) {
  FrameHub hub_a, hub_b;
  StreamSender sender(test_options());
  sender.watch(hub_a);
  sender.watch(hub_b);
  auto fa = shared_frame_of(1, 3000), fb = shared_frame_of(1, 5000);
  std::const_pointer_cast<EncodedFrame>(fb)->frame = 77;
  hub_a.publish(fa);
  hub_b.publish(fb);
  SocketPair a, b;
  auto run_a = std::async(std::launch::async, [&] { return sender.run_stream(a.server, hub_a); });
  auto run_b = std::async(std::launch::async, [&] { return sender.run_stream(b.server, hub_b); });
  StopAtEnd stop_at_end{sender};
  Received ra, rb;
  ASSERT_TRUE(read_until(
      a.client, ra, [](const Received& x) { return x.parts.size() >= 1; }, scaled(5000ms)));
  ASSERT_TRUE(read_until(
      b.client, rb, [](const Received& x) { return x.parts.size() >= 1; }, scaled(5000ms)));
  EXPECT_EQ(ra.parts[0].second, jpeg_of(*fa));
  EXPECT_EQ(rb.parts[0].first, 77);
  EXPECT_EQ(rb.parts[0].second, jpeg_of(*fb));
  auto fb2 = shared_frame_of(2, 4000);
  hub_b.publish(fb2);
  ASSERT_TRUE(read_until(
      b.client, rb, [](const Received& x) { return x.parts.size() >= 2; }, scaled(5000ms)));
  EXPECT_EQ(rb.parts[1].second, jpeg_of(*fb2));
  hub_a.stop();
  EXPECT_EQ(run_a.wait_for(scaled(2000ms)), std::future_status::ready);
  EXPECT_EQ(sender.streams(), 1) << "the other hub's stream goes on";
  auto fb3 = shared_frame_of(3, 4500);
  hub_b.publish(fb3);
  ASSERT_TRUE(read_until(
      b.client, rb, [](const Received& x) { return x.parts.size() >= 3; }, scaled(5000ms)));
  EXPECT_EQ(rb.parts[2].second, jpeg_of(*fb3));
}

// Many streams while frames of changing sizes keep coming: each gets whole parts of ever newer
// frames, exactly their bytes.
TEST(StreamSender, ManyStreamsEachGetWholePartsInOrder) {
  FrameHub hub;
  StreamSender sender(test_options());
  sender.watch(hub);
  constexpr int kStreams = 12;
  Streams streams(sender, kStreams, hub);
  StopAtEnd stop_at_end{sender};
  auto size_of = [](int64_t seq) { return size_t(20000 + (seq % 5) * 70000); };
  std::atomic<bool> publishing{true};
  std::thread publisher([&] {
    for (int64_t seq = 1; publishing.load(); ++seq) {
      hub.publish(shared_frame_of(seq, size_of(seq)));
      std::this_thread::sleep_for(3ms);
    }
  });
  std::vector<Received> got(kStreams);
  std::vector<std::thread> readers;
  std::atomic<int> complete{0};
  for (int i = 0; i < kStreams; ++i)
    readers.emplace_back([&, i] {
      if (read_until(
              streams.pairs[size_t(i)]->client, got[size_t(i)],
              [](const Received& x) { return x.parts.size() >= 15; }, scaled(20000ms)))
        ++complete;
    });
  for (auto& t : readers) t.join();
  publishing.store(false);
  publisher.join();
  EXPECT_EQ(complete.load(), kStreams);
  for (const Received& r : got) {
    EXPECT_FALSE(r.malformed);
    for (size_t i = 1; i < r.parts.size(); ++i) EXPECT_GT(r.parts[i].first, r.parts[i - 1].first);
    for (const auto& [frame, jpeg] : r.parts) {
      const int64_t seq = frame - 1000;
      EXPECT_EQ(jpeg, jpeg_of(*shared_frame_of(seq, size_of(seq))));
    }
  }
  for (auto& p : streams.pairs) p->close_client();
  for (auto& run : streams.runs) EXPECT_EQ(run.wait_for(scaled(3000ms)), std::future_status::ready);
}

}  // namespace
}  // namespace hdrcast
