// The live parameters as JSON: GET /api/params writes them, POST /api/params parses a
// partial update (kept apart from the HTTP code so the fuzzer can drive it alone).
#pragma once

#include <string>

#include "base/error.h"
#include "exposure/live_params.h"

namespace hdrcast {

// A partial update applied to `current`, or the reason it is refused (not JSON, not an object,
// unknown key, wrong type, out of range); nothing is applied on error.
Result<LiveParams> parse_params_update(const std::string& body, const LiveParams& current);
std::string params_to_json(const LiveParams& p);
// GET api/schema: each parameter's name, kind, unit, doc, flag, scene key, range (or choices)
// and the page's slider, from the one table (scene/live_param_table.h).
std::string params_schema_json();

}  // namespace hdrcast
