#pragma once
/// @file options.hpp
/// What a planner is told: the weights of its objective (planner.hpp), its solver and its
/// tolerances, and resolve(), which checks them against a model once and fills the defaults.

#include <Eigen/Core>
#include <string_view>

#include "slithers/core/lie/se3.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/core/result.hpp"

namespace slithers::optim {

struct State;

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
  double dt = path::kDefaultStepDuration;
  /// Weights of the pose error [rx, ry, rz, x, y, z] (1/rad, 1/m). Paper: 25.
  lie::Vec6 lambda_e = lie::Vec6::Constant(25.0);
  /// Motion weights per variable (penalise u - u_{k-1}); empty = defaults (see resolve()).
  Eigen::VectorXd lambda_v;
  /// Posture weights per variable (penalise u - posture); empty = defaults. In a step shorter
  /// than 0.1 s a base variable's weight is scaled by dt / 0.1 (planner.hpp), as is
  /// headroom_weight.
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
  /// Singularity margin (planner.hpp "Objective"): sum_k 1/2 singularity_weight max(0, s0 -
  /// sigma_k(q))^2 with s0 = singularity_margin and sigma_k the singular values of the arm's body
  /// Jacobian with its linear rows divided by the arm's length (dimensionless; the base does not
  /// enter); near a singularity only the smallest, s(q), is below s0.
  /// Zero (plans unchanged) wherever s >= s0; below it, it moves the arm away from the singular
  /// configuration where the redundancy allows. 0 for either turns it off. Off by default for
  /// now (issue 13 asks for on; not reached). Measured on the twelve paper runs (the UR5e's zero
  /// posture is at its elbow singularity; the holonomic sine's plan sits exactly on wrist_2 = 0,
  /// where the tracking null space does not change s at first order, so a hinge leaves it only
  /// through its negative curvature ~ w s0): w = 100 or 300 stays on it; w = 1000, s0 = 0.1
  /// keeps every run >= 0.17 rad from the wrist singularity after 2 s, all steps converged, each
  /// in at most 12 iterations (with the margin's own Hessian, newton_solver.cpp), but the
  /// differential-drive vertical helix at dt 0.1 has a joint jerk of 13 rad/s^3 (target 5) at
  /// 2.0-2.6 s, where the margin prolongs its start transient, a start-transient step of the
  /// holonomic vertical helix at dt 0.2 ends at the 200-iteration cap, and the median step takes
  /// 64-102 us (off: 5-12); no (w, s0) of 12 tried met all (tests/core/singularity_test.cpp).
  /// Since (2026-12-24): no step at the cap (at most 24 iterations), the median 28-48 us with the
  /// singular values from the Gram matrix's eigendecomposition (singularity.cpp), but the
  /// differential-drive horizontal helix at dt 0.2 takes a branch whose steady joint jerk is
  /// 60 rad/s^3 (1.7 before: its branch is chosen at rounding level in the start transient), and
  /// on the random robots (step_stats random --singularity 1000) 72.5 % of the steps after 1 s
  /// converge (88.9 % off): there the margin's gradient outweighs the pose penalty lambda_e.
  /// Since (2026-12-25, the margin's Hessian in closed form): median 15-34 us, p99 48-232 us
  /// (off: 5-12, <= 47), that helix at 1.7 rad/s^3 again; still the differential-drive
  /// vertical helix at dt 0.1 at 13 rad/s^3 and the random robots at 72.5 % (median 25 us).
  /// Tried and left: where a step with the margin does not converge, the step without it
  /// (random robots 86.95 %, but the switches between the two put steady jerks of 20 and
  /// 1259 rad/s^3 into two paper runs).
  /// Since (2026-12-25, newton_solver.cpp kMarginPenaltyFactor: the margin no longer outweighs a
  /// goal within reach, SQP steps taken where they pass without the margin's share of the
  /// multiplier): random robots 79.9 % (the rest where a step is out of reach, whose best effort
  /// the margin still moves), the differential-drive vertical helix at dt 0.1 at 9.8 rad/s^3, the
  /// other paper runs the same.
  /// Off (resolved to 0) for a robot of at most 6 variables: without redundancy no motion keeps
  /// the margin and meets the goal, so the margin could only trade pose error for itself. The
  /// random robots' fixed 6-joint arms had lost 180 of 180 steps (seed 1054) and 105 of 144
  /// (seed 1042) to it; with it off there, 79.9 -> 83.5 % converged after 1 s (step_stats
  /// random --singularity 1000; the steps after 1 s short of their goal with neither a bound
  /// active nor a singularity near, i.e. without a stated reason, 84 -> 4, the 4 at
  /// max_iterations), the paper robots (8 and 9 variables) unchanged.
  double singularity_weight = 0.0;
  double singularity_margin = 0.1;
  ErrorModel error_model = ErrorModel::kGeodesic;
  Algorithm algorithm = Algorithm::kNewton;
  /// Pose error at which a step counts as converged (rad and m, max norm of e).
  double tolerance = 1e-9;
  /// Iteration cap of one step (own solvers: iterations; NLopt: objective evaluations).
  int max_iterations = 200;
  /// kNewton only. false (default): SQP with a separate penalty-Newton fallback. true: every
  /// iteration solves the exact-penalty SQP subproblem min g^T d + 1/2 d^T H d + ||c + Jc d||
  /// over the box, which moves continuously between the exact and the best-effort regime (issue
  /// 13, part 1): on the twelve paper runs at most 62 iterations and <= 0.3 ms per step (the
  /// default, since its null-space augmentation, finite-difference penalty Hessian and
  /// stationarity test: at most 45 and <= 0.45 ms), with the same or lower RMSE;
  /// but its different start transient leaves the holonomic vertical helix at dt 0.2 in a
  /// steady state with a joint jerk of 5.45 rad/s^3 (limit 5) and a 2.5x median step time, so it
  /// is not the default yet (tests/bench/core/step_stats paper --sl2qp).
  bool exact_penalty_subproblem = false;
  /// Lookahead (receding horizon), in steps, 1 <= lookahead <= kMaxLookahead. 1 (default): the
  /// greedy step, each step optimising only its own goal. N > 1: step k optimises u(k), ...,
  /// u(k+N-1) against goals k ... k+N-1 with the same per-step terms and the same per-step box
  /// chained through the horizon, and applies u(k); the next step starts from that plan shifted
  /// by one. The horizon is the goals the planner is given ahead of this one (StepPlanner::step's
  /// preview, the rest of the path in run()): it shrinks near the end of a path (where the solve
  /// continues the last known goals with the path's last motion, so the plan's end is as smooth
  /// as its middle). A horizon of one goal is the greedy step. Needs algorithm kNewton (planner.hpp
  /// "Lookahead").
  /// Default 1, by measurement (README "Why the default is 1"; step_stats lookahead): where the
  /// goals are reachable the greedy step is exact and lookahead only lowers the start transient's
  /// RMSE (0.89-1.00x at N = 3..10), at 11x (N = 3) to 38x (N = 10) the time per step; it pays
  /// at jumps (N = 10: <= 0.6x greedy's RMSE) and on paths faster than the base (N = 10: <= 0.08x).
  int lookahead = 1;
};

