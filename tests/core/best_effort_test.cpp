// Both own solvers (the default, and PlannerOptions::exact_penalty_subproblem of issue 13) on
// random robots: screw-model arms of 6 and 7 joints (revolute and prismatic, limits that exclude
// zero for some) on every base kind, following paths made as the forward kinematics of smooth
// joint and base trajectories within the bounds (tests/support/random_robot.hpp), from random
// start postures. No step fails, converged steps are within the tolerance, plans are
// deterministic, plans never leave their bounds, and the generator's paths are reachable by
// construction. Convergence rates and the distributions of iterations and time are printed by
// tests/bench/core/step_stats (`step_stats random [--sl2qp]`), not asserted here: today 88.9 %
// of the steps after the first second converge with the default solver (87.9 % after 3 s),
// against the 99.9 % (step_stats random, 60 cases, 8100 steps after 1 s; 88.8 % before
// the penalty iteration's exact Hessian in closed form, newton_solver.cpp; 89.1 % before
// the best-effort iteration's trust region and Hessian switch of 2026-12-24, newton_solver.cpp,
// whose differential-drive cases take other branches; 88.4 % before the box kept joints within
// braking distance of their limits; 88.6 % before its Hessian switch after cut analytic steps,
// newton_solver.cpp penalty_local_; 88.86 % before its far regime, penalty_far_; 88.94 % before
// the base's own curvature, sqp_common.hpp add_constraint_curvature, with 12 steps of two
// differential-drive cases on other branches, the seed sets 2000 and 3000 within one step). Of
// its 900 misses 800 end with a bound of their box active (a position bound in 401, a velocity
// bound in 612, an acceleration bound or braking side in 567), and 100 with none (best-effort
// runs where the exact penalty with lambda_e = 25 prefers a residual of a few cm), all of them
// near a singular configuration (singular_value_ratio <= 0.020; the test below). They are not
// the random start's: started exactly at the generating
// trajectory's first posture and base pose, 88.1 % converged (measured before the braking
// side). Before the exact Hessian, 827 of the 908 misses were on mobile bases (the
// differential-drive cases: 71.9 %): the greedy plan resolves the redundancy (base + arm, or 7 joints) by its own motion and
// posture terms, not as the generating trajectory does, and its posture later meets a joint
// limit that the generator's never reaches (the misses do not fall after 3 s). Lookahead 10
// gives 91.1 % (step_stats random --lookahead 10).
// Tried and left, same 60 cases. 2026-12-23: lambda_e = 100 turns 96 of the 100 misses with no
// bound active into misses at a bound (86.95 % overall; they are where the exact penalty
// prefers a residual to following the goal into an ill-conditioned posture); the singularity
// margin at weight 1, 10, 30, 100 gives 88.6, 87.8, 86.9, 84.3 %; soft joint position bounds
// 5-20 % inside the limits (weight 1-100) 88.7-90.5 %. 2026-12-24 (before the braking side,
// 88.38 %): SQP steps kept where their multiplier exceeds 1 by raising the merit's penalty
// parameter above it (the textbook SQP rule) converge 4 more steps (88.43 %) but put a
// holonomic sine step at the UR5e's wrist singularity at the 200-iteration cap; a pull of the
// goal towards where the posture puts the end effector in the base's plane (base placement,
// weight 0.1-100) 88.4-88.5 %, 81.0 % at 100; posture weights x1/3 and x10/3 on the base 87.9
// and 77.1 %, on the joints 86.6 and 86.1 % (x10: 69.1 %); motion weights x0.3 and x3 89.0 and
// 86.6 %; on the differential-drive cases lookahead 10, 20, 40: 85.0, 86.4, 80.5 %.
// Until 2026-12-18 a fixed base also started up to 10 cm from the base pose its path was made
// from, so its paths were not reachable (78.8 % overall; the fixed-base cases' steps after 1 s
// 68.2 % -> 97.0 %). Since the default solver's penalty Newton step uses a finite-difference
// Hessian, none of the 60 cases stops at max_iterations.

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "paper_runs.hpp"
#include "random_robot.hpp"
#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers_test.hpp"

