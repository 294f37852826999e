#pragma once
/// The faster-than-the-base lookahead test path (issue 13 section 2): a goal that rests, then
/// runs along world x faster than the base can drive, then rests again. Shared by
/// tests/core/lookahead_test.cpp and tests/bench/core/step_stats (mode lookahead).

#include <algorithm>
#include <cmath>

#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/step.hpp"
#include "slithers/core/path/path.hpp"

namespace slithers::testing {

/// The base's top speed along its x axis: the velocity bound of its forward variable (variable 1,
/// after omega, for both built-in mobile bases).
inline double base_top_speed(const model::RobotModel& m) {
  const auto& v = m.variables[1].velocity;
  return std::min(-v.lower, v.upper);
}

/// From the end effector's pose at `start` (t < 2 s at rest), the goal moves along world x at
/// `factor` times the base's top speed for `run` seconds, then rests until t = 2 + run + 3 s;
/// sampled every dt. Over the run the goal gains (factor - 1) top speed run on the base, which
/// only the arm's reach can make up, and a planner that sees the run coming can spend its rest
/// getting the base ahead of the end effector first.
inline path::Path sprint_path(const model::RobotModel& m, const optim::State& start, double factor, double run,
                              double dt) {
  const lie::SE3 home = kinematics::step_fk(m, start.world_T_base, start.u, dt);
  const double speed = factor * base_top_speed(m);
  path::Path path;
  for (int k = 0; k < static_cast<int>(std::lround((5.0 + run) / dt)); ++k) {
    const double t = k * dt;
    const double x = speed * std::clamp(t - 2.0, 0.0, run);
    path.push_back({t, lie::SE3(home.rotation(), home.translation() + lie::Vec3(x, 0.0, 0.0))});
  }
  return path;
}

}  // namespace slithers::testing
