#pragma once
/// Comparison helpers for the client tests: steps received through the service against the core
/// planner run in-process, and models after a round trip.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "slithers/convert/convert.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers_test.hpp"

namespace slithers::testing {

/// A pose as the server sees it after the client sent it (position + unit quaternion).
inline lie::SE3 through_proto(const lie::SE3& pose) {
  auto p = convert::pose_from_proto(convert::to_proto(pose), "pose");
  EXPECT_TRUE(p.ok()) << p.error().message;
  return *p;
}

/// A path as the server sees it when sent as explicit poses.
inline path::Path through_proto(path::Path p) {
  for (auto& tp : p) tp.pose = through_proto(tp.pose);
  return p;
}

/// The core planner in-process on a generated path with default options and options.dt = dt.
inline std::vector<optim::StepResult> in_process_plan(const std::string& robot, const std::string& path_name,
                                                      double duration, double dt, int lookahead = 1) {
  auto m = model::builtin_model(robot);
  EXPECT_TRUE(m.ok());
  auto shared = model::make_shared_model(*m);
  EXPECT_TRUE(shared.ok());
  auto p = path::generate(path_name, path::GeneratorParams{duration, dt});
  EXPECT_TRUE(p.ok()) << p.error().message;
  optim::PlannerOptions o;
  o.dt = dt;
  o.lookahead = lookahead;
  auto steps = optim::plan_all(*shared, *p, o, optim::zero_state(**shared));
  EXPECT_TRUE(steps.ok()) << steps.error().message;
  return steps.ok() ? std::move(steps).value() : std::vector<optim::StepResult>{};
}

/// Same steps: everything the planner decides (u, iterations, status, errors, t) bit for bit;
/// poses (sent as quaternions) to 1e-12 on the group. Solve times are wall times and differ.
inline ::testing::AssertionResult same_steps(const std::vector<optim::StepResult>& got,
                                             const std::vector<optim::StepResult>& want) {
  if (got.size() != want.size())
    return ::testing::AssertionFailure() << "got " << got.size() << " steps, want " << want.size();
  for (std::size_t i = 0; i < got.size(); ++i) {
    const auto& g = got[i];
    const auto& w = want[i];
    auto fail = [&](const char* what) {
      return ::testing::AssertionFailure() << "step " << i << ": " << what << " differs";
    };
    if (g.step != w.step) return fail("step index");
    if (g.t != w.t) return fail("t");
    if (g.u.size() != w.u.size() || g.u != w.u)
      return fail("u") << "\n got  " << g.u.transpose() << "\n want " << w.u.transpose();
    if (g.iterations != w.iterations) return fail("iterations");
    if (g.status != w.status) return fail("status");
    if (g.position_error != w.position_error) return fail("position_error") << ": " << g.position_error << " vs " << w.position_error;
    if (g.rotation_error != w.rotation_error) return fail("rotation_error");
    if (auto r = se3_near(g.world_T_base, w.world_T_base, 1e-12); !r) return fail("world_T_base") << r.message();
    if (auto r = se3_near(g.world_T_ee, w.world_T_ee, 1e-12); !r) return fail("world_T_ee") << r.message();
    if (auto r = se3_near(g.world_T_goal, w.world_T_goal, 1e-12); !r) return fail("world_T_goal") << r.message();
  }
  return ::testing::AssertionSuccess();
}

/// Same model: every field (home pose to 1e-12, the rest exactly).
inline ::testing::AssertionResult same_model(const model::RobotModel& a, const model::RobotModel& b) {
  if (a.name != b.name) return ::testing::AssertionFailure() << "name " << a.name << " vs " << b.name;
  if (a.description != b.description)
    return ::testing::AssertionFailure() << "description '" << a.description << "' vs '" << b.description << "'";
  if (a.base_kind != b.base_kind) return ::testing::AssertionFailure() << "base_kind";
  if (a.variables.size() != b.variables.size()) return ::testing::AssertionFailure() << "variable count";
  for (std::size_t i = 0; i < a.variables.size(); ++i) {
    const auto& x = a.variables[i];
    const auto& y = b.variables[i];
    if (x.name != y.name || x.position.lower != y.position.lower || x.position.upper != y.position.upper ||
        x.velocity.lower != y.velocity.lower || x.velocity.upper != y.velocity.upper ||
        x.max_acceleration != y.max_acceleration)
      return ::testing::AssertionFailure() << "variables[" << i << "] (" << x.name << ") differs";
  }
  if (a.joints.size() != b.joints.size()) return ::testing::AssertionFailure() << "joint count";
  for (std::size_t i = 0; i < a.joints.size(); ++i)
    if (a.joints[i].type != b.joints[i].type || a.joints[i].screw != b.joints[i].screw)
      return ::testing::AssertionFailure() << "joints[" << i << "] differs";
  return se3_near(a.home, b.home, 1e-12);
}

}  // namespace slithers::testing
