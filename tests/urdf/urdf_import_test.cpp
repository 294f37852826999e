// load_urdf: hand-computed screws on a small URDF, the shared UR5e / Husky files, the built-in
// husky_ur5e model as a second truth, and one test per rejection case checking its message.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <utility>

#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/model/urdf.hpp"
#include "slithers_test.hpp"

namespace slithers {
namespace {

using ::testing::HasSubstr;
using model::BaseKind;
using model::RobotModel;
using model::UrdfImportOptions;

UrdfImportOptions chain(std::string base_link, std::string tip_link) {
  UrdfImportOptions o;
  o.base_link = std::move(base_link);
  o.tip_link = std::move(tip_link);
  return o;
}

std::string urdf_path(const std::string& file) { return testing::urdf_file(file); }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Expects an error with the given code whose message contains every fragment.
::testing::AssertionResult fails_with(const Result<RobotModel>& r, Code code,
                                      std::initializer_list<std::string> fragments) {
  if (r.ok()) return ::testing::AssertionFailure() << "import succeeded, expected " << code_name(code);
  const Error& e = r.error();
  if (e.code != code)
    return ::testing::AssertionFailure() << "code " << code_name(e.code) << ", expected " << code_name(code)
                                         << " (message: " << e.message << ")";
  for (const std::string& f : fragments)
    if (e.message.find(f) == std::string::npos)
      return ::testing::AssertionFailure() << "message \"" << e.message << "\" lacks \"" << f << "\"";
  return ::testing::AssertionSuccess() << e.message;
}

// base -(fixed: Rz(90 deg), (1,0,0))-> l1 -(j1 revolute, x axis, at (0,2,0))-> l2
//      -(j2 prismatic, axis (0,0,2), at (0,0,1))-> l3 -(j3 continuous, y axis, at (0,0,0.5))-> tip
constexpr const char* kToyUrdf = R"(<robot name="toy">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tip"/>
  <joint name="mount" type="fixed"><parent link="base"/><child link="l1"/>
    <origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/></joint>
  <joint name="j1" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 2 0"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="2" velocity="3" effort="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l2"/><child link="l3"/><origin xyz="0 0 1"/>
    <axis xyz="0 0 2"/><limit lower="0" upper="0.5" velocity="0.1" effort="1"/></joint>
  <joint name="j3" type="continuous"><parent link="l3"/><child link="tip"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/></joint>
</robot>)";

TEST(UrdfImport, ToyChainGivesHandComputedScrews) {
  auto r = model::load_urdf(kToyUrdf, {});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const RobotModel& m = r.value();
  EXPECT_EQ(m.name, "toy");
  EXPECT_EQ(m.base_kind, BaseKind::kFixed);
  ASSERT_EQ(m.num_joints(), 3);
  ASSERT_EQ(m.num_variables(), 3);
  // Joint frames in base: R = Rz(90 deg); j1 at (1,0,0) + Rz(0,2,0) = (-1,0,0), axis Rz x = y:
  // S1 = (0,1,0, -(y x (-1,0,0))) = (0,1,0, 0,0,-1). j2: axis Rz z = z: S2 = (0,0,0, 0,0,1).
  // j3 at (-1,0,1.5), axis Rz y = -x: S3 = (-1,0,0, -((-x) x (-1,0,1.5))) = (-1,0,0, 0,-1.5,0).
  lie::Vec6 s1, s2, s3;
  s1 << 0, 1, 0, 0, 0, -1;
  s2 << 0, 0, 0, 0, 0, 1;
  s3 << -1, 0, 0, 0, -1.5, 0;
  EXPECT_EQ(m.joints[0].type, model::JointType::kRevolute);
  EXPECT_EQ(m.joints[1].type, model::JointType::kPrismatic);
  EXPECT_EQ(m.joints[2].type, model::JointType::kRevolute);
  EXPECT_TRUE(testing::matrix_near(m.joints[0].screw, s1, 1e-15));
  EXPECT_TRUE(testing::matrix_near(m.joints[1].screw, s2, 1e-15));
  EXPECT_TRUE(testing::matrix_near(m.joints[2].screw, s3, 1e-15));
  lie::Mat3 Rz;
  Rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_TRUE(testing::se3_near(m.home, lie::SE3(Rz, lie::Vec3(-1, 0, 1.5)), 1e-15));

  EXPECT_EQ(m.variables[0].name, "j1");
  EXPECT_EQ(m.variables[0].position.lower, -1.0);
  EXPECT_EQ(m.variables[0].position.upper, 2.0);
  EXPECT_EQ(m.variables[0].velocity.lower, -3.0);
  EXPECT_EQ(m.variables[0].velocity.upper, 3.0);
  EXPECT_EQ(m.variables[1].name, "j2");
  EXPECT_EQ(m.variables[1].position.lower, 0.0);
  EXPECT_EQ(m.variables[1].position.upper, 0.5);
  EXPECT_EQ(m.variables[1].velocity.upper, 0.1);
  EXPECT_EQ(m.variables[2].name, "j3");
  EXPECT_FALSE(m.variables[2].position.bounded()) << "continuous joint: no position bound";
  EXPECT_FALSE(m.variables[2].velocity.bounded()) << "no <limit>: no velocity bound";
  for (const auto& v : m.variables) EXPECT_EQ(v.max_acceleration, model::kInf);
  EXPECT_TRUE(model::validate(m).ok());

  // FK at a non-zero configuration, composed by hand: base_T_tip(q) with q = (pi/2, 0.25, pi).
  // j1 rotates about the base y axis through (-1,0,0); j2 slides along base z; j3 turns about -x.
  Eigen::VectorXd q(3);
  q << std::numbers::pi / 2, 0.25, std::numbers::pi;
  // Composition from the chain (not from screws): each joint acts in its own frame.
  const lie::SE3 base_T_l1(Rz, lie::Vec3(1, 0, 0));
  const lie::SE3 l1_T_l2 = lie::SE3(lie::Mat3::Identity(), lie::Vec3(0, 2, 0)) *
                           lie::SE3(Eigen::AngleAxisd(q[0], lie::Vec3::UnitX()).toRotationMatrix(), lie::Vec3::Zero());
  const lie::SE3 l2_T_l3(lie::Mat3::Identity(), lie::Vec3(0, 0, 1 + q[1]));
  const lie::SE3 l3_T_tip = lie::SE3(lie::Mat3::Identity(), lie::Vec3(0, 0, 0.5)) *
                            lie::SE3(Eigen::AngleAxisd(q[2], lie::Vec3::UnitY()).toRotationMatrix(), lie::Vec3::Zero());
  EXPECT_TRUE(testing::se3_near(kinematics::arm_fk(m, q), base_T_l1 * l1_T_l2 * l2_T_l3 * l3_T_tip, 1e-12));
}

TEST(UrdfImport, TextAndPathGiveTheSameModel) {
  const std::string path = urdf_path("ur5e.urdf");
  auto from_path = model::load_urdf_file(path, {});
  auto from_text = model::load_urdf("\n  " + read_text(path), {});
  ASSERT_TRUE(from_path.ok()) << from_path.error().message;
  ASSERT_TRUE(from_text.ok()) << from_text.error().message;
  ASSERT_EQ(from_path->num_joints(), from_text->num_joints());
  for (int i = 0; i < from_path->num_joints(); ++i)
    EXPECT_EQ(from_path->joints[static_cast<std::size_t>(i)].screw, from_text->joints[static_cast<std::size_t>(i)].screw);
  EXPECT_EQ(from_path->home.matrix(), from_text->home.matrix());
}

TEST(UrdfImport, TextWithByteOrderMarkIsText) {
  auto r = model::load_urdf("\xEF\xBB\xBF" + read_text(urdf_path("ur5e.urdf")), {});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->num_joints(), 6);
}

