// StepResult's conversion (convert.hpp to_proto / step_from_proto) for the fields a step reports
// why it fell short with: active_bounds, start_outside_bounds, singular_value_ratio.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "slithers/convert/convert.hpp"
#include "slithers/core/optim/step.hpp"

namespace slithers::testing {
namespace {

optim::StepResult short_step() {
  optim::StepResult s;
  s.step = 4;
  s.t = 0.5;
  s.u = Eigen::VectorXd::LinSpaced(8, -0.5, 0.5);
  s.status = optim::StepStatus::kBestEffort;
  s.position_error = 0.02;
  s.active_bounds = {{1, optim::LimitKind::kVelocity, true}};
  s.start_outside = {{0, optim::LimitKind::kVelocity, 0.25}};
  s.singular_value_ratio = 0.0021;
  return s;
}

TEST(StepResultConvert, ReasonsRoundTrip) {
  const optim::StepResult s = short_step();
  const v1::StepResult p = convert::to_proto(s);
  ASSERT_TRUE(p.has_singular_value_ratio());
  EXPECT_EQ(p.singular_value_ratio(), 0.0021);
  const auto back = convert::step_from_proto(p, "step");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->active_bounds, s.active_bounds);
  EXPECT_EQ(back->start_outside, s.start_outside);
  EXPECT_EQ(back->singular_value_ratio, s.singular_value_ratio);
  EXPECT_EQ(back->status, optim::StepStatus::kBestEffort);
}

TEST(StepResultConvert, AConvergedStepHasNoRatio) {
  optim::StepResult s = short_step();
  s.status = optim::StepStatus::kConverged;
  s.singular_value_ratio.reset();
  const v1::StepResult p = convert::to_proto(s);
  EXPECT_FALSE(p.has_singular_value_ratio());
  const auto back = convert::step_from_proto(p, "step");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_FALSE(back->singular_value_ratio.has_value());
}

TEST(StepResultConvert, ARatioOutsideZeroToOneIsInvalidAndNamed) {
  for (const double bad : {-0.1, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    v1::StepResult p = convert::to_proto(short_step());
    p.set_singular_value_ratio(bad);
    const auto back = convert::step_from_proto(p, "step[3]");
    ASSERT_FALSE(back.ok()) << bad;
    EXPECT_EQ(back.error().code, Code::kInvalidArgument);
    EXPECT_NE(back.error().message.find("step[3].singular_value_ratio"), std::string::npos) << back.error().message;
  }
}

}  // namespace
}  // namespace slithers::testing
