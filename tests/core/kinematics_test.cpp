/// Forward kinematics and Jacobians (core/include/slithers/core/kinematics/kinematics.hpp),
/// checked against independent truth:
///  - poses worked out by hand from the screw table of PAPER.md (home pose, single rotated
///    joints, base arcs integrated from the constant-body-velocity ODE);
///  - FK by another route: the product of 4x4 matrix exponentials of hat6(S_i q_i) (Eigen's
///    MatrixFunctions), with the base step as the matrix exponential of hat6(V dt);
///  - the body Jacobian against central differences on SE(3) of that independent FK:
///    J_b e_j ~ (Log(T(u)^-1 T(u + h e_j)) - Log(T(u)^-1 T(u - h e_j))) / 2h;
///  - J_s qdot against the spatial twist differenced from FK.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/lie/se3.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers_test.hpp"

namespace slithers {
namespace {

using Eigen::VectorXd;
using lie::Mat3;
using lie::Mat4;
using lie::Mat6;
using lie::SE3;
using lie::Vec3;
using lie::Vec6;
using testing::kSeed;
using testing::matrix_near;
using testing::se3_near;

constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Independent truth
// ---------------------------------------------------------------------------------------------

/// The UR5e screw table of PAPER.md, with the mount offset (0.34, 0, 0.384) added to p.
struct PaperJoint {
  Vec3 w;
  Vec3 p;
};
std::vector<PaperJoint> paper_ur5e_table() {
  const Vec3 mount(0.34, 0.0, 0.384);
  return {{Vec3(0, 0, 1), Vec3(0, 0, 0.163) + mount},        {Vec3(0, 1, 0), Vec3(0, 0, 0.163) + mount},
          {Vec3(0, 1, 0), Vec3(0.425, 0, 0.162) + mount},    {Vec3(0, 1, 0), Vec3(0.817, 0.133, 0.162) + mount},
          {Vec3(0, 0, -1), Vec3(0.817, 0.133, 0.063) + mount}, {Vec3(0, 1, 0), Vec3(0.817, 0.233, 0.063) + mount}};
}

/// PAPER.md home pose in the base frame.
SE3 paper_home() {
  Mat3 R;
  R << -1, 0, 0,  //
      0, 0, 1,    //
      0, 1, 0;
  return SE3(R, Vec3(0.817 + 0.34, 0.233, 0.063 + 0.384));
}

Mat3 rot_z(double a) {
  Mat3 R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

Mat4 expm(const Vec6& xi) { return lie::hat6(xi).exp(); }

/// base_T_ee by the product of matrix exponentials, [MR] §4.1.1, Eq. (4.14).
Mat4 arm_fk_expm(const model::RobotModel& m, const VectorXd& q) {
  Mat4 T = Mat4::Identity();
  for (int i = 0; i < m.num_joints(); ++i) T = T * expm(m.joints[static_cast<std::size_t>(i)].screw * q(i));
  return T * m.home.matrix();
}

/// world_T_ee after one step (paper Eq. (7)): prev * expm([sum_j S_j u_j] dt) * arm.
Mat4 step_fk_expm(const model::RobotModel& m, const SE3& prev, const VectorXd& u, double dt) {
  const std::vector<Vec6> screws = model::base_screws(m.base_kind);
  Vec6 V = Vec6::Zero();
  for (int j = 0; j < m.num_base(); ++j) V += screws[static_cast<std::size_t>(j)] * u(j);
  return prev.matrix() * expm(V * dt) * arm_fk_expm(m, u.tail(m.num_joints()));
}

SE3 to_se3(const Mat4& m) { return SE3::from_matrix(m); }

std::string describe(const VectorXd& u) {
  std::ostringstream os;
  os.precision(17);
  os << "u = [" << u.transpose() << "] (seed " << kSeed << ")";
  return os.str();
}

/// A fixed-base arm with prismatic joints, built by hand: z-revolute at the origin, x-prismatic,
/// y-revolute through (0.5, 0, 0.2), prismatic along (0, 1, 1)/sqrt2; home at (1, 0, 0.5).
model::RobotModel prismatic_test_model() {
  model::RobotModel m;
  m.name = "prismatic_test";
  m.description = "hand-made fixed-base arm with two prismatic joints";
  m.base_kind = model::BaseKind::kFixed;
  auto revolute = [](const Vec3& w, const Vec3& p) {
    return model::Joint{model::JointType::kRevolute, lie::twist(w, -w.cross(p))};
  };
  auto prismatic = [](const Vec3& v) { return model::Joint{model::JointType::kPrismatic, lie::twist(Vec3::Zero(), v)}; };
  m.joints = {revolute(Vec3::UnitZ(), Vec3::Zero()), prismatic(Vec3::UnitX()),
              revolute(Vec3::UnitY(), Vec3(0.5, 0.0, 0.2)), prismatic(Vec3(0.0, 1.0, 1.0).normalized())};
  for (const char* name : {"j1", "slide_x", "j3", "slide_yz"}) {
    model::Variable v;
    v.name = name;
    v.position = {-2.0, 2.0};
    v.velocity = {-1.0, 1.0};
    m.variables.push_back(v);
  }
  m.home = SE3(Mat3::Identity(), Vec3(1.0, 0.0, 0.5));
  return m;
}

std::vector<model::RobotModel> all_models() {
  return {model::husky_ur5e(), model::holonomic_ur5e(), prismatic_test_model()};
}

/// Random u: base velocities within their bounds, joints within [-2pi, 2pi] (or the joint's
/// finite position bounds).
VectorXd random_u(const model::RobotModel& m, std::mt19937& rng) {
  VectorXd u(m.num_variables());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < m.num_variables(); ++i) {
    const model::Variable& var = m.variables[static_cast<std::size_t>(i)];
    model::Interval box = i < m.num_base() ? var.velocity : var.position;
    if (!std::isfinite(box.lower)) box.lower = -2.0 * kPi;
    if (!std::isfinite(box.upper)) box.upper = 2.0 * kPi;
    u(i) = box.lower + (box.upper - box.lower) * unit(rng);
  }
  return u;
}

// ---------------------------------------------------------------------------------------------
// The built-in models are the paper's
// ---------------------------------------------------------------------------------------------

TEST(KinematicsModel, BuiltinScrewsAndHomeMatchPaperTable) {
  const std::vector<PaperJoint> table = paper_ur5e_table();
  for (const model::RobotModel& m : {model::husky_ur5e(), model::holonomic_ur5e()}) {
    ASSERT_EQ(m.num_joints(), 6) << m.name;
    ASSERT_TRUE(model::validate(m).ok()) << m.name << ": " << model::validate(m).error().message;
    for (std::size_t i = 0; i < 6; ++i) {
      const Vec6 S = lie::twist(table[i].w, -table[i].w.cross(table[i].p));
      EXPECT_TRUE(matrix_near(m.joints[i].screw, S, 1e-12)) << m.name << " joint " << i;
      EXPECT_EQ(m.joints[i].type, model::JointType::kRevolute);
    }
    EXPECT_TRUE(se3_near(m.home, paper_home(), 1e-12)) << m.name;
  }
  EXPECT_EQ(model::husky_ur5e().num_variables(), 8);
  EXPECT_EQ(model::holonomic_ur5e().num_variables(), 9);
  ASSERT_TRUE(model::validate(prismatic_test_model()).ok()) << model::validate(prismatic_test_model()).error().message;
}

TEST(KinematicsBase, BaseTwistByHand) {
  const model::RobotModel husky = model::husky_ur5e(), holo = model::holonomic_ur5e();
  VectorXd ub(2);
  ub << 0.7, -1.5;
  EXPECT_TRUE(matrix_near(kinematics::base_twist(husky, ub), lie::twist(Vec3(0, 0, 0.7), Vec3(-1.5, 0, 0)), 0.0));
  VectorXd uh(3);
  uh << 0.7, -1.5, 0.25;
  EXPECT_TRUE(matrix_near(kinematics::base_twist(holo, uh), lie::twist(Vec3(0, 0, 0.7), Vec3(-1.5, 0.25, 0)), 0.0));
  EXPECT_TRUE(matrix_near(kinematics::base_twist(prismatic_test_model(), VectorXd(0)), Vec6::Zero(), 0.0));
}

// ---------------------------------------------------------------------------------------------
// FK against hand-computed poses
// ---------------------------------------------------------------------------------------------

TEST(KinematicsFk, HomePoseAtZero) {
  for (const model::RobotModel& m : {model::husky_ur5e(), model::holonomic_ur5e()}) {
    EXPECT_TRUE(se3_near(kinematics::arm_fk(m, VectorXd::Zero(6)), paper_home(), 1e-15)) << m.name;
    const VectorXd u = VectorXd::Zero(m.num_variables());
    EXPECT_TRUE(se3_near(kinematics::step_fk(m, SE3::identity(), u, 0.1), paper_home(), 1e-15)) << m.name;
    // The home position by the numbers of PAPER.md: (1.157, 0.233, 0.447).
    EXPECT_TRUE(matrix_near(kinematics::arm_fk(m, VectorXd::Zero(6)).translation(), Vec3(1.157, 0.233, 0.447), 1e-15));
  }
}

TEST(KinematicsFk, ShoulderPanByHalfPi) {
  // Pan axis: z through (0.34, 0, *). The home point (1.157, 0.233) is (0.817, 0.233) from the
  // axis; turned by +90 deg it is (-0.233, 0.817), i.e. (0.107, 0.817) in the base frame; z stays
  // 0.447. R = Rz(90) * M_R = [[0,0,-1],[-1,0,0],[0,1,0]].
  Mat3 R;
  R << 0, 0, -1,  //
      -1, 0, 0,   //
      0, 1, 0;
  const SE3 truth(R, Vec3(0.107, 0.817, 0.447));
  VectorXd q = VectorXd::Zero(6);
  q(0) = kPi / 2.0;
  for (const model::RobotModel& m : {model::husky_ur5e(), model::holonomic_ur5e()})
    EXPECT_TRUE(se3_near(kinematics::arm_fk(m, q), truth, 1e-14)) << m.name;
}

TEST(KinematicsFk, ShoulderLiftByHalfPi) {
  // Lift axis: y through (0.34, 0, 0.547). Home point offset from it: (0.817, 0.233, -0.1). A turn
  // by +90 deg about y maps (x, z) -> (z, -x): offset (-0.1, 0.233, -0.817), so the point is
  // (0.24, 0.233, -0.27). R = Ry(90) * M_R = [[0,1,0],[0,0,1],[1,0,0]].
  Mat3 R;
  R << 0, 1, 0,  //
      0, 0, 1,   //
      1, 0, 0;
  const SE3 truth(R, Vec3(0.24, 0.233, -0.27));
  VectorXd q = VectorXd::Zero(6);
  q(1) = kPi / 2.0;
  EXPECT_TRUE(se3_near(kinematics::arm_fk(model::husky_ur5e(), q), truth, 1e-14));
}

TEST(KinematicsFk, WristThreeTurnsAboutItsAxis) {
  // Wrist 3: y through (1.157, 0.233, 0.447) = the home point, so the point stays put and
  // R = Ry(a) * M_R.
  const double a = 0.7;
  Mat3 Ry;
  Ry << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  VectorXd q = VectorXd::Zero(6);
  q(5) = a;
  const SE3 truth(Ry * paper_home().rotation(), paper_home().translation());
  EXPECT_TRUE(se3_near(kinematics::arm_fk(model::holonomic_ur5e(), q), truth, 1e-14));
}

TEST(KinematicsFk, ElbowAndWristTwoCancel) {
  // Elbow +a, wrist 1 -a (both about y): the forearm turns, the wrist comes back level. Wrist-1
  // axis point (1.157, 0.133, 0.546) turns about the elbow axis through (0.765, *, 0.546): offset
  // (0.392, 0) -> (0.392 cos a, -0.392 sin a) in (x, z). The end effector keeps M_R and is shifted
  // by the same amount as the wrist-1 point.
  const double a = 0.4;
  VectorXd q = VectorXd::Zero(6);
  q(2) = a;
  q(3) = -a;
  const Vec3 shift(0.392 * std::cos(a) - 0.392, 0.0, -0.392 * std::sin(a));
  const SE3 truth(paper_home().rotation(), paper_home().translation() + shift);
  EXPECT_TRUE(se3_near(kinematics::arm_fk(model::husky_ur5e(), q), truth, 1e-14));
}

TEST(KinematicsFk, DifferentialDriveArcByHand) {
  // Constant body velocity (omega about z, v along x) for dt: heading phi = omega dt; the base
  // origin moves on a circle of radius v / omega: (r sin phi, r (1 - cos phi), 0).
  const model::RobotModel m = model::husky_ur5e();
  struct Case {
    double omega, v, dt;
  };
  for (const Case& c : {Case{1.0, 2.0, 0.5}, Case{-kPi, 5.0, 0.2}, Case{0.3, -1.0, 0.1}, Case{1e-9, 1.0, 0.1}}) {
    const double phi = c.omega * c.dt, r = c.v / c.omega;
    // 1 - cos phi written as 2 sin^2(phi/2): at omega = 1e-9, 1 - cos(1e-10) rounds to 0.
    const SE3 base_truth(rot_z(phi), Vec3(r * std::sin(phi), 2.0 * r * std::pow(std::sin(0.5 * phi), 2), 0.0));
    VectorXd ub(2);
    ub << c.omega, c.v;
    EXPECT_TRUE(se3_near(kinematics::advance_base(m, SE3::identity(), ub, c.dt), base_truth, 1e-13)) << c.omega;
    VectorXd u = VectorXd::Zero(8);
    u.head(2) = ub;
    EXPECT_TRUE(se3_near(kinematics::step_fk(m, SE3::identity(), u, c.dt), base_truth * paper_home(), 1e-13));
  }
  // Straight line and turn on the spot.
  VectorXd ub(2);
  ub << 0.0, 2.0;
  EXPECT_TRUE(se3_near(kinematics::advance_base(m, SE3::identity(), ub, 0.1), SE3(Mat3::Identity(), Vec3(0.2, 0, 0)), 1e-15));
  ub << 2.0, 0.0;
  EXPECT_TRUE(se3_near(kinematics::advance_base(m, SE3::identity(), ub, 0.1), SE3(rot_z(0.2), Vec3::Zero()), 1e-15));
}

TEST(KinematicsFk, HolonomicArcByHand) {
  // Body velocity (vx, vy) turning with heading omega t: the displacement is
  // int_0^dt Rz(omega t) (vx, vy) dt = (vx sin phi - vy (1 - cos phi), vx (1 - cos phi) + vy sin phi) / omega.
  const model::RobotModel m = model::holonomic_ur5e();
  const double omega = 1.0, vx = 2.0, vy = 1.0, dt = 0.5, phi = omega * dt;
  const Vec3 p((vx * std::sin(phi) - vy * (1.0 - std::cos(phi))) / omega,
               (vx * (1.0 - std::cos(phi)) + vy * std::sin(phi)) / omega, 0.0);
  VectorXd ub(3);
  ub << omega, vx, vy;
  const SE3 base_truth(rot_z(phi), p);
  EXPECT_TRUE(se3_near(kinematics::advance_base(m, SE3::identity(), ub, dt), base_truth, 1e-14));
  // From a non-trivial previous pose: world_T_base(k) = world_T_base(k-1) * step.
  const SE3 prev(rot_z(0.8), Vec3(3.0, -1.0, 0.0));
  EXPECT_TRUE(se3_near(kinematics::advance_base(m, prev, ub, dt), prev * base_truth, 1e-14));
  // Pure sideways motion.
  ub << 0.0, 0.0, -2.0;
  EXPECT_TRUE(se3_near(kinematics::advance_base(m, prev, ub, 0.2), prev * SE3(Mat3::Identity(), Vec3(0, -0.4, 0)), 1e-15));
}

TEST(KinematicsFk, BaseArcWithPanJointByHand) {
  // Both pieces by hand, composed: prev * arc(omega, v, dt) * pan(pi/2).
  const model::RobotModel m = model::husky_ur5e();
  const double omega = 1.0, v = 2.0, dt = 0.5, phi = omega * dt;
  const SE3 arc(rot_z(phi), Vec3(2.0 * std::sin(phi), 2.0 * (1.0 - std::cos(phi)), 0.0));
  Mat3 R;
  R << 0, 0, -1, -1, 0, 0, 0, 1, 0;
  const SE3 pan(R, Vec3(0.107, 0.817, 0.447));
  const SE3 prev(rot_z(-2.0), Vec3(0.5, 0.25, 0.0));
  VectorXd u = VectorXd::Zero(8);
  u(0) = omega;
  u(1) = v;
  u(2) = kPi / 2.0;
  EXPECT_TRUE(se3_near(kinematics::step_fk(m, prev, u, dt), prev * arc * pan, 1e-14));
}

TEST(KinematicsFk, PrismaticModelByHand) {
  // Slide x by 0.3, then turn the z-revolute by pi/2: the home point (1, 0, 0.5) goes to
  // (1.3, 0, 0.5), then to (0, 1.3, 0.5), and R = Rz(90).
  const model::RobotModel m = prismatic_test_model();
  VectorXd q(4);
  q << kPi / 2.0, 0.3, 0.0, 0.0;
  EXPECT_TRUE(se3_near(kinematics::arm_fk(m, q), SE3(rot_z(kPi / 2.0), Vec3(0.0, 1.3, 0.5)), 1e-15));
  // The last slide moves the end effector along (0, 1, 1)/sqrt2 by 0.5 (it is the last joint).
  q << 0.0, 0.0, 0.0, 0.5;
  EXPECT_TRUE(se3_near(kinematics::arm_fk(m, q), SE3(Mat3::Identity(), Vec3(1.0, 0.5 / std::sqrt(2.0), 0.5 + 0.5 / std::sqrt(2.0))), 1e-15));
  // Fixed base: step_fk is prev * arm_fk, whatever dt.
  const SE3 prev(rot_z(0.3), Vec3(1.0, 2.0, 3.0));
  EXPECT_TRUE(se3_near(kinematics::step_fk(m, prev, q, 0.1), prev * kinematics::arm_fk(m, q), 1e-15));
  EXPECT_TRUE(se3_near(kinematics::advance_base(m, prev, VectorXd(0), 0.1), prev, 0.0));
}

// ---------------------------------------------------------------------------------------------
// FK by an independent route
// ---------------------------------------------------------------------------------------------

TEST(KinematicsFk, MatchesProductOfMatrixExponentials) {
  std::mt19937 rng{kSeed};
  std::uniform_real_distribution<double> dt_dist(0.05, 0.5);
  for (const model::RobotModel& m : all_models()) {
    for (int i = 0; i < 200; ++i) {
      const VectorXd u = random_u(m, rng);
      const VectorXd q = u.tail(m.num_joints());
      const SE3 prev = testing::random_pose(rng);
      const double dt = dt_dist(rng);
      EXPECT_TRUE(se3_near(kinematics::arm_fk(m, q), to_se3(arm_fk_expm(m, q)), 1e-12)) << m.name << " " << describe(u);
      const SE3 step = kinematics::step_fk(m, prev, u, dt);
      EXPECT_TRUE(se3_near(step, to_se3(step_fk_expm(m, prev, u, dt)), 1e-12)) << m.name << " " << describe(u);
      // The pieces compose as documented.
      const SE3 base = kinematics::advance_base(m, prev, u.head(m.num_base()), dt);
      EXPECT_TRUE(se3_near(step, base * kinematics::arm_fk(m, q), 1e-13)) << m.name;
      kinematics::StepKinematics sk;
      kinematics::step_fk_jacobian(m, prev, u, dt, sk);
      EXPECT_TRUE(se3_near(sk.world_T_base, base, 1e-13)) << m.name;
      EXPECT_TRUE(se3_near(sk.base_T_ee, kinematics::arm_fk(m, q), 1e-13)) << m.name;
      EXPECT_TRUE(se3_near(sk.world_T_ee, step, 1e-13)) << m.name;
      EXPECT_TRUE(matrix_near(sk.world_T_ee.rotation().transpose() * sk.world_T_ee.rotation(), Mat3::Identity(), 1e-14));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Jacobians against central differences
// ---------------------------------------------------------------------------------------------

constexpr double kH = 1e-6;
// Central differences with h = 1e-6 on poses of size ~1-10: truncation ~h^2 ~ 1e-12, rounding
// ~eps * |T| / h ~ 1e-9.
constexpr double kJacTol = 1e-7;

/// Body Jacobian of world_T_ee(u) by central differences of the matrix-exponential FK.
Eigen::MatrixXd fd_body_jacobian(const model::RobotModel& m, const SE3& prev, const VectorXd& u, double dt) {
  Eigen::MatrixXd J(6, m.num_variables());
  const SE3 T0inv = to_se3(step_fk_expm(m, prev, u, dt)).inverse();
  for (int j = 0; j < m.num_variables(); ++j) {
    VectorXd up = u, um = u;
    up(j) += kH;
    um(j) -= kH;
    J.col(j) = ((T0inv * to_se3(step_fk_expm(m, prev, up, dt))).log() -
                (T0inv * to_se3(step_fk_expm(m, prev, um, dt))).log()) /
               (2.0 * kH);
  }
  return J;
}

void expect_body_jacobian(const model::RobotModel& m, const SE3& prev, const VectorXd& u, double dt) {
  kinematics::StepKinematics sk;
  kinematics::step_fk_jacobian(m, prev, u, dt, sk);
  ASSERT_EQ(sk.J_body.cols(), m.num_variables()) << m.name;
  EXPECT_TRUE(matrix_near(Eigen::MatrixXd(sk.J_body), fd_body_jacobian(m, prev, u, dt), kJacTol))
      << m.name << " dt " << dt << " " << describe(u);
}

TEST(KinematicsJacobian, BodyJacobianMatchesCentralDifferences) {
  std::mt19937 rng{kSeed + 1};
  std::uniform_real_distribution<double> dt_dist(0.05, 0.5);
  for (const model::RobotModel& m : all_models()) {
    for (int i = 0; i < 200; ++i) {
      const VectorXd u = random_u(m, rng);
      const SE3 prev = testing::random_pose(rng);
      const double dt = i % 3 == 0 ? 0.1 : (i % 3 == 1 ? 0.2 : dt_dist(rng));
      expect_body_jacobian(m, prev, u, dt);
    }
  }
}

TEST(KinematicsJacobian, BodyJacobianAtSpecialConfigurations) {
  // Zero velocities (the Taylor branches of Jr(V dt)), tiny turn rates, the bounds, and the arm
  // at home (several joint axes parallel: a singular arm, still a well-defined Jacobian).
  for (const model::RobotModel& m : all_models()) {
    const int nb = m.num_base();
    std::vector<VectorXd> us;
    us.push_back(VectorXd::Zero(m.num_variables()));
    for (const double w : {1e-12, 1e-8, 1e-4, 1e-2, kPi}) {
      VectorXd u = VectorXd::Zero(m.num_variables());
      if (nb > 0) {
        u(0) = w;
        for (int j = 1; j < nb; ++j) u(j) = 1.5 * j;
      }
      us.push_back(u);
    }
    for (const VectorXd& u : us) {
      expect_body_jacobian(m, SE3::identity(), u, 0.1);
      expect_body_jacobian(m, SE3(rot_z(1.0), Vec3(1.0, 2.0, 0.0)), u, 0.2);
    }
  }
}

TEST(KinematicsJacobian, BodyJacobianOfHuskyAtHomeByHand) {
  // At u = 0, base at the origin: the base-v column is the unit x-translation seen in the EE frame,
  // M_R^T (1, 0, 0) = (-1, 0, 0); the base-omega column is Ad(M^-1) (0,0,1, 0,0,0).
  const model::RobotModel m = model::husky_ur5e();
  kinematics::StepKinematics sk;
  kinematics::step_fk_jacobian(m, SE3::identity(), VectorXd::Zero(8), 0.1, sk);
  const double dt = 0.1;
  EXPECT_TRUE(matrix_near(sk.J_body.col(1), lie::twist(Vec3::Zero(), Vec3(-dt, 0, 0)), 1e-15));
  // omega about base z through the base origin moves the EE point p = (1.157, 0.233, 0.447) at
  // z x p = (-0.233, 1.157, 0) in the base frame, M_R^T (-0.233, 1.157, 0) = (0.233, 0, 1.157) in
  // the EE frame; the angular part is M_R^T z = (0, 1, 0).
  const Vec6 col0 = lie::twist(Vec3(0, dt, 0), Vec3(0.233 * dt, 0, 1.157 * dt));
  EXPECT_TRUE(matrix_near(sk.J_body.col(0), col0, 1e-15));
}

TEST(KinematicsJacobian, SpaceJacobianTimesRatesIsTheDifferencedTwist) {
  // [MR] §5.1.1: [V_s] = dT/dt T^-1 = [J_s qdot]; and the body twist [V_b] = T^-1 dT/dt.
  std::mt19937 rng{kSeed + 2};
  std::normal_distribution<double> g(0.0, 1.0);
  for (const model::RobotModel& m : all_models()) {
    const int n = m.num_joints();
    for (int i = 0; i < 200; ++i) {
      const VectorXd q = random_u(m, rng).tail(n);
      VectorXd qdot(n);
      for (int j = 0; j < n; ++j) qdot(j) = g(rng);
      const SE3 T = kinematics::arm_fk(m, q);
      const SE3 Tp = kinematics::arm_fk(m, q + kH * qdot), Tm = kinematics::arm_fk(m, q - kH * qdot);
      const Vec6 Vs = ((Tp * T.inverse()).log() - (Tm * T.inverse()).log()) / (2.0 * kH);
      const Vec6 Vb = ((T.inverse() * Tp).log() - (T.inverse() * Tm).log()) / (2.0 * kH);
      const kinematics::Mat6N Js = kinematics::arm_space_jacobian(m, q);
      ASSERT_EQ(Js.cols(), n);
      EXPECT_TRUE(matrix_near(Js * qdot, Vs, kJacTol * (1.0 + qdot.norm()))) << m.name << " " << describe(q);
      EXPECT_TRUE(matrix_near(T.adjoint_inv_apply(Js * qdot), Vb, kJacTol * (1.0 + qdot.norm()))) << m.name;
      // Column 1 is S_1 itself; with q = 0 every column is its screw.
      EXPECT_TRUE(matrix_near(Js.col(0), m.joints[0].screw, 0.0)) << m.name;
    }
    const kinematics::Mat6N J0 = kinematics::arm_space_jacobian(m, VectorXd::Zero(n));
    for (int j = 0; j < n; ++j)
      EXPECT_TRUE(matrix_near(J0.col(j), m.joints[static_cast<std::size_t>(j)].screw, 1e-15)) << m.name << " " << j;
  }
}

TEST(KinematicsJacobian, ArmColumnsOfBodyJacobianAreAdjointOfSpaceJacobian) {
  // The documented structure: arm columns = Ad(base_T_ee^-1) J_s.
  std::mt19937 rng{kSeed + 3};
  for (const model::RobotModel& m : all_models()) {
    for (int i = 0; i < 50; ++i) {
      const VectorXd u = random_u(m, rng);
      kinematics::StepKinematics sk;
      kinematics::step_fk_jacobian(m, testing::random_pose(rng), u, 0.1, sk);
      const kinematics::Mat6N Js = kinematics::arm_space_jacobian(m, u.tail(m.num_joints()));
      const Eigen::MatrixXd expected = sk.base_T_ee.inverse().adjoint() * Js;
      EXPECT_TRUE(matrix_near(Eigen::MatrixXd(sk.J_body.rightCols(m.num_joints())), expected, 1e-12)) << m.name;
    }
  }
}

TEST(KinematicsJacobian, BaseColumnDerivativeMatchesCentralDifferences) {
  // d b_j / d u_a of the base columns against central differences of step_fk_jacobian, with
  // turn angles omega dt at zero, inside and outside the series' range (1e-2) and up to 2.5 rad.
  std::mt19937 rng{kSeed + 5};
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const model::RobotModel& m : {model::husky_ur5e(), model::holonomic_ur5e()}) {
    const int nb = m.num_base();
    for (const double theta : {0.0, 1e-7, -3e-3, 0.00999, 0.01001, -0.2, 1.3, 2.5}) {
      for (const double dt : {0.05, 0.2}) {
        VectorXd u = random_u(m, rng);
        u(0) = theta / dt;
        for (int j = 1; j < nb; ++j) u(j) = 2.0 * unit(rng);
        kinematics::StepKinematics at;
        const SE3 prev = testing::random_pose(rng);
        kinematics::step_fk_jacobian(m, prev, u, dt, at);
        const auto derivative = kinematics::base_jacobian_derivative(m, u.head(nb), dt, at.base_T_ee);
        for (int a = 0; a < nb; ++a) {
          const kinematics::Mat6N& d = derivative[static_cast<std::size_t>(a)];
          const double h = 1e-5;
          VectorXd up = u, um = u;
          up(a) += h;
          um(a) -= h;
          kinematics::StepKinematics kp, km;
          kinematics::step_fk_jacobian(m, prev, up, dt, kp);
          kinematics::step_fk_jacobian(m, prev, um, dt, km);
          const Eigen::MatrixXd fd = (kp.J_body.leftCols(nb) - km.J_body.leftCols(nb)) / (up(a) - um(a));
          EXPECT_TRUE(matrix_near(Eigen::MatrixXd(d), fd, 1e-8))
              << m.name << " theta " << theta << " dt " << dt << " a " << a << "\n" << d << "\n" << fd;
        }
      }
    }
  }
}

TEST(KinematicsJacobian, MovedKinematicsEqualsAFullEvaluationAtTheMovedVariables) {
  // step_fk_jacobian_moved is exact for any move h (not a linearisation): T(u + h e_i) =
  // T(u) Exp(b_i h) for a joint, a new base exponential for a base velocity. So it must equal
  // step_fk_jacobian at u + h e_i to rounding, for every variable of every base kind, for the
  // finite-difference steps it is used with (1e-6) and for large moves alike.
  std::mt19937 rng{kSeed + 4};
  for (const model::RobotModel& m : all_models()) {
    for (int trial = 0; trial < 30; ++trial) {
      const VectorXd u = random_u(m, rng);
      const SE3 prev = testing::random_pose(rng);
      const double dt = trial % 2 == 0 ? 0.1 : 0.2;
      kinematics::StepKinematics at, moved, full;
      kinematics::step_fk_jacobian(m, prev, u, dt, at);
      for (int i = 0; i < m.num_variables(); ++i) {
        for (const double h : {1e-6, -0.3, 1.7}) {
          VectorXd x = u;
          x(i) += h;
          kinematics::step_fk_jacobian_moved(m, prev, u, dt, at, i, x(i) - u(i), moved);
          kinematics::step_fk_jacobian(m, prev, x, dt, full);
          const std::string where = m.name + " variable " + std::to_string(i) + " h " + std::to_string(h);
          EXPECT_TRUE(se3_near(moved.world_T_ee, full.world_T_ee, 1e-12)) << where;
          EXPECT_TRUE(se3_near(moved.base_T_ee, full.base_T_ee, 1e-12)) << where;
          EXPECT_TRUE(se3_near(moved.world_T_base, full.world_T_base, 1e-12)) << where;
          EXPECT_TRUE(matrix_near(Eigen::MatrixXd(moved.J_body), Eigen::MatrixXd(full.J_body), 1e-12)) << where;
        }
      }
    }
  }
}

}  // namespace
}  // namespace slithers
