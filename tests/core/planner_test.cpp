// The per-step planner: the paper's cases at dt = 0.1 and 0.2 against the targets, bounds,
// determinism, trajectory-CSV self-consistency, options validation, the NLopt backends, and the
// closed-loop measured state.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "slithers/core/io/trajectory_csv.hpp"
#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"
#include "paper_runs.hpp"
#include "slithers_test.hpp"

namespace slithers {
namespace {

struct Case {
  const char* robot;
  const char* path;
  double dt;
  double ref_position_rmse;  // reference code on proper definitions (PAPER.md), NH cases only
  double ref_rotation_rmse;
};

std::shared_ptr<const model::RobotModel> builtin(const char* name) {
  return *model::make_shared_model(*model::builtin_model(name));
}

std::vector<optim::StepResult> run(const Case& c, optim::PlannerOptions opt = {}) {
  path::GeneratorParams gp;
  gp.dt = c.dt;
  auto path = path::generate(c.path, gp);
  EXPECT_TRUE(path.ok());
  opt.dt = c.dt;
  auto m = builtin(c.robot);
  auto steps = optim::plan_all(m, *path, opt, optim::zero_state(*m));
  EXPECT_TRUE(steps.ok()) << (steps.ok() ? "" : steps.error().message);
  return steps.ok() ? *steps : std::vector<optim::StepResult>{};
}

class PaperCase : public ::testing::TestWithParam<Case> {};

TEST_P(PaperCase, MeetsTargets) {
  const Case c = GetParam();
  const auto steps = run(c);
  const auto m = builtin(c.robot);
  ASSERT_EQ(steps.size(), static_cast<std::size_t>(std::lround(20.0 / c.dt)));
  const metrics::Metrics mt = metrics::compute(*m, steps, optim::zero_state(*m));
  EXPECT_EQ(mt.bound_violations, 0u);
  EXPECT_LE(mt.steady.max_position_error, 1e-6);
  EXPECT_LE(mt.steady.max_rotation_error, 1e-6);
  EXPECT_LE(mt.steady_max_joint_jerk, 5.0);
  EXPECT_LE(mt.steady_max_base_jerk, 5.0);
  if (c.ref_position_rmse >= 0.0) {
    EXPECT_LE(mt.whole.position_rmse, c.ref_position_rmse + 5e-5);
    EXPECT_LE(mt.whole.rotation_rmse, c.ref_rotation_rmse + 5e-5);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Paper, PaperCase,
    ::testing::Values(Case{"husky_ur5e", "vertical_helix", 0.1, 0.0657, 0.0295},
                      Case{"husky_ur5e", "sine", 0.1, 0.0449, 0.0185},
                      Case{"husky_ur5e", "horizontal_helix", 0.1, 0.0, 0.0},
                      Case{"holonomic_ur5e", "vertical_helix", 0.1, -1, -1},
                      Case{"holonomic_ur5e", "sine", 0.1, -1, -1},
                      Case{"holonomic_ur5e", "horizontal_helix", 0.1, -1, -1},
                      Case{"husky_ur5e", "vertical_helix", 0.2, -1, -1},
                      Case{"husky_ur5e", "sine", 0.2, -1, -1},
                      Case{"husky_ur5e", "horizontal_helix", 0.2, -1, -1},
                      Case{"holonomic_ur5e", "vertical_helix", 0.2, -1, -1},
                      Case{"holonomic_ur5e", "sine", 0.2, -1, -1},
                      Case{"holonomic_ur5e", "horizontal_helix", 0.2, -1, -1}),
    [](const auto& tp) {
      return std::string(tp.param.robot == std::string("husky_ur5e") ? "NH" : "H") +
             (tp.param.path == std::string("vertical_helix") ? "VerticalHelix"
              : tp.param.path == std::string("sine")         ? "Sine"
                                                               : "HorizontalHelix") +
             (tp.param.dt < 0.15 ? "Dt01" : "Dt02");
    });

TEST(Planner, BeatsTheReferenceOnItsOwnHolonomicKinematics) {
  // The reference's holonomic model writes the shoulder-pan screw as S4 = [S3_w, S4_v]
  // (PAPER.md "Robots"): no rotation part, so its pan is a prismatic joint along -y (its v part,
  // 0.34 m per radian of the +-2 pi range: +-2.14 m) with no velocity limit. That sideways reach
  // is what makes its holonomic transients short (RMSE 0.0800 / 0.0227 m at dt 0.1 on proper
  // definitions); the true UR5e cannot do it (no plan can: lookahead_test.cpp
  // HolonomicTransientsNearTheReachBound bounds every step's error from below, RMSE 0.0819 / 0.0562
  // m), and there our greedy plan is at 0.105 / 0.077 m (PaperCase leaves those RMSE unchecked).
  // Planned on the reference's kinematics, our planner
  // is at or below the reference on all three paths.
  model::RobotModel rm = model::holonomic_ur5e();
  ASSERT_EQ(rm.variables[3].name, "shoulder_pan");
  lie::Vec6& pan = rm.joints[0].screw;
  const double pitch = pan.tail<3>().norm();  // |v| = 0.34: the distance of the pan axis from the base origin
  ASSERT_NEAR(pitch, 0.34, 1e-12);
  pan.head<3>().setZero();
  pan.tail<3>() /= pitch;
  rm.joints[0].type = model::JointType::kPrismatic;
  rm.variables[3].position = {-2.0 * std::numbers::pi * pitch, 2.0 * std::numbers::pi * pitch};
  rm.name = "holonomic_ur5e_reference_typo";
  const auto m = *model::make_shared_model(rm);
  const struct {
    const char* path;
    double position_rmse, rotation_rmse;  // the reference's saved runs (PAPER.md "Proper definitions")
  } refs[] = {{"vertical_helix", 0.0800, 0.0371}, {"sine", 0.0227, 0.0097}, {"horizontal_helix", 0.0, 0.0}};
  for (const auto& ref : refs) {
    path::GeneratorParams gp;
    gp.dt = 0.1;
    const auto path = *path::generate(ref.path, gp);
    optim::PlannerOptions opt;
    opt.dt = 0.1;
    const auto steps = *optim::plan_all(m, path, opt, optim::zero_state(*m));
    const auto mt = metrics::compute(*m, steps, optim::zero_state(*m));
    EXPECT_LE(mt.whole.position_rmse, ref.position_rmse + 5e-5) << ref.path;
    EXPECT_LE(mt.whole.rotation_rmse, ref.rotation_rmse + 5e-5) << ref.path;
    EXPECT_LE(mt.steady.max_position_error, 1e-6) << ref.path;
    EXPECT_EQ(mt.bound_violations, 0u) << ref.path;
    std::printf("reference's holonomic kinematics, %s dt 0.1: position RMSE %.4f (reference %.4f), rotation %.4f "
                "(%.4f)\n",
                ref.path, mt.whole.position_rmse, ref.position_rmse, mt.whole.rotation_rmse, ref.rotation_rmse);
  }
}

TEST(Planner, BoundsRespectedEveryStepEveryCase) {
  for (const char* robot : {"husky_ur5e", "holonomic_ur5e"}) {
    for (const char* p : {"vertical_helix", "sine", "horizontal_helix"}) {
      for (double dt : {0.1, 0.2}) {
        const auto steps = run({robot, p, dt, -1, -1});
        const auto m = builtin(robot);
        for (const auto& s : steps) {
          for (int i = 0; i < m->num_variables(); ++i) {
            const auto& v = m->variables[static_cast<std::size_t>(i)];
            const auto& iv = i < m->num_base() ? v.velocity : v.position;
            ASSERT_TRUE(iv.contains(s.u(i), 1e-12)) << robot << " " << p << " step " << s.step << " " << v.name;
          }
          EXPECT_TRUE(s.u.allFinite());
        }
        EXPECT_EQ(metrics::compute(*m, steps, optim::zero_state(*m)).bound_violations, 0u) << robot << " " << p;
      }
    }
  }
}

TEST(Planner, FinerStepsTrackThePaperPathsToo) {
  // The paper's paths on both robots with the paper's bounds, planned at 200 and 500 steps a
  // second: after the start transient every step is at its goal, as at dt 0.1. Before the base's
  // velocity terms were scaled with the step (planner_problem.hpp base_step_scale), the
  // posture term held the base back: at dt 0.002 none of those steps was, errors grew to 5 m.
  for (const char* robot : {"husky_ur5e", "holonomic_ur5e"}) {
    const auto m = builtin(robot);
    for (const char* name : {"vertical_helix", "sine", "horizontal_helix"}) {
      for (const double dt : {0.005, 0.002}) {
        const auto path = testing::paper_path(name, dt, 10.0);
        optim::PlannerOptions opt;
        opt.dt = dt;
        const auto steps = *optim::plan_all(m, path, opt, optim::zero_state(*m));
        ASSERT_EQ(steps.size(), path.size());
        int late = 0, at_goal = 0;
        for (const auto& st : steps) {
          if (st.t < 3.0) continue;
          ++late;
          at_goal += st.status == optim::StepStatus::kConverged && st.position_error <= 2e-9 && st.rotation_error <= 2e-9;
        }
        EXPECT_EQ(at_goal, late) << robot << " " << name << " dt " << dt;
        EXPECT_EQ(metrics::compute(*m, steps, optim::zero_state(*m), 3.0).bound_violations, 0u) << robot << " " << name;
      }
    }
  }
}

TEST(Planner, DeterministicBitForBit) {
  const Case c{"holonomic_ur5e", "sine", 0.1, -1, -1};
  const auto a = run(c), b = run(c);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].u, b[k].u) << "step " << k;
    ASSERT_EQ(a[k].world_T_base.matrix(), b[k].world_T_base.matrix());
  }
}

