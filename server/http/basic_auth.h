// HTTP basic authentication (RFC 7617): the credentials a "user:password" pair must send, and
// the check of a request's Authorization header against them.
#pragma once

#include <string>
#include <string_view>

namespace hdrcast {

// RFC 4648 base64 of `in`.
std::string base64(const std::string& in);

// The base64 token of "user:password", as a header sends it after "Basic ".
inline std::string basic_credentials(const std::string& user_password) {
  return base64(user_password);
}

// Whether `authorization` (the header's value) carries `credentials`: the scheme in any case
// ("Basic", "basic", ...), then the token, compared in a time that does not depend on where the
// two differ.
bool authorization_matches(std::string_view authorization, std::string_view credentials);

}  // namespace hdrcast
