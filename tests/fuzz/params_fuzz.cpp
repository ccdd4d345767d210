// libFuzzer target `params`: the POST /api/params body parser on arbitrary bytes (a refused
// body changes nothing; an accepted one gives parameters inside their documented ranges), and
// the stream query's `fps`, `width` and `hdr` (the bytes split at the first two '&') likewise.
#include <cmath>
#include <cstdint>
#include <string>

#include "http/params_json.h"
#include "http/stream_query.h"
#include "pipeline/renditions.h"
#include "scene/live_param_table.h"

using namespace hdrcast;

namespace {

void check_stream_query(const std::string& bytes) {
  const size_t amp = bytes.find('&');
  const size_t amp2 = amp == std::string::npos ? amp : bytes.find('&', amp + 1);
  const std::string fps = bytes.substr(0, amp);
  const std::string width =
      amp == std::string::npos ? std::string() : bytes.substr(amp + 1, amp2 - amp - 1);
  const std::string hdr = amp2 == std::string::npos ? std::string() : bytes.substr(amp2 + 1);
  auto q = parse_stream_query(
      fps, amp == std::string::npos ? std::nullopt : std::optional<std::string_view>(width),
      amp2 == std::string::npos ? std::nullopt : std::optional<std::string_view>(hdr));
  if (!q) {
    if (q.error().message.empty()) __builtin_trap();
    return;
  }
  if (!(q->fps >= kMinStreamFps && q->fps <= kMaxStreamFps)) __builtin_trap();
  if (amp != std::string::npos && (q->width < kMinRenditionWidth || q->width > kMaxRenditionWidth))
    __builtin_trap();
  if (q->hdr != (amp2 != std::string::npos && hdr == "1")) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string body(reinterpret_cast<const char*>(data), size);
  check_stream_query(body);
  const LiveParams current;
  auto next = parse_params_update(body, current);
  if (!next) {
    if (next.error().message.empty()) __builtin_trap();
    return 0;
  }
  const LiveParams& p = *next;
  // Every accepted value lies in its range in the one table (scene/live_param_table.h).
  Scene s;
  p.apply_to(s);
  for (const LiveParamSpec& spec : live_param_specs())
    if (!check_live_value(spec, live_value_of(spec, s))) __builtin_trap();
  // The accepted parameters, written out and parsed again, are the same.
  auto again = parse_params_update(params_to_json(p), LiveParams{});
  if (!again || params_to_json(*again) != params_to_json(p)) __builtin_trap();
  return 0;
}