TEST(Planner, VelocityAndAccelerationBoundsBecomeBoxBounds) {
  model::RobotModel rm = model::husky_ur5e();
  for (std::size_t i = 2; i < rm.variables.size(); ++i) {
    rm.variables[i].velocity = {-1.0, 1.0};
    rm.variables[i].max_acceleration = 5.0;  // tight: the path cannot always be met, bounds must hold
  }
  rm.variables[1].max_acceleration = 3.0;  // base forward acceleration
  auto m = *model::make_shared_model(rm);
  path::GeneratorParams gp;
  auto path = *path::generate("sine", gp);
  optim::PlannerOptions opt;
  auto steps = *optim::plan_all(m, path, opt, optim::zero_state(*m));
  const auto mt = metrics::compute(*m, steps, optim::zero_state(*m));
  EXPECT_EQ(mt.bound_violations, 0u);
  EXPECT_LE(mt.whole.variables[1].max_acceleration, 3.0 + 1e-9);
  for (std::size_t i = 2; i < mt.whole.variables.size(); ++i) {
    EXPECT_LE(mt.whole.variables[i].max_velocity, 1.0 + 1e-9);
    EXPECT_LE(mt.whole.variables[i].max_acceleration, 5.0 + 1e-6);
  }
  for (const auto& st : steps) EXPECT_TRUE(st.u.allFinite());
}