TEST(UrdfImport, Ur5eDefaultsPickRootAndToolFrame) {
  auto r = model::load_urdf_file(urdf_path("ur5e.urdf"), {});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const RobotModel& m = r.value();
  EXPECT_EQ(m.name, "ur5e");
  EXPECT_THAT(m.description, HasSubstr("world -> tool0"));
  ASSERT_EQ(m.num_variables(), 6);
  const char* names[] = {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                         "wrist_1_joint",      "wrist_2_joint",       "wrist_3_joint"};
  // From the file's <limit> tags.
  const double upper[] = {6.28318530718, 6.28318530718, 3.14159265359, 6.28318530718, 6.28318530718, 6.28318530718};
  const double vel[] = {3.14, 3.14, 3.14, 6.28, 6.28, 6.28};
  for (int i = 0; i < 6; ++i) {
    const auto& v = m.variables[static_cast<std::size_t>(i)];
    EXPECT_EQ(v.name, names[i]);
    EXPECT_EQ(v.position.upper, upper[i]);
    EXPECT_EQ(v.position.lower, -upper[i]);
    EXPECT_EQ(v.velocity.upper, vel[i]);
    EXPECT_EQ(v.velocity.lower, -vel[i]);
  }
  EXPECT_TRUE(model::make_shared_model(m).ok());
}

