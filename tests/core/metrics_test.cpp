// Metrics on synthetic trajectories whose derivatives are known in closed form (q = t^3 has jerk
// 6, u = t^2 has acceleration 2t - h by a backward difference and jerk 2), hand-computed error
// RMSEs, solve-time statistics, bound violations, and the streaming Accumulator against compute().

#include "slithers/core/metrics/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "slithers_test.hpp"

namespace slithers::metrics {
namespace {

using lie::Mat3;
using lie::SE3;
using lie::Vec3;
using model::Interval;
using model::RobotModel;
using optim::StepResult;

constexpr double kPi = 3.14159265358979323846;

/// A hand-built model: a differential-drive (or holonomic) base and two revolute joints. The
/// screws do not matter to the metrics; bounds are set per test.
RobotModel small_model(model::BaseKind kind = model::BaseKind::kDifferentialDrive) {
  RobotModel m;
  m.name = "small";
  m.base_kind = kind;
  if (kind == model::BaseKind::kDifferentialDrive) {
    m.variables = {{"base_omega", {}, {-kPi, kPi}, model::kInf}, {"base_v", {}, {-1.0, 1.0}, 2.0}};
  } else if (kind == model::BaseKind::kHolonomic) {
    m.variables = {{"base_omega", {}, {-kPi, kPi}, model::kInf},
                   {"base_vx", {}, {-2.0, 2.0}, model::kInf},
                   {"base_vy", {}, {-2.0, 2.0}, model::kInf}};
  }
  m.variables.push_back({"j1", {-1.0, 1.0}, {-0.5, 0.5}, 1.0});
  m.variables.push_back({"j2", {}, {}, model::kInf});
  lie::Vec6 s1, s2;
  s1 << 0, 0, 1, 0, 0, 0;
  s2 << 0, 1, 0, 0, 0, 0;
  m.joints = {{model::JointType::kRevolute, s1}, {model::JointType::kRevolute, s2}};
  return m;
}

optim::State rest(const RobotModel& m) { return {SE3(), Eigen::VectorXd::Zero(m.num_variables())}; }

StepResult make_step(int k, double t, const Eigen::VectorXd& u) {
  StepResult s;
  s.step = k;
  s.t = t;
  s.u = u;
  return s;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

/// Every field of two Metrics equal bit for bit (NaN equal to NaN), listing the differences.
::testing::AssertionResult metrics_equal(const Metrics& a, const Metrics& b) {
  std::ostringstream diff;
  const auto check = [&](const char* name, double x, double y) {
    if (!same(x, y)) diff << "\n " << name << ": " << x << " vs " << y;
  };
  const auto check_window = [&](const char* name, const Window& x, const Window& y) {
    if (x.steps != y.steps) diff << "\n " << name << ".steps: " << x.steps << " vs " << y.steps;
    check("rmse_pos", x.position_rmse, y.position_rmse);
    check("rmse_rot", x.rotation_rmse, y.rotation_rmse);
    check("max_pos", x.max_position_error, y.max_position_error);
    check("max_rot", x.max_rotation_error, y.max_rotation_error);
    if (x.variables.size() != y.variables.size()) {
      diff << "\n " << name << ".variables size";
      return;
    }
    for (std::size_t i = 0; i < x.variables.size(); ++i) {
      if (x.variables[i].name != y.variables[i].name) diff << "\n name " << i;
      check("vel", x.variables[i].max_velocity, y.variables[i].max_velocity);
      check("acc", x.variables[i].max_acceleration, y.variables[i].max_acceleration);
      check("jerk", x.variables[i].max_jerk, y.variables[i].max_jerk);
    }
  };
  check_window("whole", a.whole, b.whole);
  check_window("steady", a.steady, b.steady);
  check("steady_start", a.steady_start, b.steady_start);
  check("mean_solve_us", a.mean_solve_us, b.mean_solve_us);
  check("median_solve_us", a.median_solve_us, b.median_solve_us);
  check("p99_solve_us", a.p99_solve_us, b.p99_solve_us);
  check("mean_iterations", a.mean_iterations, b.mean_iterations);
  if (a.converged_steps != b.converged_steps) diff << "\n converged_steps";
  if (a.min_horizon != b.min_horizon || a.max_horizon != b.max_horizon)
    diff << "\n horizon: " << a.min_horizon << ".." << a.max_horizon << " vs " << b.min_horizon << ".."
         << b.max_horizon;
  if (a.bound_violations != b.bound_violations)
    diff << "\n bound_violations: " << a.bound_violations << " vs " << b.bound_violations;
  check("fwd_v", a.max_forward_velocity, b.max_forward_velocity);
  check("fwd_a", a.max_forward_acceleration, b.max_forward_acceleration);
  check("fwd_j", a.max_forward_jerk, b.max_forward_jerk);
  check("tr_v", a.max_translation_velocity, b.max_translation_velocity);
  check("tr_a", a.max_translation_acceleration, b.max_translation_acceleration);
  check("tr_j", a.max_translation_jerk, b.max_translation_jerk);
  check("ang_v", a.max_angular_velocity, b.max_angular_velocity);
  check("ang_a", a.max_angular_acceleration, b.max_angular_acceleration);
  check("ang_j", a.max_angular_jerk, b.max_angular_jerk);
  check("joint_v", a.max_joint_velocity, b.max_joint_velocity);
  check("joint_a", a.max_joint_acceleration, b.max_joint_acceleration);
  check("joint_j", a.max_joint_jerk, b.max_joint_jerk);
  check("steady_joint_j", a.steady_max_joint_jerk, b.steady_max_joint_jerk);
  check("steady_base_j", a.steady_max_base_jerk, b.steady_max_base_jerk);
  if (diff.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "metrics differ:" << diff.str();
}

Metrics streamed(const RobotModel& m, const std::vector<StepResult>& steps, const optim::State& start,
                 double steady_start) {
  Accumulator acc(m, start, steady_start);
  for (const auto& s : steps) acc.add(s);
  return acc.result();
}

// The synthetic trajectory, h = 0.25 (binary: every difference below is exact), t_k = k h, k < 12,
// so T = 2.75 and the steady window (t >= 2) holds k = 8..11.
//   base_omega = -t            : velocity T, acceleration 1, jerk 0
//   base_v     = t^2           : velocity T^2, acceleration (2t - h) -> 2T - h, jerk 2
//   j1         = t^3           : velocity 3t^2 - 3th + h^2, acceleration 6t - 6h, jerk 6
//   j2         = 1 at k = 2    : D1 = +-4, D2 = 16, -32, 16, D3 = -192, 192, -64 (k = 3, 4, 5)
// Pose errors: ee at the origin; goal (0.3, 0.4, 0) and Rz(0.2) before t = 2 (errors 0.5 m and
// 0.2 rad), (0, 0, 0.1) and Rx(0.05) from t = 2 on.
constexpr double kH = 0.25;
constexpr int kN = 12;

std::vector<StepResult> synthetic(const RobotModel& m) {
  std::vector<StepResult> steps;
  for (int k = 0; k < kN; ++k) {
    const double t = k * kH;
    Eigen::VectorXd u(m.num_variables());
    u << -t, t * t, t * t * t, (k == 2 ? 1.0 : 0.0);
    StepResult s = make_step(k, t, u);
    if (t < 2.0) {
      s.world_T_goal = SE3(lie::so3_exp(Vec3(0, 0, 0.2)), Vec3(0.3, 0.4, 0.0));
    } else {
      s.world_T_goal = SE3(lie::so3_exp(Vec3(0.05, 0, 0)), Vec3(0.0, 0.0, 0.1));
    }
    s.solve_time_us = ((k * 5) % kN + 1) * 10.0;  // a permutation of 10, 20, ..., 120
    s.iterations = k;
    s.status = (k == 3 || k == 7) ? optim::StepStatus::kBestEffort : optim::StepStatus::kConverged;
    steps.push_back(s);
  }
  return steps;
}

TEST(MetricsCompute, KnownDerivatives) {
  const RobotModel m = small_model();
  const Metrics r = compute(m, synthetic(m), rest(m));
  const double T = (kN - 1) * kH;
  ASSERT_EQ(r.whole.variables.size(), 4u);
  const auto& omega = r.whole.variables[0];
  const auto& v = r.whole.variables[1];
  const auto& j1 = r.whole.variables[2];
  const auto& j2 = r.whole.variables[3];
  EXPECT_EQ(omega.name, "base_omega");
  EXPECT_EQ(j2.name, "j2");
  EXPECT_DOUBLE_EQ(omega.max_velocity, T);
  EXPECT_DOUBLE_EQ(omega.max_acceleration, 1.0);
  EXPECT_DOUBLE_EQ(omega.max_jerk, 0.0);
  EXPECT_DOUBLE_EQ(v.max_velocity, T * T);
  EXPECT_DOUBLE_EQ(v.max_acceleration, 2.0 * T - kH);
  EXPECT_DOUBLE_EQ(v.max_jerk, 2.0);
  EXPECT_DOUBLE_EQ(j1.max_velocity, 3 * T * T - 3 * T * kH + kH * kH);  // 20.6875
  EXPECT_DOUBLE_EQ(j1.max_acceleration, 6 * T - 6 * kH);                 // 15
  EXPECT_DOUBLE_EQ(j1.max_jerk, 6.0);
  EXPECT_DOUBLE_EQ(j2.max_velocity, 4.0);
  EXPECT_DOUBLE_EQ(j2.max_acceleration, 32.0);
  EXPECT_DOUBLE_EQ(j2.max_jerk, 192.0);
}

TEST(MetricsCompute, SteadyWindowUsesEarlierSamplesAsHistory) {
  const RobotModel m = small_model();
  const auto steps = synthetic(m);
  // steady_start = 2: k = 8..11, j2 is flat there.
  const Metrics r = compute(m, steps, rest(m));
  EXPECT_EQ(r.steady.steps, 4u);
  EXPECT_DOUBLE_EQ(r.steady.variables[2].max_jerk, 6.0);
  EXPECT_DOUBLE_EQ(r.steady.variables[3].max_velocity, 0.0);
  EXPECT_DOUBLE_EQ(r.steady.variables[3].max_jerk, 0.0);
  EXPECT_DOUBLE_EQ(r.steady.variables[1].max_acceleration, 2.0 * 2.75 - kH);
  EXPECT_DOUBLE_EQ(r.steady_max_joint_jerk, 6.0);
  EXPECT_DOUBLE_EQ(r.steady_max_base_jerk, 2.0);
  // steady_start = 1: k = 4..11. At k = 4 j2's differences reach back to the bump at k = 2.
  const Metrics r1 = compute(m, steps, rest(m), 1.0);
  EXPECT_EQ(r1.steady.steps, 8u);
  EXPECT_DOUBLE_EQ(r1.steady.variables[3].max_velocity, 0.0);
  EXPECT_DOUBLE_EQ(r1.steady.variables[3].max_acceleration, 16.0);
  EXPECT_DOUBLE_EQ(r1.steady.variables[3].max_jerk, 192.0);
  EXPECT_DOUBLE_EQ(r1.steady_max_joint_jerk, 192.0);
}

TEST(MetricsCompute, ErrorRmseOnProperDefinitions) {
  const RobotModel m = small_model();
  const Metrics r = compute(m, synthetic(m), rest(m));
  // Euclidean |(0.3, 0.4, 0)| = 0.5 for 8 steps, 0.1 for 4 steps.
  EXPECT_EQ(r.whole.steps, 12u);
  EXPECT_NEAR(r.whole.position_rmse, std::sqrt((8 * 0.25 + 4 * 0.01) / 12.0), 1e-15);
  EXPECT_NEAR(r.whole.max_position_error, 0.5, 1e-15);
  EXPECT_NEAR(r.steady.position_rmse, 0.1, 1e-15);
  EXPECT_NEAR(r.steady.max_position_error, 0.1, 1e-15);
  // Geodesic angles 0.2 and 0.05 rad.
  EXPECT_NEAR(r.whole.rotation_rmse, std::sqrt((8 * 0.04 + 4 * 0.0025) / 12.0), 1e-14);
  EXPECT_NEAR(r.whole.max_rotation_error, 0.2, 1e-14);
  EXPECT_NEAR(r.steady.rotation_rmse, 0.05, 1e-14);
}

TEST(MetricsCompute, RotationErrorIsGeodesicNearPi) {
  // Goal Rz(3.1), reached Rz(-3.1): 0.0832 rad apart on the group (the component difference of
  // the rotation vectors would say 6.2).
  const RobotModel m = small_model();
  StepResult s = make_step(0, 0.0, Eigen::VectorXd::Zero(4));
  s.world_T_goal = SE3(lie::so3_exp(Vec3(0, 0, 3.1)), Vec3::Zero());
  s.world_T_ee = SE3(lie::so3_exp(Vec3(0, 0, -3.1)), Vec3::Zero());
  const Metrics r = compute(m, {s}, rest(m));
  EXPECT_NEAR(r.whole.max_rotation_error, 2.0 * kPi - 6.2, 1e-12);
}

TEST(MetricsCompute, SolveTimeStatistics) {
  const RobotModel m = small_model();
  const Metrics r = compute(m, synthetic(m), rest(m));
  EXPECT_DOUBLE_EQ(r.mean_solve_us, 65.0);
  EXPECT_DOUBLE_EQ(r.median_solve_us, 65.0);  // (60 + 70) / 2
  EXPECT_DOUBLE_EQ(r.p99_solve_us, 120.0);    // nearest rank ceil(0.99 * 12) = 12
  EXPECT_DOUBLE_EQ(r.mean_iterations, 5.5);
  EXPECT_EQ(r.converged_steps, 10u);
  // Odd count and a p99 below the maximum: 1..200 us, median 100.5 of 200, p99 = 198th = 198.
  std::vector<StepResult> many;
  for (int k = 0; k < 200; ++k) {
    StepResult s = make_step(k, k * 0.1, Eigen::VectorXd::Zero(4));
    s.solve_time_us = 200.0 - k;
    many.push_back(s);
  }
  const Metrics r2 = compute(m, many, rest(m));
  EXPECT_DOUBLE_EQ(r2.median_solve_us, 100.5);
  EXPECT_DOUBLE_EQ(r2.p99_solve_us, 198.0);
  many.pop_back();  // 199 samples: 2..200, median 101
  EXPECT_DOUBLE_EQ(compute(m, many, rest(m)).median_solve_us, 101.0);
}

TEST(MetricsCompute, HorizonRangeOfTheSteps) {
  const RobotModel m = small_model();
  EXPECT_EQ(compute(m, {}, rest(m)).max_horizon, 0);
  std::vector<StepResult> steps = synthetic(m);
  EXPECT_EQ(compute(m, steps, rest(m)).min_horizon, 1);  // greedy steps
  EXPECT_EQ(compute(m, steps, rest(m)).max_horizon, 1);
  // A lookahead of 5 shrinking over the last four steps of the path: 5, ..., 5, 4, 3, 2, 1.
  for (std::size_t k = 0; k < steps.size(); ++k)
    steps[k].horizon = static_cast<int>(std::min<std::size_t>(5, steps.size() - k));
  const Metrics r = compute(m, steps, rest(m));
  EXPECT_EQ(r.min_horizon, 1);
  EXPECT_EQ(r.max_horizon, 5);
}

TEST(MetricsCompute, TableOneAggregatesDifferentialDrive) {
  const RobotModel m = small_model();
  const Metrics r = compute(m, synthetic(m), rest(m));
  const double T = 2.75;
  EXPECT_DOUBLE_EQ(r.max_forward_velocity, T * T);
  EXPECT_DOUBLE_EQ(r.max_forward_acceleration, 2 * T - kH);
  EXPECT_DOUBLE_EQ(r.max_forward_jerk, 2.0);
  EXPECT_TRUE(std::isnan(r.max_translation_velocity));  // no base_vy
  EXPECT_TRUE(std::isnan(r.max_translation_acceleration));
  EXPECT_TRUE(std::isnan(r.max_translation_jerk));
  EXPECT_DOUBLE_EQ(r.max_angular_velocity, T);
  EXPECT_DOUBLE_EQ(r.max_angular_acceleration, 1.0);
  EXPECT_DOUBLE_EQ(r.max_angular_jerk, 0.0);
  EXPECT_DOUBLE_EQ(r.max_joint_velocity, 20.6875);  // j1
  EXPECT_DOUBLE_EQ(r.max_joint_acceleration, 32.0);  // j2
  EXPECT_DOUBLE_EQ(r.max_joint_jerk, 192.0);         // j2
}

TEST(MetricsCompute, TableOneAggregatesHolonomic) {
  // base_vx = 2t, base_vy = -t^2 over h = 0.5, 5 steps (T = 2).
  const RobotModel m = small_model(model::BaseKind::kHolonomic);
  std::vector<StepResult> steps;
  for (int k = 0; k < 5; ++k) {
    const double t = 0.5 * k;
    Eigen::VectorXd u(5);
    u << 0.0, 2 * t, -t * t, 0.0, 0.0;
    steps.push_back(make_step(k, t, u));
  }
  const Metrics r = compute(m, steps, rest(m));
  EXPECT_DOUBLE_EQ(r.max_forward_velocity, 4.0);
  EXPECT_DOUBLE_EQ(r.max_forward_acceleration, 2.0);
  EXPECT_DOUBLE_EQ(r.max_forward_jerk, 0.0);
  EXPECT_DOUBLE_EQ(r.max_translation_velocity, 4.0);
  EXPECT_DOUBLE_EQ(r.max_translation_acceleration, 2 * 2.0 - 0.5);
  EXPECT_DOUBLE_EQ(r.max_translation_jerk, 2.0);
  EXPECT_DOUBLE_EQ(r.max_angular_velocity, 0.0);
}

TEST(MetricsCompute, FixedBaseHasNoBaseAggregates) {
  RobotModel m = small_model(model::BaseKind::kFixed);
  std::vector<StepResult> steps;
  for (int k = 0; k < 4; ++k) {
    const double t = k * 1.0;
    Eigen::VectorXd u(2);
    u << 0.1 * t * t * t, 0.0;
    steps.push_back(make_step(k, t, u));
  }
  const Metrics r = compute(m, steps, rest(m));
  EXPECT_TRUE(std::isnan(r.max_forward_velocity));
  EXPECT_TRUE(std::isnan(r.max_angular_jerk));
  EXPECT_TRUE(std::isnan(r.steady_max_base_jerk));
  EXPECT_NEAR(r.max_joint_jerk, 0.6, 1e-12);
}

TEST(MetricsCompute, EmptyTrajectory) {
  const RobotModel m = small_model();
  const Metrics r = compute(m, {}, rest(m));
  EXPECT_EQ(r.whole.steps, 0u);
  EXPECT_EQ(r.steady.steps, 0u);
  EXPECT_EQ(r.whole.position_rmse, 0.0);
  EXPECT_EQ(r.mean_solve_us, 0.0);
  EXPECT_EQ(r.bound_violations, 0u);
  EXPECT_TRUE(metrics_equal(r, streamed(m, {}, rest(m), 2.0)));
}

TEST(MetricsCompute, NonIncreasingTimeGivesNaNNotASilentValue) {
  const RobotModel m = small_model();
  std::vector<StepResult> steps = {make_step(0, 0.0, Eigen::VectorXd::Zero(4)),
                                   make_step(1, 0.0, Eigen::VectorXd::Zero(4))};
  const Metrics r = compute(m, steps, rest(m));
  EXPECT_TRUE(std::isnan(r.whole.variables[2].max_velocity));
  EXPECT_TRUE(std::isnan(r.max_joint_velocity));
}

// ---- bound violations ----------------------------------------------------------------------
// small_model(): base_v in [-1, 1] with |acceleration| <= 2; j1 in [-1, 1], velocity in
// [-0.5, 0.5], |acceleration| <= 1. h = 0.5.

std::size_t violations(const std::vector<std::vector<double>>& rows, const std::vector<double>& start_u = {}) {
  const RobotModel m = small_model();
  optim::State start = rest(m);
  for (std::size_t i = 0; i < start_u.size(); ++i) start.u[static_cast<Eigen::Index>(i)] = start_u[i];
  std::vector<StepResult> steps;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    steps.push_back(make_step(static_cast<int>(k), 0.5 * static_cast<double>(k),
                              Eigen::Map<const Eigen::VectorXd>(rows[k].data(), static_cast<Eigen::Index>(rows[k].size()))));
  }
  const std::size_t batch = compute(m, steps, start).bound_violations;
  EXPECT_EQ(batch, streamed(m, steps, start, 2.0).bound_violations);
  return batch;
}

// j1 ramps up at the velocity bound and stops at the position bound, within every bound.
const std::vector<std::vector<double>> kWithinBounds = {
    {0, 1.0, 0.125, 0}, {0, 1.0, 0.375, 0}, {0, 1.0, 0.625, 0}, {0, 0.5, 0.875, 0}, {0, 0.0, 1.0, 0}, {0, 0.0, 1.0, 0}};

TEST(MetricsBounds, NoneWithinBounds) {
  EXPECT_EQ(violations(kWithinBounds), 0u);
  // base_v 1.0 from rest at step 0 is an acceleration of 2 = the bound (h_0 = t_1 - t_0 = 0.5).
  EXPECT_EQ(violations({{0, 1.0, 0, 0}, {0, 1.0, 0, 0}}), 0u);
}

TEST(MetricsBounds, BaseVelocityAndAcceleration) {
  auto rows = kWithinBounds;
  rows[1][1] = 1.0 + 1e-6;  // velocity interval of a base variable is on u itself
  EXPECT_EQ(violations(rows), 1u);
  rows = kWithinBounds;
  rows[4][1] = -0.6;  // from 0.5: acceleration -2.2 at step 4; back to 0: +1.2 at step 5
  EXPECT_EQ(violations(rows), 1u);
}

TEST(MetricsBounds, StartStateIsTheHistoryOfStepZero) {
  // Moving at base_v = 1 before step 0, then -0.2: acceleration -2.4 at step 0.
  EXPECT_EQ(violations({{0, -0.2, 0, 0}, {0, -0.2, 0, 0}}, {0, 1.0, 0, 0}), 1u);
  EXPECT_EQ(violations({{0, 0.5, 0, 0}, {0, 0.5, 0, 0}}, {0, 1.0, 0, 0}), 0u);
  // j1 held at 0.9: fine from a start at 0.9, but from 0 it jumps: velocity 1.8 and acceleration
  // 3.6 at step 0, acceleration -3.6 at step 1.
  EXPECT_EQ(violations({{0, 0, 0.9, 0}, {0, 0, 0.9, 0}}, {0, 0, 0.9, 0}), 0u);
  EXPECT_EQ(violations({{0, 0, 0.9, 0}, {0, 0, 0.9, 0}}), 2u);
}

TEST(MetricsBounds, JointPositionVelocityAcceleration) {
  auto rows = kWithinBounds;
  rows[4][2] = 1.0 + 1e-8;  // position only (velocity 0.25, accelerations tiny)
  EXPECT_EQ(violations(rows), 1u);
  rows[4][2] = 1.0 + 1e-10;  // within the 1e-9 tolerance
  EXPECT_EQ(violations(rows), 0u);
  rows = kWithinBounds;
  rows[2][2] = 0.6251;  // velocity 0.5002 at step 2 only
  EXPECT_EQ(violations(rows), 1u);
  rows = kWithinBounds;
  rows[3][2] = 0.5;  // velocity 0.5 -> -0.25: acceleration -1.5 at step 3
  rows[4][2] = 0.5;  // -0.25 -> 0: acceleration 0.5
  rows[5][2] = 0.5;
  EXPECT_EQ(violations(rows), 1u);
}

TEST(MetricsBounds, NonFiniteOrMissingValuesCount) {
  auto rows = kWithinBounds;
  rows[2][3] = std::nan("");  // j2 is unbounded, but NaN is never within bounds
  EXPECT_EQ(violations(rows), 1u);
  rows = kWithinBounds;
  rows[3].pop_back();  // u of the wrong size
  EXPECT_EQ(violations(rows), 1u);
}

TEST(MetricsBounds, SingleStepChecksIntervalsOnly) {
  // No duration for a lone step: j1 = 0.9 from rest would break the rate bounds, not the interval.
  EXPECT_EQ(violations({{0, 0, 0.9, 0}}), 0u);
  EXPECT_EQ(violations({{0, 0, 1.5, 0}}), 1u);
}

// ---- Accumulator ---------------------------------------------------------------------------

TEST(MetricsAccumulator, SameAsComputeOnSyntheticTrajectory) {
  const RobotModel m = small_model();
  const auto steps = synthetic(m);
  for (double steady_start : {2.0, 1.0, 0.0, 100.0}) {
    EXPECT_TRUE(metrics_equal(compute(m, steps, rest(m), steady_start), streamed(m, steps, rest(m), steady_start)))
        << "steady_start " << steady_start;
  }
}

TEST(MetricsAccumulator, SameAsComputeOnRandomTrajectoriesAndEveryPrefix) {
  std::mt19937 rng{slithers::testing::kSeed};
  SCOPED_TRACE(::testing::Message() << "seed " << slithers::testing::kSeed);
  std::uniform_real_distribution<double> U(-1.2, 1.2);
  std::uniform_real_distribution<double> dt(0.05, 0.2);
  for (auto kind : {model::BaseKind::kDifferentialDrive, model::BaseKind::kHolonomic, model::BaseKind::kFixed}) {
    const RobotModel m = small_model(kind);
    optim::State start = rest(m);
    for (Eigen::Index i = 0; i < start.u.size(); ++i) start.u[i] = 0.3 * U(rng);
    std::vector<StepResult> steps;
    double t = 0.0;
    Accumulator acc(m, start, 1.0);
    EXPECT_TRUE(metrics_equal(compute(m, steps, start, 1.0), acc.result()));
    for (int k = 0; k < 40; ++k) {
      Eigen::VectorXd u(m.num_variables());
      for (Eigen::Index i = 0; i < u.size(); ++i) u[i] = U(rng);
      StepResult s = make_step(k, t, u);
      s.world_T_goal = slithers::testing::random_pose(rng);
      s.world_T_ee = slithers::testing::random_pose(rng);
      s.solve_time_us = 100.0 * dt(rng);
      s.iterations = k % 7;
      s.status = k % 3 == 0 ? optim::StepStatus::kMaxIterations : optim::StepStatus::kConverged;
      steps.push_back(s);
      acc.add(s);
      EXPECT_TRUE(metrics_equal(compute(m, steps, start, 1.0), acc.result())) << "after step " << k;
      t += dt(rng);
    }
    EXPECT_GT(compute(m, steps, start, 1.0).bound_violations, 0u);  // random values break bounds
  }
}

// ---- the golden Table I file (read by the paper-reproduction tool) -------------------------

namespace golden {

std::vector<std::vector<std::string>> read_rows(const std::string& file, std::vector<std::string>& header) {
  std::ifstream in(file);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    if (line.back() == ',') f.emplace_back();
    if (header.empty()) {
      header = f;
    } else {
      rows.push_back(f);
    }
  }
  return rows;
}

TEST(MetricsGolden, TableOneFileIsWellFormed) {
  const std::string file = slithers::testing::source_dir() + "/tests/golden/data/table1.csv";
  std::ifstream probe(file);
  ASSERT_TRUE(probe.good()) << file;
  std::string first;
  std::getline(probe, first);
  EXPECT_EQ(first.rfind("# Source:", 0), 0u) << "the first line names the source";
  EXPECT_NE(first.find("Table I"), std::string::npos);

  std::vector<std::string> header;
  const auto rows = read_rows(file, header);
  const std::vector<std::string> expected_header = {
      "metric", "label", "unit", "husky_ur5e_vertical_helix", "husky_ur5e_sine", "husky_ur5e_horizontal_helix",
      "holonomic_ur5e_vertical_helix", "holonomic_ur5e_sine", "holonomic_ur5e_horizontal_helix"};
  EXPECT_EQ(header, expected_header);
  ASSERT_EQ(rows.size(), 15u);
  for (const auto& r : rows) {
    ASSERT_EQ(r.size(), 9u) << r[0];
    const bool translation = r[0].find("translation") != std::string::npos;
    for (std::size_t c = 3; c < 9; ++c) {
      if (translation && c < 6) {
        EXPECT_TRUE(r[c].empty()) << r[0] << " column " << c << ": the differential drive has no base_vy";
        continue;
      }
      std::size_t used = 0;
      const double v = std::stod(r[c], &used);
      EXPECT_EQ(used, r[c].size()) << r[0];
      EXPECT_GT(v, 0.0) << r[0];
    }
  }
  EXPECT_EQ(rows[0][0], "position_rmse");
  EXPECT_EQ(rows[0][3], "0.0415");
  EXPECT_EQ(rows[1][7], "0.2841");  // H-sine rotation RMSE (a sign flip of a rotation vector, PAPER.md)
  EXPECT_EQ(rows[14][0], "max_joint_jerk");
}

TEST(MetricsGolden, TableOneFileMatchesPaperMd) {
  // Cross-check every cell against the table in docs/reference/PAPER.md (part of the repository).
  std::ifstream md(slithers::testing::paper_md());
  ASSERT_TRUE(md.good()) << "cannot read " << slithers::testing::paper_md();
  std::string line;
  bool in_table = false;
  std::vector<std::vector<std::string>> md_rows;
  while (std::getline(md, line)) {
    if (line.rfind("## Table I", 0) == 0) in_table = true;
    if (!in_table || line.rfind("| ", 0) != 0 || line.rfind("| metric", 0) == 0) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line.substr(1));
    std::string cell;
    while (std::getline(ss, cell, '|')) {
      const auto b = cell.find_first_not_of(' ');
      const auto e = cell.find_last_not_of(' ');
      cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
    }
    md_rows.push_back(cells);
  }
  std::vector<std::string> header;
  const auto rows = read_rows(slithers::testing::source_dir() + "/tests/golden/data/table1.csv", header);
  ASSERT_EQ(md_rows.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_GE(md_rows[i].size(), 7u);
    EXPECT_EQ(md_rows[i][0].rfind(rows[i][1], 0), 0u) << md_rows[i][0] << " vs " << rows[i][1];
    for (std::size_t c = 0; c < 6; ++c) {
      const std::string& m = md_rows[i][c + 1];
      EXPECT_EQ(m == "\xE2\x80\x93" ? "" : m, rows[i][c + 3]) << rows[i][0] << " case " << c;  // U+2013 dash
    }
  }
}

}  // namespace golden

}  // namespace
}  // namespace slithers::metrics
