// Bandwidth per client: `?fps=N` caps one stream and leaves the others at the full rate,
// `?width=W` renditions are the right size and made only while asked for, and a held source
// sends its frame again once a second and nothing new.
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <future>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "support/serve_process.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;
using test::Part;
using test::ServeProcess;

// Parts a second between the second part and the last (the first goes out at once).
double rate_of(const std::vector<Part>& parts) {
  if (parts.size() < 3) return 0;
  return double(parts.size() - 2) / (parts.back().arrived - parts[1].arrived);
}

int64_t rendition_count(httplib::Client& c) {
  const json state = test::get_json(c, "/api/state");
  if (!state["stage_ms"].contains("rendition")) return 0;
  return state["stage_ms"]["rendition"]["count"].get<int64_t>();
}

TEST(Bandwidth, ACappedStreamGetsItsRateWhileAnotherGetsEveryFrame) {
  ServeProcess s({"--fps", "30"});
  constexpr double kCap = 5;
  auto capped = std::async(std::launch::async,
                           [&] { return test::read_parts(s, 12, 20, "/stream.mjpg?fps=5"); });
  // The uncapped stream reads over the same seconds (until the capped one is done).
  std::vector<Part> full;
  auto c = s.client();
  std::string buffer;
  c.Get("/stream.mjpg", [&](const char* data, size_t n) {
    buffer.append(data, n);
    size_t at;
    while ((at = buffer.find("Content-Length: ")) != std::string::npos &&
           buffer.find("\r\n\r\n", at) != std::string::npos) {
      const size_t body = buffer.find("\r\n\r\n", at) + 4;
      const size_t len = std::stoul(buffer.substr(at + 16));
      if (buffer.size() < body + len) break;
      full.push_back(
          {"", "",
           std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
               .count()});
      buffer.erase(0, body + len);
    }
    return capped.wait_for(std::chrono::seconds(0)) != std::future_status::ready;
  });
  const std::vector<Part> few = capped.get();
  ASSERT_EQ(few.size(), 12u);
  const double capped_rate = rate_of(few);
  EXPECT_NEAR(capped_rate, kCap, kCap * 0.1) << "parts a second with ?fps=5";
  // The full stream kept the served rate over the same time.
  const double served = test::get_json(c, "/api/state")["fps_out"].get<double>();
  ASSERT_GT(full.size(), 10u);
  EXPECT_NEAR(rate_of(full), served, served * 0.15) << "the uncapped stream, against fps_out";
  EXPECT_GT(rate_of(full), 3 * capped_rate);
  // A cap of one frame in two seconds: two parts at least 1.8 s apart.
  const auto slow = test::read_parts(s, 3, 30, "/stream.mjpg?fps=0.5");
  ASSERT_EQ(slow.size(), 3u);
  EXPECT_GE(slow[2].arrived - slow[1].arrived, 1.8);
}

TEST(Bandwidth, RenditionsAreTheirSizeAndMadeOnlyWhileAskedFor) {
  ServeProcess s;  // 96 x 48
  auto c = s.client();
  const auto full = test::read_parts(s, 3);
  ASSERT_EQ(full.size(), 3u);
  EXPECT_EQ(rendition_count(c), 0) << "nobody asked for a smaller width";
  const auto small = test::read_parts(s, 4, 10, "/stream.mjpg?width=48");
  ASSERT_EQ(small.size(), 4u);
  for (const Part& p : small) {
    int w = 0, h = 0;
    ASSERT_TRUE(test::jpeg_size(p.jpeg, w, h));
    EXPECT_EQ(w, 48);
    EXPECT_EQ(h, 24);
  }
  EXPECT_LT(small[3].jpeg.size(), full[2].jpeg.size());
  auto snap = c.Get("/snapshot.jpg?width=33");
  ASSERT_TRUE(snap);
  ASSERT_EQ(snap->status, 200);
  int w = 0, h = 0;
  ASSERT_TRUE(test::jpeg_size(snap->body, w, h));
  EXPECT_EQ(w, 33);
  EXPECT_EQ(h, 17);  // 48 * 33 / 96 = 16.5, rounded
  const auto alias = test::read_parts(s, 2, 10, "/?action=stream&width=64");
  ASSERT_EQ(alias.size(), 2u);
  ASSERT_TRUE(test::jpeg_size(alias[1].jpeg, w, h));
  EXPECT_EQ(w, 64);
  // Nobody asks now: while the full stream goes on, no more renditions are made.
  EXPECT_GT(test::made_once_renditions_left(s, c, [&] { return rendition_count(c); }), 4);
}

