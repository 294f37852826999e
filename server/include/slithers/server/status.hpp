#pragma once
/// @file status.hpp
/// The one place that maps core error codes to gRPC status codes (STYLE.md §4).

#include <grpcpp/support/status.h>

#include <cstddef>
#include <string>

#include "slithers/core/result.hpp"

namespace slithers::server {

/// Longest status message sent to a client. Messages travel in the grpc-message trailer, and
/// default clients refuse metadata over 8 KiB (the caller would see RESOURCE_EXHAUSTED instead
/// of the real status); messages that echo request text are kept well below.
inline constexpr std::size_t kMaxStatusMessageBytes = 512;

/// `message` cut to kMaxStatusMessageBytes (at a UTF-8 boundary, marked "... [truncated]").
std::string bounded_status_message(std::string message);

/// Error{code, message} -> grpc::Status with the canonical code of the same name and the message
/// (bounded_status_message).
grpc::Status to_grpc_status(const Error& error);
grpc::Status to_grpc_status(const Status& status);

}  // namespace slithers::server
