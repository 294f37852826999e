// Trajectory CSV: the exact schema, a literal row, a bit-exact round trip, and a clear error for
// every kind of bad file.

#include "slithers/core/io/trajectory_csv.hpp"
#include "slithers/core/optim/planner.hpp"

#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/path/path.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "slithers_test.hpp"

namespace slithers::io {
namespace {

using ::testing::HasSubstr;
using lie::Mat3;
using lie::SE3;
using lie::Vec3;
using optim::StepResult;
using optim::StepStatus;
using slithers::testing::se3_near;

model::RobotModel small_model() {
  model::RobotModel m;
  m.name = "small";
  m.base_kind = model::BaseKind::kDifferentialDrive;
  m.variables = {{"base_omega", {}, {-3.0, 3.0}, model::kInf},
                 {"base_v", {}, {-1.0, 1.0}, model::kInf},
                 {"j1", {-6.0, 6.0}, {}, model::kInf},
                 {"j2", {-6.0, 6.0}, {}, model::kInf}};
  lie::Vec6 s;
  s << 0, 0, 1, 0, 0, 0;
  m.joints = {{model::JointType::kRevolute, s}, {model::JointType::kRevolute, s}};
  return m;
}

/// The header before the limit columns existed (files written then must still read).
constexpr std::string_view kHeaderV1 =
    "step,t,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz,base_omega,base_v,j1,j2,"
    "ee_x,ee_y,ee_z,ee_qw,ee_qx,ee_qy,ee_qz,goal_x,goal_y,goal_z,goal_qw,goal_qx,goal_qy,goal_qz,"
    "pos_err_m,rot_err_rad,solve_time_us,iterations,status";
const std::string kHeader = std::string(kHeaderV1) + ",active_bounds,start_outside,singular_value_ratio";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string join(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
  return out;
}

StepResult literal_step() {
  StepResult s;
  s.step = 3;
  s.t = 3 * 0.1;  // 0.30000000000000004
  s.u.resize(4);
  s.u << 0.1, -2.5, 0.5, 2.0;
  s.world_T_base = SE3(Mat3::Identity(), Vec3(1, 2, 3));
  Mat3 rz_pi;
  rz_pi << -1, 0, 0, 0, -1, 0, 0, 0, 1;
  s.world_T_ee = SE3(rz_pi, Vec3(0.5, -0.25, 1.0));
  s.world_T_goal = SE3(lie::so3_exp(Vec3(-3.0, 0, 0)), Vec3(0, 0, 0));  // Eigen gives w < 0 here
  s.position_error = 0.001;
  s.rotation_error = 0.002;
  s.solve_time_us = 12.5;
  s.iterations = 7;
  s.status = StepStatus::kBestEffort;
  return s;
}

std::string write_all(const model::RobotModel& m, const std::vector<StepResult>& steps) {
  std::ostringstream out;
  write_trajectory_header(out, m);
  for (const auto& s : steps) write_trajectory_row(out, s, m);
  return out.str();
}

Result<std::vector<StepResult>> parse(const std::string& text, const model::RobotModel& m) {
  std::istringstream in(text);
  return read_trajectory(in, m, "traj.csv");
}

TEST(TrajectoryCsv, ColumnsAndHeader) {
  const auto m = small_model();
  const auto cols = trajectory_columns(m);
  EXPECT_EQ(cols.size(), 32u);
  std::ostringstream out;
  write_trajectory_header(out, m);
  EXPECT_EQ(out.str(), std::string(kHeader) + "\n");
}

TEST(TrajectoryCsv, LiteralRow) {
  std::ostringstream out;
  write_trajectory_row(out, literal_step(), small_model());
  const std::string row = out.str();
  ASSERT_FALSE(row.empty());
  EXPECT_EQ(row.back(), '\n');
  const auto f = split(row.substr(0, row.size() - 1));
  ASSERT_EQ(f.size(), 35u);
  // 17 significant digits; base identity; ee = Rz(pi) -> (w, x, y, z) = (0, 0, 0, 1).
  EXPECT_EQ(join({f.begin(), f.begin() + 20}),
            "3,0.30000000000000004,1,2,3,1,0,0,0,0.10000000000000001,-2.5,0.5,2,0.5,-0.25,1,0,0,0,1");
  // Goal Rx(-3): q = (cos 1.5, -sin 1.5, 0, 0) with w >= 0.
  EXPECT_EQ(join({f.begin() + 20, f.begin() + 23}), "0,0,0");
  EXPECT_NEAR(std::stod(f[23]), std::cos(1.5), 1e-16);
  EXPECT_NEAR(std::stod(f[24]), -std::sin(1.5), 1e-16);
  EXPECT_EQ(f[25], "0");
  EXPECT_EQ(f[26], "0");
  EXPECT_EQ(join({f.begin() + 27, f.end()}),
            "0.001,0.002,12.5,7," + std::string(optim::to_string(StepStatus::kBestEffort)) + ",,,");
}

TEST(TrajectoryCsv, LimitColumnsNameVariablesKindsAndSides) {
  const auto m = small_model();
  StepResult s = literal_step();
  s.active_bounds = {{1, optim::LimitKind::kVelocity, true}, {2, optim::LimitKind::kPosition, false},
                     {3, optim::LimitKind::kAcceleration, true}};
  s.start_outside = {{1, optim::LimitKind::kVelocity, 0.0018475073034289}, {3, optim::LimitKind::kPosition, -0.25}};
  std::ostringstream out;
  write_trajectory_row(out, s, m);
  const auto f = split(out.str().substr(0, out.str().size() - 1));
  ASSERT_EQ(f.size(), 35u);
  EXPECT_EQ(f[32], "base_v:velocity:upper;j1:position:lower;j2:acceleration:upper");
  EXPECT_EQ(f[33], "base_v:velocity:0.0018475073034289;j2:position:-0.25");
  const auto r = parse(kHeader + "\n" + out.str(), m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 1u);
  EXPECT_EQ((*r)[0].active_bounds, s.active_bounds);
  EXPECT_EQ((*r)[0].start_outside, s.start_outside);
  EXPECT_FALSE((*r)[0].singular_value_ratio.has_value());
}

TEST(TrajectoryCsv, SingularValueRatioRoundTripsAndIsChecked) {
  const auto m = small_model();
  StepResult s = literal_step();
  s.singular_value_ratio = 0.0031415926535897933;
  std::ostringstream out;
  write_trajectory_row(out, s, m);
  const std::string row = out.str();
  EXPECT_EQ(row.substr(row.rfind(',') + 1), "0.0031415926535897933\n");
  const auto r = parse(kHeader + "\n" + row, m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 1u);
  ASSERT_TRUE((*r)[0].singular_value_ratio.has_value());
  EXPECT_EQ(*(*r)[0].singular_value_ratio, *s.singular_value_ratio);
  // Written before the column existed: read as unknown.
  const std::string old_header = std::string(kHeaderV1) + ",active_bounds,start_outside";
  const auto old = parse(old_header + "\n" + row.substr(0, row.rfind(',')) + "\n", m);
  ASSERT_TRUE(old.ok()) << old.error().message;
  EXPECT_FALSE((*old)[0].singular_value_ratio.has_value());
  for (const char* bad : {"1.5", "-0.1", "nan", "x"}) {
    const auto e = parse(kHeader + "\n" + row.substr(0, row.rfind(',') + 1) + bad + "\n", m);
    ASSERT_FALSE(e.ok()) << bad;
    EXPECT_NE(e.error().message.find("column 35"), std::string::npos) << e.error().message;
  }
}

TEST(TrajectoryCsv, AnotherColumnAfterStatusIsNotReadAsALimitColumn) {
  // Found by fuzz_trajectory_csv: one unknown column after `status` was indexed past the header.
  const auto m = small_model();
  std::ostringstream out;
  write_trajectory_row(out, literal_step(), m);
  std::string row = out.str();
  row.resize(row.size() - 4);  // drop ",,,\n": the three empty cells after status
  const auto r = parse(std::string(kHeaderV1) + ",note\n" + row + ",hello\n", m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 1u);
  EXPECT_TRUE((*r)[0].active_bounds.empty());
  EXPECT_TRUE((*r)[0].start_outside.empty());
}

TEST(TrajectoryCsv, FilesWithoutTheLimitColumnsStillRead) {
  const auto m = small_model();
  std::ostringstream out;
  write_trajectory_row(out, literal_step(), m);
  std::string row = out.str();
  row.resize(row.size() - 4);  // drop ",,,\n": the three empty cells after status
  const auto r = parse(std::string(kHeaderV1) + "\n" + row + "\n", m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 1u);
  EXPECT_TRUE((*r)[0].active_bounds.empty());
  EXPECT_EQ((*r)[0].status, StepStatus::kBestEffort);
}

TEST(TrajectoryCsv, RoundTripIsBitExact) {
  const auto m = small_model();
  std::mt19937 rng{slithers::testing::kSeed};
  SCOPED_TRACE(::testing::Message() << "seed " << slithers::testing::kSeed);
  std::uniform_real_distribution<double> U(-10.0, 10.0);
  std::vector<StepResult> steps = {literal_step()};
  const std::array<StepStatus, 4> statuses = {StepStatus::kConverged, StepStatus::kBestEffort,
                                              StepStatus::kMaxIterations, StepStatus::kFailed};
  for (int k = 0; k < 50; ++k) {
    StepResult s;
    s.step = k;
    s.t = 0.1 * k + 1e-13 * U(rng);
    s.u = Eigen::VectorXd::NullaryExpr(4, [&] { return U(rng); });
    s.u[1] = 1e-300 * U(rng);  // tiny values keep their digits too
    s.world_T_base = slithers::testing::random_pose(rng);
    s.world_T_ee = slithers::testing::random_pose(rng);
    s.world_T_goal = slithers::testing::random_pose(rng);
    s.position_error = std::abs(U(rng)) * 1e-7;
    s.rotation_error = std::abs(U(rng));
    s.solve_time_us = std::abs(U(rng)) * 7.0;
    s.iterations = k;
    s.status = statuses[static_cast<std::size_t>(k) % statuses.size()];
    steps.push_back(s);
  }
  const std::string text = write_all(m, steps);
  const auto r = parse(text, m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), steps.size());
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const StepResult& a = steps[k];
    const StepResult& b = (*r)[k];
    EXPECT_EQ(b.step, a.step);
    EXPECT_EQ(b.t, a.t) << k;
    EXPECT_EQ(b.u, a.u) << k;
    EXPECT_EQ(b.world_T_base.translation(), a.world_T_base.translation()) << k;
    EXPECT_EQ(b.world_T_ee.translation(), a.world_T_ee.translation()) << k;
    EXPECT_EQ(b.world_T_goal.translation(), a.world_T_goal.translation()) << k;
    // Rotations pass through a quaternion: equal to rounding.
    EXPECT_TRUE(se3_near(b.world_T_base, a.world_T_base, 1e-15)) << k;
    EXPECT_TRUE(se3_near(b.world_T_ee, a.world_T_ee, 1e-15)) << k;
    EXPECT_TRUE(se3_near(b.world_T_goal, a.world_T_goal, 1e-15)) << k;
    EXPECT_EQ(b.position_error, a.position_error) << k;
    EXPECT_EQ(b.rotation_error, a.rotation_error) << k;
    EXPECT_EQ(b.solve_time_us, a.solve_time_us) << k;
    EXPECT_EQ(b.iterations, a.iterations) << k;
    EXPECT_EQ(b.status, a.status) << k;
  }
}

