// The read-only API bodies from a made-up snapshot: state JSON fields, trace rows, and the
// Prometheus text (failed frames by reason, cumulative histogram buckets).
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

TEST(StateJson, CarriesThePipelineAndTheServiceFigures) {
  const auto j = state_json(sample_snapshot(), {.clients = 3, .max_clients = 8, .width = 96});
  EXPECT_EQ(j["scene"], "sky-day");
  EXPECT_EQ(j["stages"], nlohmann::json::array({"decode", "key", "tonemap"}));
  EXPECT_EQ(j["frame"], 42);
  EXPECT_EQ(j["clients"], 3);
  EXPECT_EQ(j["max_clients"], 8);
  EXPECT_EQ(j["width"], 96);
  EXPECT_EQ(j["failed"]["total"], 5);
  EXPECT_EQ(j["failed"]["reasons"]["missing"], 3);
  EXPECT_EQ(j["stage_ms"]["decode"]["p50"], 1.5);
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
  EXPECT_EQ(j[1].size(), 13u);  // every column of the trace
}

TEST(MetricsText, FailedFramesByReasonAndCumulativeBuckets) {
  const std::string m = metrics_text(sample_snapshot(), {.clients = 3, .sender_streams = 2});
  EXPECT_NE(m.find("hdrcast_frames_failed_total{reason=\"corrupt\"} 2\n"), std::string::npos);
  EXPECT_NE(m.find("hdrcast_frames_failed_total{reason=\"missing\"} 3\n"), std::string::npos);
  EXPECT_NE(m.find("\nhdrcast_clients 3\n"), std::string::npos);
  EXPECT_NE(m.find("\nhdrcast_sender_streams 2\n"), std::string::npos);
  EXPECT_NE(m.find("hdrcast_stage_duration_ms_bucket{stage=\"decode\",le=\"1\"} 0\n"),
            std::string::npos);
  EXPECT_NE(m.find("hdrcast_stage_duration_ms_bucket{stage=\"decode\",le=\"2\"} 7\n"),
            std::string::npos);
  EXPECT_NE(m.find("hdrcast_stage_duration_ms_bucket{stage=\"decode\",le=\"+Inf\"} 7\n"),
            std::string::npos);
  EXPECT_NE(m.find("hdrcast_stage_duration_ms_count{stage=\"decode\"} 7\n"), std::string::npos);
}

}  // namespace
}  // namespace hdrcast
