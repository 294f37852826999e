#pragma once
// Private: the per-step box of planner.hpp with its dependence on the history, and the lookahead
// (receding-horizon) problem and its solver (horizon_solver.cpp).

#include <array>
#include <vector>

#include "planner_problem.hpp"

namespace slithers::optim::detail {

/// The per-step box (planner.hpp "Per-step box") of a step of duration h after u1 = u_{k-1} and
/// u2 = u_{k-2} (hp: the duration of step k-1), with which limit made each side and each side's
/// derivative with respect to u1 and u2 (per variable: a side is lower(u1, u2) = c + d1 u1 + d2 u2
/// on the piece that is active).
struct StepBox {
  VecN lower, upper;
  VecN dlower1, dlower2, dupper1, dupper2;
  std::array<LimitKind, model::kMaxVariables> lower_kind{}, upper_kind{};
};
void step_box(const model::RobotModel& m, const VecN& u1, const VecN& u2, double h, double hp, StepBox& box);

/// One stage of the horizon: its goal and its duration.
struct HorizonStage {
  lie::SE3 world_T_goal;
  lie::SE3 goal_T_world;
  lie::Vec6 log_goal = lie::Vec6::Zero();  ///< ErrorModel::kPaper only
  double h = path::kDefaultStepDuration;
};

/// The lookahead problem at step k over M = stages.size() stages u_0 = u(k), ..., u_{M-1}:
///
///   min_U  sum_i  f_i(u_i, u_{i-1}, u_{i-2}, u_{i-3}) + || W e_i || + 1/2 mu || W e_i ||^2
///   s.t.   u_i in box_i(u_{i-1}, u_{i-2})                 (step_box, chained through the stages)
///
/// f_i: the greedy step's motion w_m (u_i - u_{i-1})^2, posture w_p (u_i - posture)^2, jerk,
/// headroom and singularity-margin terms (planner.hpp) with u_{i-1}, ... the earlier stages (before stage 0: the history
/// u1, u2, u3). base_{i-1}: the base pose after stage i-1, integrated from world_T_base through
/// the base velocities of stages 0..i-1. With M = 1 this is exactly the greedy step's problem.
struct HorizonProblem {
  const model::RobotModel* model = nullptr;
  ErrorModel error_model = ErrorModel::kGeodesic;
  lie::Vec6 weights = lie::Vec6::Ones();  ///< W = diag(lambda_e)
  lie::SE3 world_T_base;                  ///< before stage 0
  VecN u1, u2, u3;                        ///< u_{k-1}, u_{k-2}, u_{k-3}
  double h_prev = path::kDefaultStepDuration;  ///< duration of step k-1
  VecN wm, wp, posture;                   ///< squared motion and posture weights, posture
  double lambda_j = 0.0;
  VecN soft_lower, soft_upper;            ///< headroom interval (kappa > 0 only)
  double kappa = 0.0;                     ///< headroom weight at kCalibratedStep (each stage: base_step_scale)
  SingularityMargin singularity;          ///< on each stage's joints (singularity.hpp)
  /// mu of the squared error term 1/2 mu ||W e_i||^2 added to each stage's exact penalty.
  double error_weight = 0.0;
  std::vector<HorizonStage> stages;
  double tolerance = 1e-9;  ///< on stage 0's pose error (the step that is applied)
  /// On the pose errors of the stages after the first (0: `tolerance`); see horizon_solver.cpp.
  double plan_tolerance = 0.0;
  int max_iterations = 200;
  /// Try SQP first where every stage's warm multiplier is inside the unit ball (horizon_solver.cpp
  /// sqp()); false: the augmented Lagrangian iteration alone (tests compare the two).
  bool sqp = true;

  int n() const { return static_cast<int>(wm.size()); }
  int horizon() const { return static_cast<int>(stages.size()); }
};

struct HorizonSolution {
  std::vector<VecN> u;          ///< per stage
  std::vector<lie::Vec6> y;     ///< multiplier of each stage's pose term (||y|| <= 1)
  int iterations = 0;           ///< Newton iterations, all outer iterations together
  StepStatus status = StepStatus::kConverged;  ///< of stage 0
};

/// Solves the lookahead problem from `warm` (u and y per stage; missing or wrongly sized entries
/// are filled from the history). Method (horizon_solver.cpp): where every stage is within reach of
/// the warm start, SQP with each stage's pose as an equality constraint; else (or if that fails)
/// an augmented Lagrangian of the exact penalty on each stage's pose term, whose inner problems are
/// solved by a projected Gauss-Newton iteration; both solve their Newton systems by a Riccati
/// recursion over the stages.
/// `alternative`, if given, is a second warm start: the solve starts from the one of the two with
/// the lower objective Phi (after projection on the chained boxes).
HorizonSolution solve_horizon(const HorizonProblem& p, const HorizonSolution& warm,
                              const HorizonSolution* alternative = nullptr);

/// The objective of the lookahead problem at U (for tests and diagnostics): sum_i f_i + ||W e_i||.
double horizon_objective(const HorizonProblem& p, const std::vector<VecN>& U);

}  // namespace slithers::optim::detail
