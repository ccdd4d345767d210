// `?hdr=1` on a stream or snapshot: each part an Ultra HDR file whose primary image is the SDR
// frame everyone else gets and whose gain map follows the live `hdr_max_stops`; the gain map
// made only while someone asks; every malformed value a 400.
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "gain_map/ultrahdr_file.h"
#include "support/serve_process.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;
using test::Part;
using test::ServeProcess;

int64_t gain_maps_made(httplib::Client& c) {
  const json state = test::get_json(c, "/api/state");
  if (!state["stage_ms"].contains("gain_map")) return 0;
  return state["stage_ms"]["gain_map"]["count"].get<int64_t>();
}

TEST(HdrStream, PartsAreUltraHdrFilesMadeOnlyWhileAskedFor) {
  ServeProcess s;  // the 96 x 48 daylight sky: the sun is far above SDR white
  auto c = s.client();
  ASSERT_EQ(test::read_parts(s, 3).size(), 3u);
  EXPECT_EQ(gain_maps_made(c), 0) << "nobody asked for HDR";
  const auto parts = test::read_parts(s, 4, 10, "/stream.mjpg?hdr=1");
  ASSERT_EQ(parts.size(), 4u);
  for (const Part& p : parts) {
    auto file = split_ultrahdr(test::bytes_of(p.jpeg));
    ASSERT_TRUE(file.ok()) << file.error().message;
    int w = 0, h = 0, mw = 0, mh = 0;
    EXPECT_FALSE(test::decode_jpeg_rgb(file->primary, w, h).empty());
    EXPECT_EQ(w, 96);
    EXPECT_EQ(h, 48);
    EXPECT_FALSE(test::decode_jpeg_rgb(file->gain_map, mw, mh).empty());
    EXPECT_EQ(mw, 24);
    EXPECT_EQ(mh, 12);
    EXPECT_TRUE(check_gain_map_metadata(file->metadata).ok());
    EXPECT_GT(file->metadata.capacity_max_log2, 1.0) << "the sun gives headroom";
    EXPECT_LE(file->metadata.capacity_max_log2, 6.0);
  }
  // A smaller HDR rendition: the primary at the width, the same gain map (it is scaled by the
  // decoder); the SDR stream and the SDR rendition stay plain JPEGs.
  auto small = c.Get("/snapshot.jpg?hdr=1&width=48");
  ASSERT_TRUE(small);
  ASSERT_EQ(small->status, 200);
  auto file = split_ultrahdr(test::bytes_of(small->body));
  ASSERT_TRUE(file.ok()) << file.error().message;
  int w = 0, h = 0;
  test::decode_jpeg_rgb(file->primary, w, h);
  EXPECT_EQ(w, 48);
  EXPECT_EQ(h, 24);
  test::decode_jpeg_rgb(file->gain_map, w, h);
  EXPECT_EQ(w, 24);
  const auto plain = test::read_parts(s, 2);
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_FALSE(split_ultrahdr(test::bytes_of(plain[1].jpeg)).ok());
  auto sdr_small = c.Get("/snapshot.jpg?width=48&hdr=0");
  ASSERT_TRUE(sdr_small);
  EXPECT_FALSE(split_ultrahdr(test::bytes_of(sdr_small->body)).ok());
  EXPECT_TRUE(test::jpeg_size(sdr_small->body, w, h));
  // Once nobody asks, no gain map is made while the SDR stream goes on.
  EXPECT_GE(test::made_once_renditions_left(s, c, [&] { return gain_maps_made(c); }), 4);
}

TEST(HdrStream, ThePrimaryImageIsTheSdrFrameAndTheCapIsALiveParameter) {
  ServeProcess s({"--adapt", "none"});
  auto c = s.client();
  ASSERT_EQ(test::read_parts(s, 2).size(), 2u);
  // Four stops brighter: whichever frame is held, its sky is then well above SDR white.
  ASSERT_EQ(test::status_of(c.Post("/api/params", R"({"exposure_bias": 4})", "application/json")),
            200);
  ASSERT_EQ(test::status_of(c.Post("/api/control", R"({"action": "pause"})", "application/json")),
            200);
  // Held: the SDR stream and the HDR one show the same source frame (after the first part,
  // which may be one still in flight at the pause; the HDR client's arrival maps it once more,
  // under a new output number), with the same pixels.
  const auto sdr = test::read_parts(s, 2);
  const auto hdr = test::read_parts(s, 2, 10, "/stream.mjpg?hdr=1");
  ASSERT_EQ(sdr.size(), 2u);
  ASSERT_EQ(hdr.size(), 2u);
  auto file = split_ultrahdr(test::bytes_of(hdr[1].jpeg));
  ASSERT_TRUE(file.ok()) << file.error().message;
  int w = 0, h = 0, pw = 0, ph = 0;
  const auto want = test::decode_jpeg_rgb(test::bytes_of(sdr[1].jpeg), w, h);
  const auto got = test::decode_jpeg_rgb(file->primary, pw, ph);
  ASSERT_FALSE(want.empty());
  EXPECT_TRUE(got == want) << "the HDR file's primary image is the SDR frame";
  const double capacity = file->metadata.capacity_max_log2;
  EXPECT_GT(capacity, 1.0);
  // The boost cap, live: one stop at most from the next frame on.
  ASSERT_EQ(test::status_of(c.Post("/api/params", R"({"hdr_max_stops": 1})", "application/json")),
            200);
  EXPECT_EQ(test::get_json(c, "/api/params")["hdr_max_stops"], 1.0);
  ASSERT_TRUE(test::wait_for([&] {
    auto r = c.Get("/snapshot.jpg?hdr=1");
    if (!r || r->status != 200) return false;
    auto f = split_ultrahdr(test::bytes_of(r->body));
    return f.ok() && f->metadata.capacity_max_log2 == 1.0 && f->metadata.max_log2 <= 1 + 1.0 / 64;
  }));
  for (const char* body :
       {R"({"hdr_max_stops": 0})", R"({"hdr_max_stops": 17})", R"({"hdr_max_stops": "6"})"}) {
    auto r = c.Post("/api/params", body, "application/json");
    ASSERT_TRUE(r) << body;
    EXPECT_EQ(r->status, 400) << body;
    EXPECT_NE(r->body.find("hdr_max_stops"), std::string::npos) << r->body;
  }
}

TEST(HdrStream, MalformedHdrValuesAreRefused) {
  ServeProcess s;
  auto c = s.client();
  for (const char* path :
       {"/stream.mjpg?hdr=2", "/stream.mjpg?hdr=yes", "/stream.mjpg?hdr=", "/snapshot.jpg?hdr=true",
        "/snapshot.jpg?hdr=1&width=8", "/?action=snapshot&hdr=-1", "/stream?hdr=1%00"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 400) << path;
    EXPECT_NE(r->body.find("must"), std::string::npos) << path << ": " << r->body;
  }
  // The aliases take it too.
  auto alias = c.Get("/?action=snapshot&hdr=1");
  ASSERT_TRUE(alias);
  EXPECT_EQ(alias->status, 200);
  EXPECT_TRUE(split_ultrahdr(test::bytes_of(alias->body)).ok());
}

}  // namespace
}  // namespace hdrcast
