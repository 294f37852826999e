#pragma once
/// @file status.hpp
/// The one place that maps status codes between core and gRPC (STYLE.md §4), both directions:
/// the server answers with to_grpc_status, the client reads answers with from_grpc_status. No
/// other file casts one code type to the other.

#include <grpcpp/support/status.h>

#include <cstddef>
#include <string>

#include "slithers/core/result.hpp"

namespace slithers::convert {

/// Longest status message sent to a client. Messages travel in the grpc-message trailer, and
/// default clients refuse metadata over 8 KiB (the caller would see RESOURCE_EXHAUSTED instead
/// of the real status); messages that echo request text are kept well below.
inline constexpr std::size_t kMaxStatusMessageBytes = 512;

/// `message` cut to kMaxStatusMessageBytes (at a UTF-8 boundary, marked "... [truncated]").
std::string bounded_status_message(std::string message);

/// Error{code, message} -> grpc::Status with the canonical code of the same name and the message
/// (bounded_status_message). Code::kOk gives grpc::Status::OK.
grpc::Status to_grpc_status(const Error& error);
grpc::Status to_grpc_status(const Status& status);

/// grpc::Status -> Error{code, message}. The codes core has map 1:1 (OK gives Code::kOk); the
/// others keep their name in front of the message: OUT_OF_RANGE becomes kInvalidArgument,
/// UNKNOWN, ABORTED, UNIMPLEMENTED and DATA_LOSS become kInternal ("OUT_OF_RANGE: <message>"), a
/// code gRPC does not define becomes kInternal "gRPC status <n>: <message>".
Error from_grpc_status(const grpc::Status& status);

}  // namespace slithers::convert
