// Unit tests of the CLI's helpers: flag-list parsers, JSON syntax locations, the progress bar,
// the exit-code mapping.
#include <gtest/gtest.h>

#include <sstream>

#include "cli_common.hpp"
#include "json_syntax.hpp"
#include "plan_output.hpp"
#include "progress.hpp"

namespace slithers::cli {
namespace {

TEST(ParseListTest, AcceptsCommasAndSpaces) {
  auto v = parse_list("1, 2.5 -3e-2,4", "--x");
  ASSERT_TRUE(v.ok()) << v.error().message;
  EXPECT_EQ(*v, (std::vector<double>{1.0, 2.5, -0.03, 4.0}));
}

TEST(ParseListTest, RejectsGarbageNamingTheFlag) {
  auto v = parse_list("1,two", "--lambda-v");
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.error().code, Code::kInvalidArgument);
  EXPECT_NE(v.error().message.find("--lambda-v"), std::string::npos);
  EXPECT_NE(v.error().message.find("'two'"), std::string::npos);
  EXPECT_FALSE(parse_list("", "--x").ok());
  EXPECT_FALSE(parse_list("inf", "--x").ok());
  EXPECT_FALSE(parse_list("nan", "--x").ok());
}

TEST(ParseWeightsTest, OneValueIsBroadcast) {
  auto v = parse_weights("2", "--w", 4, "one per variable");
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v->size(), 4);
  EXPECT_EQ((*v)[3], 2.0);
  auto w = parse_weights("1,2,3", "--w", 4, "one per variable");
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error().message.find("expected 1 or 4 values"), std::string::npos) << w.error().message;
  EXPECT_NE(w.error().message.find("got 3"), std::string::npos) << w.error().message;
}

TEST(ParseIntervalsTest, PairsAndSymmetricBounds) {
  auto v = parse_intervals("-1:2, 0.5", "--base-limits");
  ASSERT_TRUE(v.ok()) << v.error().message;
  ASSERT_EQ(v->size(), 2u);
  EXPECT_EQ((*v)[0].lower, -1.0);
  EXPECT_EQ((*v)[0].upper, 2.0);
  EXPECT_EQ((*v)[1].lower, -0.5);
  EXPECT_EQ((*v)[1].upper, 0.5);
  EXPECT_FALSE(parse_intervals("2:1", "--base-limits").ok());
  EXPECT_FALSE(parse_intervals("-1", "--base-limits").ok());
  EXPECT_FALSE(parse_intervals("a:b", "--base-limits").ok());
}

TEST(CountedListTest, ExactCountOrAMessageSayingWhatFor) {
  auto u = parse_list("1,2,3", "--start-u", 3, "(one per variable of r)");
  ASSERT_TRUE(u.ok()) << u.error().message;
  EXPECT_EQ(u->size(), 3u);
  auto short_u = parse_list("1,2", "--start-u", 3, "(one per variable of r)");
  ASSERT_FALSE(short_u.ok());
  EXPECT_EQ(short_u.error().message, "--start-u: expected 3 values (one per variable of r), got 2");
  auto iv = parse_intervals("1,1", "--base-limits", 3, "for a holonomic base");
  ASSERT_FALSE(iv.ok());
  EXPECT_EQ(iv.error().message, "--base-limits: expected 3 intervals for a holonomic base, got 2");
  // A syntax error wins over the count.
  auto bad = parse_intervals("1,x", "--base-limits", 3, "for a holonomic base");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("'x' is not a number"), std::string::npos) << bad.error().message;
}

TEST(JsonSyntaxTest, WellFormedJsonHasNoError) {
  EXPECT_FALSE(json_syntax_error(R"({"a": [1, -2.5e3, true, null, {"b": "x\"\u00e9"}], "c": {}})").has_value());
  EXPECT_FALSE(json_syntax_error("  [ ]  \n").has_value());
}

