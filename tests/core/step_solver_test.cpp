/// The greedy step solvers' private building blocks (core/src/sqp_common.hpp) against
/// independent truth: the exact constraint curvature against central differences of the
/// analytic gradient of y^T W e(u), at large pose errors, on every base kind and both error
/// models.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "random_robot.hpp"
#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/lie/se3.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers_test.hpp"
#include "sqp_common.hpp"

namespace slithers {
namespace {

using optim::detail::MatN;
using optim::detail::StepProblem;
using optim::detail::VecN;

/// Opens SqpSolverBase's curvature terms to the test.
class CurvatureProbe : optim::detail::SqpSolverBase {
 public:
  explicit CurvatureProbe(const StepProblem& p) : SqpSolverBase(p, lie::Vec6::Zero()) {}

  MatN exact(const VecN& u, const lie::Vec6& y) {
    evaluate(u);
    MatN H = MatN::Zero(n_, n_);
    add_exact_constraint_curvature(u, y, H);
    return H;
  }
  MatN expansion(const VecN& u, const lie::Vec6& y) {
    evaluate(u);
    MatN H = MatN::Zero(n_, n_);
    add_constraint_curvature(u, y, H);
    return H;
  }
  const lie::Vec6& error() const { return e_; }
};

StepProblem problem_for(const model::RobotModel& m, const lie::SE3& prev, const lie::SE3& goal,
                        optim::ErrorModel error_model, double dt, std::mt19937& rng) {
  std::uniform_real_distribution<double> weight(0.5, 30.0);
  StepProblem p;
  p.model = &m;
  p.world_T_base_prev = prev;
  p.world_T_goal = goal;
  p.goal_T_world = goal.inverse();
  p.log_goal = goal.log();
  p.error_model = error_model;
  for (int k = 0; k < 6; ++k) p.weights(k) = weight(rng);
  p.dt = dt;
  const int n = m.num_variables();
  p.hdiag = VecN::Ones(n);
  p.ref = VecN::Zero(n);
  p.lower = VecN::Constant(n, -1e3);
  p.upper = VecN::Constant(n, 1e3);
  return p;
}

/// u: base velocities within their bounds (turn angles up to ~2.5 rad a step), joints in
/// [-pi, pi] or their position bounds.
VecN random_u(const model::RobotModel& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  VecN u(m.num_variables());
  for (int i = 0; i < m.num_variables(); ++i) {
    const model::Variable& var = m.variables[static_cast<std::size_t>(i)];
    model::Interval box = i < m.num_base() ? var.velocity : var.position;
    box.lower = std::max(box.lower, -std::numbers::pi);
    box.upper = std::min(box.upper, std::numbers::pi);
    u(i) = box.lower + (box.upper - box.lower) * unit(rng);
  }
  return u;
}

std::vector<model::RobotModel> models(std::mt19937& rng) {
  std::vector<model::RobotModel> out = {model::husky_ur5e(), model::holonomic_ur5e()};
  for (const model::BaseKind kind :
       {model::BaseKind::kFixed, model::BaseKind::kDifferentialDrive, model::BaseKind::kHolonomic})
    for (const int joints : {6, 7}) out.push_back(testing::random_robot(rng, kind, joints));
  return out;
}

TEST(StepSolverCurvature, ExactCurvatureMatchesCentralDifferencesAtLargeErrors) {
  // d2 (y^T W e) / du2 = d/du (J^T W y) with y held, J = de/du = Jr^-1(a) J_body the analytic
  // Jacobian (itself checked against differences of e in kinematics_test.cpp). Goals 0.3-2.5 rad
  // and up to 1.5 m away: where the expansion about e = 0 (add_constraint_curvature) is wrong.
  std::mt19937 rng{testing::kSeed + 21};
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int worse_expansions = 0, cases = 0;
  for (const model::RobotModel& m : models(rng)) {
    const int n = m.num_variables();
    for (const optim::ErrorModel error_model : {optim::ErrorModel::kGeodesic, optim::ErrorModel::kPaper}) {
      for (int trial = 0; trial < 6; ++trial) {
        const double dt = trial % 2 == 0 ? 0.1 : 0.2;
        const VecN u = random_u(m, rng);
        const lie::SE3 prev = testing::random_pose(rng);
        const lie::SE3 reached = kinematics::step_fk(m, prev, u, dt);
        const double angle = 0.3 + 2.2 * (0.5 + 0.5 * unit(rng));
        const lie::Vec3 axis = testing::random_vec3(rng, 1.0).normalized();
        lie::Vec6 offset;
        offset << angle * axis, testing::random_vec3(rng, 1.5);
        const lie::SE3 goal = reached * lie::SE3::exp(offset);
        const StepProblem p = problem_for(m, prev, goal, error_model, dt, rng);
        lie::Vec6 y;
        for (int k = 0; k < 6; ++k) y(k) = unit(rng);
        CurvatureProbe probe(p);
        const MatN H = probe.exact(u, y);
        ASSERT_GT(probe.error().norm(), 0.3);
        MatN fd(n, n);
        for (int i = 0; i < n; ++i) {
          const double h = 1e-5;
          VecN up = u, um = u;
          up(i) += h;
          um(i) -= h;
          kinematics::StepKinematics kin;
          lie::Vec6 e;
          optim::detail::Mat6N Jp, Jm;
          p.error_and_jacobian(up, kin, e, Jp);
          p.error_and_jacobian(um, kin, e, Jm);
          fd.col(i) = ((Jp - Jm).transpose() * p.weights.cwiseProduct(y)) / (up(i) - um(i));
        }
        const double scale = 1.0 + fd.cwiseAbs().maxCoeff();
        EXPECT_TRUE(testing::matrix_near(Eigen::MatrixXd(H), Eigen::MatrixXd(fd), 1e-6 * scale))
            << m.name << " kind " << static_cast<int>(m.base_kind) << " error model " << static_cast<int>(error_model)
            << " trial " << trial;
        const MatN K = probe.expansion(u, y);
        ++cases;
        if ((K - fd).cwiseAbs().maxCoeff() > 1e-3 * scale) ++worse_expansions;
      }
    }
  }
  // The comparison can tell: the expansion about e = 0 misses these curvatures.
  EXPECT_GT(worse_expansions, cases / 2);
}

TEST(StepSolverCurvature, ExactCurvatureEqualsTheExpansionAtZeroError) {
  // At e = 0, Jr^-1(a) = I + 1/2 ad(a) + O(a^2): the exact term is the bracket formula.
  std::mt19937 rng{testing::kSeed + 22};
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const model::RobotModel& m : models(rng)) {
    for (int trial = 0; trial < 4; ++trial) {
      const double dt = 0.1;
      const VecN u = random_u(m, rng);
      const lie::SE3 prev = testing::random_pose(rng);
      const lie::SE3 goal = kinematics::step_fk(m, prev, u, dt);
      const StepProblem p = problem_for(m, prev, goal, optim::ErrorModel::kGeodesic, dt, rng);
      lie::Vec6 y;
      for (int k = 0; k < 6; ++k) y(k) = unit(rng);
      CurvatureProbe probe(p);
      const MatN H = probe.exact(u, y);
      ASSERT_LT(probe.error().norm(), 1e-12);
      const MatN K = probe.expansion(u, y);
      EXPECT_TRUE(testing::matrix_near(Eigen::MatrixXd(H), Eigen::MatrixXd(K), 1e-8 * (1.0 + K.cwiseAbs().maxCoeff())))
          << m.name << " trial " << trial;
    }
  }
}

}  // namespace
}  // namespace slithers
