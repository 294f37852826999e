// The one code mapping (convert/status.hpp): core -> gRPC keeps the code of the same name and
// bounds the message; gRPC -> core keeps the codes core has and names the others in the message.
#include "slithers/convert/status.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace slithers::testing {
namespace {

using grpc::StatusCode;

/// Every core code with its gRPC counterpart.
const std::vector<std::pair<Code, StatusCode>>& same_named_codes() {
  static const std::vector<std::pair<Code, StatusCode>> codes = {
      {Code::kCancelled, StatusCode::CANCELLED},
      {Code::kInvalidArgument, StatusCode::INVALID_ARGUMENT},
      {Code::kDeadlineExceeded, StatusCode::DEADLINE_EXCEEDED},
      {Code::kNotFound, StatusCode::NOT_FOUND},
      {Code::kAlreadyExists, StatusCode::ALREADY_EXISTS},
      {Code::kPermissionDenied, StatusCode::PERMISSION_DENIED},
      {Code::kResourceExhausted, StatusCode::RESOURCE_EXHAUSTED},
      {Code::kFailedPrecondition, StatusCode::FAILED_PRECONDITION},
      {Code::kInternal, StatusCode::INTERNAL},
      {Code::kUnavailable, StatusCode::UNAVAILABLE},
      {Code::kUnauthenticated, StatusCode::UNAUTHENTICATED}};
  return codes;
}

TEST(StatusMapping, CoreCodesMapToTheGrpcCodeOfTheSameNameAndBack) {
  for (const auto& [core, grpc_code] : same_named_codes()) {
    const grpc::Status s = convert::to_grpc_status(Error{core, "field: expected 1, got 2"});
    EXPECT_EQ(s.error_code(), grpc_code) << code_name(core);
    EXPECT_EQ(s.error_message(), "field: expected 1, got 2");
    const Error back = convert::from_grpc_status(s);
    EXPECT_EQ(back.code, core) << code_name(core);
    EXPECT_EQ(back.message, "field: expected 1, got 2");
  }
}

TEST(StatusMapping, OkIsOkBothWays) {
  EXPECT_TRUE(convert::to_grpc_status(Status::Ok()).ok());
  EXPECT_TRUE(convert::to_grpc_status(Error{Code::kOk, "ignored"}).ok());
  EXPECT_EQ(convert::from_grpc_status(grpc::Status::OK).code, Code::kOk);
  const grpc::Status failed = convert::to_grpc_status(Status(Error{Code::kNotFound, "robot_name: 'x' not hosted"}));
  EXPECT_EQ(failed.error_code(), StatusCode::NOT_FOUND);
  EXPECT_EQ(failed.error_message(), "robot_name: 'x' not hosted");
}

TEST(StatusMapping, GrpcCodesCoreLacksKeepTheirNameInTheMessage) {
  const std::vector<std::pair<StatusCode, std::pair<Code, const char*>>> cases = {
      {StatusCode::OUT_OF_RANGE, {Code::kInvalidArgument, "OUT_OF_RANGE: m"}},
      {StatusCode::UNKNOWN, {Code::kInternal, "UNKNOWN: m"}},
      {StatusCode::ABORTED, {Code::kInternal, "ABORTED: m"}},
      {StatusCode::UNIMPLEMENTED, {Code::kInternal, "UNIMPLEMENTED: m"}},
      {StatusCode::DATA_LOSS, {Code::kInternal, "DATA_LOSS: m"}},
      {static_cast<StatusCode>(20), {Code::kInternal, "gRPC status 20: m"}}};
  for (const auto& [grpc_code, expected] : cases) {
    const Error e = convert::from_grpc_status(grpc::Status(grpc_code, "m"));
    EXPECT_EQ(e.code, expected.first) << expected.second;
    EXPECT_EQ(e.message, expected.second);
  }
}

TEST(StatusMapping, LongMessagesAreBoundedAndMarked) {
  const grpc::Status s = convert::to_grpc_status(invalid_argument(std::string(100000, 'x')));
  EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message().size(), convert::kMaxStatusMessageBytes);
  EXPECT_EQ(s.error_message().substr(s.error_message().size() - 15), "... [truncated]");
  const std::string exact(convert::kMaxStatusMessageBytes, 'y');
  EXPECT_EQ(convert::bounded_status_message(exact), exact) << "at the limit: kept whole";
  EXPECT_EQ(convert::bounded_status_message("short"), "short");
}

TEST(StatusMapping, BoundedMessageCutsAtACharacterBoundary) {
  // The cut (kMaxStatusMessageBytes minus the mark) falls inside the run of two-byte characters.
  const std::string text = std::string(490, 'a') + "\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9";
  const std::string cut = convert::bounded_status_message(text + std::string(100, 'b'));
  EXPECT_LE(cut.size(), convert::kMaxStatusMessageBytes);
  const std::string body = cut.substr(0, cut.find("... [truncated]"));
  ASSERT_FALSE(body.empty());
  EXPECT_NE(static_cast<unsigned char>(body.back()) & 0xC0U, 0xC0U) << "cut after a lead byte";
  // Every byte kept is a whole character: the cut is before a lead byte, never after one.
  ASSERT_GT(body.size(), 490U);
  EXPECT_EQ(body.substr(0, 490), std::string(490, 'a'));
  EXPECT_EQ((body.size() - 490) % 2, 0U) << "two-byte characters kept whole";
}

}  // namespace
}  // namespace slithers::testing
