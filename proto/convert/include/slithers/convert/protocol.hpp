#pragma once
/// @file protocol.hpp
/// The conventions of the slithers.v1 service that travel outside its messages: the metadata
/// keys and the bearer-token rule. One home for the server and the C++ client (the Python client
/// follows the same rules: the token in client/python/slithers/client.py, the replica key in
/// _streams.py).

#include <cstddef>
#include <string>
#include <string_view>

namespace slithers::convert {

/// Response initial-metadata key carrying the id of the replica that served the call.
inline constexpr const char* kReplicaMetadataKey = "x-slithers-replica";
/// Request metadata key of the bearer token (lower case, as gRPC delivers it).
inline constexpr const char* kAuthorizationMetadataKey = "authorization";
/// The scheme of the authorization value "Bearer <token>" (the server compares it ignoring case).
inline constexpr const char* kBearerScheme = "Bearer";

/// The token rule: printable ASCII without spaces, every character in 0x21..0x7e.
constexpr bool is_token_char(char c) noexcept { return c >= 0x21 && c <= 0x7e; }

/// Index of the first character of `token` that breaks the token rule (is_token_char), or
/// std::string_view::npos when every character keeps it. Callers name the position 1-based in
/// their messages and never show the token itself.
std::size_t find_bad_token_char(std::string_view token) noexcept;

/// The authorization metadata value for `token`: "Bearer <token>".
std::string authorization_value(std::string_view token);

}  // namespace slithers::convert
