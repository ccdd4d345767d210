// StreamParts: one part per frame, whole and unchanged while a stream holds it, buffers reused.
#include "http/stream_parts.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

namespace hdrcast {
namespace {

EncodedFrame frame_of(int64_t sequence, size_t bytes) {
  EncodedFrame f;
  f.sequence = sequence;
  f.frame = 100 + sequence;
  f.unix_time = 1766000000.25 + double(sequence);
  f.jpeg.resize(bytes);
  for (size_t i = 0; i < bytes; ++i) f.jpeg[i] = uint8_t(sequence * 31 + int64_t(i));
  return f;
}

std::string expected_part(const EncodedFrame& f) {
  return "Content-Type: image/jpeg\r\nContent-Length: " + std::to_string(f.jpeg.size()) +
         "\r\nX-Frame: " + std::to_string(f.frame) +
         "\r\nX-Timestamp: " + fmt::format("{:.6f}", f.unix_time) + "\r\n\r\n" +
         std::string(reinterpret_cast<const char*>(f.jpeg.data()), f.jpeg.size()) +
         "\r\n--b0undary\r\n";
}

TEST(StreamParts, PartIsTheHeadersTheJpegAndTheNextBoundary) {
  StreamParts parts("b0undary");
  EXPECT_EQ(parts.opening(), "--b0undary\r\n");
  const EncodedFrame f = frame_of(1, 1000);
  EXPECT_EQ(*parts.part_for(f), expected_part(f));
}

TEST(StreamParts, OneFrameIsBuiltOnceAndANewFrameLeavesTheOldPartAsItWas) {
  StreamParts parts("b0undary");
  const EncodedFrame f1 = frame_of(1, 5000), f2 = frame_of(2, 7000);
  const auto a = parts.part_for(f1);
  EXPECT_EQ(parts.part_for(f1).get(), a.get());  // the same part, not a copy
  const auto b = parts.part_for(f2);
  EXPECT_NE(b.get(), a.get());
  EXPECT_EQ(*a, expected_part(f1));  // a stream still sending the old part sees it whole
  EXPECT_EQ(*b, expected_part(f2));
}

TEST(StreamParts, ABufferNoStreamHoldsIsReused) {
  StreamParts parts("b0undary");
  const std::string* first = parts.part_for(frame_of(1, 3000)).get();
  // No stream holds frame 1's part when frame 2 replaces it, so frame 2 is built in its buffer.
  const auto second = parts.part_for(frame_of(2, 3000));
  EXPECT_EQ(second.get(), first);
  EXPECT_EQ(*second, expected_part(frame_of(2, 3000)));
  // Held, it is not reused.
  const auto third = parts.part_for(frame_of(3, 4000));
  EXPECT_NE(third.get(), second.get());
  EXPECT_EQ(*second, expected_part(frame_of(2, 3000)));
}

TEST(StreamParts, AStreamAskingForAnOlderFrameGetsItsOwnPartAndTheNewerStaysCurrent) {
  StreamParts parts("b0undary");
  const EncodedFrame f4 = frame_of(4, 1000), f3 = frame_of(3, 900);
  const auto newer = parts.part_for(f4);
  const auto older = parts.part_for(f3);
  EXPECT_EQ(*older, expected_part(f3));
  EXPECT_EQ(parts.part_for(f4).get(), newer.get());
}

// Streams on several threads ask for parts while frames keep coming: every part they get is
// exactly its frame's (run under ThreadSanitizer too).
TEST(StreamParts, StreamsOnManyThreadsEachGetWholeParts) {
  StreamParts parts("b0undary");
  constexpr int kFrames = 400;
  std::vector<EncodedFrame> frames;
  for (int i = 1; i <= kFrames; ++i) frames.push_back(frame_of(i, 2000 + size_t(i % 7) * 300));
  std::atomic<int> newest{0};
  std::atomic<int> bad{0};
  std::vector<std::thread> streams;
  for (int t = 0; t < 6; ++t) {
    streams.emplace_back([&] {
      while (true) {
        const int n = newest.load();
        if (n >= kFrames) break;
        if (n == 0) continue;
        const EncodedFrame& f = frames[size_t(n - 1)];
        const auto part = parts.part_for(f);
        if (*part != expected_part(f)) ++bad;
      }
    });
  }
  for (int i = 1; i <= kFrames; ++i) {
    newest.store(i);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  for (auto& s : streams) s.join();
  EXPECT_EQ(bad.load(), 0);
}

}  // namespace
}  // namespace hdrcast
