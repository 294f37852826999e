#pragma once
/// @file kinematics.hpp
/// Forward kinematics and Jacobians of a mobile manipulator by the product of exponentials.
///
/// One step (paper Eq. (7), PAPER.md "Step timing"):
///   world_T_base(k) = world_T_base(k-1) * Exp(V(u_base) dt),   V = sum_j S_base_j u_j
///   world_T_ee(k)   = world_T_base(k) * Exp([S_1] q_1) ... Exp([S_n] q_n) * M
/// where u = [u_base; q] are the model's variables in order.

#include <Eigen/Core>

#include <array>

#include "slithers/core/lie/se3.hpp"
#include "slithers/core/model/robot_model.hpp"

namespace slithers::kinematics {

using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, model::kMaxVariables, 1>;
using Mat6N = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, model::kMaxVariables>;

/// base_T_ee(q) = prod_i Exp([S_i] q_i) M. [MR] Eq. (4.14). q: (num_joints).
lie::SE3 arm_fk(const model::RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Space Jacobian of the arm in the base frame, 6 x num_joints, rows [omega; v]:
/// column i = Ad(Exp(S_1 q_1)...Exp(S_{i-1} q_{i-1})) S_i. [MR] §5.1.1, Eq. (5.11).
Mat6N arm_space_jacobian(const model::RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Base twist per unit time V = sum_j S_j u_j (base frame), from the base variables u_base.
lie::Vec6 base_twist(const model::RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& u_base);

/// world_T_base after one step of duration dt with base velocities u_base.
lie::SE3 advance_base(const model::RobotModel& model, const lie::SE3& world_T_base,
                      const Eigen::Ref<const Eigen::VectorXd>& u_base, double dt);

/// End-effector pose after one step from world_T_base_prev with all variables u (num_variables).
lie::SE3 step_fk(const model::RobotModel& model, const lie::SE3& world_T_base_prev,
                 const Eigen::Ref<const Eigen::VectorXd>& u, double dt);

/// Step FK and its body (right, local) Jacobian with respect to u:
///   world_T_ee(u + d) ~ world_T_ee(u) * Exp(J_b d),  J_b: 6 x num_variables, rows [omega; v].
/// Base columns: Ad(base_T_ee^-1) Jr(V dt) S_j dt (Jr: SE(3) right Jacobian, [SOLA] Eq. (179));
/// arm columns: Ad(base_T_ee^-1) J_s (the arm's space Jacobian). Written for the screw
/// structure: one pass over the joints, no 4x4 products.
struct StepKinematics {
  lie::SE3 world_T_base;  ///< after the step
  lie::SE3 base_T_ee;
  lie::SE3 world_T_ee;
  Mat6N J_body;  ///< d world_T_ee / d u, right perturbation
};
void step_fk_jacobian(const model::RobotModel& model, const lie::SE3& world_T_base_prev,
                      const Eigen::Ref<const Eigen::VectorXd>& u, double dt, StepKinematics& out);

/// d J_b / d u_a for the base columns (6 x num_base), the one part of J_b's derivative that is
/// not a Lie bracket of its columns: base column j is Ad(base_T_ee^-1) Jr(V dt) S_j dt, and
/// Jr(V dt) changes with the base velocities themselves (the joint columns' derivatives are
/// [b_j, b_i], see StepKinematics). In closed form: V dt = (theta about z; rho in the plane) is a
/// planar twist, on which the SE(3) right Jacobian's base columns are SE(2)'s ([SOLA] App. C,
/// SE(2)), functions of theta alone times rho (series below |theta| = 1e-2). Element a (for
/// a < num_base; the others are empty) is d b_j / d u_a over the base columns j.
std::array<Mat6N, 3> base_jacobian_derivative(const model::RobotModel& model,
                                              const Eigen::Ref<const Eigen::VectorXd>& u_base, double dt,
                                              const lie::SE3& base_T_ee);

/// step_fk_jacobian at u + h e_i, from `at` = step_fk_jacobian at u (the same world_T_base_prev
/// and dt), without the product of exponentials: for a joint, T(u + h e_i) = T(u) Exp(b_i h)
/// exactly (b_i: its body column), so the end effector moves by E = Exp(b_i h), the columns
/// before it become Ad(E^-1) b_j and the others are unchanged; for a base velocity, only the
/// base's exponential and its own columns change. Equal to step_fk_jacobian(u + h e_i) up to
/// rounding, in O(n) 6-vector operations (the finite-difference Hessians of the step solvers).
void step_fk_jacobian_moved(const model::RobotModel& model, const lie::SE3& world_T_base_prev,
                            const Eigen::Ref<const Eigen::VectorXd>& u, double dt, const StepKinematics& at, int i,
                            double h, StepKinematics& out);

}  // namespace slithers::kinematics