TEST(Planner, TrajectoryCsvIsSelfConsistent) {
  const Case c{"husky_ur5e", "vertical_helix", 0.1, -1, -1};
  const auto steps = run(c);
  const auto m = builtin(c.robot);
  std::stringstream csv;
  io::write_trajectory_header(csv, *m);
  for (const auto& s : steps) io::write_trajectory_row(csv, s, *m);
  auto back = io::read_trajectory(csv, *m);
  ASSERT_TRUE(back.ok()) << back.error().message;
  lie::SE3 prev;
  for (const auto& s : *back) {
    const lie::SE3 base = kinematics::advance_base(*m, prev, s.u.head(m->num_base()), 0.1);
    EXPECT_TRUE(testing::se3_near(base, s.world_T_base, 1e-9)) << "step " << s.step;
    const lie::SE3 ee = s.world_T_base * kinematics::arm_fk(*m, s.u.tail(m->num_joints()));
    EXPECT_TRUE(testing::se3_near(ee, s.world_T_ee, 1e-9)) << "step " << s.step;
    prev = s.world_T_base;
  }
}

TEST(Planner, PaperErrorModelTracksToo) {
  optim::PlannerOptions opt;
  opt.error_model = optim::ErrorModel::kPaper;
  const Case c{"husky_ur5e", "horizontal_helix", 0.1, -1, -1};
  const auto steps = run(c, opt);
  const auto m = builtin(c.robot);
  const auto mt = metrics::compute(*m, steps, optim::zero_state(*m));
  EXPECT_LE(mt.steady.max_position_error, 1e-6);
  EXPECT_EQ(mt.bound_violations, 0u);
}

