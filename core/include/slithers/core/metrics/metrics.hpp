#pragma once
/// @file metrics.hpp
/// Every row of the paper's Table I, on proper definitions (PAPER.md "Proper definitions"):
///  - position error  = ||t_goal - t_ee|| (m), Euclidean; RMSE over steps
///  - rotation error  = ||Log(R_goal^T R_ee)|| (rad), geodesic; RMSE over steps
///  - derivatives by plain backward finite differences over the solved steps, with the step's own
///    duration h_k = t_k - t_{k-1} (uniform dt for generated paths):
///      joints (positions q):   vel = Dq/h, acc = D^2 q/h^2, jerk = D^3 q/h^3
///      base (velocities u):    vel = u,    acc = Du/h,      jerk = D^2 u/h^2
///    where D is the backward difference; the first differences start at the first solved step
///    (the start state is not a sample). Maxima are of absolute values.
/// Steady state: the same over steps with t >= steady_start (default kDefaultSteadyStart = 2 s,
/// after the transient); a steady-state derivative uses samples before steady_start as its history.

#include <memory>
#include <string>
#include <vector>

#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/step.hpp"

namespace slithers::metrics {

/// Start (s) of the steady-state window where nothing else sets one: the paper's transient is
/// over by t = 2 s.
inline constexpr double kDefaultSteadyStart = 2.0;

struct VariableStats {
  std::string name;
  double max_velocity = 0.0;      ///< |u| for base variables, |dq/dt| for joints
  double max_acceleration = 0.0;
  double max_jerk = 0.0;
};

struct Window {
  std::size_t steps = 0;
  double position_rmse = 0.0;       ///< m
  double rotation_rmse = 0.0;       ///< rad
  double max_position_error = 0.0;  ///< m
  double max_rotation_error = 0.0;  ///< rad
  std::vector<VariableStats> variables;  ///< in model order
};

struct Metrics {
  Window whole;
  Window steady;              ///< t >= steady_start
  double steady_start = kDefaultSteadyStart;  ///< s
  double mean_solve_us = 0.0;
  double median_solve_us = 0.0;
  double p99_solve_us = 0.0;
  double mean_iterations = 0.0;
  std::size_t converged_steps = 0;
  /// Steps of the steady window whose status is not converged: a run with any is not "ok".
  std::size_t steady_unconverged_steps = 0;
  /// Steps at which some variable is outside its position/velocity/acceleration bounds by more
  /// than 1e-9 (relative to the bound's scale), with the start state as the history of step 0.
  std::size_t bound_violations = 0;
  /// Fewest and most goals a step optimised together (StepResult::horizon): the lookahead where
  /// that many goals were known, fewer near the end of a path; 1 for greedy steps, 0 if no steps.
  int min_horizon = 0, max_horizon = 0;

  // Table I aggregates of `whole` (NaN where the model has no such variable):
  double max_forward_velocity = 0.0, max_forward_acceleration = 0.0, max_forward_jerk = 0.0;
  double max_translation_velocity = 0.0, max_translation_acceleration = 0.0, max_translation_jerk = 0.0;
  double max_angular_velocity = 0.0, max_angular_acceleration = 0.0, max_angular_jerk = 0.0;
  double max_joint_velocity = 0.0, max_joint_acceleration = 0.0, max_joint_jerk = 0.0;
  /// Largest jerk over the steady window: arm joints, base variables.
  double steady_max_joint_jerk = 0.0, steady_max_base_jerk = 0.0;
};

/// Metrics of a solved trajectory. `start` is the state before step 0 (for bound checks).
Metrics compute(const model::RobotModel& model, const std::vector<optim::StepResult>& steps,
                const optim::State& start, double steady_start = kDefaultSteadyStart);

/// Incremental form for streams: add steps one at a time, read the metrics at the end, without
/// keeping the whole trajectory (keeps the last 3 samples and the solve times).
class Accumulator {
 public:
  Accumulator(const model::RobotModel& model, const optim::State& start, double steady_start = kDefaultSteadyStart);
  void add(const optim::StepResult& step);
  Metrics result() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace slithers::metrics
