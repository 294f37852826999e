#pragma once
/// @file planner.hpp
/// The per-step SLITHERS planner (paper §III-C) and the whole-path loop.
///
/// At step k, for the goal world_T_goal(k), solve for all variables u = [u_base; q]:
///
///   min_u  || W_e e(u) ||                                  (pose error; exact penalty, see below)
///        + 1/2 || w_m (.) (u - u_{k-1}) ||^2                (motion: the paper's lambda_v term)
///        + 1/2 || w_p (.) (u - u_home) ||^2                 (posture: what the reference code does)
///        + 1/2 lambda_j^2 || jerk(u) ||^2                   (backward differences over the history)
///        + 1/2 kappa || excess of the linear base velocities over headroom * bound ||^2
///        + sum_k 1/2 w_s max(0, s0 - sigma_k(q))^2         (singularity margin; default off)
///   s.t.  per-step box bounds (position, velocity, acceleration; see "Per-step box" below).
///
/// The weights are per step, calibrated at the paper's dt of 0.1 s. In a shorter step h a base
/// velocity moves the end effector by only v h, so the terms on a base velocity's size (its
/// posture weight, pulling it towards rest, and kappa) are scaled by h / 0.1 (below 0.1 s only):
/// the pose term's pull on the base keeps the balance it has at 0.1 s (planner_problem.hpp
/// base_step_scale; step_stats rates).
///
/// Singularity margin (PlannerOptions::singularity_weight w_s, singularity_margin s0): sigma_k
/// are the min(6, nj) singular values of the arm's body Jacobian (6 x nj, joints only: the base
/// does not make the arm singular) with its linear rows divided by the arm's length L (the
/// largest distance of the home end-effector position from a revolute axis at home), so
/// dimensionless; the smallest, s(q), is zero exactly at a singular configuration of the arm
/// (the sum over all of them keeps the term C^1 where two cross). The term is zero wherever s >= s0,
/// so plans away from singularities are unchanged; near one it moves the arm away where the
/// redundancy allows. Its gradient comes from the screw model (d b_j / d q_i = [b_j, b_i] for
/// the body columns, i > j), its Hessian is the Gauss-Newton sum_k w_s grad sigma_k grad
/// sigma_k^T over the active ones. It is C^1 in u (a hinge), except at sigma_k = 0.
///
/// e(u) is the 6-vector pose error [rotation; translation] of the reached pose world_T_ee(u)
/// (kinematics.hpp) against the goal, in one of the ErrorModel forms; W_e = diag(lambda_e).
///
/// Why this form: the paper writes a sum of unsquared norms. The unsquared pose term is an exact
/// penalty: when the goal is reachable within the bounds and lambda_e exceeds the multiplier of the
/// constraint e(u) = 0, its minimiser has exactly zero pose error, which is why the paper's form
/// tracks where a squared one lags (MEASURED.md: ~1 cm). But it is non-smooth exactly at the
/// optimum, so gradient solvers stall there. We keep the exact penalty and solve it by SQP with
/// it as the merit function (newton_solver.cpp): each step solves the QP with e(u) = 0
/// linearised; its multiplier y is a subgradient of ||W e|| at e = 0 whenever ||y|| <= 1, and
/// where it is not (or the box makes e = 0 unreachable) a Newton step on f + ||W e|| with e != 0
/// is taken instead. Reachable goals: zero error, the regularisers choose among the
/// redundant solutions. Unreachable goals (bounds active, e.g. the start transient): the best
/// trade-off of the same exact-penalty objective. The regularisers are squared: they are smooth,
/// their minimiser among the exact solutions is unique, and their sum behaves like a damped
/// second-order filter on u, which is what keeps the joints' jerk low.
///
/// Per-step box: bounds on u(k) given the history (PAPER.md; issue: velocity and acceleration
/// bounds become box bounds per step):
///   base j:  velocity interval  and  |u - u_{k-1}| <= a_max dt
///   joint i: position interval, q_{k-1} + dt * velocity interval, and
///            |q - 2 q_{k-1} + q_{k-2}| <= a_max dt^2, and with an a_max the braking side
///            q - q_{k-1} <= a_max dt^2 (sqrt(1 + 2 (q_upper - q_{k-1}) / (a_max dt^2)) - 1)
///            (and its mirror at q_lower): the largest step after which the joint can still
///            stop inside its position interval (velocity v = (q - q_{k-1}) / dt, distance left
///            >= v^2 / (2 a_max), which bounds the discrete stopping distance). From a state
///            that meets it, the full-deceleration step meets it again, so a plan from rest never
///            leaves the position interval for its acceleration bound (before, the rate bound
///            won and joints ran up to 0.8 rad past a limit); ActiveBound reports that side as
///            kind acceleration.
/// If the history itself is outside the bounds (a measured state), the rate bounds are kept and
/// the position/velocity interval is relaxed towards them: the step moves back inside as fast as
/// the rate bounds allow (inside at once when they allow it), and the box is never empty.
///
/// Lookahead (PlannerOptions::lookahead = N > 1, receding horizon): with the goals ahead known
/// (step()'s preview), step k solves over u_0 = u(k), ..., u_{M-1}, M = min(N, 1 + preview):
///
///   min  sum_i  f_i(u_i; u_{i-1}, u_{i-2}, u_{i-3}) + || W_e e_i(u_i) || + 1/2 mu || W_e e_i(u_i) ||^2
///   s.t. u_i in the per-step box of stage i, given u_{i-1}, u_{i-2}
///
/// The squared error term (mu = 1) is zero with its gradient where a goal is reachable, so it
/// changes no exact solution and no steady state; where error cannot be avoided (a jump, a goal
/// faster than the base) it spreads the error over the stages, where the exact penalty alone is
/// indifferent to which stage takes it (on a 1 m jump: 0.43x greedy's largest error against 0.66x
/// without it).
/// with f_i the greedy step's motion, posture, jerk and headroom terms over the stages (before
/// stage 0: the history), e_i the pose error against goal k+i with the base integrated through
/// the stages' base velocities, and the per-step box chained: stage i's velocity and acceleration
/// bounds are relative to stages i-1 and i-2. It applies u_0 and keeps the rest, shifted by one,
/// as the next step's warm start. M = 1 is the greedy step itself (same solver, same result).
/// Where the known goals run out before the last step's horizon did (the end of a path, a
/// shorter preview), the solve continues them past the last known goal with the path's last
/// motion (planner.cpp extend_horizon), as a terminal term: the horizon's free end then stays as
/// far from the applied step as before (without it, following a plan to its end put joint jerks
/// of 6-60 rad/s^3 into the last second of the paper paths at N = 10; with it <= 1.7, as
/// mid-path). StepResult::horizon counts the known goals: it shrinks to 1 at a path's end.
/// Solver (horizon_solver.cpp): where every stage of the warm start is within reach, SQP with
/// each stage's pose as an equality constraint (quadratic convergence: 1-3 iterations a steady
/// step); else, or where that fails, an augmented Lagrangian of each stage's exact penalty (so a
/// stage whose goal is reachable ends exact, one that is not keeps the penalty's best trade-off)
/// with one projected Gauss-Newton step per multiplier update. Both keep every iterate in every
/// stage's chained box exactly (a sequential projection, stage by stage) and solve their Newton
/// steps by a Riccati recursion over the stages: linear in M, not a dense solve over M n
/// variables. Cost (step_stats lookahead --repeat 3): at N = 10 the median step takes
/// 0.067-0.20 ms on the paper paths, 8.1-22x the greedy step's in the same run (median over the
/// runs 13.8-15.4x in seven runs), p99 0.17-13 ms (issue 13's p99 <= 1 ms is not met yet: the
/// start transients' steps take 3-16 ms).

