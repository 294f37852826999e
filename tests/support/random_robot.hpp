#pragma once
// Seeded random screw-model robots and paths that they can follow exactly, for the randomised
// planner test (tests/core/best_effort_test.cpp) and the step statistics tool
// (tests/bench/core/step_stats.cpp).
//
// A robot: 6 or 7 joints (revolute, some prismatic) on a fixed, differential-drive or holonomic
// base, with position limits (some excluding zero), velocity limits and, for some variables,
// acceleration limits. A path: the forward kinematics of smooth joint and base-velocity
// trajectories that stay within half of every bound, integrated exactly as the planner does
// (world_T_base(k) = world_T_base(k-1) Exp(sum_j S_j u_j dt); kinematics::step_fk), so each goal
// is reachable within its step's box by construction. The start state is a random posture near
// the trajectory's first one, at rest; a mobile base starts up to 10 cm from the trajectory's
// first base pose, a fixed one at it.

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"

namespace slithers::testing {

struct RandomCase {
  std::shared_ptr<const model::RobotModel> model;
  path::Path path;
  optim::State start;
  Eigen::VectorXd posture;  ///< planner posture (inside the bounds)
  /// The generating trajectory: u of step k (base velocities, joint positions) and the base pose
  /// before step 0; step_fk(base before k, trajectory[k], dt) = path[k].pose.
  std::vector<Eigen::VectorXd> trajectory;
  lie::SE3 trajectory_base_start;
  double dt = 0.1;
  std::string description;
};

namespace detail_random {

inline lie::Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  lie::Vec3 v(n01(rng), n01(rng), n01(rng));
  return v.normalized();
}

}  // namespace detail_random

/// A random model with `joints` joints on `base`; deterministic in `rng`. Without
/// `acceleration_limits` no variable has an acceleration bound.
inline model::RobotModel random_robot(std::mt19937& rng, model::BaseKind base, int joints,
                                      bool acceleration_limits = true) {
  using detail_random::random_unit;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  model::RobotModel m;
  m.name = "random";
  m.base_kind = base;
  const int nb = model::base_variable_count(base);
  for (int j = 0; j < nb; ++j) {
    model::Variable v;
    v.name = "base";
    v.name += std::to_string(j);
    const double vmax = j == 0 ? 1.0 + u01(rng) : 1.0 + 1.5 * u01(rng);  // rad/s, m/s
    v.velocity = {-vmax, vmax};
    if (u01(rng) < 0.5 && acceleration_limits) v.max_acceleration = 3.0 + 5.0 * u01(rng);
    m.variables.push_back(v);
  }
  // A chain of links of 0.1 - 0.4 m in random directions from the mount point.
  lie::Vec3 p(0.2, 0.0, 0.4);
  // At most two prismatic joints, never the first two (those carry the arm's reach).
  int prismatic = 0;
  for (int i = 0; i < joints; ++i) {
    model::Joint jt;
    model::Variable v;
    v.name = "q";
    v.name += std::to_string(i);
    const bool slide = i >= 2 && prismatic < 2 && u01(rng) < 0.2;
    if (slide) {
      ++prismatic;
      jt.type = model::JointType::kPrismatic;
      const lie::Vec3 dir = random_unit(rng);
      jt.screw << lie::Vec3::Zero(), dir;
      const double lo = u01(rng) < 0.5 ? 0.0 : 0.05 + 0.1 * u01(rng);  // may exclude zero
      v.position = {lo, lo + 0.3 + 0.3 * u01(rng)};
      v.velocity = {-0.5 - 0.5 * u01(rng), 0.5 + 0.5 * u01(rng)};
    } else {
      jt.type = model::JointType::kRevolute;
      const lie::Vec3 w = random_unit(rng);
      jt.screw << w, -w.cross(p);
      const double r = u01(rng);
      if (r < 0.25) {  // a limit interval that excludes zero
        const double lo = 0.1 + 0.4 * u01(rng);
        v.position = u01(rng) < 0.5 ? model::Interval{lo, lo + 2.0 + u01(rng)}
                                    : model::Interval{-lo - 2.0 - u01(rng), -lo};
      } else if (r < 0.6) {
        v.position = {-2.0 - u01(rng), 2.0 + u01(rng)};
      } else {
        v.position = {-2.0 * std::numbers::pi, 2.0 * std::numbers::pi};
      }
      const double vmax = 1.5 + 1.5 * u01(rng);
      v.velocity = {-vmax, vmax};
    }
    if (u01(rng) < 0.4 && acceleration_limits) v.max_acceleration = 8.0 + 10.0 * u01(rng);
    m.variables.push_back(v);
    m.joints.push_back(jt);
    p += (0.1 + 0.3 * u01(rng)) * random_unit(rng);
  }
  const Eigen::Quaterniond qr(Eigen::AngleAxisd(std::numbers::pi * u01(rng), random_unit(rng)));
  m.home = lie::SE3(qr.toRotationMatrix(), p + 0.1 * random_unit(rng));
  return m;
}