TEST(UrdfImport, Ur5eExplicitChainAndName) {
  UrdfImportOptions o;
  o.name = "my_ur5e";
  o.base_link = "base_link";
  o.tip_link = "wrist_3_link";
  auto r = model::load_urdf_file(urdf_path("ur5e.urdf"), o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->name, "my_ur5e");
  EXPECT_EQ(r->num_joints(), 6);
  EXPECT_THAT(r->description, HasSubstr("base_link -> wrist_3_link"));
}

TEST(UrdfImport, BaseVariablesFromOptions) {
  UrdfImportOptions o;
  o.base_kind = BaseKind::kDifferentialDrive;
  auto dd = model::load_urdf_file(urdf_path("ur5e.urdf"), o);
  ASSERT_TRUE(dd.ok()) << dd.error().message;
  ASSERT_EQ(dd->num_variables(), 8);
  EXPECT_EQ(dd->variables[0].name, "base_omega");
  EXPECT_EQ(dd->variables[1].name, "base_v");
  EXPECT_EQ(dd->variables[0].velocity.upper, std::numbers::pi);  // default omega bound
  EXPECT_EQ(dd->variables[0].velocity.lower, -std::numbers::pi);
  EXPECT_EQ(dd->variables[1].velocity.upper, 1.0);  // default linear bound
  EXPECT_EQ(dd->variables[1].max_acceleration, model::kInf);
  EXPECT_EQ(dd->variables[2].name, "shoulder_pan_joint");

  o.base_kind = BaseKind::kHolonomic;
  o.base_velocity = {{-1.0, 1.0}, {-2.0, 2.0}, {-0.5, 0.5}};
  o.base_max_acceleration = {3.0, 4.0, 5.0};
  auto h = model::load_urdf_file(urdf_path("ur5e.urdf"), o);
  ASSERT_TRUE(h.ok()) << h.error().message;
  ASSERT_EQ(h->num_variables(), 9);
  EXPECT_EQ(h->variables[1].name, "base_vx");
  EXPECT_EQ(h->variables[2].name, "base_vy");
  EXPECT_EQ(h->variables[1].velocity.upper, 2.0);
  EXPECT_EQ(h->variables[2].velocity.lower, -0.5);
  EXPECT_EQ(h->variables[2].max_acceleration, 5.0);
  EXPECT_FALSE(h->variables[0].position.bounded());
  EXPECT_TRUE(model::validate(h.value()).ok());
}

TEST(UrdfImport, VelocityZeroMeansUnbounded) {
  auto r = model::load_urdf(R"(<robot name="z"><link name="a"/><link name="b"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="0" effort="0"/></joint></robot>)", {});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_FALSE(r->variables[0].velocity.bounded());
  EXPECT_EQ(r->variables[0].position.upper, 1.0);
}

TEST(UrdfImport, MimicJointOutsideTheChainIsIgnored) {
  auto r = model::load_urdf(R"(<robot name="g"><link name="a"/><link name="b"/><link name="f"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
    <joint name="finger" type="revolute"><parent link="a"/><child link="f"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/><mimic joint="j"/></joint></robot>)",
                            chain("", "b"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->num_joints(), 1);
}