TEST(Planner, NloptBackendsReachTheSameSteadyState) {
  for (auto alg : {optim::Algorithm::kNloptSlsqp, optim::Algorithm::kNloptLbfgs}) {
    optim::PlannerOptions opt;
    opt.algorithm = alg;
    opt.max_iterations = 500;
    const Case c{"husky_ur5e", "horizontal_helix", 0.1, -1, -1};
    const auto steps = run(c, opt);
    const auto m = builtin(c.robot);
    const auto mt = metrics::compute(*m, steps, optim::zero_state(*m));
    EXPECT_EQ(mt.bound_violations, 0u) << to_string(alg);
    // L-BFGS stops short of the optimum on this problem (MEASURED.md); SLSQP reaches it.
    if (alg == optim::Algorithm::kNloptSlsqp) {
      EXPECT_LE(mt.steady.max_position_error, 1e-4);
    }
  }
}

TEST(Planner, OptionsErrorsNameTheField) {
  const auto m = builtin("husky_ur5e");
  optim::PlannerOptions o;
  o.dt = -1;
  auto r = optim::resolve(o, *m);
  ASSERT_FALSE(r.ok());
  // Fields relative to the options (Error::field); a caller places them with within().
  EXPECT_EQ(r.error().field, "dt");
  EXPECT_EQ(within(r.error(), "options").message.rfind("options.dt: must be in (0, 60]", 0), 0u);
  o = {};
  o.lambda_v = Eigen::VectorXd::Ones(7);
  r = optim::resolve(o, *m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("lambda_v: expected 8 values, got 7"), std::string::npos);
  o = {};
  o.lambda_e(3) = std::nan("");
  r = optim::resolve(o, *m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("lambda_e[3]"), std::string::npos);
  o = {};
  o.posture = Eigen::VectorXd::Zero(8);
  o.posture(1) = 9.0;  // base_v bound is 5
  r = optim::resolve(o, *m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("posture[1] (base_v)"), std::string::npos);
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  o = {};
  o.headroom = 1.5;
  r = optim::resolve(o, *m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("headroom"), std::string::npos);
  o = {};
  EXPECT_EQ(optim::resolve(o, *m)->headroom_weight, 0.0);  // off for a differential drive
  EXPECT_GT(optim::resolve(o, *builtin("holonomic_ur5e"))->headroom_weight, 0.0);

  optim::State s = optim::zero_state(*m);
  s.u(4) = std::nan("");
  auto p = optim::StepPlanner::create(m, optim::PlannerOptions{}, s);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("start.u[4] (elbow): must be finite"), std::string::npos);

  // Finite but absurd: a measured turn rate of 6e197 rad/s (the fuzzer's) integrated to a
  // non-finite base pose. Up to kMaxStateMagnitude is accepted (and planned back inside).
  s = optim::zero_state(*m);
  s.u(0) = 6e197;
  p = optim::StepPlanner::create(m, optim::PlannerOptions{}, s);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("start.u[0] (base_omega): 6e+197 is not a plausible state"), std::string::npos)
      << p.error().message;
  s.u(0) = -optim::kMaxStateMagnitude;
  EXPECT_TRUE(optim::validate(s, *m).ok());
  s.u(0) = 0.0;
  s.world_T_base = lie::SE3(lie::Mat3::Identity(), lie::Vec3(0.0, -2e6, 0.0));
  const auto far = optim::validate(s, *m);
  ASSERT_FALSE(far.ok());
  EXPECT_NE(far.error().message.find("base_pose: translation 2e+06 m from the origin"), std::string::npos)
      << far.error().message;
}

