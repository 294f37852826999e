// Error field paths: invalid_field() and within(), the structural prefixing every layer uses to
// place a callee's error inside its own input.
#include <gtest/gtest.h>

#include "slithers/core/result.hpp"

namespace slithers {
namespace {

TEST(ErrorField, InvalidFieldNamesTheField) {
  const Error e = invalid_field("lambda_v", "expected 8 values, got 7");
  EXPECT_EQ(e.code, Code::kInvalidArgument);
  EXPECT_EQ(e.field, "lambda_v");
  EXPECT_EQ(e.message, "lambda_v: expected 8 values, got 7");
}

TEST(ErrorField, WithinJoinsMembersWithADotAndIndicesWithout) {
  const Error member = within(invalid_field("lambda_v[3]", "must be finite"), "options");
  EXPECT_EQ(member.field, "options.lambda_v[3]");
  EXPECT_EQ(member.message, "options.lambda_v[3]: must be finite");
  const Error index = within(invalid_field("[2].t", "must be finite"), "path.poses");
  EXPECT_EQ(index.field, "path.poses[2].t");
  EXPECT_EQ(index.message, "path.poses[2].t: must be finite");
  // Nested: each caller adds its own level.
  const Error nested = within(within(invalid_field("u[1]", "must be finite"), "start"), "request");
  EXPECT_EQ(nested.message, "request.start.u[1]: must be finite");
}

TEST(ErrorField, TextAfterTheFieldIsKept) {
  // "posture[3] (wrist_2): ...": the variable's name follows the path, not a ": ".
  const Error e{Code::kInvalidArgument, "posture[3] (wrist_2): must be within [0, 1]", "posture[3]"};
  EXPECT_EQ(within(e, "options").message, "options.posture[3] (wrist_2): must be within [0, 1]");
}

TEST(ErrorField, AnErrorAboutNoFieldBecomesOneAboutTheParent) {
  const Error e = within(invalid_argument("must contain at least one pose"), "path");
  EXPECT_EQ(e.field, "path");
  EXPECT_EQ(e.message, "path: must contain at least one pose");
}

TEST(ErrorField, KeepsTheCodeAndAnEmptyParentChangesNothing) {
  const Error e{Code::kResourceExhausted, "duration: too many samples", "duration"};
  EXPECT_EQ(within(e, "path.generator").code, Code::kResourceExhausted);
  EXPECT_EQ(within(e, "").message, e.message);
  EXPECT_EQ(within(e, "").field, e.field);
}

TEST(ErrorField, AMessageThatDoesNotStartWithItsFieldIsPlacedWhole) {
  // A field that the message does not start with is not trusted for rewriting.
  const Error e{Code::kInvalidArgument, "something else: bad", "lambda_v"};
  const Error w = within(e, "options");
  EXPECT_EQ(w.message, "options: something else: bad");
  EXPECT_EQ(w.field, "options");
}

}  // namespace
}  // namespace slithers
