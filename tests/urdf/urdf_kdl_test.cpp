// Forward kinematics of URDF-imported models against KDL (orocos_kdl + kdl_parser), an
// independent implementation that reads the same URDF with its own tree walk and composes
// per-segment frames (no screw axes). 1,000 seeded random configurations within the limits;
// position and rotation must agree to 1e-9. The space Jacobian is checked against KDL's too.

#include <gtest/gtest.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/model/urdf.hpp"
#include "slithers_test.hpp"

namespace slithers {
namespace {

using model::RobotModel;
using model::UrdfImportOptions;

std::string read_shared_urdf(const std::string& file) {
  std::ifstream in(testing::urdf_file(file));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

lie::SE3 to_se3(const KDL::Frame& f) {
  lie::Mat3 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = f.M(r, c);
  return {R, lie::Vec3(f.p.x(), f.p.y(), f.p.z())};
}

struct Figures {
  double max_position_error = 0.0;  // m
  double max_rotation_error = 0.0;  // rad
  double max_jacobian_error = 0.0;
};

/// Samples `n` configurations within the model's position limits (continuous joints in
/// [-2 pi, 2 pi]) and compares arm_fk with KDL's ChainFkSolverPos_recursive on base->tip.
::testing::AssertionResult fk_matches_kdl(const std::string& xml, const UrdfImportOptions& options,
                                          const std::string& kdl_base, const std::string& kdl_tip, int n,
                                          double tol, Figures& fig) {
  if (xml.empty()) return ::testing::AssertionFailure() << "empty URDF text (file not found?)";
  auto imported = model::load_urdf(xml, options);
  if (!imported.ok()) return ::testing::AssertionFailure() << "load_urdf: " << imported.error().message;
  const RobotModel& m = imported.value();

  KDL::Tree tree;
  if (!kdl_parser::treeFromString(xml, tree)) return ::testing::AssertionFailure() << "kdl_parser failed";
  KDL::Chain chain;
  if (!tree.getChain(kdl_base, kdl_tip, chain))
    return ::testing::AssertionFailure() << "KDL getChain(" << kdl_base << ", " << kdl_tip << ") failed";
  if (static_cast<int>(chain.getNrOfJoints()) != m.num_joints())
    return ::testing::AssertionFailure() << "joint count: KDL " << chain.getNrOfJoints() << ", imported "
                                         << m.num_joints();

  // KDL joint k -> our variable, by URDF joint name (must also be the same order).
  std::vector<int> arm_index;
  for (const KDL::Segment& seg : chain.segments) {
    if (seg.getJoint().getType() == KDL::Joint::None) continue;
    const int idx = m.index_of(seg.getJoint().getName());
    if (idx < 0) return ::testing::AssertionFailure() << "KDL joint " << seg.getJoint().getName() << " not in model";
    arm_index.push_back(idx - m.num_base());
  }
  for (int k = 0; k < m.num_joints(); ++k)
    if (arm_index[static_cast<std::size_t>(k)] != k) return ::testing::AssertionFailure() << "joint order differs at " << k;

  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac_solver(chain);
  std::mt19937 rng{testing::kSeed};
  const unsigned nj = chain.getNrOfJoints();
  KDL::JntArray q_kdl(nj);
  Eigen::VectorXd q(m.num_joints());
  for (int s = 0; s < n; ++s) {
    for (int k = 0; k < m.num_joints(); ++k) {
      const model::Interval& lim = m.variables[static_cast<std::size_t>(m.num_base() + k)].position;
      const double lo = lim.bounded() ? lim.lower : -2.0 * std::numbers::pi;
      const double hi = lim.bounded() ? lim.upper : 2.0 * std::numbers::pi;
      q[k] = std::uniform_real_distribution<double>(lo, hi)(rng);
      q_kdl(static_cast<unsigned>(k)) = q[k];
    }
    KDL::Frame f;
    if (fk.JntToCart(q_kdl, f) < 0) return ::testing::AssertionFailure() << "KDL FK failed";
    const lie::SE3 kdl_T = to_se3(f);
    const lie::SE3 our_T = kinematics::arm_fk(m, q);
    const double dp = (kdl_T.translation() - our_T.translation()).norm();
    // Geodesic angle from the Frobenius norm, exact to first order and without acos's loss near 0.
    const double dr = (kdl_T.rotation().transpose() * our_T.rotation() - lie::Mat3::Identity()).norm() / std::sqrt(2.0);
    fig.max_position_error = std::max(fig.max_position_error, dp);
    fig.max_rotation_error = std::max(fig.max_rotation_error, dr);
    if (!(dp <= tol && dr <= tol)) {
      return ::testing::AssertionFailure() << "sample " << s << " (seed " << testing::kSeed << "): position error "
                                           << dp << " m, rotation error " << dr << " rad > " << tol
                                           << "\nq = " << q.transpose() << "\n"
                                           << testing::se3_near(kdl_T, our_T, 0.0).message();
    }

    // KDL's Jacobian: rows [v; omega], reference point at the tip, base-frame axes. Ours: space
    // form [omega; v_s] with v_s the velocity of the point at the base origin, v_s = v_tip + p x w.
    KDL::Jacobian jk(nj);
    if (jac_solver.JntToJac(q_kdl, jk) < 0) return ::testing::AssertionFailure() << "KDL Jacobian failed";
    const kinematics::Mat6N J_s = kinematics::arm_space_jacobian(m, q);
    const lie::Vec3 p = kdl_T.translation();
    for (unsigned c = 0; c < nj; ++c) {
      const lie::Vec3 v_tip(jk(0, c), jk(1, c), jk(2, c));
      const lie::Vec3 w(jk(3, c), jk(4, c), jk(5, c));
      const lie::Vec6 expected = lie::twist(w, v_tip + p.cross(w));
      const double dj = (J_s.col(static_cast<Eigen::Index>(c)) - expected).cwiseAbs().maxCoeff();
      fig.max_jacobian_error = std::max(fig.max_jacobian_error, dj);
      if (!(dj <= tol)) {
        return ::testing::AssertionFailure() << "sample " << s << ": Jacobian column " << c << " differs by " << dj
                                             << "\nours " << J_s.col(static_cast<Eigen::Index>(c)).transpose()
                                             << "\nKDL  " << expected.transpose();
      }
    }
  }
  return ::testing::AssertionSuccess();
}

void report(const std::string& what, const Figures& f) {
  std::cout << "[ figures  ] " << what << ": max position error " << f.max_position_error << " m, max rotation error "
            << f.max_rotation_error << " rad, max Jacobian error " << f.max_jacobian_error << "\n";
  ::testing::Test::RecordProperty("max_position_error_m", std::to_string(f.max_position_error));
  ::testing::Test::RecordProperty("max_rotation_error_rad", std::to_string(f.max_rotation_error));
}

constexpr int kSamples = 1000;
constexpr double kTol = 1e-9;

TEST(UrdfKdl, Ur5eDefaultChainMatchesKdl) {
  // Defaults: base = root link ("world"), tip = "tool0" (see urdf_import_test.cpp).
  Figures fig;
  EXPECT_TRUE(fk_matches_kdl(read_shared_urdf("ur5e.urdf"), {}, "world", "tool0", kSamples, kTol, fig));
  report("ur5e world->tool0", fig);
}

TEST(UrdfKdl, Ur5eBaseLinkToEeLinkMatchesKdl) {
  UrdfImportOptions o;
  o.base_link = "base_link";
  o.tip_link = "ee_link";
  Figures fig;
  EXPECT_TRUE(fk_matches_kdl(read_shared_urdf("ur5e.urdf"), o, "base_link", "ee_link", kSamples, kTol, fig));
  report("ur5e base_link->ee_link", fig);
}

TEST(UrdfKdl, HuskyBaseLinkToToolMatchesKdl) {
  UrdfImportOptions o;
  o.base_link = "base_link";
  o.tip_link = "ur_arm_tool0";
  o.base_kind = model::BaseKind::kDifferentialDrive;
  Figures fig;
  EXPECT_TRUE(fk_matches_kdl(read_shared_urdf("husky_ur5e.urdf"), o, "base_link", "ur_arm_tool0", kSamples, kTol, fig));
  report("husky_ur5e base_link->ur_arm_tool0", fig);
}

TEST(UrdfKdl, HuskyBaseLinkToFlangeMatchesKdl) {
  UrdfImportOptions o;
  o.base_link = "base_link";
  o.tip_link = "ur_arm_flange";
  o.base_kind = model::BaseKind::kHolonomic;
  Figures fig;
  EXPECT_TRUE(fk_matches_kdl(read_shared_urdf("husky_ur5e.urdf"), o, "base_link", "ur_arm_flange", kSamples, kTol, fig));
  report("husky_ur5e base_link->ur_arm_flange", fig);
}

TEST(UrdfKdl, HuskyArmOnlyChainMatchesKdl) {
  // A chain that starts inside the tree (the arm's own base frame).
  UrdfImportOptions o;
  o.base_link = "ur_arm_base_link";
  o.tip_link = "ur_arm_wrist_3_link";
  Figures fig;
  EXPECT_TRUE(fk_matches_kdl(read_shared_urdf("husky_ur5e.urdf"), o, "ur_arm_base_link", "ur_arm_wrist_3_link", kSamples, kTol, fig));
  report("husky_ur5e ur_arm_base_link->ur_arm_wrist_3_link", fig);
}

// Every joint kind the importer supports, non-unit axes, rotated origins and fixed joints between
// moving ones: KDL normalises the axes and composes the same frames independently.
constexpr const char* kMixedUrdf = R"(<?xml version="1.0"?>
<robot name="mixed">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/><link name="tip"/>
  <joint name="mount" type="fixed"><parent link="base"/><child link="a"/>
    <origin xyz="0.3 -0.2 0.5" rpy="0.3 -0.7 1.1"/></joint>
  <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0.1 0.2 0.3" rpy="-0.4 0.2 0.9"/><axis xyz="1 2 -0.5"/>
    <limit lower="-0.4" upper="0.8" velocity="0.5" effort="10"/></joint>
  <joint name="turn" type="continuous"><parent link="b"/><child link="c"/>
    <origin xyz="0 0.4 -0.1" rpy="1.2 0 -0.3"/><axis xyz="0 0 3"/></joint>
  <joint name="offset" type="fixed"><parent link="c"/><child link="d"/>
    <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/></joint>
  <joint name="hinge" type="revolute"><parent link="d"/><child link="e"/>
    <origin xyz="-0.2 0.1 0.6" rpy="2.0 -1.0 0.5"/><axis xyz="0.6 -0.8 0"/>
    <limit lower="-2.5" upper="1.5" velocity="2" effort="10"/></joint>
  <joint name="tool" type="fixed"><parent link="e"/><child link="tip"/>
    <origin xyz="0 0 0.15" rpy="3.0 0.1 -2.0"/></joint>
</robot>)";

TEST(UrdfKdl, MixedJointKindsMatchKdl) {
  Figures fig;
  EXPECT_TRUE(fk_matches_kdl(kMixedUrdf, {}, "base", "tip", kSamples, kTol, fig));
  report("mixed base->tip", fig);
}

}  // namespace
}  // namespace slithers
