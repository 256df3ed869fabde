// The credentials of an `Authorization: Bearer <token>` header (RFC 6750 2.1). The scheme is
// case-insensitive (RFC 9110 11.1: `bearer T` and `BEARER T` are the same), one or more
// spaces follow it, and the token is the rest of the value.
#pragma once

#include <optional>
#include <string_view>

namespace probe::server {

// The token, or none when the value is not the Bearer scheme with a token.
std::optional<std::string_view> bearerCredentials(std::string_view authorization);

}  // namespace probe::server