#include <functional>
#include <memory>
#include <span>

#include "slithers/core/lie/se3.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/options.hpp"
#include "slithers/core/optim/step.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/core/result.hpp"

namespace slithers::optim {

class StepPlanner {
 public:
  /// Validates the model, the options (resolve()) and the start state. Errors name the
  /// argument: "model.<field>", "options.<field>", "start.<field>" (Error::field).
  static Result<StepPlanner> create(std::shared_ptr<const model::RobotModel> model,
                                    const PlannerOptions& options, const State& start);
  /// Options already resolved for `model`, and a `model` already validated (model::validate;
  /// the server's repository and request conversion check every model they hand out): only the
  /// start state is checked.
  static Result<StepPlanner> create(std::shared_ptr<const model::RobotModel> model,
                                    const ResolvedOptions& options, const State& start);
  ~StepPlanner();
  StepPlanner(StepPlanner&&) noexcept;
  StepPlanner& operator=(StepPlanner&&) noexcept;

  /// Solves one step towards world_T_goal, reached after `dt` seconds (<= 0: options.dt; longer
  /// than path::kMaxStepDuration: that long, which path::validate and the server's Track checks
  /// keep from happening), and advances the state. Never throws; a solver failure is reported
  /// in the result's status.
  StepResult step(const lie::SE3& world_T_goal, double t, double dt = 0.0);
  /// The same with the goals after this one (their times after t, increasing): with
  /// options.lookahead = N > 1 the first N - 1 of them are the horizon (see "Lookahead" above);
  /// greedy planning (N = 1) ignores them. Step i of the horizon lasts preview[i].t minus the time
  /// before it; the horizon ends before a preview goal whose time does not increase, or increases
  /// by more than path::kMaxStepDuration.
  StepResult step(const lie::SE3& world_T_goal, double t, double dt, std::span<const path::TimedPose> preview);

