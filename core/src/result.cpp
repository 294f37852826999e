#include "slithers/core/result.hpp"

namespace slithers {

const char* code_name(Code code) noexcept {
  // The canonical names (absl::StatusCode / grpc::StatusCode), so logs read the same on both sides.
  switch (code) {
    case Code::kOk: return "OK";
    case Code::kCancelled: return "CANCELLED";
    case Code::kInvalidArgument: return "INVALID_ARGUMENT";
    case Code::kDeadlineExceeded: return "DEADLINE_EXCEEDED";
    case Code::kNotFound: return "NOT_FOUND";
    case Code::kAlreadyExists: return "ALREADY_EXISTS";
    case Code::kPermissionDenied: return "PERMISSION_DENIED";
    case Code::kResourceExhausted: return "RESOURCE_EXHAUSTED";
    case Code::kFailedPrecondition: return "FAILED_PRECONDITION";
    case Code::kInternal: return "INTERNAL";
    case Code::kUnavailable: return "UNAVAILABLE";
    case Code::kUnauthenticated: return "UNAUTHENTICATED";
  }
  return "UNKNOWN";  // a value cast from an int outside the enum
}

Error invalid_field(std::string field, std::string_view what) {
  std::string message;
  message.reserve(field.size() + 2 + what.size());
  message.append(field).append(": ").append(what);
  return Error{Code::kInvalidArgument, std::move(message), std::move(field)};
}

Error within(Error error, std::string_view parent) {
  if (parent.empty()) return error;
  std::string field(parent);
  std::string_view rest = error.message;
  if (!error.field.empty() && rest.starts_with(error.field)) {
    if (error.field.front() != '[') field += '.';
    field += error.field;
    rest.remove_prefix(error.field.size());
  } else {
    field.append(": ").append(rest);
    error.message = std::move(field);
    error.field = std::string(parent);
    return error;
  }
  error.message = field + std::string(rest);
  error.field = std::move(field);
  return error;
}

}  // namespace slithers