// ---- The Husky + UR5e file against the built-in husky_ur5e model (PAPER.md) ----

UrdfImportOptions husky_options() {
  UrdfImportOptions o;
  o.name = "husky_ur5e_urdf";
  o.base_link = "base_link";
  o.tip_link = "ur_arm_tool0";
  o.base_kind = BaseKind::kDifferentialDrive;
  o.base_velocity = {{-std::numbers::pi, std::numbers::pi}, {-5.0, 5.0}};  // PAPER.md bounds
  return o;
}

TEST(UrdfImport, HuskyDefaultTipIsTheArmTool) {
  UrdfImportOptions o;
  o.base_kind = BaseKind::kDifferentialDrive;
  auto r = model::load_urdf_file(urdf_path("husky_ur5e.urdf"), o);  // base = root = base_link
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_THAT(r->description, HasSubstr("base_link -> ur_arm_tool0"));
  EXPECT_EQ(r->num_joints(), 6);  // the wheels are not on the chain
  EXPECT_EQ(r->name, "husky");
}

// Where the URDF and the paper's model differ, found by this test:
//  1. Mount: the paper mounts the arm base at (0.34, 0, 0.384) in its mobile-base frame; the URDF
//     puts ur_arm_base_link at (0.0812 + 0.36367 - 0.105, 0, 0.245 + 0.00639) = (0.34, 0, 0.25139)
//     in the Husky's base_link. The 0.13261 m in z is the height of base_link above the ground
//     (base_footprint is at z = -0.13228): the paper's base frame sits on the ground.
//  2. Dimensions: the paper rounds the UR5e to mm (0.163 vs d1 = 0.1625, 0.817 vs 0.8172, 0.233 vs
//     0.2329, 0.063 vs 0.0628): screw points differ by up to 0.5 mm.
//  3. Frames: the UR URDF's base_link is rotated by pi about z against the controller frames
//     (base_link_inertia, "base"); in base_link coordinates the axes equal the paper's exactly, so
//     joint angles mean the same. The paper's end-effector frame is the URDF's ur_arm_tool0
//     (not ur_arm_flange, which is tool0 rotated; not wrist_3_link).
//  4. Names: the URDF's joints are ur_arm_shoulder_pan_joint ...; the built-in's shoulder_pan ...
//  5. Limits: the URDF's elbow is limited to [-pi, pi] and every joint to 3.14 rad/s; the
//     built-in uses [-2 pi, 2 pi] for all joints and no velocity bound.
TEST(UrdfImport, HuskyMatchesBuiltinModelUpToMountAndRounding) {
  auto r = model::load_urdf_file(urdf_path("husky_ur5e.urdf"), husky_options());
  ASSERT_TRUE(r.ok()) << r.error().message;
  const RobotModel& urdf = r.value();
  const RobotModel builtin = model::husky_ur5e();
  ASSERT_EQ(urdf.num_variables(), builtin.num_variables());
  ASSERT_EQ(urdf.num_joints(), builtin.num_joints());
  EXPECT_EQ(urdf.base_kind, builtin.base_kind);
  for (int i = 0; i < urdf.num_base(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    EXPECT_EQ(urdf.variables[k].name, builtin.variables[k].name);
    EXPECT_EQ(urdf.variables[k].velocity.lower, builtin.variables[k].velocity.lower);
    EXPECT_EQ(urdf.variables[k].velocity.upper, builtin.variables[k].velocity.upper);
  }

  // (1) the mount offset between the two base frames, from the URDF's numbers.
  const lie::Vec3 urdf_mount(0.0812 + 0.36367 - 0.105, 0.0, 0.245 + 0.00639);
  const lie::Vec3 paper_mount(0.34, 0.0, 0.384);
  const lie::SE3 urdf_T_paper(lie::Mat3::Identity(), urdf_mount - paper_mount);

  for (int i = 0; i < urdf.num_joints(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const lie::Vec6& s_u = urdf.joints[k].screw;
    const lie::Vec6 s_b = urdf_T_paper.adjoint_apply(builtin.joints[k].screw);
    EXPECT_EQ(urdf.joints[k].type, builtin.joints[k].type);
    // (3) same axes: the URDF's 1.570796327 rad roll differs from pi/2 by 3e-10.
    EXPECT_TRUE(testing::matrix_near(s_u.head<3>(), s_b.head<3>(), 1e-9)) << "joint " << i;
    // (2) same points up to the paper's mm rounding (moment error = point error for unit axes).
    EXPECT_TRUE(testing::matrix_near(s_u.tail<3>(), s_b.tail<3>(), 6e-4)) << "joint " << i;
    EXPECT_TRUE(urdf.variables[k + 2].position.contains(0.0));
  }
  // (3) tool frame: the paper's end-effector frame is ur_arm_tool0 (R = [[-1,0,0],[0,0,1],[0,1,0]]).
  const lie::SE3 paper_home_in_urdf = urdf_T_paper * builtin.home;
  EXPECT_TRUE(testing::matrix_near(urdf.home.rotation(), paper_home_in_urdf.rotation(), 1e-9));
  EXPECT_TRUE(testing::matrix_near(urdf.home.translation(), paper_home_in_urdf.translation(), 6e-4));

  // The same over random configurations. Both models have the same axes, so each URDF factor is
  // the paper's conjugated by a translation d_i: Exp(S'_i q) = D_i Exp(S_i q) D_i^-1, which moves
  // a point by (I - R_i) d_i, at most 2 |w_i x d_i| = 2 |v'_i - v_i|. Hence the bound
  // |p_urdf - p_paper| <= sum_i 2 |v'_i - v_i| + |t'_M - t_M|; the rotations are identical.
  double bound = (urdf.home.translation() - paper_home_in_urdf.translation()).norm();
  for (int i = 0; i < urdf.num_joints(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    bound += 2.0 * (urdf.joints[k].screw - urdf_T_paper.adjoint_apply(builtin.joints[k].screw)).tail<3>().norm();
  }
  std::mt19937 rng{testing::kSeed};
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  double max_dp = 0.0, max_dr = 0.0;
  for (int s = 0; s < 1000; ++s) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) q[j] = u(rng);
    const lie::SE3 a = kinematics::arm_fk(urdf, q);
    const lie::SE3 b = urdf_T_paper * kinematics::arm_fk(builtin, q);
    max_dp = std::max(max_dp, (a.translation() - b.translation()).norm());
    max_dr = std::max(max_dr, (a.rotation() - b.rotation()).norm());
  }
  std::cout << "[ figures  ] URDF vs built-in husky_ur5e (after the mount shift): max position difference "
            << max_dp << " m (bound " << bound << " m), max rotation difference " << max_dr << "\n";
  EXPECT_LE(max_dp, bound + 1e-12);
  EXPECT_LT(bound, 5e-3);
  EXPECT_LT(max_dr, 1e-8);
}

// ---- Rejections: each names the element ----

constexpr const char* kTwoLinks = R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>)";