TEST(TrajectoryCsv, HeaderOnlyIsAnEmptyTrajectoryAndCommentsAreSkipped) {
  const auto m = small_model();
  const auto r = parse(std::string("# written by a test\n") + kHeader + "\r\n\n", m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->empty());
}

TEST(TrajectoryCsv, ExtraTrailingColumnsAreIgnored) {
  const auto m = small_model();
  std::ostringstream row;
  write_trajectory_row(row, literal_step(), m);
  std::string line = row.str();
  line.pop_back();
  const auto r = parse(kHeader + ",note\n" + line + ",hello\n", m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 1u);
  EXPECT_EQ((*r)[0].iterations, 7);
}

struct BadCase {
  std::string text;
  std::vector<std::string> expected;
};

TEST(TrajectoryCsv, RejectsBadFilesNamingLineAndColumn) {
  const auto m = small_model();
  std::ostringstream row;
  write_trajectory_row(row, literal_step(), m);
  std::string good = row.str();
  good.pop_back();
  const auto fields = split(good);
  const auto with = [&](std::size_t column, const std::string& value) {  // 1-based column
    auto f = fields;
    f[column - 1] = value;
    return join(f) + "\n";
  };
  const std::string h = kHeader + "\n";
  std::string wrong_name(kHeader);
  wrong_name.replace(wrong_name.find(",j1,"), 4, ",shoulder,");
  std::string status_list;
  for (auto s : {StepStatus::kConverged, StepStatus::kBestEffort, StepStatus::kMaxIterations, StepStatus::kFailed}) {
    status_list += (status_list.empty() ? "" : ", ") + std::string(optim::to_string(s));
  }
  std::string short_row = good.substr(0, good.rfind(','));  // drops the last column

  const std::vector<BadCase> cases = {
      {"", {"traj.csv: empty file", "model 'small'"}},
      {wrong_name + "\n", {"traj.csv:1:", "header column 12: expected 'j1' for model 'small', got 'shoulder'"}},
      {"step,t,base_x\n", {"traj.csv:1:", "header has 3 columns, model 'small' needs 32", "column 4 (base_y)"}},
      {h + short_row + "\n", {"traj.csv:2:", "expected 35 columns as in the header, got 34"}},
      {h + with(33, "nope:velocity:upper"), {"column 33 (active_bounds): unknown variable 'nope' of model 'small'"}},
      {h + with(33, "j1:speed:upper"), {"column 33 (active_bounds): limit kind: expected position, velocity"}},
      {h + with(33, "j1:position:left"), {"column 33 (active_bounds): expected lower or upper"}},
      {h + with(33, "j1"), {"column 33 (active_bounds): expected <variable>:<kind>:<value>, got 'j1'"}},
      {h + with(34, "j1:position:abc"), {"column 34 (start_outside): expected a finite amount"}},
      {h + good + "\n" + with(12, "abc"), {"traj.csv:3:", "column 12 (j1): not a number: 'abc'"}},
      {h + with(28, "nan"), {"traj.csv:2:", "column 28 (pos_err_m): not a finite number: 'nan'"}},
      {h + with(2, "-inf"), {"traj.csv:2:", "column 2 (t): not a finite number"}},
      {h + with(30, ""), {"column 30 (solve_time_us): not a number: ''"}},
      {h + with(1, "1.5"), {"column 1 (step): expected a non-negative integer, got '1.5'"}},
      {h + with(31, "-1"), {"column 31 (iterations): expected a non-negative integer, got '-1'"}},
      {h + with(32, "ok"), {"column 32 (status): unknown status 'ok', expected one of " + status_list}},
      {h + with(6, "0.9"), {"traj.csv:2:", "column 6 (base_qw): quaternion (base_qw..base_qz) has norm 0.9"}},
      {h + with(24, "0.5"), {"column 24 (goal_qw): quaternion (goal_qw..goal_qz)"}},
  };
  for (const auto& c : cases) {
    const auto r = parse(c.text, m);
    ASSERT_FALSE(r.ok()) << "accepted:\n" << c.text;
    EXPECT_EQ(r.error().code, Code::kInvalidArgument);
    for (const auto& e : c.expected) EXPECT_THAT(r.error().message, HasSubstr(e)) << c.text;
  }
}

