// `hdrcast serve --port 0` in a child process for the integration tests: started on a tiny
// generated sequence, its port read from the "listening on" line, its stderr kept and checked
// for sanitizer reports when it ends.
#pragma once

#include <httplib.h>
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace hdrcast::test {

// The sequence every served test plays: sky-day at 96x48, 12 frames, made once per process.
const std::string& tiny_scene();

// A library folder of four tiny channels, made once per process: the sequence folders
// sky-day (96x48), strobe (64x36) and tunnel-exit (80x40), and scenes/dusk.json, which plays
// the folder night-city (48x24), so that folder is no channel of its own. 12 frames each.
const std::string& tiny_library();

// How much slower this build runs than Release (HDRCAST_TEST_TIME_SCALE, set by scripts/test
// for the sanitizer passes; 1 otherwise). Time limits in the served tests are multiplied by
// it and rate floors divided by it.
double time_scale();

// Seconds on the steady clock since `t0`.
double seconds_since(std::chrono::steady_clock::time_point t0);

// Waits for `done` (polled every 20 ms) up to `seconds` times time_scale(); true if it came.
bool wait_for(const std::function<bool()>& done, double seconds = 20);

// A response's status, or -1 when the request failed (no crash on a null result).
int status_of(const httplib::Result& r);
// GET `path` as JSON; a failed request or a body that is not JSON is a test failure and
// gives an empty object.
nlohmann::json get_json(httplib::Client& c, const std::string& path);

class ServeProcess;

// A TCP connection to 127.0.0.1:port with a 5 s receive timeout; -1 if it cannot connect.
int connect_loopback(int port);
// Sends all of `bytes` (less when the connection fails first).
void send_all(int fd, const std::string& bytes);
// Sends raw bytes and returns the response's status code (0 if the connection closed first).
int raw_status(int port, const std::string& request);

// One part of an MJPEG stream.
struct Part {
  std::string headers;
  std::string jpeg;
  double arrived = 0;  // when its last byte came, seconds on the steady clock
};

// A header's value in a part's headers ("" when absent).
std::string part_header(const Part& p, const std::string& name);

// Reads `count` parts of the stream at `path` (or for `seconds`, times time_scale()), splitting
// on the boundary.
std::vector<Part> read_parts(const ServeProcess& s, size_t count, double seconds = 10,
                             const std::string& path = "/stream.mjpg");

// What `made()` counts once the last rendition client has gone (the state's `renditions` back
// to 0) and the frames in flight are out (8 parts of the plain stream read); a test failure if
// it moves while 12 more are read: nothing is made for nobody.
int64_t made_once_renditions_left(const ServeProcess& s, httplib::Client& c,
                                  const std::function<int64_t()>& made);

// Whether `jpeg` decodes whole; its size in w and h.
bool jpeg_size(const std::string& jpeg, int& w, int& h);

class ServeProcess {
 public:
  // Serves `scene` (default: tiny_scene()) with the extra arguments.
  explicit ServeProcess(std::vector<std::string> extra = {}, std::string scene = {});
  ~ServeProcess();
  int port() const { return port_; }
  httplib::Client client() const;
  // SIGTERM (or `sig`); returns the exit status (-1 if it did not exit within 5 s) and how long
  // it took.
  std::pair<int, double> terminate(int sig = 15);
  std::string log() const;         // what the server wrote to stderr so far
  int64_t resident_bytes() const;  // the server's VmRSS
  int thread_count() const;        // the server's threads now
  // Whether a mapped file of the server's has `name` in its path (/proc/PID/maps).
  bool maps_file(const std::string& name) const;

 private:
  std::string log_;
  pid_t pid_ = -1;
  int port_ = 0;
  bool exited_ = false;
};

}  // namespace hdrcast::test
