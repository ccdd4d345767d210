// ServeProcess: fork and exec of the hdrcast executable, its stdout read for the port.
#include "support/serve_process.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <turbojpeg.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "support/test_support.h"

namespace hdrcast::test {

namespace {

// spdlog's default logger made at start-up, on the main thread, as the executable makes it
// before any thread: made first on a pipeline thread of an in-process test, inside Debian's
// libspdlog (built without TSan), ThreadSanitizer could not see it ordered before another
// thread's use.
[[maybe_unused]] const spdlog::logger* const kLoggerMadeFirst = spdlog::default_logger_raw();

}  // namespace

using Clock = std::chrono::steady_clock;

const std::string& tiny_scene() {
  static const std::string dir = [] {
    const std::string out = temp_path("serve-seq");
    const std::string cmd = std::string(HDRCAST_EXE) + " generate sky-day --out " + out +
                            " --size 96x48 --frames 12 > /dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    return out + "/sky-day";
  }();
  return dir;
}

ServeProcess::ServeProcess(std::vector<std::string> extra, std::string scene)
    : log_(temp_path("serve.log")) {
  int out[2];
  EXPECT_EQ(pipe(out), 0);
  if (scene.empty()) scene = tiny_scene();
  pid_ = fork();
  if (pid_ == 0) {
    dup2(out[1], 1);
    close(out[0]);
    const int log = open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(log, 2);
    std::vector<std::string> args = {HDRCAST_EXE, "serve", scene, "--port", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(out[1]);
  // Stdout up to the "listening on" line.
  std::string text;
  char c;
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < deadline && read(out[0], &c, 1) == 1) {
    text += c;
    if (c == '\n' && text.find("listening on ") != std::string::npos) break;
  }
  close(out[0]);
  const auto at = text.find("127.0.0.1:");
  if (at != std::string::npos) port_ = std::atoi(text.c_str() + at + 10);
}

ServeProcess::~ServeProcess() {
  if (pid_ > 0 && !exited_) {
    kill(pid_, SIGTERM);  // a clean stop, so a sanitizer's exit report gets written
    int status = 0;
    for (int i = 0; i < 300 && waitpid(pid_, &status, WNOHANG) != pid_; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, WNOHANG);
  }
  // Whatever the server wrote to stderr must hold no sanitizer report.
  const std::string text = read_file_text(log_);
  for (const char* bad : {"Sanitizer", "runtime error:"})
    if (text.find(bad) != std::string::npos)
      ADD_FAILURE() << "the server reported:\n" << text.substr(0, 4000);
  // A test that failed shows what the server logged (the end of it), to tell why.
  if (::testing::Test::HasFailure())
    std::fprintf(stderr, "--- the server's log (its last 6000 bytes):\n%s\n---\n",
                 text.substr(text.size() > 6000 ? text.size() - 6000 : 0).c_str());
}

httplib::Client ServeProcess::client() const {
  httplib::Client c("127.0.0.1", port_);
  c.set_read_timeout(5, 0);
  return c;
}

std::pair<int, double> ServeProcess::terminate(int sig) {
  const auto t0 = Clock::now();
  kill(pid_, sig);
  int status = 0;
  for (int i = 0; i < 500; ++i) {
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const double secs = seconds_since(t0);
  return {exited_ && WIFEXITED(status) ? WEXITSTATUS(status) : -1, secs};
}

std::string ServeProcess::log() const {
  return read_file_text(log_);
}

int connect_loopback(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(uint16_t(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd < 0 || connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    if (fd >= 0) close(fd);
    return -1;
  }
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  return fd;
}

void send_all(int fd, const std::string& bytes) {
  size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return;
    sent += size_t(n);
  }
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int raw_status(int port, const std::string& request) {
  const int fd = connect_loopback(port);
  if (fd < 0) return -1;
  send_all(fd, request);
  char buf[512];
  const ssize_t n = recv(fd, buf, sizeof buf - 1, 0);
  close(fd);
  if (n <= 12) return 0;
  buf[n] = 0;
  return std::atoi(buf + 9);  // "HTTP/1.1 400 ..."
}

double time_scale() {
  const char* v = std::getenv("HDRCAST_TEST_TIME_SCALE");
  const double s = v ? std::atof(v) : 1.0;
  return s >= 1 ? s : 1.0;
}

bool wait_for(const std::function<bool()>& done, double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds * time_scale());
  while (!done()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

int64_t made_once_renditions_left(const ServeProcess& s, httplib::Client& c,
                                  const std::function<int64_t()>& made) {
  EXPECT_TRUE(wait_for([&] { return get_json(c, "/api/state")["renditions"] == 0; }));
  EXPECT_EQ(read_parts(s, 8).size(), 8u);
  const int64_t before = made();
  EXPECT_EQ(read_parts(s, 12).size(), 12u);
  EXPECT_EQ(made(), before) << "made while nobody asked";
  return before;
}

int status_of(const httplib::Result& r) {
  return r ? r->status : -1;
}

nlohmann::json get_json(httplib::Client& c, const std::string& path) {
  auto r = c.Get(path);
  if (!r) {
    ADD_FAILURE() << "GET " << path << " failed: " << httplib::to_string(r.error());
    return nlohmann::json::object();
  }
  try {
    return nlohmann::json::parse(r->body);
  } catch (const nlohmann::json::exception& e) {
    ADD_FAILURE() << "GET " << path << ": not JSON: " << e.what();
    return nlohmann::json::object();
  }
}

std::vector<Part> read_parts(const ServeProcess& s, size_t count, double seconds,
                             const std::string& path) {
  std::string buffer;
  std::vector<Part> parts;
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds * time_scale());
  auto c = s.client();
  c.Get(path, [&](const char* data, size_t n) {
    buffer.append(data, n);
    // One read can carry several parts (a client slowed down by a loaded machine): keep only
    // the ones asked for.
    while (parts.size() < count) {
      const auto head_end = buffer.find("\r\n\r\n");
      if (head_end == std::string::npos) break;
      const auto len_at = buffer.find("Content-Length: ");
      if (len_at == std::string::npos || len_at > head_end) break;
      const size_t len = std::stoul(buffer.substr(len_at + 16));
      if (buffer.size() < head_end + 4 + len) break;
      parts.push_back({buffer.substr(0, head_end), buffer.substr(head_end + 4, len),
                       std::chrono::duration<double>(Clock::now().time_since_epoch()).count()});
      buffer.erase(0, head_end + 4 + len);
    }
    return parts.size() < count && Clock::now() < deadline;
  });
  return parts;
}

std::string part_header(const Part& p, const std::string& name) {
  const size_t at = p.headers.find(name + ": ");
  if (at == std::string::npos) return {};
  const size_t from = at + name.size() + 2;
  return p.headers.substr(from, p.headers.find("\r\n", from) - from);
}

bool jpeg_size(const std::string& jpeg, int& w, int& h) {
  return !decode_jpeg_rgb(bytes_of(jpeg), w, h).empty();
}

int ServeProcess::thread_count() const {
  const std::string status = read_file_text("/proc/" + std::to_string(pid_) + "/status");
  const auto at = status.find("Threads:");
  return at == std::string::npos ? 0 : std::atoi(status.c_str() + at + 8);
}

bool ServeProcess::maps_file(const std::string& name) const {
  return read_file_text("/proc/" + std::to_string(pid_) + "/maps").find(name) != std::string::npos;
}

const std::string& tiny_library() {
  static const std::string dir = [] {
    const std::string out = temp_path("serve-library");
    struct Sequence {
      const char* generator;
      const char* size;
    };
    for (const Sequence& q : {Sequence{"sky-day", "96x48"}, Sequence{"strobe", "64x36"},
                              Sequence{"tunnel-exit", "80x40"}, Sequence{"night-city", "48x24"}}) {
      const std::string cmd = std::string(HDRCAST_EXE) + " generate " + q.generator + " --out " +
                              out + " --size " + q.size + " --frames 12 > /dev/null 2>&1";
      EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    }
    std::filesystem::create_directories(out + "/scenes");
    std::ofstream(out + "/scenes/dusk.json")
        << R"({"name": "dusk", "frames": "../night-city/%04d.hdr", "fps": 30})";
    return out;
  }();
  return dir;
}

int64_t ServeProcess::resident_bytes() const {
  const std::string status = read_file_text("/proc/" + std::to_string(pid_) + "/status");
  const auto at = status.find("VmRSS:");
  return at == std::string::npos ? 0 : std::atoll(status.c_str() + at + 6) * 1024;
}

}  // namespace hdrcast::test