TEST(UrdfImportRejects, MissingFileIsNotFound) {
  EXPECT_TRUE(fails_with(model::load_urdf_file("/nonexistent/dir/robot.urdf", {}), Code::kNotFound,
                         {"urdf: cannot read", "/nonexistent/dir/robot.urdf", "No such file"}));
}

TEST(UrdfImportRejects, DirectoryIsNotAFile) {
  EXPECT_TRUE(fails_with(model::load_urdf_file(testing::source_dir() + "/tests/data/urdf", {}), Code::kInvalidArgument, {"is a directory"}));
}

TEST(UrdfImportRejects, EmptyInput) {
  EXPECT_TRUE(fails_with(model::load_urdf("", {}), Code::kInvalidArgument, {"urdf: empty"}));
  EXPECT_TRUE(fails_with(model::load_urdf(" \n\t", {}), Code::kInvalidArgument, {"urdf: empty"}));
}

TEST(UrdfImportRejects, TextThatIsNotXmlIsNotReadAsAPath) {
  EXPECT_TRUE(fails_with(model::load_urdf(urdf_path("ur5e.urdf"), {}), Code::kInvalidArgument,
                         {"urdf: expected URDF XML text, starting with '<'"}));
}

TEST(UrdfImportRejects, MalformedXml) {
  EXPECT_TRUE(fails_with(model::load_urdf(R"(<robot name="r"><link name="a"></robot>)", {}), Code::kInvalidArgument,
                         {"malformed URDF"}));
}

