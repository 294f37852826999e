#include "slithers/core/kinematics/kinematics.hpp"

#include <cmath>

namespace slithers::kinematics {

using lie::Mat3;
using lie::SE3;
using lie::Vec3;
using lie::Vec6;

namespace {

/// Exp([S] q) for one joint, written for the screw structure. Revolute (|w| = 1, v = -w x p):
/// R = I + sin q [w] + (1 - cos q) [w]^2, t = (I - R) p with p = w x v the axis point nearest the
/// origin ([MR] Eq. (3.88) with w . v = 0). Prismatic (w = 0): R = I, t = v q.
SE3 joint_exp(const model::Joint& joint, double q) {
  if (joint.type == model::JointType::kPrismatic) return {Mat3::Identity(), joint.screw.tail<3>() * q};
  const Vec3 w = joint.screw.head<3>();
  const Vec3 p = w.cross(joint.screw.tail<3>());
  const double s = std::sin(q), c = std::cos(q);
  const Mat3 W = lie::hat(w);
  const Mat3 R = Mat3::Identity() + s * W + (1.0 - c) * (W * W);
  return {R, p - R * p};
}

/// The base's part of step_fk_jacobian: out.world_T_base after the step, and the base columns
/// of out.J_body in the base frame after it (not yet Ad(base_T_ee^-1)): d/du_j Exp(V dt) =
/// Exp(V dt) * Exp(Jr(V dt) S_j dt d), a body twist at the base after the step, which is the base
/// frame of the arm's space Jacobian. [SOLA] Eq. (179).
void base_step(const model::RobotModel& model, const SE3& world_T_base_prev,
               const Eigen::Ref<const Eigen::VectorXd>& u_base, double dt, StepKinematics& out) {
  const int nb = model.num_base();
  if (nb == 0) {
    out.world_T_base = world_T_base_prev;
    return;
  }
  const Vec6 xi = base_twist(model, u_base) * dt;
  out.world_T_base = world_T_base_prev * SE3::exp(xi);
  const lie::Mat6 Jr = lie::se3_right_jacobian(xi);
  // Base screws are the unit twists e_2 (omega), e_3 (v / vx), e_4 (vy): Jr S_j = Jr.col(2 + j).
  for (int j = 0; j < nb; ++j) out.J_body.col(j) = Jr.col(2 + j) * dt;
}

}  // namespace

SE3 arm_fk(const model::RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q) {
  SE3 T;
  for (int i = 0; i < model.num_joints(); ++i) T = T * joint_exp(model.joints[static_cast<std::size_t>(i)], q(i));
  return T * model.home;
}

Mat6N arm_space_jacobian(const model::RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q) {
  Mat6N J(6, model.num_joints());
  SE3 T;
  for (int i = 0; i < model.num_joints(); ++i) {
    const auto& joint = model.joints[static_cast<std::size_t>(i)];
    J.col(i) = T.adjoint_apply(joint.screw);
    T = T * joint_exp(joint, q(i));
  }
  return J;
}

Vec6 base_twist(const model::RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& u_base) {
  // The three kinds' screws are unit axes of the base frame (model::base_screws): read them
  // directly instead of summing 6-vectors.
  Vec6 V = Vec6::Zero();
  switch (model.base_kind) {
    case model::BaseKind::kFixed: break;
    case model::BaseKind::kDifferentialDrive:
      V(2) = u_base(0);
      V(3) = u_base(1);
      break;
    case model::BaseKind::kHolonomic:
      V(2) = u_base(0);
      V(3) = u_base(1);
      V(4) = u_base(2);
      break;
  }
  return V;
}

SE3 advance_base(const model::RobotModel& model, const SE3& world_T_base,
                 const Eigen::Ref<const Eigen::VectorXd>& u_base, double dt) {
  if (model.num_base() == 0) return world_T_base;
  return world_T_base * SE3::exp(base_twist(model, u_base) * dt);
}

SE3 step_fk(const model::RobotModel& model, const SE3& world_T_base_prev,
            const Eigen::Ref<const Eigen::VectorXd>& u, double dt) {
  const int nb = model.num_base();
  const SE3 world_T_base = advance_base(model, world_T_base_prev, u.head(nb), dt);
  return world_T_base * arm_fk(model, u.tail(model.num_joints()));
}

void step_fk_jacobian(const model::RobotModel& model, const SE3& world_T_base_prev,
                      const Eigen::Ref<const Eigen::VectorXd>& u, double dt, StepKinematics& out) {
  const int nb = model.num_base();
  const int nj = model.num_joints();
  out.J_body.resize(6, nb + nj);

  // Arm: space Jacobian columns in the base frame while accumulating the product of exponentials.
  SE3 T;
  for (int i = 0; i < nj; ++i) {
    const auto& joint = model.joints[static_cast<std::size_t>(i)];
    out.J_body.col(nb + i) = T.adjoint_apply(joint.screw);
    T = T * joint_exp(joint, u(nb + i));
  }
  out.base_T_ee = T * model.home;

  base_step(model, world_T_base_prev, u.head(nb), dt, out);
  out.world_T_ee = out.world_T_base * out.base_T_ee;

  // Base-frame twists -> end-effector body twists: Ad(base_T_ee^-1).
  for (int c = 0; c < nb + nj; ++c) out.J_body.col(c) = out.base_T_ee.adjoint_inv_apply(out.J_body.col(c));
}

std::array<Mat6N, 3> base_jacobian_derivative(const model::RobotModel& model,
                                              const Eigen::Ref<const Eigen::VectorXd>& u_base, double dt,
                                              const SE3& base_T_ee) {
  const int nb = model.num_base();
  std::array<Mat6N, 3> out;
  if (nb == 0) return out;
  // V dt = (0, 0, theta; rho1, rho2, 0): theta = omega dt, rho = (v_x, v_y) dt (v_y = 0 for a
  // differential drive). SE(2)'s right Jacobian gives the base frame columns Jr S_j:
  //   omega: (0, 0, 1; rho1 C - rho2 D, rho1 D + rho2 C, 0),  v_x: (0; A, -B, 0),  v_y: (0; B, A, 0)
  // with A = sin(t) / t, B = (1 - cos t) / t, C = (t - sin t) / t^2, D = (1 - cos t) / t^2.
  const double t = u_base(0) * dt, r1 = u_base(1) * dt, r2 = nb > 2 ? u_base(2) * dt : 0.0;
  double A1, B1, C, D, C1, D1;  // A', B', C, D, C', D' (' = d / d theta)
  if (std::abs(t) < 1e-2) {
    const double t2 = t * t;
    A1 = t * (-1.0 / 3.0 + t2 * (1.0 / 30.0 - t2 / 840.0));
    B1 = 0.5 + t2 * (-1.0 / 8.0 + t2 / 144.0);
    C = t * (1.0 / 6.0 + t2 * (-1.0 / 120.0 + t2 / 5040.0));
    D = 0.5 + t2 * (-1.0 / 24.0 + t2 / 720.0);
    C1 = 1.0 / 6.0 + t2 * (-1.0 / 40.0 + t2 / 1008.0);
    D1 = t * (-1.0 / 12.0 + t2 * (1.0 / 180.0 - t2 / 6720.0));
  } else {
    const double s = std::sin(t), h = std::sin(0.5 * t), omc = 2.0 * h * h;  // 1 - cos t
    const double c = 1.0 - omc;
    A1 = (t * c - s) / (t * t);
    B1 = (t * s - omc) / (t * t);
    C = (t - s) / (t * t);
    D = omc / (t * t);
    C1 = (omc * t - 2.0 * (t - s)) / (t * t * t);
    D1 = (t * s - 2.0 * omc) / (t * t * t);
  }
  // d (Jr S_j) / d xi_a, xi = (theta, rho1, rho2), in the base frame; b_j = Ad(base_T_ee^-1)
  // Jr S_j dt and d xi_a / d u_a = dt. Only theta moves the v_x and v_y columns.
  const double s2 = dt * dt;
  const auto column = [&](double x, double y) { return base_T_ee.adjoint_inv_apply(Vec6(0, 0, 0, x * s2, y * s2, 0)); };
  for (int a = 0; a < nb; ++a) out[static_cast<std::size_t>(a)] = Mat6N::Zero(6, nb);
  out[0].col(0) = column(r1 * C1 - r2 * D1, r1 * D1 + r2 * C1);
  out[0].col(1) = column(A1, -B1);
  if (nb > 2) out[0].col(2) = column(B1, A1);
  out[1].col(0) = column(C, D);
  if (nb > 2) out[2].col(0) = column(-D, C);
  return out;
}

void step_fk_jacobian_moved(const model::RobotModel& model, const SE3& world_T_base_prev,
                            const Eigen::Ref<const Eigen::VectorXd>& u, double dt, const StepKinematics& at, int i,
                            double h, StepKinematics& out) {
  const int nb = model.num_base();
  out.J_body = at.J_body;
  if (i >= nb) {
    // Exp(S_i (q_i + h)) = Exp(S_i q_i) Exp(S_i h), and moving Exp(S_i h) past the joints after
    // i conjugates it into Exp(b_i h): the columns j < i are Ad(X_j^-1) S_j with X_j' = X_j E.
    const SE3 E = SE3::exp(at.J_body.col(i) * h);
    out.world_T_base = at.world_T_base;
    out.base_T_ee = at.base_T_ee * E;
    out.world_T_ee = at.world_T_ee * E;
    for (int c = 0; c < i; ++c) out.J_body.col(c) = E.adjoint_inv_apply(at.J_body.col(c));
    return;
  }
  VecN ub = u.head(nb);
  ub(i) += h;
  base_step(model, world_T_base_prev, ub, dt, out);
  out.base_T_ee = at.base_T_ee;
  out.world_T_ee = out.world_T_base * out.base_T_ee;
  for (int j = 0; j < nb; ++j) out.J_body.col(j) = out.base_T_ee.adjoint_inv_apply(out.J_body.col(j));
}

}  // namespace slithers::kinematics