namespace slithers {
namespace {

constexpr unsigned kSeed = 20261218u;
constexpr int kCasesPerKind = 5;    // x 3 base kinds x {6, 7} joints; dt 0.1 and 0.05 alternating
constexpr double kDuration = 10.0;  // s

const model::BaseKind kKinds[] = {model::BaseKind::kFixed, model::BaseKind::kDifferentialDrive,
                                  model::BaseKind::kHolonomic};

testing::RandomCase make_case(int i, model::BaseKind kind, int joints, bool acceleration_limits = true) {
  const unsigned seed = kSeed + static_cast<unsigned>(1000 * static_cast<int>(kind) + 100 * joints + i);
  return testing::random_case(seed, kind, joints, i % 2 == 0 ? 0.1 : 0.05, kDuration, acceleration_limits);
}

std::vector<testing::RandomCase> all_cases(bool acceleration_limits = true) {
  std::vector<testing::RandomCase> cases;
  for (const auto kind : kKinds)
    for (int joints : {6, 7})
      for (int i = 0; i < kCasesPerKind; ++i) cases.push_back(make_case(i, kind, joints, acceleration_limits));
  return cases;
}

std::vector<optim::StepResult> plan(const testing::RandomCase& c, bool sl2qp) {
  optim::PlannerOptions opt;
  opt.dt = c.dt;
  opt.posture = c.posture;
  opt.exact_penalty_subproblem = sl2qp;
  auto steps = optim::plan_all(c.model, c.path, opt, c.start);
  EXPECT_TRUE(steps.ok()) << c.description << ": " << (steps.ok() ? "" : steps.error().message);
  return steps.ok() ? *steps : std::vector<optim::StepResult>{};
}

TEST(RandomRobots, PathsAreReachableByConstruction) {
  for (const auto& c : all_cases()) {
    const model::RobotModel& m = *c.model;
    const int n = m.num_variables(), nb = m.num_base();
    ASSERT_EQ(c.trajectory.size(), c.path.size()) << c.description;
    EXPECT_TRUE(m.base_kind == model::BaseKind::kFixed || nb > 0) << c.description;
    lie::SE3 base = c.trajectory_base_start;
    // A fixed base cannot move: it starts where its path was made, so the first goal is
    // reachable from the start state itself.
    if (m.base_kind == model::BaseKind::kFixed) {
      ASSERT_FALSE(c.trajectory.empty()) << c.description;
      EXPECT_TRUE(slithers::testing::se3_near(kinematics::step_fk(m, c.start.world_T_base, c.trajectory[0], c.dt),
                                              c.path[0].pose, 1e-12))
          << c.description;
    }
    for (std::size_t k = 0; k < c.path.size(); ++k) {
      const Eigen::VectorXd& u = c.trajectory[k];
      ASSERT_EQ(u.size(), n);
      const lie::SE3 reached = kinematics::step_fk(m, base, u, c.dt);
      ASSERT_TRUE(slithers::testing::se3_near(reached, c.path[k].pose, 1e-12)) << c.description << " step " << k;
      base = kinematics::advance_base(m, base, u.head(nb), c.dt);
      for (int i = 0; i < n; ++i) {
        const auto& v = m.variables[static_cast<std::size_t>(i)];
        const std::string where = c.description + " step " + std::to_string(k) + " " + v.name;
        if (i < nb) {
          ASSERT_TRUE(v.velocity.contains(u(i))) << where;
          if (k >= 1 && std::isfinite(v.max_acceleration)) {
            ASSERT_LE(std::abs(u(i) - c.trajectory[k - 1](i)), v.max_acceleration * c.dt * (1.0 + 1e-12)) << where;
          }
        } else {
          ASSERT_TRUE(v.position.contains(u(i))) << where;
          if (k >= 1) {
            ASSERT_TRUE(v.velocity.contains((u(i) - c.trajectory[k - 1](i)) / c.dt)) << where;
          }
          if (k >= 2 && std::isfinite(v.max_acceleration)) {
            ASSERT_LE(std::abs(u(i) - 2.0 * c.trajectory[k - 1](i) + c.trajectory[k - 2](i)),
                      v.max_acceleration * c.dt * c.dt * (1.0 + 1e-12))
                << where;
          }
        }
      }
    }
  }
  // Some joint limit intervals exclude zero, and both joint types occur across the cases.
  int excluding = 0, prismatic = 0;
  for (const auto& c : all_cases()) {
    for (int i = c.model->num_base(); i < c.model->num_variables(); ++i)
      excluding += c.model->variables[static_cast<std::size_t>(i)].position.contains(0.0) ? 0 : 1;
    for (const auto& j : c.model->joints) prismatic += j.type == model::JointType::kPrismatic ? 1 : 0;
  }
  EXPECT_GT(excluding, 0);
  EXPECT_GT(prismatic, 0);
}

class RandomRobotsSolver : public ::testing::TestWithParam<bool> {};

TEST_P(RandomRobotsSolver, StepsNeverFail) {
  for (const auto& c : all_cases()) {
    const auto steps = plan(c, GetParam());
    ASSERT_EQ(steps.size(), c.path.size()) << c.description;
    for (const auto& s : steps) {
      ASSERT_TRUE(s.u.allFinite()) << c.description << " step " << s.step;
      EXPECT_NE(s.status, optim::StepStatus::kFailed) << c.description << " step " << s.step;
      if (s.status == optim::StepStatus::kConverged) {
        EXPECT_LE(std::max(s.position_error, s.rotation_error), 2e-9) << c.description << " step " << s.step;
      }
    }
  }
}

// Every step's box lies within the variables' own bounds, so a plan never leaves them; with
// acceleration limits because the box keeps each joint within braking distance of its position
// limits (planner.hpp "Per-step box"). Before that, a joint that approached a limit faster than
// it could brake within one step got a box outside its position interval: here 26 steps in 6
// of the 30 cases (the default solver), on step_stats random's 60 cases 45, by up to 0.17 rad.
TEST_P(RandomRobotsSolver, StepsStayWithinBounds) {
  for (bool acceleration_limits : {false, true}) {
    for (const auto& c : all_cases(acceleration_limits)) {
      const auto steps = plan(c, GetParam());
      ASSERT_EQ(steps.size(), c.path.size()) << c.description;
      EXPECT_EQ(metrics::compute(*c.model, steps, c.start, 1.0).bound_violations, 0u)
          << c.description << (acceleration_limits ? ", acceleration limits" : "");
    }
  }
}

TEST_P(RandomRobotsSolver, PlanIsDeterministic) {
  for (const auto kind : kKinds) {
    const testing::RandomCase c = make_case(3, kind, 7);
    const auto a = plan(c, GetParam()), b = plan(c, GetParam());
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      ASSERT_EQ(a[k].u, b[k].u) << c.description << " step " << k;
      ASSERT_EQ(a[k].iterations, b[k].iterations) << c.description << " step " << k;
    }
  }
}

// Every step that does not converge carries singular_value_ratio (sigma_min / sigma_max of
// diag(lambda_e) J at its solution, checked here against the eigenvalues of W J J^T W), and
// none that converges does. After the first second, a step short of its goal with no bound of
// its box active is near a singular configuration: its ratio is below kNearSingularRatio (0.03;
// step.hpp has the measurement). Here 8 such steps (default solver) and 32 (the exact-penalty
// subproblem).
TEST_P(RandomRobotsSolver, StepsShortOfTheirGoalWithNoBoundAreNearASingularity) {
  int unexplained = 0, singular = 0;
  for (const auto& c : all_cases()) {
    const auto steps = plan(c, GetParam());
    ASSERT_EQ(steps.size(), c.path.size()) << c.description;
    optim::PlannerOptions opt;
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const auto& s = steps[k];
      const std::string where = c.description + " step " + std::to_string(k);
      if (s.status == optim::StepStatus::kConverged) {
        EXPECT_FALSE(s.singular_value_ratio.has_value()) << where;
        continue;
      }
      ASSERT_TRUE(s.singular_value_ratio.has_value()) << where;
      kinematics::StepKinematics kin;
      kinematics::step_fk_jacobian(*c.model, k == 0 ? c.start.world_T_base : steps[k - 1].world_T_base, s.u, c.dt,
                                   kin);
      const Eigen::MatrixXd WJ = opt.lambda_e.asDiagonal() * kin.J_body;
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(WJ * WJ.transpose());
      const double expected = std::sqrt(std::max(eig.eigenvalues()(0), 0.0) / eig.eigenvalues()(5));
      EXPECT_NEAR(*s.singular_value_ratio, expected, 1e-6) << where;
      if (s.t >= 1.0 && s.active_bounds.empty() && s.start_outside.empty()) {
        ++singular;
        EXPECT_LT(*s.singular_value_ratio, optim::kNearSingularRatio) << where;
        unexplained += optim::near_singularity(s) ? 0 : 1;
      }
    }
  }
  std::printf("steps after 1 s short of their goal with no bound active: %d, %d of them not near a singularity\n",
              singular, unexplained);
  EXPECT_GT(singular, 0);  // the cases have such steps: the test is not empty
}

