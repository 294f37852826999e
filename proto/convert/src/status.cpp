#include "slithers/convert/status.hpp"

#include <fmt/format.h>

#include <string_view>

namespace slithers::convert {

std::string bounded_status_message(std::string message) {
  if (message.size() <= kMaxStatusMessageBytes) return message;
  static constexpr std::string_view kMark = "... [truncated]";
  std::size_t keep = kMaxStatusMessageBytes - kMark.size();
  // Cut at a UTF-8 character boundary (never inside a multi-byte sequence).
  while (keep > 0 && (static_cast<unsigned char>(message[keep]) & 0xC0U) == 0x80U) --keep;
  message.resize(keep);
  message += kMark;
  return message;
}

grpc::Status to_grpc_status(const Error& error) {
  grpc::StatusCode code = grpc::StatusCode::INTERNAL;
  switch (error.code) {
    case Code::kOk: return grpc::Status::OK;
    case Code::kCancelled: code = grpc::StatusCode::CANCELLED; break;
    case Code::kInvalidArgument: code = grpc::StatusCode::INVALID_ARGUMENT; break;
    case Code::kDeadlineExceeded: code = grpc::StatusCode::DEADLINE_EXCEEDED; break;
    case Code::kNotFound: code = grpc::StatusCode::NOT_FOUND; break;
    case Code::kAlreadyExists: code = grpc::StatusCode::ALREADY_EXISTS; break;
    case Code::kPermissionDenied: code = grpc::StatusCode::PERMISSION_DENIED; break;
    case Code::kResourceExhausted: code = grpc::StatusCode::RESOURCE_EXHAUSTED; break;
    case Code::kFailedPrecondition: code = grpc::StatusCode::FAILED_PRECONDITION; break;
    case Code::kInternal: code = grpc::StatusCode::INTERNAL; break;
    case Code::kUnavailable: code = grpc::StatusCode::UNAVAILABLE; break;
    case Code::kUnauthenticated: code = grpc::StatusCode::UNAUTHENTICATED; break;
  }
  return {code, bounded_status_message(error.message)};
}

grpc::Status to_grpc_status(const Status& status) {
  return status.ok() ? grpc::Status::OK : to_grpc_status(status.error());
}

Error from_grpc_status(const grpc::Status& status) {
  const std::string& msg = status.error_message();
  switch (status.error_code()) {
    case grpc::StatusCode::OK: return Error{Code::kOk, msg};
    case grpc::StatusCode::CANCELLED: return Error{Code::kCancelled, msg};
    case grpc::StatusCode::INVALID_ARGUMENT: return Error{Code::kInvalidArgument, msg};
    case grpc::StatusCode::DEADLINE_EXCEEDED: return Error{Code::kDeadlineExceeded, msg};
    case grpc::StatusCode::NOT_FOUND: return Error{Code::kNotFound, msg};
    case grpc::StatusCode::ALREADY_EXISTS: return Error{Code::kAlreadyExists, msg};
    case grpc::StatusCode::PERMISSION_DENIED: return Error{Code::kPermissionDenied, msg};
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return Error{Code::kResourceExhausted, msg};
    case grpc::StatusCode::FAILED_PRECONDITION: return Error{Code::kFailedPrecondition, msg};
    case grpc::StatusCode::INTERNAL: return Error{Code::kInternal, msg};
    case grpc::StatusCode::UNAVAILABLE: return Error{Code::kUnavailable, msg};
    case grpc::StatusCode::UNAUTHENTICATED: return Error{Code::kUnauthenticated, msg};
    case grpc::StatusCode::OUT_OF_RANGE: return Error{Code::kInvalidArgument, "OUT_OF_RANGE: " + msg};
    case grpc::StatusCode::UNKNOWN: return Error{Code::kInternal, "UNKNOWN: " + msg};
    case grpc::StatusCode::ABORTED: return Error{Code::kInternal, "ABORTED: " + msg};
    case grpc::StatusCode::UNIMPLEMENTED: return Error{Code::kInternal, "UNIMPLEMENTED: " + msg};
    case grpc::StatusCode::DATA_LOSS: return Error{Code::kInternal, "DATA_LOSS: " + msg};
    default: break;
  }
  return Error{Code::kInternal, fmt::format("gRPC status {}: {}", static_cast<int>(status.error_code()), msg)};
}

}  // namespace slithers::convert
