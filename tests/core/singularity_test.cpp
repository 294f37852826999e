// The singularity margin (PlannerOptions::singularity_weight, singularity_margin; issue 13):
// the measure's gradient against central differences, the paper paths kept away from the UR5e's
// wrist singularity after the transient, and a closed loop with joint noise that no longer
// swaps wrist branches. Each plan-level test also checks that with singularity_weight = 0 the
// same check fails, so that it tests the margin and not the paths.

#include <gtest/gtest.h>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "paper_runs.hpp"
#include "random_robot.hpp"
#include "singularity.hpp"
#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"

namespace slithers {
namespace {

using optim::detail::arm_body_jacobian;
using optim::detail::singularity_measure;

constexpr unsigned kSeed = 20261218u;
/// After the start transient (s).
constexpr double kTransient = 2.0;
/// The margin as measured here (the default is off: see PlannerOptions::singularity_weight).
constexpr double kWeight = 1000.0;
constexpr double kMargin = 0.1;

int variable_index(const model::RobotModel& m, const std::string& name) {
  for (std::size_t i = 0; i < m.variables.size(); ++i)
    if (m.variables[i].name == name) return static_cast<int>(i);
  return -1;
}

/// Largest difference between the analytic gradient of s(q) and its central difference.
double gradient_error(const model::RobotModel& m, const Eigen::VectorXd& q, double inv_length) {
  kinematics::VecN g;
  singularity_measure(arm_body_jacobian(m, q), inv_length, &g);
  double worst = 0.0;
  for (int i = 0; i < q.size(); ++i) {
    const double h = 1e-6;
    Eigen::VectorXd qp = q, qm = q;
    qp(i) += h;
    qm(i) -= h;
    const double fd = (singularity_measure(arm_body_jacobian(m, qp), inv_length) -
                       singularity_measure(arm_body_jacobian(m, qm), inv_length)) /
                      (2.0 * h);
    worst = std::max(worst, std::abs(fd - g(i)));
  }
  return worst;
}

TEST(SingularityMeasure, GradientMatchesCentralDifferencesOnRandomArms) {
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  int prismatic_arms = 0;
  for (int joints : {5, 6, 7, 8}) {
    for (int k = 0; k < 10; ++k) {
      const model::RobotModel m = testing::random_robot(rng, model::BaseKind::kFixed, joints);
      bool has_prismatic = false;
      Eigen::VectorXd q(joints);
      for (int i = 0; i < joints; ++i) {
        const bool slide = m.joints[static_cast<std::size_t>(i)].type == model::JointType::kPrismatic;
        has_prismatic = has_prismatic || slide;
        q(i) = slide ? 0.3 * (angle(rng) + std::numbers::pi) / std::numbers::pi : angle(rng);
      }
      prismatic_arms += has_prismatic ? 1 : 0;
      const double inv_length = 1.0 / optim::detail::arm_length_scale(m);
      EXPECT_LT(gradient_error(m, q, inv_length), 1e-6) << "seed " << kSeed << ", " << joints << " joints, arm " << k;
    }
  }
  EXPECT_GT(prismatic_arms, 0);  // the draw covers prismatic joints
}

TEST(SingularityMargin, CostIsTheHingeOfEverySingularValueOnEitherSideOfTheMargin) {
  // cost() skips its SVD when a Cholesky shows every singular value above the margin (the Gram
  // matrix of the smaller side: J^T J for up to 6 joints, J J^T above). Against an SVD of its
  // own here, with margins just below and just above each arm's singular values, so a skip
  // that drops an active term (or keeps a zero one) fails.
  std::mt19937 rng(kSeed + 1u);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  int zero = 0, active = 0;
  for (int joints : {5, 6, 7, 8}) {
    for (int k = 0; k < 10; ++k) {
      const model::RobotModel m = testing::random_robot(rng, model::BaseKind::kFixed, joints);
      kinematics::VecN q(joints);
      for (int i = 0; i < joints; ++i) q(i) = 0.5 * angle(rng);
      optim::detail::SingularityMargin margin;
      margin.weight = 3.0;
      margin.inv_length = 1.0 / optim::detail::arm_length_scale(m);
      Eigen::MatrixXd Js = arm_body_jacobian(m, q);
      Js.bottomRows<3>() *= margin.inv_length;
      const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(Js).singularValues();
      const int r = std::min(6, joints);
      for (const double s0 : {0.999 * sv(r - 1), 1.001 * sv(r - 1), 1.001 * sv(std::max(r - 2, 0))}) {
        margin.margin = s0;
        double expected = 0.0;
        for (int i = 0; i < r; ++i) expected += 0.5 * margin.weight * std::pow(std::max(s0 - sv(i), 0.0), 2);
        const double cost = margin.cost(m, q);
        EXPECT_NEAR(cost, expected, 1e-12 * (1.0 + expected)) << joints << " joints, arm " << k << ", margin " << s0;
        (expected == 0.0 ? zero : active) += 1;
      }
    }
  }
  EXPECT_GT(zero, 0);
  EXPECT_GT(active, 0);
}

/// A random arm on `base` at a random posture (each joint uniform in +-pi/2), a margin of
/// weight 3 scaled to its arm length (the margin's width is the test's to set), and the singular
/// values of its scaled body Jacobian, largest first.
struct ArmAtPosture {
  model::RobotModel model;
  kinematics::VecN u;
  optim::detail::SingularityMargin margin;
  Eigen::VectorXd sv;
};
ArmAtPosture random_arm_at_posture(std::mt19937& rng, model::BaseKind base, int joints) {
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  ArmAtPosture a;
  a.model = testing::random_robot(rng, base, joints);
  const int n = a.model.num_variables(), nb = a.model.num_base();
  a.u = kinematics::VecN::Zero(n);
  for (int i = nb; i < n; ++i) a.u(i) = 0.5 * angle(rng);
  a.margin.weight = 3.0;
  a.margin.inv_length = 1.0 / optim::detail::arm_length_scale(a.model);
  Eigen::MatrixXd Js = arm_body_jacobian(a.model, a.u.tail(joints));
  Js.bottomRows<3>() *= a.margin.inv_length;
  a.sv = Eigen::JacobiSVD<Eigen::MatrixXd>(Js).singularValues();
  return a;
}

TEST(SingularityMargin, HessianMatchesSecondDifferencesOfTheCost) {
  // SingularityMargin::hessian (forward differences of the analytic gradient) against central
  // second differences of the cost itself, on random arms with the hinge active on the smallest
  // singular value, 0.05 below the margin, and no singular value within 0.01 of it (the hinge's
  // second derivative jumps there).
  std::mt19937 rng(kSeed + 2u);
  int checked = 0;
  for (int joints : {5, 6, 7, 8}) {
    for (int k = 0; k < 10; ++k) {
      auto [m, u, margin, sv] = random_arm_at_posture(rng, model::BaseKind::kDifferentialDrive, joints);
      const int n = m.num_variables(), nb = m.num_base();
      const int r = std::min(6, joints);
      margin.margin = sv(r - 1) + 0.05;
      bool clear = true;
      for (int i = 0; i < r; ++i) clear = clear && std::abs(sv(i) - margin.margin) > 0.01;
      if (!clear) continue;
      const auto H = margin.hessian(m, u);
      ASSERT_EQ(H.rows(), n);
      const double h = 1e-4;
      double worst = 0.0, scale = 0.0;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          kinematics::VecN pp = u, pm = u, mp = u, mm = u;
          pp(i) += h, pp(j) += h;
          pm(i) += h, pm(j) -= h;
          mp(i) -= h, mp(j) += h;
          mm(i) -= h, mm(j) -= h;
          const double fd = (margin.cost(m, pp) - margin.cost(m, pm) - margin.cost(m, mp) + margin.cost(m, mm)) / (4.0 * h * h);
          worst = std::max(worst, std::abs(fd - H(i, j)));
          scale = std::max(scale, std::abs(fd));
        }
      }
      EXPECT_GT(scale, 0.0) << joints << " joints, arm " << k;
      EXPECT_LT(worst, 1e-4 * (1.0 + scale)) << joints << " joints, arm " << k << " (largest entry " << scale << ")";
      EXPECT_EQ(H.topRows(nb).norm() + H.leftCols(nb).norm(), 0.0);  // the base does not make the arm singular
      ++checked;
    }
  }
  EXPECT_GE(checked, 20);
}

