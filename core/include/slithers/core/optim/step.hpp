#pragma once
/// @file step.hpp
/// The data of the step loop: the robot's state between steps and what one step reports. Below
/// the planner (planner.hpp), the metrics and the trajectory CSV, which all use them.

#include <Eigen/Core>
#include <optional>
#include <string_view>
#include <vector>

#include "slithers/core/lie/se3.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/result.hpp"

namespace slithers::optim {

/// The robot's state between steps.
struct State {
  lie::SE3 world_T_base;
  Eigen::VectorXd u;  ///< all variables (base velocities, joint positions), num_variables
};
/// At rest at the origin: every variable zero, base at the world origin (PAPER.md).
State zero_state(const model::RobotModel& model);
/// Checks sizes, finiteness and that the base rotation is orthonormal; errors name the field
/// relative to the state ("u[3]", "base_pose"; Error::field). A state outside the variables' position/velocity bounds is valid: a measured state
/// is noisy, and a robot at its velocity bound reads slightly beyond it. The planner moves back
/// inside as fast as the rate bounds allow (its per-step box, StepPlanner) and flags the step (StepResult::start_outside).
/// A magnitude above kMaxStateMagnitude (base translation or any variable) is not noise but a
/// units or encoding error, and would overflow the plan (a base turn rate of 6e197 rad/s
/// integrates to a non-finite pose): it is rejected.
Status validate(const State& state, const model::RobotModel& model);
/// Largest |value| validate() accepts in a state (m, rad, m/s, rad/s).
inline constexpr double kMaxStateMagnitude = 1e6;

enum class StepStatus {
  kConverged,      ///< pose error within tolerance
  kBestEffort,     ///< goal not reachable within this step's bounds: best exact-penalty trade-off
  kMaxIterations,  ///< iteration cap reached before convergence
  kFailed,         ///< the solver failed (NaN, NLopt error): the previous u, clamped into this step's box
};
std::string_view to_string(StepStatus s) noexcept;

/// Which limit of a variable: its position bounds (joints), its velocity bounds (base variables:
/// the variable itself; joints: dq/dt) or its acceleration bound.
enum class LimitKind { kPosition, kVelocity, kAcceleration };
std::string_view to_string(LimitKind k) noexcept;  ///< "position", "velocity", "acceleration"
Result<LimitKind> parse_limit_kind(std::string_view text);

/// A variable whose solved value ended at a side of this step's box, and which limit made that
/// side (kAcceleration for a joint also where its braking side made it: planner.hpp "Per-step
/// box"). For a step that did not converge this says why: a goal out of reach within this step's
/// speed limits (start transient, a jump, a base that fell behind) has velocity or acceleration
/// bounds active; a goal outside the robot's workspace has none (or only position bounds).
struct ActiveBound {
  int variable = 0;  ///< index in the model's variables
  LimitKind kind = LimitKind::kVelocity;
  bool upper = false;  ///< true: the upper side, false: the lower
  bool operator==(const ActiveBound&) const = default;
};

/// A variable of the state a step started from (the start state, or a measured state in closed
/// loop) that was outside its own position/velocity bounds, by `amount` (variable units; > 0:
/// above the upper bound, < 0: below the lower).
struct StateExcess {
  int variable = 0;
  LimitKind kind = LimitKind::kVelocity;  ///< kPosition (joints) or kVelocity (base variables)
  double amount = 0.0;
  bool operator==(const StateExcess&) const = default;
};

/// The variables of `state` outside their position/velocity bounds by more than 1e-9 relative.
std::vector<StateExcess> state_excess(const State& state, const model::RobotModel& model);

struct StepResult {
  int step = 0;                  ///< 0-based index in the path
  double t = 0.0;                ///< path time of the goal (s)
  Eigen::VectorXd u;             ///< solved variables
  lie::SE3 world_T_base;         ///< mobile base after the step
  lie::SE3 world_T_ee;           ///< reached end-effector pose
  lie::SE3 world_T_goal;         ///< the goal of this step
  double position_error = 0.0;   ///< ||t_goal - t_ee|| (m)
  double rotation_error = 0.0;   ///< ||Log(R_goal^T R_ee)|| (rad)
  int iterations = 0;
  StepStatus status = StepStatus::kConverged;
  double solve_time_us = 0.0;    ///< wall time of the solve (us)
  /// Steps optimised together for this one (PlannerOptions::lookahead, shorter near the end of
  /// the known goals); 1 for a greedy step.
  int horizon = 1;
  /// Variables that ended at a side of this step's box (in variable order); empty when none.
  std::vector<ActiveBound> active_bounds;
  /// The state this step started from was outside its bounds (measured noise, or a start state
  /// given so): which variables and by how much. Empty when it was inside.
  std::vector<StateExcess> start_outside;
  /// A step that did not converge: the smallest singular value of the pose error's Jacobian in
  /// the step's variables (diag(lambda_e) J, J the end effector's body Jacobian in the base
  /// velocities and joints at the solution) over its largest. Near a singular configuration
  /// (below ~0.03) the goal needs a large motion in the few directions that move the end
  /// effector there, and the exact penalty prefers a residual to it: the reason of a step short
  /// of its goal with no bound of its box active (active_bounds empty; kNearSingularRatio).
  /// Empty for a converged step.
  std::optional<double> singular_value_ratio;
};

/// Below this StepResult::singular_value_ratio a step is near a singular configuration (the reason
/// of a step short of its goal with no bound active). Measured (tests/bench/core/step_stats
/// random, 60 random arms, default solver): all 100 such steps after the first second at most
/// 0.020, 99 below 0.01; a quarter of the converged steps are below it too (a singularity the
/// goal does not need to leave).
inline constexpr double kNearSingularRatio = 0.03;

/// A step that did not converge, with no bound of its box active, ended near a singular
/// configuration (its singular_value_ratio below kNearSingularRatio).
inline bool near_singularity(const StepResult& step) {
  return step.active_bounds.empty() && step.singular_value_ratio && *step.singular_value_ratio < kNearSingularRatio;
}

/// sigma_min / sigma_max of diag(weights) J (StepResult::singular_value_ratio); 0 where J is 0.
double singular_value_ratio(const lie::Vec6& weights, const Eigen::Ref<const Eigen::MatrixXd>& J);

}  // namespace slithers::optim
