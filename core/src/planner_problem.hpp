#pragma once
// Private: the per-step problem shared by the solver backends (newton_solver.cpp, nlopt_solver.cpp).

#include <Eigen/Cholesky>
#include <cmath>
#include <Eigen/Core>

#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/optim/options.hpp"
#include "slithers/core/optim/step.hpp"
#include "singularity.hpp"

namespace slithers::optim::detail {

using kinematics::Mat6N;
using kinematics::VecN;
/// A value within this (relative) of a bound is at it; beyond it, outside.
inline constexpr double kBoundTolerance = 1e-9;
inline double bound_slack(double bound) { return kBoundTolerance * (1.0 + std::abs(bound)); }

/// The step duration the default weights are calibrated at (the paper's 0.1 s).
inline constexpr double kCalibratedStep = 0.1;
/// Scale of the terms on a base velocity's size (its posture term, which pulls it towards
/// rest, and the headroom term) in a step of duration h: h / kCalibratedStep below it, 1 above.
/// A base velocity moves the end effector by v h, so the pose term's pull on it is ~ h while a
/// term on v itself is not; unscaled, below ~0.02 s the posture term outweighed the pose term
/// and the base lagged its path with no bound active (husky_ur5e on the paper paths at dt
/// 0.002: none of the steps after 3 s at the goal, errors growing to 5 m; step_stats rates).
/// The joint terms (positions) and the base's motion term (v - v1, ~ its acceleration h) need
/// no scale. Left at 1 above 0.1 s, where the paper's runs at 0.2 s were calibrated, and for a
/// duration within round-off of it (a path's time differences: 0.3 - 0.2 < 0.1).
inline double base_step_scale(double h) {
  return h < kCalibratedStep * (1.0 - 1e-9) ? h / kCalibratedStep : 1.0;
}

/// One step's problem:  min_u  f(u) + || c(u) ||   s.t.  lower <= u <= upper,
///   f(u) = 1/2 sum_j hdiag_j (u_j - ref_j)^2   (motion + posture + jerk, all separable)
///          + sum_k 1/2 w max(0, s0 - sigma_k(q))^2  (singularity margin, singularity.hpp; not separable),
///   c(u) = W e(u)                              (weighted 6-vector pose error).
/// hess_f() is the separable part's (diagonal) Hessian; the margin's Gauss-Newton Hessian
/// (R R^T) comes from grad_f()'s `gn` and is added by the solver to the full matrix it builds.
struct StepProblem {
  const model::RobotModel* model = nullptr;
  lie::SE3 world_T_base_prev;
  lie::SE3 world_T_goal;
  lie::SE3 goal_T_world;  ///< inverse of the goal
  lie::Vec6 log_goal;     ///< Log(goal), for the paper's error model
  ErrorModel error_model = ErrorModel::kGeodesic;
  lie::Vec6 weights;      ///< W = diag(lambda_e)
  double dt = path::kDefaultStepDuration;
  VecN hdiag, ref;        ///< f's curvature and centre
  /// Headroom: beyond [soft_lower, soft_upper] a variable pays 1/2 kappa (excess)^2 more, so
  /// that a saturating base velocity is relieved by the other variables (e.g. by turning a
  /// holonomic base so that both axes share the speed) before it hits its hard bound.
  VecN soft_lower, soft_upper;
  double kappa = 0.0;
  SingularityMargin singularity;
  VecN lower, upper;      ///< this step's box
  double tolerance = 1e-9;
  int max_iterations = 200;

  int n() const { return static_cast<int>(hdiag.size()); }

  double f(const VecN& u) const {
    double v = 0.5 * (hdiag.array() * (u - ref).array().square()).sum();
    if (kappa > 0.0) {
      const auto over = (u - soft_upper).cwiseMax(0.0).array() + (soft_lower - u).cwiseMax(0.0).array();
      v += 0.5 * kappa * over.square().sum();
    }
    return v + singularity.cost(*model, u);
  }
  /// f's gradient; `J_body`: the step's body Jacobian at u if at hand (saves the margin's own);
  /// `gn`: receives the margin's Gauss-Newton factor (size 0 where it is inactive).
  VecN grad_f(const VecN& u, const Mat6N* J_body = nullptr, GaussNewtonFactor* gn = nullptr) const {
    VecN g = grad_separable(u);
    if (singularity.active()) {
      singularity.cost(*model, u, J_body, &g, gn);
    } else if (gn != nullptr) {
      gn->resize(0, 0);
    }
    return g;
  }
  /// The separable part's gradient: grad_f without the singularity margin.
  VecN grad_separable(const VecN& u) const {
    VecN g = hdiag.cwiseProduct(u - ref);
    if (kappa > 0.0) g += kappa * ((u - soft_upper).cwiseMax(0.0) - (soft_lower - u).cwiseMax(0.0));
    return g;
  }
  VecN hess_f(const VecN& u) const {
    VecN h = hdiag;
    if (kappa > 0.0)
      for (int i = 0; i < n(); ++i)
        if (u(i) > soft_upper(i) || u(i) < soft_lower(i)) h(i) += kappa;
    return h;
  }

