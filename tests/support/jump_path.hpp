#pragma once
/// The lookahead test path (issue 13 section 2): a goal that jumps sideways farther than the base
/// can travel in one step, and back later. Shared by tests/core/lookahead_test.cpp and
/// tests/bench/core/step_stats (mode lookahead).

#include <cmath>

#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/step.hpp"
#include "slithers/core/path/path.hpp"

namespace slithers::testing {

/// At rest at the origin with the arm bent away from the UR5e's singular zero posture
/// (q = 0.3, -1.0, 1.2, -0.6, 1.1, 0.2 rad for the first six joints).
inline optim::State bent_start(const model::RobotModel& m) {
  optim::State s = optim::zero_state(m);
  const int nb = m.num_base();
  const double q[] = {0.3, -1.0, 1.2, -0.6, 1.1, 0.2};
  for (int j = 0; j < 6 && nb + j < m.num_variables(); ++j) s.u(nb + j) = q[j];
  return s;
}

/// From the end effector's pose at `start`, the goal drives along world x at 0.5 m/s for 9 s,
/// sampled every dt; from t = 3 s to t = 6 s it is `jump` m to the side (world y).
inline path::Path jump_path(const model::RobotModel& m, const optim::State& start, double jump, double dt) {
  const lie::SE3 home = kinematics::step_fk(m, start.world_T_base, start.u, dt);
  path::Path path;
  for (int k = 0; k < static_cast<int>(std::lround(9.0 / dt)); ++k) {
    const double t = k * dt;
    const double y = t >= 3.0 - 1e-9 && t < 6.0 - 1e-9 ? jump : 0.0;
    path.push_back({t, lie::SE3(home.rotation(), home.translation() + lie::Vec3(0.5 * t, y, 0.0))});
  }
  return path;
}

}  // namespace slithers::testing
