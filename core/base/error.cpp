// Names of the core error codes, for messages and JSON.
#include "base/error.h"

namespace hdrcast {

std::string_view to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::io:
      return "io";
    case ErrorCode::format:
      return "format";
    case ErrorCode::corrupt:
      return "corrupt";
    case ErrorCode::truncated:
      return "truncated";
    case ErrorCode::limit:
      return "limit";
    case ErrorCode::usage:
      return "usage";
    case ErrorCode::unsupported:
      return "unsupported";
    case ErrorCode::size:
      return "size";
  }
  return "unknown";
}

}  // namespace hdrcast