  /// Pose error e(u) (unweighted) and the reached pose.
  lie::Vec6 error(const VecN& u, lie::SE3* world_T_ee = nullptr) const {
    const lie::SE3 T = kinematics::step_fk(*model, world_T_base_prev, u, dt);
    if (world_T_ee != nullptr) *world_T_ee = T;
    return error_of(T);
  }
  lie::Vec6 error_of(const lie::SE3& T) const {
    if (error_model == ErrorModel::kGeodesic) return (goal_T_world * T).log();
    return T.log() - log_goal;
  }

  /// e(u) and de/du (6 x n): de = E J_b du with E = Jr^-1 of the error's Log argument.
  void error_and_jacobian(const VecN& u, kinematics::StepKinematics& kin, lie::Vec6& e, Mat6N& J) const {
    kinematics::step_fk_jacobian(*model, world_T_base_prev, u, dt, kin);
    error_and_jacobian_of(kin, e, J);
  }
  /// The same at u + h e_i, from `at` = the kinematics at u (kinematics::step_fk_jacobian_moved).
  void error_and_jacobian_moved(const VecN& u, const kinematics::StepKinematics& at, int i, double h,
                                kinematics::StepKinematics& kin, lie::Vec6& e, Mat6N& J) const {
    kinematics::step_fk_jacobian_moved(*model, world_T_base_prev, u, dt, at, i, h, kin);
    error_and_jacobian_of(kin, e, J);
  }
  /// The argument a of Log whose inverse right Jacobian gives de/du = Jr^-1(a) J_body: e itself
  /// for the geodesic error, Log(T) = e + Log(goal) for the paper's.
  lie::Vec6 log_argument(const lie::Vec6& e) const {
    return error_model == ErrorModel::kGeodesic ? e : lie::Vec6(e + log_goal);
  }
  /// e and de/du from the step's kinematics.
  void error_and_jacobian_of(const kinematics::StepKinematics& kin, lie::Vec6& e, Mat6N& J) const {
    lie::Vec6 log_arg;
    if (error_model == ErrorModel::kGeodesic) {
      e = (goal_T_world * kin.world_T_ee).log();
      log_arg = e;
    } else {
      log_arg = kin.world_T_ee.log();
      e = log_arg - log_goal;
    }
    J.noalias() = lie::se3_right_jacobian_inv(log_arg) * kin.J_body;
  }

  VecN clamp(const VecN& u) const { return u.cwiseMax(lower).cwiseMin(upper); }
};

struct SolveOutcome {
  VecN u;
  lie::Vec6 multiplier = lie::Vec6::Zero();  ///< z, for the next step's warm start
  int iterations = 0;
  StepStatus status = StepStatus::kConverged;
};

/// Own solver: augmented Lagrangian on c(u) = 0 over a projected Gauss-Newton inner solve; if the
/// multiplier leaves the unit ball (the exact penalty prefers a residual) or the constraint cannot
/// be met within the box, a projected Newton solve of f + ||c|| itself.
SolveOutcome solve_newton(const StepProblem& p, const VecN& u0, const lie::Vec6& z0);

/// Own solver, alternative (PlannerOptions::exact_penalty_subproblem): each iteration solves the
/// exact-penalty SQP subproblem min g^T d + 1/2 d^T H d + ||c + Jc d|| over the box, whose
/// best-effort regime is a secular equation in the residual norm (sl2qp_solver.cpp).
SolveOutcome solve_sl2qp(const StepProblem& p, const VecN& u0, const lie::Vec6& z0);

/// NLopt backends on the epsilon-smoothed exact penalty f + sqrt(||c||^2 + eps^2).
SolveOutcome solve_nlopt(const StepProblem& p, const VecN& u0, Algorithm algorithm);

}  // namespace slithers::optim::detail
