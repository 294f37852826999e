#include "slithers/server/status.hpp"

namespace slithers::server {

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

}  // namespace slithers::server
