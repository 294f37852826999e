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
///   s.t.  per-step box bounds (position, velocity, acceleration; see "Per-step box bounds" below).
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

#include <Eigen/Core>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/lie/se3.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/core/result.hpp"

namespace slithers::optim {

/// How the 6-vector pose error e is formed from reached T and goal G.
enum class ErrorModel {
  kGeodesic,  ///< e = Log(G^-1 T) on SE(3): the error in the goal frame, the same in any world frame (default)
  kPaper,     ///< e = Log(T) - Log(G): the paper's Eq. (13); discontinuous where an angle crosses pi
};
std::string_view to_string(ErrorModel m) noexcept;
Result<ErrorModel> parse_error_model(std::string_view text);  ///< "geodesic", "paper"

/// The solver behind one step.
enum class Algorithm {
  kNewton,       ///< own: SQP on the exact-penalty merit function (default)
  // The NLopt backends minimise the epsilon-smoothed exact penalty f + sqrt(||W e||^2 + eps^2)
  // over the box, with analytic gradients (nlopt_solver.cpp).
  kNloptSlsqp,   ///< NLopt LD_SLSQP
  kNloptLbfgs,   ///< NLopt LD_LBFGS
  kNloptMma,     ///< NLopt LD_MMA
  kNloptCcsaq,   ///< NLopt LD_CCSAQ
};
std::string_view to_string(Algorithm a) noexcept;
/// "newton", "slsqp", "lbfgs", "mma", "ccsaq" (also "nlopt_slsqp" etc.).
Result<Algorithm> parse_algorithm(std::string_view text);

struct PlannerOptions {
  /// Duration of a step (s): the base integrates its velocities over it. For an explicit path it
  /// is the duration of the first step (from the start state to the first goal); later steps
  /// use the difference of the path's times.
  double dt = 0.1;
  /// Weights of the pose error [rx, ry, rz, x, y, z] (1/rad, 1/m). Paper: 25.
  lie::Vec6 lambda_e = lie::Vec6::Constant(25.0);
  /// Motion weights per variable (penalise u - u_{k-1}); empty = defaults (see resolve()).
  Eigen::VectorXd lambda_v;
  /// Posture weights per variable (penalise u - posture); empty = defaults.
  Eigen::VectorXd lambda_p;
  /// Posture per variable (base: velocities, normally 0; joints: positions). Empty = the model's
  /// home posture (RobotModel::home_posture) if it declares one, else the start state's joint
  /// positions with the base at rest; see resolve().
  Eigen::VectorXd posture;
  /// Jerk weight (paper: 0.001). Default 0, as in the reference code: a greedy step-by-step
  /// penalty on the third difference is an unstable recursion unless (w_m + w_p)^2 > w_j w_p
  /// (Jury's criterion on z^3 (w_j+w_m+w_p) - z^2 (3w_j+w_m) + 3 w_j z - w_j, per joint, with
  /// w = the squared weights); at dt = 0.1 the paper's 0.001 gives w_j = 1 against w_m, w_p ~ 0.01
  /// and the joints ring (measured: steady jerk 300-4000 rad/s^3). Values up to ~1e-4 are safe.
  double lambda_j = 0.0;
  /// Velocity headroom of the linear base velocities: beyond headroom * bound a variable pays
  /// 1/2 headroom_weight (excess)^2 on top of f, so a saturating axis is relieved by the others
  /// before it reaches its hard bound. Only a holonomic base can redistribute its linear speed
  /// (by turning), so the default (-1) is 3.0 there and 0 (off) for the other kinds.
  double headroom = 0.7;
  double headroom_weight = -1.0;
  ErrorModel error_model = ErrorModel::kGeodesic;
  Algorithm algorithm = Algorithm::kNewton;
  /// Pose error at which a step counts as converged (rad and m, max norm of e).
  double tolerance = 1e-9;
  /// Iteration cap of one step (own solvers: iterations; NLopt: objective evaluations).
  int max_iterations = 200;
  /// kNewton only. false (default): SQP with a separate penalty-Newton fallback. true: every
  /// iteration solves the exact-penalty SQP subproblem min g^T d + 1/2 d^T H d + ||c + Jc d||
  /// over the box, which moves continuously between the exact and the best-effort regime (issue
  /// 13, part 1): on the twelve paper runs no step reaches the cap (at most 62 iterations against
  /// 200) and the slowest step takes <= 0.35 ms (against <= 1.9 ms), with the same or lower RMSE;
  /// but its different start transient leaves the holonomic vertical helix at dt 0.2 in a
  /// steady state with a joint jerk of 5.45 rad/s^3 (limit 5) and a 2.5x median step time, so it
  /// is not the default yet (tests/bench/core/step_stats paper --sl2qp).
  bool exact_penalty_subproblem = false;
};

/// The robot's state between steps.
struct State {
  lie::SE3 world_T_base;
  Eigen::VectorXd u;  ///< all variables (base velocities, joint positions), num_variables
};
/// At rest at the origin: every variable zero, base at the world origin (PAPER.md).
State zero_state(const model::RobotModel& model);
/// Checks sizes, finiteness and that the base rotation is orthonormal; messages start with
/// `field`. A state outside the variables' position/velocity bounds is valid: a measured state
/// is noisy, and a robot at its velocity bound reads slightly beyond it. The planner moves back
/// inside as fast as the rate bounds allow (the box below) and flags the step (StepResult::start_outside).
Status validate(const State& state, const model::RobotModel& model, std::string_view field = "start");

/// Fills defaults for a model and checks every field against it (sizes, finiteness, ranges);
/// messages name the field, e.g. "options.lambda_v: expected 8 values, got 7". The default
/// posture is the model's home posture, else `start`'s joint positions with the base at rest
/// (zero velocities), clamped into the joints' position bounds.
Result<PlannerOptions> resolve(const PlannerOptions& options, const model::RobotModel& model,
                               const State* start = nullptr);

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
/// side. For a step that did not converge this says why: a goal out of reach within this step's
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
  /// Variables that ended at a side of this step's box (in variable order); empty when none.
  std::vector<ActiveBound> active_bounds;
  /// The state this step started from was outside its bounds (measured noise, or a start state
  /// given so): which variables and by how much. Empty when it was inside.
  std::vector<StateExcess> start_outside;
};

/// Per-step box bounds on u(k) given the history (PAPER.md; issue: velocity and acceleration
/// bounds become box bounds per step):
///   base j:  velocity interval  and  |u - u_{k-1}| <= a_max dt
///   joint i: position interval, q_{k-1} + dt * velocity interval, and
///            |q - 2 q_{k-1} + q_{k-2}| <= a_max dt^2
/// If the history itself is outside the bounds (a measured state), the rate bounds are kept and
/// the position/velocity interval is relaxed towards them: the step moves back inside as fast as
/// the rate bounds allow (inside at once when they allow it), and the box is never empty.
struct Box {
  kinematics::VecN lower, upper;
};

class StepPlanner {
 public:
  /// Validates options and the start state against the model.
  static Result<StepPlanner> create(std::shared_ptr<const model::RobotModel> model,
                                    const PlannerOptions& options, const State& start);
  ~StepPlanner();
  StepPlanner(StepPlanner&&) noexcept;
  StepPlanner& operator=(StepPlanner&&) noexcept;

  /// Solves one step towards world_T_goal, reached after `dt` seconds (<= 0: options.dt), and
  /// advances the state. Never throws; a solver failure is reported in the result's status.
  StepResult step(const lie::SE3& world_T_goal, double t, double dt = 0.0);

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
/// path in order (step_duration), calling `on_step` after each until it returns false.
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