TEST(TrajectoryCsv, PlannedPathIsSelfConsistent) {
  // The CSV check on a real plan (2 s of each paper path, both robots): from the file
  // alone, each base pose follows from the previous one and the base velocities, each
  // end-effector pose from the base pose and the joints, and the errors from ee and goal, to 1e-9.
  for (const auto& robot : {model::husky_ur5e(), model::holonomic_ur5e()}) {
    auto shared = model::make_shared_model(robot);
    ASSERT_TRUE(shared.ok()) << shared.error().message;
    const model::RobotModel& m = **shared;
    for (const auto& name : path::generator_names()) {
      SCOPED_TRACE(m.name + " " + name);
      path::GeneratorParams gp;
      gp.duration = 2.0;
      const auto p = path::generate(name, gp);
      ASSERT_TRUE(p.ok());
      optim::PlannerOptions options;
      options.dt = gp.dt;
      const optim::State start = optim::zero_state(m);
      const auto plan = optim::plan_all(*shared, *p, options, start);
      ASSERT_TRUE(plan.ok()) << plan.error().message;
      ASSERT_EQ(plan->size(), p->size());

      std::ostringstream out;
      write_trajectory_header(out, m);
      for (const auto& s : *plan) write_trajectory_row(out, s, m);
      std::istringstream in(out.str());
      const auto rows = read_trajectory(in, m);
      ASSERT_TRUE(rows.ok()) << rows.error().message;
      ASSERT_EQ(rows->size(), plan->size());

      const int nb = m.num_base();
      SE3 base = start.world_T_base;
      for (std::size_t k = 0; k < rows->size(); ++k) {
        const StepResult& r = (*rows)[k];
        const double dt = k == 0 ? options.dt : r.t - (*rows)[k - 1].t;
        base = kinematics::advance_base(m, base, r.u.head(nb), dt);
        EXPECT_TRUE(se3_near(base, r.world_T_base, 1e-9)) << "step " << k;
        const SE3 ee = r.world_T_base * kinematics::arm_fk(m, r.u.tail(m.num_joints()));
        EXPECT_TRUE(se3_near(ee, r.world_T_ee, 1e-9)) << "step " << k;
        EXPECT_NEAR(r.position_error, (r.world_T_goal.translation() - ee.translation()).norm(), 1e-9) << k;
        EXPECT_NEAR(r.rotation_error, lie::so3_angle(r.world_T_goal.rotation(), ee.rotation()), 1e-9) << k;
        EXPECT_TRUE(se3_near(r.world_T_goal, (*p)[k].pose, 1e-12)) << "step " << k;
        base = r.world_T_base;  // continue from the file's value, as a reader would
      }
      // Every bound respected, and the same metrics from the file as from the plan.
      const metrics::Metrics from_plan = metrics::compute(m, *plan, start);
      const metrics::Metrics from_file = metrics::compute(m, *rows, start);
      EXPECT_EQ(from_plan.bound_violations, 0u);
      EXPECT_EQ(from_file.bound_violations, 0u);
      EXPECT_NEAR(from_file.whole.position_rmse, from_plan.whole.position_rmse, 1e-12);
      EXPECT_EQ(from_file.max_joint_jerk, from_plan.max_joint_jerk);
    }
  }
}

}  // namespace
}  // namespace slithers::io