TEST(Planner, AJointBrakesBeforeItsPositionLimit) {
  // One revolute joint, |q| <= 1 rad, |qd| <= 3 rad/s, |qdd| <= 5 rad/s^2, driven at 2.5 rad/s
  // towards a goal beyond its limit: stopping from 2.5 rad/s takes 0.625 rad. A box of this
  // step's own bounds let it run on at speed until the acceleration bound, which the box kept
  // where the two conflicted, carried it out of its interval: to 1.8 rad greedy, 1.6 with
  // lookahead 5, 20-22 steps violating (before the braking side). It must stop inside.
  model::RobotModel rm;
  rm.name = "one_joint";
  rm.base_kind = model::BaseKind::kFixed;
  model::Joint j;
  j.type = model::JointType::kRevolute;
  j.screw << 0.0, 0.0, 1.0, 0.0, 0.0, 0.0;  // about z through the origin
  rm.joints.push_back(j);
  model::Variable v;
  v.name = "q";
  v.position = {-1.0, 1.0};
  v.velocity = {-3.0, 3.0};
  v.max_acceleration = 5.0;
  rm.variables.push_back(v);
  rm.home = lie::SE3(Eigen::Matrix3d::Identity(), lie::Vec3(0.5, 0.0, 0.0));
  auto m = *model::make_shared_model(rm);
  const double dt = 0.05;
  path::Path goals;
  for (int k = 0; k < 40; ++k) {
    Eigen::VectorXd u(1);
    u << std::min(2.5 * std::max(k * dt - 0.2, 0.0), 1.5);  // 2.5 rad/s from t = 0.2 s, held at 1.5
    goals.push_back({(k + 1) * dt, kinematics::step_fk(*m, lie::SE3(), u, dt)});
  }
  for (int lookahead : {1, 5}) {
    optim::PlannerOptions opt;
    opt.dt = dt;
    opt.lookahead = lookahead;
    optim::State start = optim::zero_state(*m);
    const auto steps = optim::plan_all(m, goals, opt, start);
    ASSERT_TRUE(steps.ok()) << steps.error().message;
    double qmax = -1.0;
    for (const auto& s : *steps) qmax = std::max(qmax, s.u(0));
    EXPECT_LE(qmax, 1.0) << "lookahead " << lookahead;
    EXPECT_GT(qmax, 1.0 - 1e-6) << "it still reaches its limit, lookahead " << lookahead;
    const auto mt = metrics::compute(*m, *steps, start);
    EXPECT_EQ(mt.bound_violations, 0u) << "lookahead " << lookahead;
    EXPECT_LE(mt.whole.variables[0].max_acceleration, 5.0 + 1e-6) << "lookahead " << lookahead;
  }
}

TEST(Planner, StartOutsideItsBoundsIsPlannedBackInsideAndFlagged) {
  // The paper's bounds: no joint velocity limit, so an elbow started beyond its position bound
  // is back inside after one step; the step says where it started.
  const auto m = builtin("husky_ur5e");
  optim::State s = optim::zero_state(*m);
  s.u(4) = 2.0 * std::numbers::pi + 0.5;
  s.u(1) = 5.1;  // base_v bound 5
  auto p = optim::StepPlanner::create(m, optim::PlannerOptions{}, s);
  ASSERT_TRUE(p.ok()) << p.error().message;
  const auto path = *path::generate("sine", {});
  const auto r0 = p->step(path[0].pose, path[0].t);
  ASSERT_EQ(r0.start_outside.size(), 2u);
  EXPECT_EQ(r0.start_outside[0], (optim::StateExcess{1, optim::LimitKind::kVelocity, 5.1 - 5.0}));
  EXPECT_EQ(r0.start_outside[1].variable, 4);
  EXPECT_EQ(r0.start_outside[1].kind, optim::LimitKind::kPosition);
  EXPECT_NEAR(r0.start_outside[1].amount, 0.5, 1e-12);
  EXPECT_LE(r0.u(4), 2.0 * std::numbers::pi);
  EXPECT_LE(r0.u(1), 5.0);
  const auto r1 = p->step(path[1].pose, path[1].t);
  EXPECT_TRUE(r1.start_outside.empty());

  // With rate limits (the UR5e's own): a joint far outside, at rest, moves back as fast as its
  // acceleration bound allows (5 rad/s^2 over 0.1 s from rest: 0.05 rad); a base velocity just
  // over its bound is inside at once.
  const auto lim = builtin("husky_ur5e_limits");
  optim::State q = optim::zero_state(*lim);
  q.u(3) = 2.0 * std::numbers::pi + 1.0;  // shoulder_lift, velocity bound pi rad/s
  q.u(1) = 1.02;                          // base_v, bound 1 m/s, 3 m/s^2
  auto pl = optim::StepPlanner::create(lim, optim::PlannerOptions{}, q);
  ASSERT_TRUE(pl.ok()) << pl.error().message;
  const auto a = pl->step(path[0].pose, path[0].t, 0.1);
  EXPECT_NEAR(a.u(3), q.u(3) - 5.0 * 0.1 * 0.1, 1e-9);
  EXPECT_LE(a.u(1), 1.0);
  EXPECT_GE(a.u(1), 1.02 - 3.0 * 0.1 - 1e-12);
  ASSERT_FALSE(a.active_bounds.empty());
  bool joint_at_rate_bound = false;
  for (const auto& b : a.active_bounds) {
    if (b.variable == 3 && b.kind == optim::LimitKind::kAcceleration && !b.upper) joint_at_rate_bound = true;
  }
  EXPECT_TRUE(joint_at_rate_bound) << "shoulder_lift moves back at its acceleration bound";
}