/// Largest PlannerOptions::lookahead.
inline constexpr int kMaxLookahead = 100;

/// Options checked against one model with every default filled: what a StepPlanner runs with.
/// Only resolve() makes one, so a holder (the server's request, StepPlanner::create) need not
/// check it again. Its fields read as PlannerOptions'; a copy changed after resolve() is a plain
/// PlannerOptions again in spirit: resolve it again (StepPlanner::create(PlannerOptions) does).
class ResolvedOptions : public PlannerOptions {
 public:
  /// Resolved for no model (num_variables() == 0): StepPlanner::create refuses it.
  ResolvedOptions() = default;
  /// The number of variables of the model it was resolved for.
  int num_variables() const noexcept { return static_cast<int>(lambda_v.size()); }

 private:
  friend Result<ResolvedOptions> resolve(const PlannerOptions&, const model::RobotModel&, const State*);
  explicit ResolvedOptions(PlannerOptions options) : PlannerOptions(std::move(options)) {}
};

/// Fills defaults for a model and checks every field against it (sizes, finiteness, ranges).
/// Errors name the field relative to the options (Error::field, e.g. "lambda_v": "lambda_v:
/// expected 8 values, got 7"); a caller places them with within(). The default posture is the
/// model's home posture, else `start`'s joint positions with the base at rest (zero velocities),
/// clamped into the joints' position bounds.
Result<ResolvedOptions> resolve(const PlannerOptions& options, const model::RobotModel& model,
                                const State* start = nullptr);

}  // namespace slithers::optim