TEST(JsonSyntaxTest, ErrorsGiveLineAndColumn) {
  auto e = json_syntax_error("{\n  \"name\": \"x\",\n  \"base_kind\": \n}\n");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->line, 4u);
  EXPECT_EQ(e->column, 1u);
  EXPECT_NE(e->message.find("expected a value"), std::string::npos) << e->message;

  auto comma = json_syntax_error("{\n  \"a\": 1\n  \"b\": 2\n}");  // missing comma
  ASSERT_TRUE(comma.has_value());
  EXPECT_EQ(comma->line, 3u);
  EXPECT_EQ(comma->column, 3u);

  auto trailing = json_syntax_error("{\"a\": [1, 2,]}");
  ASSERT_TRUE(trailing.has_value());
  EXPECT_EQ(trailing->line, 1u);
  EXPECT_EQ(trailing->column, 13u);

  auto unterminated = json_syntax_error("{\"a\": \"abc");
  ASSERT_TRUE(unterminated.has_value());
  EXPECT_NE(unterminated->message.find("unterminated"), std::string::npos);
  EXPECT_TRUE(json_syntax_error("{\"a\": 01}").has_value());
  EXPECT_TRUE(json_syntax_error("{} {}").has_value());
  EXPECT_TRUE(json_syntax_error("").has_value());
  EXPECT_TRUE(json_syntax_error(std::string(10000, '[')).has_value());  // too deep, no stack overflow
}

TEST(ProgressBarTest, FillsProportionally) {
  EXPECT_EQ(progress_bar(0, 10, 10), "[----------]");
  EXPECT_EQ(progress_bar(5, 10, 10), "[#####-----]");
  EXPECT_EQ(progress_bar(10, 10, 10), "[##########]");
  EXPECT_EQ(progress_bar(20, 10, 4), "[####]");
  EXPECT_EQ(progress_bar(3, 0, 4), "[----]");
}

TEST(PlanProgressTest, PlainLinesWhenNotATerminal) {
  std::ostringstream out;
  PlanProgress p(out, 2, /*tty=*/false, /*quiet=*/false);
  optim::StepResult s;
  s.step = 0;
  s.t = 0.0;
  s.position_error = 1e-3;
  p.step(s, "r1");
  p.restart(2, "UNAVAILABLE: gone");
  p.step(s, "r2");
  p.finish();
  const std::string text = out.str();
  EXPECT_NE(text.find("step 1/2"), std::string::npos) << text;
  EXPECT_NE(text.find("restarting the plan (attempt 2)"), std::string::npos) << text;
  EXPECT_EQ(text.find('\r'), std::string::npos) << "no carriage returns in plain mode";
}

TEST(StepReasonsTest, NoBoundActiveSaysNearASingularityBelowTheRatio) {
  const auto m = model::husky_ur5e();
  optim::StepResult s;
  s.status = optim::StepStatus::kBestEffort;
  EXPECT_EQ(StepReasons::reason(s, m), "out of reach (no bound active)");
  s.singular_value_ratio = 0.5 * optim::kNearSingularRatio;
  EXPECT_EQ(StepReasons::reason(s, m), "near a singularity (no bound active)");
  s.singular_value_ratio = 2.0 * optim::kNearSingularRatio;
  EXPECT_EQ(StepReasons::reason(s, m), "out of reach (no bound active)");
  s.active_bounds = {{0, optim::LimitKind::kVelocity, true}};
  EXPECT_EQ(StepReasons::reason(s, m), "at bounds: base_omega:velocity:upper");
  s.status = optim::StepStatus::kConverged;
  EXPECT_EQ(StepReasons::reason(s, m), "");
}

TEST(ExitCodeTest, EveryCodeHasItsExitCode) {
  EXPECT_EQ(exit_code_for(Code::kUnavailable), kExitUnreachable);
  EXPECT_EQ(exit_code_for(Code::kNotFound), kExitNotFound);
  EXPECT_EQ(exit_code_for(Code::kInvalidArgument), kExitRejected);
  EXPECT_EQ(exit_code_for(Code::kFailedPrecondition), kExitRejected);
  EXPECT_EQ(exit_code_for(Code::kResourceExhausted), kExitRejected);
  EXPECT_EQ(exit_code_for(Code::kDeadlineExceeded), kExitTimeout);
  EXPECT_EQ(exit_code_for(Code::kInternal), kExitServerError);
}

}  // namespace
}  // namespace slithers::cli