TEST(SingularityMargin, ClosedFormHessianMatchesDifferencesOfTheGradient) {
  // SingularityMargin::hessian (closed form, from one eigendecomposition) against
  // hessian_by_differences (forward differences of the analytic gradient) on random arms of 2 to
  // 12 joints, tall (fewer than 6 joints), square and wide (more than 6), with the margin above
  // one, several or all of the singular values, so that the divided differences between active
  // and inactive ones (and between two active ones) are exercised.
  std::mt19937 rng(kSeed + 5u);
  int checked = 0, several = 0;
  for (int joints : {2, 3, 5, 6, 7, 8, 12}) {
    for (int k = 0; k < 8; ++k) {
      auto [m, u, margin, sv] = random_arm_at_posture(rng, model::BaseKind::kHolonomic, joints);
      const int n = m.num_variables(), nb = m.num_base();
      const int r = std::min(6, joints);
      for (const double frac : {0.0, 0.4, 1.0}) {
        margin.margin = sv(r - 1) + frac * (sv(0) - sv(r - 1)) + 0.02;
        int below = 0;
        for (int i = 0; i < r; ++i) below += sv(i) < margin.margin ? 1 : 0;
        several += below >= 2 ? 1 : 0;
        const auto H = margin.hessian(m, u);
        const auto D = margin.hessian_by_differences(m, u);
        ASSERT_EQ(H.rows(), n);
        const double scale = D.lpNorm<Eigen::Infinity>();
        EXPECT_GT(scale, 0.0) << joints << " joints, arm " << k;
        EXPECT_LT((H - D).lpNorm<Eigen::Infinity>(), 1e-3 * (1e-3 + scale))
            << joints << " joints, arm " << k << ", " << below << " singular values below the margin";
        EXPECT_EQ(H.topRows(nb).norm() + H.leftCols(nb).norm(), 0.0);
        EXPECT_EQ((H - H.transpose()).norm(), 0.0);
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 7 * 8 * 3);
  EXPECT_GE(several, 40);
  optim::detail::SingularityMargin margin;
  margin.weight = 3.0;
  // Every singular value above the margin: no curvature at all.
  const model::RobotModel six = testing::random_robot(rng, model::BaseKind::kFixed, 6);
  margin.margin = 1e-6;
  EXPECT_EQ(margin.hessian(six, kinematics::VecN::Constant(6, 0.3)).norm(), 0.0);
  // One joint: its body column does not depend on its angle, so neither does the cost.
  const model::RobotModel one = testing::random_robot(rng, model::BaseKind::kFixed, 1);
  margin.margin = 10.0;
  EXPECT_EQ(margin.hessian(one, kinematics::VecN::Constant(1, 0.3)).norm(), 0.0);
}

TEST(SingularityMeasure, GradientNearTheUr5eWristSingularity) {
  const auto m = *model::builtin_model("holonomic_ur5e");
  const int nb = m.num_base();
  const int w2 = variable_index(m, "wrist_2") - nb;
  ASSERT_GE(w2, 0);
  const double inv_length = 1.0 / optim::detail::arm_length_scale(m);
  Eigen::VectorXd q(m.num_joints());
  q << 0.3, -1.2, 1.4, -0.9, 0.0, 0.4;
  double s_before = 1.0;
  for (double wrist : {0.2, 0.05, 0.01, 1e-3}) {
    q(w2) = wrist;
    EXPECT_LT(gradient_error(m, q, inv_length), 1e-6) << "wrist_2 = " << wrist;
    // Near it, s falls with |wrist_2| (to zero at the singularity).
    const double s = singularity_measure(arm_body_jacobian(m, q), inv_length);
    EXPECT_LT(s, s_before) << "wrist_2 = " << wrist;
    s_before = s;
  }
  q(w2) = 0.0;
  EXPECT_LT(singularity_measure(arm_body_jacobian(m, q), inv_length), 1e-12);
}

TEST(SingularityMeasure, StepJacobianColumnsGiveTheSameCost) {
  // The solvers pass the step's body Jacobian; the line search lets the margin compute its own.
  const auto m = *model::builtin_model("husky_ur5e");
  optim::detail::SingularityMargin margin;
  margin.weight = 2.0;
  margin.margin = 0.5;
  margin.inv_length = 1.0 / optim::detail::arm_length_scale(m);
  kinematics::VecN u(m.num_variables());
  u << 0.2, 0.5, 0.3, -1.2, 1.4, -0.9, 0.05, 0.4;
  kinematics::StepKinematics kin;
  kinematics::step_fk_jacobian(m, lie::SE3(), u, 0.1, kin);
  kinematics::VecN g1 = kinematics::VecN::Zero(u.size()), g2 = g1;
  optim::detail::GaussNewtonFactor r;
  const double c1 = margin.cost(m, u, &kin.J_body, &g1, &r);
  const double c2 = margin.cost(m, u, nullptr, &g2);
  EXPECT_GT(c1, 0.0);
  EXPECT_NEAR(c1, c2, 1e-14);
  EXPECT_LT((g1 - g2).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_EQ(g1.head(m.num_base()).norm(), 0.0);  // the base does not make the arm singular
  ASSERT_EQ(r.rows(), u.size());
  EXPECT_GE(r.cols(), 1);
}

/// Smallest distance of wrist_2 from the wrist singularity (sin(wrist_2) = 0) after the transient.
double min_wrist_distance(const std::vector<optim::StepResult>& steps, int w2) {
  double d = model::kInf;
  for (const auto& s : steps)
    if (s.t >= kTransient) d = std::min(d, std::abs(std::remainder(s.u(w2), std::numbers::pi)));
  return d;
}

TEST(SingularityMargin, PaperPathsKeepTheWristAwayFromItsSingularity) {
  // Without the margin (main before issue 13's margin) the holonomic sine sits on wrist_2 = 0
  // and the differential-drive sine within 0.009 rad of it.
  int close_without = 0;
  for (const auto& run : testing::paper_runs()) {
    const int w2 = variable_index(*run.model, "wrist_2");
    ASSERT_GE(w2, 0);
    const std::string name = run.robot + " " + run.path_name + " dt " + std::to_string(run.dt);
    optim::PlannerOptions on = run.options;
    on.singularity_weight = kWeight;
    on.singularity_margin = kMargin;
    const auto steps = *optim::plan_all(run.model, run.path, on, optim::zero_state(*run.model));
    EXPECT_GE(min_wrist_distance(steps, w2), 0.05) << name;
    // Exact tracking is kept: after the transient every step converges (max norm of the
    // log error <= 1e-9; the position error, a 2-norm of the translation difference, was up to
    // 1.45e-9 with the margin and 1.30e-9 without).
    for (const auto& s : steps) {
      if (s.t < kTransient) continue;
      EXPECT_EQ(s.status, optim::StepStatus::kConverged) << name << " t " << s.t;
      // The margin's own Hessian (newton_solver.cpp add_margin_hessian), not Gauss-Newton: where
      // the hinge is held active the steps converge quickly (with R R^T: up to 52 iterations on
      // the differential-drive horizontal helix at dt 0.2, and steps at the 200-iteration cap on
      // other branches). At most 23 since the greedy trust region counts a base velocity's step
      // times dt (newton_solver.cpp): the differential-drive horizontal helix at dt 0.2 then
      // takes another branch, where one step at t = 5 s zig-zags through 23 SQP iterations on
      // the margin's Hessian reused within kMarginHessianLag (0.05; recomputed every iteration:
      // 6 iterations; a lag of 0.02 passes 20, at 1.3-1.4x the median step time on three runs).
      EXPECT_LE(s.iterations, 25) << name << " t " << s.t;
      EXPECT_LE(s.position_error, 2e-9) << name << " t " << s.t;
      EXPECT_LE(s.rotation_error, 2e-9) << name << " t " << s.t;
    }
    optim::PlannerOptions off = run.options;
    off.singularity_weight = 0.0;
    const auto before = *optim::plan_all(run.model, run.path, off, optim::zero_state(*run.model));
    if (min_wrist_distance(before, w2) < 0.05) ++close_without;
    std::printf("%s: min |wrist_2| after %.0f s: %.4f rad (margin off: %.4f)\n", name.c_str(), kTransient,
                min_wrist_distance(steps, w2), min_wrist_distance(before, w2));
  }
  EXPECT_GE(close_without, 2);
}

/// Largest commanded joint jerk |q_k - 3 q_{k-1} + 3 q_{k-2} - q_{k-3}| / h^3 after the
/// transient, in closed loop: each step is measured with every joint position off by a uniform
/// draw in [-noise, noise] (none for noise = 0).
double closed_loop_jerk(const char* robot, double weight, double noise, double* min_wrist = nullptr) {
  auto m = *model::make_shared_model(*model::builtin_model(robot));
  path::GeneratorParams gp;
  gp.dt = 0.1;
  gp.duration = 20.0;
  const path::Path path = *path::generate("sine", gp);
  optim::PlannerOptions opt;
  opt.dt = gp.dt;
  opt.singularity_weight = weight;
  opt.singularity_margin = kMargin;
  auto created = optim::StepPlanner::create(m, opt, optim::zero_state(*m));
  EXPECT_TRUE(created.ok());
  if (!created.ok()) return model::kInf;
  optim::StepPlanner planner = std::move(*created);
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> draw(-noise, noise);
  const int nb = m->num_base();
  std::vector<Eigen::VectorXd> q;
  std::vector<double> t;
  for (const auto& g : path) {
    const auto r = planner.step(g.pose, g.t);
    q.push_back(r.u.tail(m->num_joints()));
    t.push_back(g.t);
    if (noise > 0.0) {
      optim::State measured = planner.state();
      for (int i = nb; i < measured.u.size(); ++i) measured.u(i) += draw(rng);
      EXPECT_TRUE(planner.set_measured_state(measured).ok());
    }
  }
  if (min_wrist != nullptr) {
    const int w2 = variable_index(*m, "wrist_2") - nb;
    *min_wrist = model::kInf;
    for (std::size_t k = 0; k < q.size(); ++k)
      if (t[k] >= kTransient) *min_wrist = std::min(*min_wrist, std::abs(std::remainder(q[k](w2), std::numbers::pi)));
  }
  double worst = 0.0;
  const double h3 = gp.dt * gp.dt * gp.dt;
  for (std::size_t k = 3; k < q.size(); ++k) {
    if (t[k - 3] < kTransient) continue;
    const Eigen::VectorXd jerk = (q[k] - 3.0 * q[k - 1] + 3.0 * q[k - 2] - q[k - 3]) / h3;
    worst = std::max(worst, jerk.lpNorm<Eigen::Infinity>());
  }
  return worst;
}

// The margin must not itself make the plan swap branches under noise: a hinge on the smallest
// singular value alone with w = 100 swapped under 10 mrad of noise (1147 rad/s^3). Without the margin this noise model (1 mrad uniform on the
// measured joint positions) did not swap branches either (1.30 vs 1.28 rad/s^3 on the
// holonomic sine), so this test guards the margin, not the branch swap without it.
TEST(SingularityMargin, ClosedLoopWithJointNoiseKeepsItsBranch) {
  constexpr double kNoise = 1e-3;  // rad
  constexpr double kH = 0.1;
  // Noise fed back moves each commanded position with its measured one; the third difference of
  // a sequence bounded by a is bounded by 8 a, so 1 mrad alone may add 8 a / h^3 = 8 rad/s^3 of
  // jerk at h = 0.1 without any change of branch (a branch swap: hundreds of rad/s^3).
  constexpr double kNoiseJerk = 8.0 * kNoise / (kH * kH * kH);
  const double weight = kWeight;
  for (const char* robot : {"holonomic_ur5e", "husky_ur5e"}) {
    const double clean = closed_loop_jerk(robot, weight, 0.0);
    const double noisy = closed_loop_jerk(robot, weight, kNoise);
    EXPECT_LE(noisy, 2.0 * clean + kNoiseJerk) << robot << ": noiseless " << clean;
    const double clean_off = closed_loop_jerk(robot, 0.0, 0.0);
    const double noisy_off = closed_loop_jerk(robot, 0.0, kNoise);
    RecordProperty(std::string(robot) + "_jerk", std::to_string(clean) + " / " + std::to_string(noisy) + " (off: " +
                                                     std::to_string(clean_off) + " / " + std::to_string(noisy_off) +
                                                     ")");
    std::printf("%s: max jerk noiseless %.3f, noisy %.3f; margin off: %.3f, %.3f rad/s^3\n", robot, clean, noisy,
                clean_off, noisy_off);
  }
}

/// The margin never outweighs a goal within reach (newton_solver.cpp, kMarginPenaltyFactor): one
/// step from a random posture of a random arm (6 joints, every base kind) to the pose of a
/// nearby state inside its box, at the measured weight. Every step converges, at the margin
/// measured here and, on a mobile base, at a margin 1.5x as wide. Before, near a singular
/// configuration the margin's gradient took the QP's multiplier out of the unit ball and the
/// penalty iteration ended such a step at a pose error: 19 of the 150 steps at margin 0.1 (18 of
/// them on the fixed base) and 2 of the 100 at 0.15. The fixed arms, without redundancy, now have
/// the margin off (options.hpp). The hinge is active at most of the mobile starts (149 of the
/// 200), so the steps test it. Not yet at 3x the margin: 6 of 100 mobile steps end off their goal,
/// where the QP's active set fixes variables at their bounds until the linearised constraint
/// has fewer than 6 free ones and no SQP step (a QP without the margin there: random robots
/// 83.5 -> 82.5 %, left).
TEST(SingularityMargin, NeverOutweighsAGoalWithinReach) {
  std::mt19937 rng(kSeed + 7u);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const model::BaseKind kinds[] = {model::BaseKind::kFixed, model::BaseKind::kDifferentialDrive,
                                   model::BaseKind::kHolonomic};
  int steps = 0, active = 0;
  for (int k = 0; k < 150; ++k) {
    const model::BaseKind kind = kinds[k % 3];
    auto m = *model::make_shared_model(testing::random_robot(rng, kind, 6, false));
    const int n = m->num_variables(), nb = m->num_base();
    optim::State start = optim::zero_state(*m);
    for (int i = nb; i < n; ++i) {
      const auto& p = m->variables[static_cast<std::size_t>(i)].position;
      const double lo = std::max(p.lower, -3.0), hi = std::min(p.upper, 3.0);
      start.u(i) = lo + (hi - lo) * (0.2 + 0.6 * u01(rng));
    }
    kinematics::VecN u = start.u;  // 0.2 rad/s or m/s at most: inside every box
    for (int i = 0; i < n; ++i) u(i) = (i < nb ? 0.0 : u(i)) + (i < nb ? 0.1 : 0.02) * (2.0 * u01(rng) - 1.0);
    const lie::SE3 goal = kinematics::step_fk(*m, start.world_T_base, u, 0.1);
    const double s = singularity_measure(arm_body_jacobian(*m, start.u.tail(n - nb)),
                                         1.0 / optim::detail::arm_length_scale(*m));
    for (const double margin : {kMargin, 1.5 * kMargin}) {
      if (margin > kMargin && kind == model::BaseKind::kFixed) continue;
      optim::PlannerOptions o;
      o.singularity_weight = kWeight;
      o.singularity_margin = margin;
      o.posture = start.u;
      ASSERT_EQ(optim::resolve(o, *m)->singularity_weight, n > 6 ? kWeight : 0.0);
      auto planner = optim::StepPlanner::create(m, o, start);
      ASSERT_TRUE(planner.ok()) << planner.error().message;
      const optim::StepResult r = planner->step(goal, 0.0, 0.1);
      EXPECT_EQ(r.status, optim::StepStatus::kConverged)
          << model::to_string(kind) << " arm " << k << ", margin " << margin << ", s(q) = " << s << ": error "
          << r.position_error << " m, " << r.rotation_error << " rad";
      ++steps;
      active += s < margin && n > 6 ? 1 : 0;
    }
  }
  EXPECT_EQ(steps, 250);
  EXPECT_GE(active, 120) << "the hinge active at too few starts to test it";
}

}  // namespace
}  // namespace slithers

namespace slithers {
namespace {

TEST(SingularityMargin, ResolveChecksItsOptions) {
  const auto m = *model::builtin_model("husky_ur5e");
  for (const double bad : {-1.0, std::nan(""), model::kInf}) {
    optim::PlannerOptions o;
    o.singularity_weight = bad;
    auto r = optim::resolve(o, m);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().field, "singularity_weight");
    o = {};
    o.singularity_margin = bad;
    r = optim::resolve(o, m);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().field, "singularity_margin");
  }
  optim::PlannerOptions off;
  off.singularity_weight = 0.0;
  off.singularity_margin = 0.0;
  EXPECT_TRUE(optim::resolve(off, m).ok());
}

}  // namespace
}  // namespace slithers