TEST(Bandwidth, MalformedOrTooManyWidthsAndRatesAreRefused) {
  ServeProcess s;
  auto c = s.client();
  for (const char* path :
       {"/stream.mjpg?fps=0", "/stream.mjpg?fps=abc", "/stream.mjpg?fps=1e9",
        "/stream.mjpg?fps=", "/stream.mjpg?fps=nan", "/stream.mjpg?width=10",
        "/stream.mjpg?width=48.5", "/stream.mjpg?width=-64", "/snapshot.jpg?width=x",
        "/snapshot.jpg?fps=-1", "/?action=stream&width=5"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 400) << path;
    EXPECT_NE(r->body.find("must"), std::string::npos) << path << ": " << r->body;
  }
  // Four widths at once; a fifth is refused while they stream, and served once one ends.
  std::atomic<bool> stop{false};
  std::vector<std::thread> readers;
  std::atomic<int> reading{0};
  for (int width : {32, 40, 48, 56})
    readers.emplace_back([&, width] {
      auto client = s.client();
      bool counted = false;
      client.Get("/stream.mjpg?width=" + std::to_string(width), [&](const char*, size_t) {
        if (!counted) {
          counted = true;
          ++reading;
        }
        return !stop.load();
      });
    });
  ASSERT_TRUE(test::wait_for([&] { return reading.load() == 4; }));
  EXPECT_EQ(test::get_json(c, "/api/state")["renditions"], 4);
  auto fifth = c.Get("/snapshot.jpg?width=64");
  ASSERT_TRUE(fifth);
  EXPECT_EQ(fifth->status, 503);
  EXPECT_NE(fifth->body.find("at most 4 renditions"), std::string::npos) << fifth->body;
  auto same = c.Get("/snapshot.jpg?width=40");  // a width in use is shared
  ASSERT_TRUE(same);
  EXPECT_EQ(same->status, 200);
  stop = true;
  for (auto& t : readers) t.join();
  // The places are free again once the streams are gone.
  EXPECT_TRUE(
      test::wait_for([&] { return test::status_of(c.Get("/snapshot.jpg?width=64")) == 200; }));
}

TEST(Bandwidth, AHeldFrameGoesOutAgainOnceASecondAndIsNotEncodedAgain) {
  ServeProcess s({"--adapt", "none"});
  auto c = s.client();
  ASSERT_EQ(test::read_parts(s, 2).size(), 2u);
  ASSERT_EQ(test::status_of(c.Post("/api/control", R"({"action": "pause"})", "application/json")),
            200);
  // Frames mapped before the pause may still be in the encoders (on a loaded machine, two or
  // three): wait until the map stage holds (`unchanged` counts its held ticks) and five of its
  // ticks pass with nothing more encoded.
  int64_t last_encoded = -1, unchanged_at_last = 0;
  ASSERT_TRUE(test::wait_for([&] {
    const json st = test::get_json(c, "/api/state");
    const int64_t encoded = st.value("encoded", int64_t(-1));
    const int64_t unchanged = st.value("unchanged", int64_t(0));
    if (unchanged == 0 || encoded != last_encoded) {
      last_encoded = encoded;
      unchanged_at_last = unchanged;
      return false;
    }
    return unchanged >= unchanged_at_last + 5;
  }));
  // Then the same frame comes again: once a second, for liveness.
  const auto parts = test::read_parts(s, 4, 20);
  ASSERT_EQ(parts.size(), 4u);
  const std::string frame = test::part_header(parts[1], "X-Frame");
  for (size_t i = 2; i < parts.size(); ++i) {
    EXPECT_EQ(test::part_header(parts[i], "X-Frame"), frame) << "part " << i;
    EXPECT_GE(parts[i].arrived - parts[i - 1].arrived, 0.9) << "part " << i;
    EXPECT_EQ(parts[i].jpeg, parts[1].jpeg);
  }
  // Bytes a second: one JPEG (and its part headers) a second, not the frame rate's worth.
  const double seconds = parts.back().arrived - parts[1].arrived;
  size_t bytes = 0;
  for (size_t i = 2; i < parts.size(); ++i) bytes += parts[i].jpeg.size();
  EXPECT_LE(double(bytes) / seconds, 1.1 * double(parts[1].jpeg.size()));
  const json held = test::get_json(c, "/api/state");
  EXPECT_TRUE(held["paused"].get<bool>());
  EXPECT_GT(held["unchanged"].get<int64_t>(), 10);
  // Nothing new is encoded while held, and a new client still gets the frame at once.
  const int64_t encoded = held["encoded"].get<int64_t>();
  const auto late = test::read_parts(s, 1, 5);
  ASSERT_EQ(late.size(), 1u);
  EXPECT_EQ(late[0].jpeg, parts[1].jpeg);
  EXPECT_LE(test::get_json(c, "/api/state")["encoded"].get<int64_t>(), encoded + 1);
  // A change (a parameter) makes a new frame; play goes on.
  ASSERT_EQ(test::status_of(c.Post("/api/params", R"({"exposure_bias": 1})", "application/json")),
            200);
  const auto changed = test::read_parts(s, 3, 10);
  ASSERT_GE(changed.size(), 2u);
  EXPECT_NE(changed.back().jpeg, parts[1].jpeg);
}

}  // namespace
}  // namespace hdrcast
