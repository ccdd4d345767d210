// `hdrcast serve LIBRARY` as browsers and scripts see it: every channel's routes under
// /c/NAME/, the routes at / for the default channel, /api/channels, on-demand start and idle
// stop (the server's threads counted), --max-active, per-channel parameters, thumbnails,
// labelled metrics, unknown and hostile channel names, and a name clash at start-up.
#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "rgbe/writer.h"
#include "support/serve_process.h"
#include "support/test_support.h"

namespace hdrcast {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
using test::ServeProcess;

json channel_entry(httplib::Client& c, const std::string& name) {
  const json list = test::get_json(c, "/api/channels");  // kept: the loop reads into it
  for (const json& e : list["channels"])
    if (e["name"] == name) return e;
  return {};
}

// A stream client on a thread of its own until the test ends, however it ends (a joinable
// thread left behind would abort the process and orphan the server).
class Viewer {
 public:
  Viewer(const ServeProcess& s, std::string path) {
    thread_ = std::thread([this, &s, path = std::move(path)] {
      std::string tail;
      auto v = s.client();
      v.Get(path, [&](const char* data, size_t n) {
        std::string chunk = tail + std::string(data, n);
        for (size_t at = 0; (at = chunk.find("Content-Type: image/jpeg", at)) != std::string::npos;
             ++at)
          ++parts_;
        tail = chunk.substr(chunk.size() > 23 ? chunk.size() - 23 : 0);
        return watching_.load();
      });
    });
  }
  ~Viewer() { leave(); }
  void leave() {
    watching_ = false;
    if (thread_.joinable()) thread_.join();
  }
  size_t parts() const { return parts_.load(); }

