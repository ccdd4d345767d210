// libFuzzer target `params`: the POST /api/params body parser on arbitrary bytes. A refused
// body changes nothing; an accepted one gives parameters inside their documented ranges.
#include <cmath>
#include <cstdint>
#include <string>

#include "http/params_json.h"

using namespace hdrcast;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string body(reinterpret_cast<const char*>(data), size);
  const LiveParams current;
  auto next = parse_params_update(body, current);
  if (!next) {
    if (next.error().message.empty()) __builtin_trap();
    return 0;
  }
  const LiveParams& p = *next;
  const bool in_range = p.middle_grey > 0 && p.middle_grey <= 100 && p.white >= 0 &&
                        p.white <= 1e6 && std::fabs(p.exposure_bias) <= 20 && p.speed_up > 0 &&
                        p.speed_up <= 1e4 && p.speed_down > 0 && p.speed_down <= 1e4 &&
                        p.quality >= 1 && p.quality <= 100;
  if (!in_range) __builtin_trap();
  // The accepted parameters, written out and parsed again, are the same.
  auto again = parse_params_update(params_to_json(p), LiveParams{});
  if (!again || params_to_json(*again) != params_to_json(p)) __builtin_trap();
  return 0;
}