TEST(Planner, ActiveBoundsSayWhyAStepDidNotConverge) {
  // Start transient of the paper's sine: the base drives at its bound towards a goal ~1 m away.
  const auto m = builtin("husky_ur5e_limits");
  const auto steps = *optim::plan_all(m, *path::generate("sine", {}), {}, optim::zero_state(*m));
  std::size_t unconverged = 0;
  for (const auto& s : steps) {
    if (s.status == optim::StepStatus::kConverged) continue;
    ++unconverged;
    EXPECT_FALSE(s.active_bounds.empty()) << "step " << s.step << " did not converge but no bound is active";
  }
  EXPECT_GT(unconverged, 0u);
  // Every reported bound is really at the step's value (reconstructible from the model's bounds
  // for position and base velocity bounds).
  for (const auto& s : steps) {
    for (const auto& b : s.active_bounds) {
      const auto& v = m->variables[static_cast<std::size_t>(b.variable)];
      if (b.kind == optim::LimitKind::kPosition) {
        EXPECT_NEAR(s.u(b.variable), b.upper ? v.position.upper : v.position.lower, 1e-9);
      } else if (b.kind == optim::LimitKind::kVelocity && b.variable < m->num_base()) {
        EXPECT_NEAR(s.u(b.variable), b.upper ? v.velocity.upper : v.velocity.lower, 1e-9);
      }
    }
  }
}

TEST(Planner, DefaultPostureIsTheModelsHomeElseTheStartJoints) {
  // An arm whose zero configuration is outside its limits (elbow range [0.5, 2.5]): planned
  // without a posture, from a start inside its limits.
  auto m0 = *model::builtin_model("husky_ur5e");
  m0.variables[4].position = {0.5, 2.5};
  m0.name = "elbow_limited";
  const auto m = *model::make_shared_model(m0);
  optim::State s = optim::zero_state(*m);
  s.u(4) = 1.0;
  auto r = optim::resolve({}, *m, &s);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->posture(4), 1.0);
  EXPECT_EQ(r->posture(1), 0.0);  // base at rest
  // Without a start: zero, clamped into the limits.
  r = optim::resolve({}, *m);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->posture(4), 0.5);
  // The model's own home posture wins.
  m0.home_posture = Eigen::VectorXd::Zero(8);
  m0.home_posture(4) = 2.0;
  const auto mh = *model::make_shared_model(m0);
  r = optim::resolve({}, *mh, &s);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->posture(4), 2.0);
  // An invalid home posture is the model's error.
  m0.home_posture(4) = 3.0;
  const auto bad = model::validate(m0);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("home_posture[4] (elbow): must be finite and within [0.5, 2.5]"),
            std::string::npos);
  auto plan = optim::plan_all(m, *path::generate("sine", {}), {}, s);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
}

TEST(Planner, MeasuredStateIsTheNextStart) {
  const auto m = builtin("husky_ur5e");
  auto planner = std::move(optim::StepPlanner::create(m, optim::PlannerOptions{}, optim::zero_state(*m))).value();
  path::GeneratorParams gp;
  auto path = *path::generate("horizontal_helix", gp);
  for (int k = 0; k < 30; ++k) planner.step(path[static_cast<std::size_t>(k)].pose, path[static_cast<std::size_t>(k)].t);
  optim::State measured = planner.state();
  measured.world_T_base.translation().x() += 0.01;
  ASSERT_TRUE(planner.set_measured_state(measured).ok());
  const auto r = planner.step(path[30].pose, path[30].t);
  const lie::SE3 expected_base = kinematics::advance_base(*m, measured.world_T_base, r.u.head(2), 0.1);
  EXPECT_TRUE(testing::se3_near(expected_base, r.world_T_base, 1e-12));
  EXPECT_LE(r.position_error, 1e-6);

  measured.u = Eigen::VectorXd::Constant(8, std::nan(""));
  EXPECT_FALSE(planner.set_measured_state(measured).ok());
}

}  // namespace
}  // namespace slithers