  /// Replaces the current state with a measured one (closed loop): the next step starts from it.
  /// The measured u replaces the latest sample of the motion/jerk history (it describes the same
  /// instant as the planned state it corrects); the older samples are kept. Errors only for a
  /// wrong size, a non-finite value or a non-orthonormal base rotation (validate()); a state
  /// outside its bounds is accepted and reported in the next step's `start_outside`.
  Status set_measured_state(const State& measured);

  const State& state() const;
  const model::RobotModel& model() const;
  const PlannerOptions& options() const;

 private:
  struct Impl;
  explicit StepPlanner(std::unique_ptr<Impl> impl);
  /// model, options and start already checked against each other.
  static StepPlanner from_checked(std::shared_ptr<const model::RobotModel> model, const PlannerOptions& options,
                                  const State& start);
  std::unique_ptr<Impl> impl_;
};

/// Called after every solved step; return false to stop (cancellation). The result is valid only
/// during the call.
using StepCallback = std::function<bool(const StepResult&)>;

struct PlanSummary {
  std::size_t steps_solved = 0;
  bool cancelled = false;
};

/// Duration of step i of `path`: `first_dt` (the planner's options.dt) for i = 0, from the start
/// state to the first goal; path[i].t - path[i-1].t after.
double step_duration(const path::Path& path, std::size_t i, double first_dt);

/// The step loop, the one behind plan() and the server's Plan call: steps `planner` through
/// path in order (step_duration), calling `on_step` after each until it returns false. Each step
/// is given the rest of the path as its preview (used with options.lookahead > 1).
/// `path` must be valid (path::validate). Deterministic: the same input gives the same output
/// bit for bit.
PlanSummary run(StepPlanner& planner, const path::Path& path, const StepCallback& on_step);

/// Runs the step loop over a path from `start`: validates the path, creates the planner, run().
Result<PlanSummary> plan(std::shared_ptr<const model::RobotModel> model, const path::Path& path,
                         const PlannerOptions& options, const State& start, const StepCallback& on_step);

/// Convenience: collects every step.
Result<std::vector<StepResult>> plan_all(std::shared_ptr<const model::RobotModel> model,
                                         const path::Path& path, const PlannerOptions& options,
                                         const State& start);

}  // namespace slithers::optim
