// libFuzzer target `head`: a connection's first bytes as the server takes them. The gate's
// look at the head (check_head) gives the same verdict whether the bytes come at once or in
// pieces (the split is read from the input), a complete head keeps every limit, and cpp-httplib
// then reads, routes and answers it (with the gate's limits in force) without crashing.
#include <cstdint>
#include <cstring>
#include <string>

#include "http/connection_gate.h"
#include "http/request_server.h"

using namespace hdrcast;

namespace {

// The answered request, in memory: reads from the input, writes into `out`.
class MemoryStream final : public httplib::Stream {
 public:
  explicit MemoryStream(std::string in) : in_(std::move(in)) {}
  bool is_readable() const override { return at_ < in_.size(); }
  bool is_writable() const override { return out.size() < (1u << 20); }
  ssize_t read(char* ptr, size_t size) override {
    const size_t n = std::min(size, in_.size() - at_);
    std::memcpy(ptr, in_.data() + at_, n);
    at_ += n;
    return ssize_t(n);
  }
  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    out.append(ptr, size);
    return ssize_t(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 40000;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 8080;
  }
  socket_t socket() const override { return -1; }
  std::string out;

 private:
  std::string in_;
  size_t at_ = 0;
};

RequestServer& server() {
  static RequestServer* s = [] {
    auto* r = new RequestServer;
    r->set_payload_max_length(64 * 1024);
    r->Get("/api/state", [](const httplib::Request&, httplib::Response& res) {
      res.set_content("{}", "application/json");
    });
    r->Post("/api/params", [](const httplib::Request& req, httplib::Response& res) {
      res.set_content(req.body.substr(0, 16), "application/json");
    });
    r->set_running(0);
    return r;
  }();
  return *s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  // The first byte: a small or the default set of limits; the second: the piece size.
  ConnectionLimits limits;
  if (data[0] & 1) {
    limits.head_bytes = 512;
    limits.line_bytes = 128;
    limits.headers = 6;
  }
  const size_t piece = 1 + data[1] % 64;
  const std::string bytes(reinterpret_cast<const char*>(data + 2), size - 2);

  HeadScan whole_scan;
  const HeadCheck whole = check_head(bytes, limits, whole_scan);
  HeadScan scan;
  HeadCheck pieces{HeadCheck::incomplete};
  for (size_t n = std::min(piece, bytes.size());; n = std::min(n + piece, bytes.size())) {
    pieces = check_head(std::string_view(bytes).substr(0, n), limits, scan);
    if (pieces.verdict != HeadCheck::incomplete || n == bytes.size()) break;
  }
  if (pieces.verdict != whole.verdict || pieces.end != whole.end || pieces.start != whole.start)
    __builtin_trap();
  if (whole.verdict != HeadCheck::complete) return 0;

  // A complete head keeps the limits.
  if (whole.end > limits.head_bytes || whole.end > bytes.size() || bytes[whole.end - 1] != '\n' ||
      whole.start >= whole.end || bytes[whole.start] == '\n' ||
      bytes.compare(whole.start, 2, "\r\n") == 0)
    __builtin_trap();
  int lines = 0;
  for (size_t start = 0; start < whole.end;) {
    const size_t nl = bytes.find('\n', start);
    if (nl - start + 1 > limits.line_bytes) __builtin_trap();
    if (nl > start && !(nl == start + 1 && bytes[start] == '\r')) ++lines;
    start = nl + 1;
  }
  if (lines > limits.headers + 1) __builtin_trap();

  // And cpp-httplib answers it, as a worker would, from its request line.
  MemoryStream stream(bytes.substr(whole.start));
  bool closed = false;
  server().serve(stream, true, closed);
  if (!stream.out.empty() && stream.out.compare(0, 9, "HTTP/1.1 ") != 0) __builtin_trap();
  return 0;
}