// Lookahead 10 on the same cases: after the first second most steps converge, and one that does
// not mostly ends at a bound of its box. Measured (the 30 cases here, 3780 steps after 1 s):
// 94.7 % converged, 63 steps short of their goal with no bound active; 89.6 % and 143 when the
// horizon solver's hold pass tested a free variable's step against 0 instead of its side's own
// motion under the step, with an exact active set (horizon_solver.cpp kActiveSet: the
// projection then cut steps that the Newton system took as free, and the solve stopped on
// false stalls short of reachable goals). Issue 13 asks for 99.9 % and a bound on every miss.
TEST(RandomRobots, LookaheadStepsShortOfTheirGoalCarryABound) {
  int after_1s = 0, converged = 0, unexplained = 0;
  for (const auto& c : all_cases()) {
    optim::PlannerOptions opt;
    opt.dt = c.dt;
    opt.posture = c.posture;
    opt.lookahead = 10;
    const auto steps = optim::plan_all(c.model, c.path, opt, c.start);
    ASSERT_TRUE(steps.ok()) << c.description;
    for (const auto& s : *steps) {
      EXPECT_NE(s.status, optim::StepStatus::kFailed) << c.description << " step " << s.step;
      if (s.t < 1.0) continue;
      ++after_1s;
      if (s.status == optim::StepStatus::kConverged)
        ++converged;
      else if (s.active_bounds.empty())
        ++unexplained;
    }
  }
  std::printf("lookahead 10, %d steps after 1 s: %.2f %% converged, %d short of the goal with no bound active\n",
              after_1s, 100.0 * converged / after_1s, unexplained);
  EXPECT_GE(converged, after_1s * 93 / 100);
  EXPECT_LE(unexplained, after_1s / 50);
}