TEST(UrdfImportRejects, NoRobotElement) {
  EXPECT_TRUE(fails_with(model::load_urdf("<foo/>", {}), Code::kInvalidArgument, {"malformed URDF", "robot"}));
}

TEST(UrdfImportRejects, RevoluteWithoutLimitNamesTheJoint) {
  EXPECT_TRUE(fails_with(model::load_urdf(R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="elbow" type="revolute"><parent link="a"/><child link="b"/></joint></robot>)", {}),
                         Code::kInvalidArgument, {"malformed URDF", "elbow"}));
}

TEST(UrdfImportRejects, JointWithUnknownLink) {
  EXPECT_TRUE(fails_with(model::load_urdf(R"(<robot name="r"><link name="a"/>
    <joint name="j" type="fixed"><parent link="a"/><child link="ghost"/></joint></robot>)", {}),
                         Code::kInvalidArgument, {"malformed URDF", "ghost"}));
}

TEST(UrdfImportRejects, MissingBaseLink) {
  EXPECT_TRUE(fails_with(model::load_urdf(kTwoLinks, chain("chassis", "")),
                         Code::kInvalidArgument, {"base_link", "'chassis'"}));
}

TEST(UrdfImportRejects, MissingTipLink) {
  EXPECT_TRUE(fails_with(model::load_urdf(kTwoLinks, chain("", "gripper")),
                         Code::kInvalidArgument, {"tip_link", "'gripper'"}));
}

TEST(UrdfImportRejects, TipNotBelowBase) {
  EXPECT_TRUE(fails_with(model::load_urdf(kTwoLinks, chain("b", "a")),
                         Code::kInvalidArgument, {"tip_link", "'a'", "not below base_link", "'b'"}));
}

TEST(UrdfImportRejects, TipOnASiblingBranch) {
  auto r = model::load_urdf_file(urdf_path("husky_ur5e.urdf"),
                            chain("front_left_wheel_link", "ur_arm_tool0"));
  EXPECT_TRUE(fails_with(r, Code::kInvalidArgument, {"'ur_arm_tool0'", "not below base_link", "'front_left_wheel_link'"}));
}

TEST(UrdfImportRejects, ChainWithoutMovingJoints) {
  EXPECT_TRUE(fails_with(model::load_urdf(kTwoLinks, chain("b", "b")),
                         Code::kInvalidArgument, {"tip_link", "no revolute, continuous or prismatic joint"}));
}

TEST(UrdfImportRejects, MimicJointInTheChain) {
  EXPECT_TRUE(fails_with(model::load_urdf(R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
    <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/><mimic joint="j1" multiplier="2"/></joint></robot>)", {}),
                         Code::kInvalidArgument, {"joint 'j2'", "mimic", "'j1'"}));
}

TEST(UrdfImportRejects, FloatingJointInTheChain) {
  EXPECT_TRUE(fails_with(model::load_urdf(R"(<robot name="r"><link name="world"/><link name="a"/><link name="b"/>
    <joint name="free" type="floating"><parent link="world"/><child link="a"/></joint>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>)", {}),
                         Code::kInvalidArgument, {"joint 'free'", "floating", "not supported"}));
}

TEST(UrdfImportRejects, PlanarJointInTheChain) {
  EXPECT_TRUE(fails_with(model::load_urdf(R"(<robot name="r"><link name="world"/><link name="a"/><link name="b"/>
    <joint name="floor" type="planar"><parent link="world"/><child link="a"/><axis xyz="0 0 1"/></joint>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>)", {}),
                         Code::kInvalidArgument, {"joint 'floor'", "planar", "not supported"}));
}

TEST(UrdfImportRejects, FloatingJointOutsideTheChainIsFine) {
  auto r = model::load_urdf(R"(<robot name="r"><link name="world"/><link name="a"/><link name="b"/>
    <joint name="free" type="floating"><parent link="world"/><child link="a"/></joint>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>)", chain("a", ""));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->num_joints(), 1);
}