 private:
  std::atomic<bool> watching_{true};
  std::atomic<size_t> parts_{0};
  std::thread thread_;
};

using test::wait_for;

TEST(ServeChannels, EveryChannelHasItsRoutesAndTheRootMeansTheDefault) {
  ServeProcess s({"--default", "strobe"}, test::tiny_library());
  ASSERT_GT(s.port(), 0);
  auto c = s.client();
  const json list = test::get_json(c, "/api/channels");
  EXPECT_EQ(list["default"], "strobe");
  std::vector<std::string> names;
  for (const json& e : list["channels"]) names.push_back(e["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"dusk", "sky-day", "strobe", "tunnel-exit"}))
      << "night-city is dusk's frames, no channel of its own";
  const json dusk = channel_entry(c, "dusk");
  EXPECT_EQ(dusk["width"], 48);
  EXPECT_EQ(dusk["height"], 24);
  EXPECT_EQ(dusk["frames"], 12);
  EXPECT_EQ(dusk["fps"], 30.0);
  EXPECT_EQ(dusk["url"], "/c/dusk/");
  EXPECT_EQ(dusk["running"], false);

  struct Want {
    const char* name;
    int width, height;
  };
  for (const Want& w : {Want{"sky-day", 96, 48}, Want{"strobe", 64, 36},
                        Want{"tunnel-exit", 80, 40}, Want{"dusk", 48, 24}}) {
    SCOPED_TRACE(w.name);
    const std::string base = std::string("/c/") + w.name + "/";
    auto page = c.Get(base);
    ASSERT_TRUE(page);
    EXPECT_EQ(page->status, 200);
    EXPECT_NE(page->body.find("stream"), std::string::npos);
    EXPECT_EQ(test::status_of(c.Get(base + "app.js")), 200);
    auto snap = c.Get(base + "snapshot.jpg");
    ASSERT_TRUE(snap);
    ASSERT_EQ(snap->status, 200);
    int width = 0, height = 0;
    ASSERT_TRUE(test::jpeg_size(snap->body, width, height));
    EXPECT_EQ(width, w.width);
    EXPECT_EQ(height, w.height);
    const json state = test::get_json(c, base + "api/state");
    EXPECT_EQ(state["channel"], w.name);
    EXPECT_EQ(state["running"], true);
    const auto parts = test::read_parts(s, 2, 10, base + "stream.mjpg");
    ASSERT_EQ(parts.size(), 2u);
    ASSERT_TRUE(test::jpeg_size(parts[1].jpeg, width, height));
    EXPECT_EQ(width, w.width);
    EXPECT_EQ(test::get_json(c, base + "api/trace?last=2").size(), 2u);
  }
  // The routes of today mean the default channel.
  EXPECT_EQ(test::get_json(c, "/api/state")["channel"], "strobe");
  auto snap = c.Get("/snapshot.jpg");
  ASSERT_TRUE(snap);
  int width = 0, height = 0;
  ASSERT_TRUE(test::jpeg_size(snap->body, width, height));
  EXPECT_EQ(width, 64);
  auto root = c.Get("/");
  ASSERT_TRUE(root);
  EXPECT_EQ(root->status, 200);
  EXPECT_NE(root->body.find("id=\"library\""), std::string::npos)
      << "several channels: the library";
  const std::string metrics = c.Get("/metrics")->body;
  for (const char* name : {"dusk", "sky-day", "strobe", "tunnel-exit"})
    EXPECT_NE(metrics.find(std::string("hdrcast_frames_out_total{channel=\"") + name + "\"}"),
              std::string::npos)
        << name;
}

TEST(ServeChannels, UnknownAndHostileNamesGet404AndNothingElse) {
  ServeProcess s({}, test::tiny_library());
  auto c = s.client();
  for (const char* path :
       {"/c/nope/", "/c/nope/stream.mjpg", "/c/nope/snapshot.jpg", "/c/nope/api/state",
        "/c/..%2F..%2Fetc/api/state", "/c/%2e%2e/snapshot.jpg", "/c/scenes/api/state",
        "/c/night-city/stream.mjpg", "/c/sky-day%00/api/state", "/c/SKY-DAY/api/state"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
    EXPECT_NE(r->body.find("error"), std::string::npos) << path;
  }
  EXPECT_EQ(test::status_of(c.Post("/c/nope/api/params", "{}", "application/json")), 404);
  auto moved = c.Get("/c/strobe");
  ASSERT_TRUE(moved);
  EXPECT_EQ(moved->status, 301);
  EXPECT_EQ(moved->get_header_value("Location"), "/c/strobe/");
  EXPECT_EQ(test::status_of(c.Put("/c/strobe/api/state", "{}", "application/json")), 405);
  EXPECT_EQ(test::status_of(c.Get("/api/state")), 200) << "the server survived";
}

TEST(ServeChannels, AViewerStartsAChannelAndIdlingStopsItAndFreesItsThreads) {
  ServeProcess s({"--idle-stop", "1"}, test::tiny_library());
  auto c = s.client();
  // The default channel (dusk, the first) starts with the server, and stops once idle.
  ASSERT_TRUE(wait_for([&] { return channel_entry(c, "dusk")["running"] == false; }))
      << test::get_json(c, "/api/channels").dump();
  ASSERT_TRUE(wait_for([&] { return test::get_json(c, "/api/channels")["active"] == 0; }));
  const int idle_threads = s.thread_count();
  EXPECT_EQ(channel_entry(c, "tunnel-exit")["running"], false);

  Viewer viewer(s, "/c/tunnel-exit/stream.mjpg");
  ASSERT_TRUE(wait_for([&] { return viewer.parts() >= 3; }));
  json entry = channel_entry(c, "tunnel-exit");
  EXPECT_EQ(entry["running"], true);
  EXPECT_EQ(entry["viewers"], 1);
  EXPECT_GE(s.thread_count(), idle_threads + 4) << "its pipeline's threads";
  // Watched for longer than the idle time: it keeps running, and frames keep coming.
  const size_t before = viewer.parts();
  std::this_thread::sleep_for(1500ms);
  EXPECT_TRUE(wait_for([&] { return viewer.parts() > before + 3; }));
  EXPECT_EQ(channel_entry(c, "tunnel-exit")["running"], true);
  viewer.leave();
  ASSERT_TRUE(wait_for([&] { return channel_entry(c, "tunnel-exit")["running"] == false; }));
  EXPECT_EQ(channel_entry(c, "tunnel-exit")["viewers"], 0);
  EXPECT_TRUE(wait_for([&] { return s.thread_count() <= idle_threads; }))
      << s.thread_count() << " threads, " << idle_threads << " when idle";
  // A snapshot of a stopped channel starts it and is a real frame.
  auto snap = c.Get("/c/tunnel-exit/snapshot.jpg");
  ASSERT_TRUE(snap);
  ASSERT_EQ(snap->status, 200);
  int w = 0, h = 0;
  EXPECT_TRUE(test::jpeg_size(snap->body, w, h));
  EXPECT_EQ(w, 80);
}

TEST(ServeChannels, PastMaxActiveAViewerGets503SayingWhy) {
  ServeProcess s({"--max-active", "1", "--idle-stop", "30"}, test::tiny_library());
  auto c = s.client();
  Viewer viewer(s, "/c/strobe/stream.mjpg");
  ASSERT_TRUE(
      wait_for([&] { return viewer.parts() > 0 && channel_entry(c, "strobe")["viewers"] == 1; }));
  for (const char* path : {"/c/sky-day/stream.mjpg", "/c/sky-day/snapshot.jpg"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 503) << path;
    EXPECT_NE(r->body.find("--max-active"), std::string::npos) << r->body;
    EXPECT_TRUE(json::accept(r->body)) << r->body;
  }
  EXPECT_EQ(channel_entry(c, "sky-day")["running"], false);
  EXPECT_EQ(channel_entry(c, "strobe")["running"], true) << "the watched channel plays on";
  viewer.leave();
  ASSERT_TRUE(wait_for([&] { return channel_entry(c, "strobe")["viewers"] == 0; }));
  EXPECT_EQ(test::status_of(c.Get("/c/sky-day/snapshot.jpg")), 200)
      << "strobe, unwatched now, makes room";
  EXPECT_EQ(channel_entry(c, "strobe")["running"], false);
}

TEST(ServeChannels, ParametersAndControlsOfOneChannelLeaveTheOthersAlone) {
  ServeProcess s({}, test::tiny_library());
  auto c = s.client();
  auto r =
      c.Post("/c/strobe/api/params", R"({"middle_grey": 0.5, "quality": 40})", "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(test::get_json(c, "/c/strobe/api/params")["middle_grey"], 0.5);
  EXPECT_EQ(test::get_json(c, "/c/sky-day/api/params")["middle_grey"], 0.18);
  EXPECT_EQ(test::get_json(c, "/api/params")["middle_grey"], 0.18) << "the default is dusk";
  ASSERT_EQ(test::status_of(
                c.Post("/c/strobe/api/control", R"({"action": "pause"})", "application/json")),
            200);
  EXPECT_EQ(test::get_json(c, "/c/strobe/api/state")["paused"], true);
  EXPECT_EQ(test::get_json(c, "/c/sky-day/api/state")["paused"], false);
}

TEST(ServeChannels, ThumbnailsAreSmallJpegsAndDoNotStartAChannel) {
  ServeProcess s({}, test::tiny_library());
  auto c = s.client();
  for (const char* name : {"sky-day", "strobe"}) {
    auto r = c.Get(std::string("/c/") + name + "/thumbnail.jpg");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "image/jpeg");
    int w = 0, h = 0;
    EXPECT_TRUE(test::jpeg_size(r->body, w, h));
    EXPECT_GT(w, 0);
    EXPECT_LE(w, 320);
    EXPECT_EQ(channel_entry(c, name)["running"], false) << name;
  }
}

// `?kiosk=1` asks for the stream alone on any server: on a library (no --kiosk) `/?kiosk=1` is
// the default channel's page, and `/` still the library; with a playlist, the page whose
// stream is the playlist's.
TEST(ServeChannels, KioskOnTheRootIsTheStreamsPageOnALibraryAndAPlaylist) {
  for (const bool with_playlist : {false, true}) {
    std::vector<std::string> args;
    if (with_playlist) args = {"--playlist", "sky-day,strobe"};
    ServeProcess s(args, test::tiny_library());
    auto c = s.client();
    auto kiosk = c.Get("/?kiosk=1");
    ASSERT_TRUE(kiosk);
    EXPECT_EQ(kiosk->status, 200);
    EXPECT_NE(kiosk->body.find("<img id=\"stream\""), std::string::npos) << with_playlist;
    auto root = c.Get("/");
    ASSERT_TRUE(root);
    EXPECT_NE(root->body.find("id=\"library\""), std::string::npos) << with_playlist;
    EXPECT_EQ(test::status_of(c.Get("/?kiosk=0")), 200);
  }
}

TEST(ServeChannels, APlaylistStreamGoesFromChannelToChannelOnOneConnection) {
  ServeProcess s({"--kiosk", "--playlist", "sky-day,strobe", "--dwell", "1"}, test::tiny_library());
  ASSERT_GT(s.port(), 0);
  auto c = s.client();
  const json state = test::get_json(c, "/api/state");
  ASSERT_TRUE(state.contains("playlist")) << state.dump();
  EXPECT_EQ(state["playlist"]["items"], json::parse(R"(["sky-day", "strobe"])"));
  const std::string on = state["playlist"]["on"], next = state["playlist"]["next"];
  EXPECT_NE(on, next);
  EXPECT_EQ(state["channel"], on);
  // One size for the whole playlist: the first item's. strobe (64x36) goes on air letterboxed
  // into sky-day's 96x48: as tall as the frame, 85 wide, black bars left and right.
  EXPECT_EQ(state["playlist"]["width"], 96);
  EXPECT_EQ(state["playlist"]["height"], 48);
  EXPECT_EQ(state["playlist"]["letterboxed"], json::parse(R"(["strobe"])"));
  // One connection, read until it has shown sky-day, strobe, then sky-day again.
  const auto parts = test::read_parts(s, 240, 20);  // 8 s at 30 fps: several switches
  std::vector<bool> runs;  // letterboxed or not, one entry per run of parts
  for (const auto& p : parts) {
    int w = 0, h = 0;
    const auto rgb = test::decode_jpeg_rgb(test::bytes_of(p.jpeg), w, h);
    ASSERT_EQ(w, 96);
    ASSERT_EQ(h, 48);
    double edge = 0;  // the mean of the two outer columns on either side
    for (int y = 0; y < h; ++y)
      for (int x : {0, 1, w - 2, w - 1})
        for (int ch = 0; ch < 3; ++ch) edge += rgb[size_t((y * w + x) * 3 + ch)];
    edge /= double(h * 4 * 3);
    const bool boxed = edge < 6;
    if (runs.empty() || runs.back() != boxed) runs.push_back(boxed);
  }
  ASSERT_GE(runs.size(), 3u) << parts.size() << " parts, all of one channel";
  EXPECT_GE(test::get_json(c, "/api/state")["playlist"]["switches"].get<int>(), 2);
  // A channel of the playlist keeps its own routes.
  EXPECT_EQ(test::status_of(c.Get("/c/strobe/api/state")), 200);
}

// With room for one running channel, the one on air is watched by the playlist: the next cannot
// start. No switch is counted, and the state says why.
TEST(ServeChannels, APlaylistThatCannotSwitchCountsNoSwitchAndSaysWhy) {
  ServeProcess s({"--playlist", "sky-day,strobe", "--dwell", "0.3", "--max-active", "1"},
                 test::tiny_library());
  auto c = s.client();
  json state;
  EXPECT_TRUE(test::wait_for([&] {
    state = test::get_json(c, "/api/state");
    return state["playlist"]["cannot_switch"].is_string();
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // several dwells
  state = test::get_json(c, "/api/state");
  EXPECT_EQ(state["playlist"]["switches"], 0) << state["playlist"].dump();
  EXPECT_EQ(state["playlist"]["on"], "sky-day");
  EXPECT_NE(state["playlist"]["cannot_switch"].get<std::string>().find("--max-active"),
            std::string::npos)
      << state["playlist"].dump();
}

TEST(ServeChannels, APlaylistOfAnUnknownChannelIsAUsageError) {
  const std::string cmd = "timeout 60 " + std::string(HDRCAST_EXE) + " serve " +
                          test::tiny_library() +
                          " --playlist sky-day,nope --port 0 > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 2);
}

// A frame written in two halves with a pause between, as a slow renderer writes it.
void write_slowly(const std::string& path, const std::vector<uint8_t>& bytes,
                  std::chrono::milliseconds pause) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr) << path;
  const size_t half = bytes.size() / 2;
  std::fwrite(bytes.data(), 1, half, f);
  std::fflush(f);
  std::this_thread::sleep_for(pause);
  std::fwrite(bytes.data() + half, 1, bytes.size() - half, f);
  std::fclose(f);
}

TEST(ServeChannels, ALiveFolderIsFollowedAndNoFrameIsReadHalfWritten) {
  const std::string root = test::temp_path("live");
  ASSERT_TRUE(test::write_random_sequence(root + "/frames", 40, 20, 2));
  std::ofstream(root + "/live.json")
      << R"({"name": "live", "frames": "frames/%04d.hdr", "follow": true, "fps": 30})";
  ServeProcess s({}, root + "/live.json");
  ASSERT_GT(s.port(), 0);
  auto c = s.client();
  Viewer viewer(s, "/stream.mjpg");  // watched throughout
  ASSERT_TRUE(wait_for([&] { return viewer.parts() > 0; }));
  json state = test::get_json(c, "/api/state");
  EXPECT_EQ(state["live"], true);
  EXPECT_EQ(state["source_frames"], 2);
  EXPECT_EQ(channel_entry(c, "live")["live"], true);
  // Frames 2 to 5 come while it plays: written slowly in place, or (4) written under a hidden
  // name and renamed into place.
  for (int k = 2; k <= 5; ++k) {
    std::vector<uint8_t> bytes;
    write_rgbe(test::random_rgbe_image(40, 20, uint32_t(100 + k)), {}, bytes);
    char name[32];
    std::snprintf(name, sizeof name, "/frames/%04d.hdr", k);
    if (k == 4) {
      write_slowly(root + "/frames/.partial.hdr", bytes, 300ms);
      std::filesystem::rename(root + "/frames/.partial.hdr", root + name);
    } else {
      write_slowly(root + name, bytes, 300ms);
    }
    ASSERT_TRUE(wait_for([&] { return test::get_json(c, "/api/state")["source_frames"] == k + 1; }))
        << "frame " << k << " was not picked up";
  }
  // Every frame is shown, none was read half-written.
  std::set<int64_t> shown;
  ASSERT_TRUE(wait_for([&] {
    for (const json& row : test::get_json(c, "/api/trace?last=2000"))
      shown.insert(row["src_frame"].get<int64_t>());
    return shown.count(5) > 0;
  }));
  // (Frames 0 and 1, there at the start, may be passed over as late on a loaded machine when
  // the next is already decoded; the ones that came while it played arrive one at a time.)
  for (int k = 2; k <= 5; ++k) EXPECT_TRUE(shown.count(k)) << "frame " << k << " never shown";
  state = test::get_json(c, "/api/state");
  EXPECT_EQ(state["failed"]["total"], 0) << state["failed"].dump();
  // A frame that disappears is skipped and counted.
  std::filesystem::remove(root + "/frames/0003.hdr");
  ASSERT_EQ(test::status_of(
                c.Post("/api/control", R"({"action": "seek", "frame": 2})", "application/json")),
            200);
  EXPECT_TRUE(wait_for([&] {
    return test::get_json(c, "/api/state")["failed"]["reasons"].value("missing", 0) >= 1;
  }));
  EXPECT_GT(viewer.parts(), 10u);
}

TEST(ServeChannels, TwoChannelsOfOneNameStopTheServerNamingBoth) {
  const std::string root = test::temp_path("clash");
  ASSERT_TRUE(test::write_random_sequence(root + "/a/sky", 8, 8, 2));
  ASSERT_TRUE(test::write_random_sequence(root + "/b/sky", 8, 8, 2));
  const std::string out = root + "/err.txt";
  const std::string cmd = "timeout 60 " + std::string(HDRCAST_EXE) + " serve " + root + "/a " +
                          root + "/b --port 0 > /dev/null 2> " + out;
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string text = test::read_file_text(out);
  EXPECT_NE(text.find(root + "/a/sky"), std::string::npos) << text;
  EXPECT_NE(text.find(root + "/b/sky"), std::string::npos) << text;
}

}  // namespace
}  // namespace hdrcast