/// A random case: robot, a path of `duration` s at step `dt`, a start posture. Deterministic in
/// `seed` (and `acceleration_limits`).
inline RandomCase random_case(unsigned seed, model::BaseKind base, int joints, double dt, double duration,
                              bool acceleration_limits = true) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  model::RobotModel m = random_robot(rng, base, joints, acceleration_limits);
  const int n = m.num_variables(), nb = m.num_base();
  RandomCase c;
  c.dt = dt;
  // Built by appending (g++ 12 -O3 warns falsely with -Wrestrict on chained operator+).
  c.description = "seed ";
  c.description += std::to_string(seed);
  c.description += ", ";
  c.description += model::to_string(base);
  c.description += ", ";
  c.description += std::to_string(joints);
  c.description += " joints, dt ";
  c.description += std::to_string(dt);
  // Smooth trajectories: centre + amplitude * sin(omega t + phase) per variable, with
  // amplitude * omega <= 0.4 v_max and amplitude * omega^2 <= 0.4 a_max, inside the middle of the
  // position interval.
  Eigen::VectorXd centre(n), amp(n), omega(n), phase(n);
  for (int i = 0; i < n; ++i) {
    const auto& v = m.variables[static_cast<std::size_t>(i)];
    const double vmax = std::min(-v.velocity.lower, v.velocity.upper);
    omega(i) = 0.3 + 1.2 * u01(rng);
    phase(i) = 2.0 * std::numbers::pi * u01(rng);
    double a;
    if (i < nb) {  // a base velocity
      centre(i) = (u01(rng) - 0.5) * 0.6 * vmax;
      a = 0.3 * vmax * u01(rng);
      if (std::isfinite(v.max_acceleration)) a = std::min(a, 0.4 * v.max_acceleration / omega(i));
    } else {
      const double lo = std::max(v.position.lower, -3.0), hi = std::min(v.position.upper, 3.0);
      const double half = 0.5 * (hi - lo);
      centre(i) = lo + half * (0.8 + 0.4 * u01(rng));
      a = std::min({0.5 * half * u01(rng) + 0.05 * half, 0.4 * vmax / omega(i)});
      if (std::isfinite(v.max_acceleration)) a = std::min(a, 0.4 * v.max_acceleration / (omega(i) * omega(i)));
      a = std::min(a, std::min(centre(i) - lo, hi - centre(i)) * 0.9);
    }
    amp(i) = a;
  }
  auto traj = [&](double t) -> Eigen::VectorXd {
    return centre.array() + amp.array() * (omega.array() * t + phase.array()).sin();
  };
  // The posture: the trajectory's mean joint positions, base at rest.
  c.posture = centre;
  c.posture.head(nb).setZero();
  auto model_ptr = model::make_shared_model(std::move(m));
  c.model = *model_ptr;
  const model::RobotModel& rm = *c.model;
  // Base start pose and the path: step k reaches traj(k dt) from the base pose after step k-1.
  lie::SE3 world_T_base(Eigen::AngleAxisd(2.0 * std::numbers::pi * u01(rng), lie::Vec3::UnitZ()).toRotationMatrix(),
                        lie::Vec3(u01(rng) - 0.5, u01(rng) - 0.5, 0.0));
  const lie::SE3 world_T_base0 = world_T_base;
  c.trajectory_base_start = world_T_base0;
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd u = traj(k * dt);
    const lie::SE3 world_T_ee = kinematics::step_fk(rm, world_T_base, u, dt);
    c.path.push_back({k * dt, world_T_ee});
    c.trajectory.push_back(u);
    world_T_base = kinematics::advance_base(rm, world_T_base, u.head(nb), dt);
  }
  // Start: the base pose before the first step, offset by up to 10 cm and 0.1 rad for a mobile
  // base; a fixed base cannot move, so its path is reachable only from the base pose it was made
  // from (with the offset, 16 of the 20 fixed-base cases of step_stats random had steps after
  // the first second that did not converge; without it 7). Joints: a random posture near the
  // trajectory's first one (up to 0.3 rad / 3 cm away, inside the bounds); at rest. The offset
  // is drawn for every kind, so the joints' draws are the same.
  const Eigen::VectorXd u0 = traj(0.0);
  const lie::SE3 base_offset(Eigen::AngleAxisd(0.2 * (u01(rng) - 0.5), lie::Vec3::UnitZ()).toRotationMatrix(),
                             lie::Vec3(0.2 * (u01(rng) - 0.5), 0.2 * (u01(rng) - 0.5), 0.0));
  c.start.world_T_base = base == model::BaseKind::kFixed ? world_T_base0 : world_T_base0 * base_offset;
  c.start.u = Eigen::VectorXd::Zero(n);
  for (int i = nb; i < n; ++i) {
    const auto& v = rm.variables[static_cast<std::size_t>(i)];
    const double span = rm.joints[static_cast<std::size_t>(i - nb)].type == model::JointType::kPrismatic ? 0.03 : 0.3;
    c.start.u(i) = std::clamp(u0(i) + span * (2.0 * u01(rng) - 1.0), v.position.lower, v.position.upper);
  }
  return c;
}

}  // namespace slithers::testing
