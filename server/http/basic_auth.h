// HTTP basic authentication: the Authorization header value a "user:password" pair must send.
#pragma once

#include <string>

namespace hdrcast {

// RFC 4648 base64 of `in`.
std::string base64(const std::string& in);

// "Basic " + base64("user:password"), compared byte for byte with the request's header.
inline std::string basic_authorization(const std::string& user_password) {
  return "Basic " + base64(user_password);
}

}  // namespace hdrcast
