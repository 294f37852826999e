#pragma once
// Private: the singularity margin (PlannerOptions::singularity_weight, singularity_margin): a
// smooth hinge on the smallest singular value of the arm's scaled body Jacobian, shared by the
// greedy step (planner_problem.hpp) and the lookahead stages (horizon_solver.cpp).

#include <Eigen/Core>

#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/model/robot_model.hpp"

namespace slithers::optim::detail {

using kinematics::Mat6N;
using kinematics::VecN;

/// Characteristic length L of an arm (m): the largest distance of the home end-effector position
/// (M's translation) from a revolute joint's axis at home, i.e. the largest radius the end
/// effector sweeps about one joint at q = 0. 1 m when there is none (only prismatic joints, or
/// every axis through the end effector), or when it is below 1 mm.
double arm_length_scale(const model::RobotModel& model);

/// Arm body Jacobian at joint positions q (num_joints), 6 x num_joints, rows [omega; v]:
/// Ad(base_T_ee^-1) J_s. [MR] Eq. (5.18). The arm columns of StepKinematics::J_body are the same.
Mat6N arm_body_jacobian(const model::RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Singularity measure s(q) = sigma_k(D J_b(q)), k = min(6, nj): the smallest singular value
/// of the arm's body Jacobian (6 x nj) with its linear rows divided by L (D = diag(I, I / L)),
/// dimensionless; zero exactly where the arm loses an end-effector direction (for nj > 6 the
/// 6th singular value: zero where the arm cannot move the end effector along some twist).
/// With `grad` (nj): ds/dq by the screw structure, d b_j / d q_i = [b_j, b_i] for i > j (body
/// columns b in product-of-exponentials order, [.,.] the Lie bracket ad(b_j) b_i; 0 for i <= j),
/// so ds/dq_i = (D u)^T [a_i, b_i], a_i = sum_{j<i} v_j b_j, with u, v the singular vectors of
/// sigma_k ([MR] §5.3 for the singular values). Where sigma_k is repeated it is not
/// differentiable; the gradient is then that of one of its branches.
double singularity_measure(const Eigen::Ref<const Eigen::Matrix<double, 6, Eigen::Dynamic>>& J_body_arm,
                           double inv_length, VecN* grad = nullptr);

/// Gauss-Newton factor R of the margin's Hessian R R^T: one column per active singular value.
using GaussNewtonFactor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, model::kMaxVariables, 6>;
/// n x n over the variables (the solvers' Hessians).
using MatN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, model::kMaxVariables, model::kMaxVariables>;

/// The singularity margin's cost  sum_k 1/2 w max(0, s0 - sigma_k(D J_b(q)))^2  over the
/// min(6, nj) singular values that can vanish (planner.hpp "Objective"). Near a singularity only
/// the smallest is below s0, so this is the hinge on s(q) = singularity_measure; summing over all
/// of them makes it a spectral function of the singular values, C^1 also where two of them
/// cross (a hinge on the smallest alone has a kink there, which showed as joint jerk).
struct SingularityMargin {
  double weight = 0.0;      ///< w
  double margin = 0.0;      ///< s0
  double inv_length = 1.0;  ///< 1 / L

  bool active() const { return weight > 0.0 && margin > 0.0; }

  /// The cost at the variables u (base first, then the joints); `J_body` (6 x n, optional) is
  /// the step's body Jacobian at u, whose joint columns are the arm's. With `grad` (size n), adds
  /// the cost's gradient (zero on the base); with `gn`, sets the Gauss-Newton factor R (n x the
  /// active singular values, columns sqrt(w) d sigma_k / du; 0 columns where none is active).
  double cost(const model::RobotModel& model, const VecN& u, const Mat6N* J_body = nullptr, VecN* grad = nullptr,
              GaussNewtonFactor* gn = nullptr) const;

  /// The cost's Hessian at u (n x n, zero on the base), in closed form from one
  /// eigendecomposition of the Gram matrix (singularity.cpp). Exact where Gauss-Newton (R R^T)
  /// is not: it carries the hinge's -w (s0 - sigma) d2 sigma, which a pinned hinge needs.
  /// Where a singular value is below 1e-6 of the largest, hessian_by_differences().
  MatN hessian(const model::RobotModel& model, const VecN& u) const;
  /// The same by forward differences of the analytic gradient over the joints (one gradient
  /// each), symmetrised.
  MatN hessian_by_differences(const model::RobotModel& model, const VecN& u) const;
};

}  // namespace slithers::optim::detail
