// `hdrcast serve --port 0` in a child process for the integration tests: started on a tiny
// generated sequence, its port read from the "listening on" line, its stderr kept and checked
// for sanitizer reports when it ends.
#pragma once

#include <httplib.h>
#include <sys/types.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace hdrcast::test {

// The sequence every served test plays: sky-day at 96x48, 12 frames, made once per process.
const std::string& tiny_scene();

class ServeProcess {
 public:
  // Serves `scene` (default: tiny_scene()) with the extra arguments.
  explicit ServeProcess(std::vector<std::string> extra = {}, std::string scene = {});
  ~ServeProcess();
  int port() const { return port_; }
  httplib::Client client() const;
  // SIGTERM; returns the exit status (-1 if it did not exit within 5 s) and how long it took.
  std::pair<int, double> terminate();
  int64_t resident_bytes() const;  // the server's VmRSS

 private:
  std::string log_;
  pid_t pid_ = -1;
  int port_ = 0;
  bool exited_ = false;
};

}  // namespace hdrcast::test