TEST(UrdfImportRejects, ZeroAxis) {
  EXPECT_TRUE(fails_with(model::load_urdf(R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/></joint></robot>)", {}),
                         Code::kInvalidArgument, {"joint 'j'", "axis"}));
}

TEST(UrdfImportRejects, LowerAboveUpper) {
  EXPECT_TRUE(fails_with(model::load_urdf(R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/>
      <limit lower="1" upper="-1" velocity="1" effort="1"/></joint></robot>)", {}),
                         Code::kInvalidArgument, {"joint 'j'", "lower must be <= upper"}));
}

TEST(UrdfImportRejects, AmbiguousDefaultTip) {
  EXPECT_TRUE(fails_with(model::load_urdf(R"(<robot name="r"><link name="a"/><link name="l"/><link name="r"/>
    <joint name="jl" type="revolute"><parent link="a"/><child link="l"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
    <joint name="jr" type="revolute"><parent link="a"/><child link="r"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>)", {}),
                         Code::kInvalidArgument, {"tip_link", "ambiguous", "'l'", "'r'"}));
}

TEST(UrdfImportRejects, OptionErrorsNameTheirFieldTextErrorsNone) {
  // The server places an option's error inside its own field (urdf.base_link); one about the
  // text has no field and reads "urdf: ...".
  auto missing_base = model::load_urdf(kTwoLinks, chain("nope", ""));
  ASSERT_FALSE(missing_base.ok());
  EXPECT_EQ(missing_base.error().field, "base_link");
  EXPECT_THAT(missing_base.error().message, ::testing::StartsWith("base_link: no link named 'nope'"));
  auto missing_tip = model::load_urdf(kTwoLinks, chain("", "nope"));
  ASSERT_FALSE(missing_tip.ok());
  EXPECT_EQ(missing_tip.error().field, "tip_link");
  auto bad_limits = model::load_urdf(R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/>
      <limit lower="1" upper="-1" velocity="1" effort="1"/></joint></robot>)", {});
  ASSERT_FALSE(bad_limits.ok());
  EXPECT_EQ(bad_limits.error().field, "");
  EXPECT_THAT(bad_limits.error().message, ::testing::StartsWith("urdf: joint 'j'"));
}

TEST(UrdfImportRejects, BaseVelocityCountMismatch) {
  UrdfImportOptions o;
  o.base_kind = BaseKind::kDifferentialDrive;
  o.base_velocity = {{-1, 1}, {-1, 1}, {-1, 1}};
  EXPECT_TRUE(fails_with(model::load_urdf(kTwoLinks, o), Code::kInvalidArgument,
                         {"base_velocity", "expected 2", "differential_drive", "got 3"}));
  o.base_velocity.clear();
  o.base_max_acceleration = {1.0};
  EXPECT_TRUE(fails_with(model::load_urdf(kTwoLinks, o), Code::kInvalidArgument,
                         {"base_max_acceleration", "expected 2", "got 1"}));
  UrdfImportOptions fixed;
  fixed.base_velocity = {{-1, 1}};
  EXPECT_TRUE(fails_with(model::load_urdf(kTwoLinks, fixed), Code::kInvalidArgument,
                         {"base_velocity", "expected 0", "fixed"}));
}

TEST(UrdfImportRejects, InvalidResultingModelIsReported) {
  // A URDF joint named like a base variable collides with it: validate names the duplicate.
  UrdfImportOptions o;
  o.base_kind = BaseKind::kDifferentialDrive;
  EXPECT_TRUE(fails_with(model::load_urdf(R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="base_v" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>)", o),
                         Code::kInvalidArgument, {"urdf import", "duplicate", "base_v"}));
  // Unbounded base velocity.
  o.base_velocity = {{-1, 1}, {-model::kInf, model::kInf}};
  EXPECT_TRUE(fails_with(model::load_urdf(kTwoLinks, o), Code::kInvalidArgument, {"urdf import", "finite velocity"}));
}

}  // namespace
}  // namespace slithers