// The twelve paper runs (PAPER.md: both robots, three paths, dt 0.1 and 0.2) with the default
// solver: no step stops at the iteration cap (before issue 13's solver changes two did, and the
// start transient took up to 200 iterations; today at most 45), and every step that does not
// converge (the start transient) ends with a bound of its box active, which says why.
TEST(PaperRuns, BestEffortStepsStayBelowTheCapAndCarryTheirBounds) {
  for (const auto& run : testing::paper_runs()) {
    const auto steps = optim::plan_all(run.model, run.path, run.options, optim::zero_state(*run.model));
    ASSERT_TRUE(steps.ok()) << run.robot << " " << run.path_name;
    for (const auto& s : *steps) {
      const std::string where =
          run.robot + " " + run.path_name + " dt " + std::to_string(run.dt) + " step " + std::to_string(s.step);
      EXPECT_NE(s.status, optim::StepStatus::kMaxIterations) << where;
      EXPECT_LE(s.iterations, 100) << where;
      if (s.status != optim::StepStatus::kConverged) {
        EXPECT_FALSE(s.active_bounds.empty()) << where;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Own, RandomRobotsSolver, ::testing::Values(false, true),
                         [](const auto& tp) { return std::string(tp.param ? "ExactPenaltySubproblem" : "Default"); });

}  // namespace
}  // namespace slithers
