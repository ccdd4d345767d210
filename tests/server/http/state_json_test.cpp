// The read-only API bodies from made-up channel reports: state JSON fields, trace rows, the
// channel list, and the Prometheus text (every series by channel, failed frames by reason,
// cumulative histogram buckets, stopped channels without pipeline series).
#include "http/state_json.h"

#include <gtest/gtest.h>

namespace hdrcast {
namespace {

PipelineSnapshot sample_snapshot() {
  PipelineSnapshot s;
  s.scene = "sky-day";
  s.plan.stages = {Stage::decode, Stage::key, Stage::tonemap};
  s.frame = 42;
  s.failed = {{"corrupt", 2}, {"missing", 3}};
  StageStats::Summary decode;
  decode.p50 = 1.5;
  decode.count = 7;
  decode.sum_ms = 11;
  for (size_t i = 0; i < decode.buckets.size(); ++i) decode.buckets[i] = i < 2 ? 0 : 7;
  s.stages["decode"] = decode;
  return s;
}

ChannelReport sample_report(const std::string& name = "sky", bool running = true) {
  ChannelReport r;
  r.name = name;
  r.running = running;
  r.viewers = 3;
  r.width = 96;
  r.height = 48;
  r.snapshot = sample_snapshot();
  return r;
}

TEST(StateJson, CarriesThePipelineAndTheServiceFigures) {
  const auto j = state_json(sample_report(), {.max_clients = 8,
                                              .frame_cache_bytes = 300,
                                              .frame_cache_capacity = 1000,
                                              .frame_cache_refused = 2});
  EXPECT_EQ(j["channel"], "sky");
  EXPECT_EQ(j["running"], true);
  EXPECT_EQ(j["scene"], "sky-day");
  EXPECT_EQ(j["stages"], nlohmann::json::array({"decode", "key", "tonemap"}));
  EXPECT_EQ(j["frame"], 42);
  EXPECT_EQ(j["clients"], 3);
  EXPECT_EQ(j["max_clients"], 8);
  EXPECT_EQ(j["width"], 96);
  EXPECT_EQ(j["height"], 48);
  EXPECT_EQ(j["failed"]["total"], 5);
  EXPECT_EQ(j["failed"]["reasons"]["missing"], 3);
  EXPECT_EQ(j["stage_ms"]["decode"]["p50"], 1.5);
  EXPECT_EQ(j["service_frame_cache"]["bytes"], 300);
  EXPECT_EQ(j["service_frame_cache"]["capacity_bytes"], 1000);
  EXPECT_EQ(j["service_frame_cache"]["refused"], 2);
}

TEST(StateJson, TraceRowsKeepTheirOrderAndFields) {
  TraceRow a, b;
  a.frame = 1;
  b.frame = 2;
  b.exposure = 0.25;
  const auto j = trace_json({a, b});
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["frame"], 1);
  EXPECT_EQ(j[1]["exposure"], 0.25);
  EXPECT_EQ(j[1].size(), 16u);  // every column of the trace
}

TEST(ChannelsJson, ListsEveryChannelWithItsUrls) {
  auto stopped = sample_report("night", false);
  stopped.viewers = 0;
  const auto j = channels_json({sample_report(), stopped}, "sky", {.active = 1, .max_active = 4});
  EXPECT_EQ(j["default"], "sky");
  EXPECT_EQ(j["active"], 1);
  EXPECT_EQ(j["max_active"], 4);
  ASSERT_EQ(j["channels"].size(), 2u);
  EXPECT_EQ(j["channels"][1]["name"], "night");
  EXPECT_EQ(j["channels"][1]["running"], false);
  EXPECT_EQ(j["channels"][1]["url"], "/c/night/");
  EXPECT_EQ(j["channels"][1]["thumbnail"], "/c/night/thumbnail.jpg");
  EXPECT_EQ(j["channels"][0]["viewers"], 3);
  EXPECT_EQ(j["channels"][0]["width"], 96);
}

TEST(MetricsText, EverySeriesByChannelAndCumulativeBuckets) {
  const std::string m = metrics_text({sample_report(), sample_report("night", false)},
                                     {.sender_streams = 2,
                                      .frame_cache_bytes = 1234,
                                      .frame_cache_capacity = 536870912,
                                      .frame_cache_refused = 5});
  EXPECT_NE(m.find("hdrcast_frames_failed_total{channel=\"sky\",reason=\"corrupt\"} 2\n"),
            std::string::npos);
  EXPECT_NE(m.find("hdrcast_frames_failed_total{channel=\"sky\",reason=\"missing\"} 3\n"),
            std::string::npos);
  EXPECT_NE(m.find("\nhdrcast_clients{channel=\"sky\"} 3\n"), std::string::npos);
  EXPECT_NE(m.find("\nhdrcast_channel_running{channel=\"night\"} 0\n"), std::string::npos);
  EXPECT_EQ(m.find("hdrcast_frames_in_total{channel=\"night\"}"), std::string::npos)
      << "a stopped channel has no pipeline series";
  EXPECT_NE(m.find("\nhdrcast_sender_streams 2\n"), std::string::npos);
  EXPECT_NE(m.find("\nhdrcast_service_frame_cache_bytes 1234\n"), std::string::npos);
  EXPECT_NE(m.find("\nhdrcast_service_frame_cache_capacity_bytes 536870912\n"), std::string::npos);
  EXPECT_NE(m.find("\nhdrcast_service_frame_cache_refused_total 5\n"), std::string::npos);
  const std::string decode = "{channel=\"sky\",stage=\"decode\"";
  // Seconds, Prometheus' base unit: the 1 and 2 ms bounds are 0.001 and 0.002.
  EXPECT_NE(m.find("hdrcast_stage_duration_seconds_bucket" + decode + ",le=\"0.001\"} 0\n"),
            std::string::npos);
  EXPECT_NE(m.find("hdrcast_stage_duration_seconds_bucket" + decode + ",le=\"0.002\"} 7\n"),
            std::string::npos);
  EXPECT_NE(m.find("hdrcast_stage_duration_seconds_bucket" + decode + ",le=\"+Inf\"} 7\n"),
            std::string::npos);
  EXPECT_NE(m.find("hdrcast_stage_duration_seconds_count" + decode + "} 7\n"), std::string::npos);
  EXPECT_EQ(m.find("_ms"), std::string::npos) << "no series in milliseconds";
  EXPECT_EQ(m.find("reason=\"none\""), std::string::npos) << "no series for no failure";
  // Each family's HELP and TYPE once, however many channels.
  EXPECT_EQ(m.find("# TYPE hdrcast_clients"), m.rfind("# TYPE hdrcast_clients"));
}

}  // namespace
}  // namespace hdrcast
