// Planning the paper's three paths with the model imported from husky_ur5e.urdf (base_link ->
// ur_arm_tool0, differential drive, the paper's base bounds) meets the accuracy of the built-in
// husky_ur5e model. The two differ in mount height (13.3 cm), mm-rounded dimensions and the
// URDF's joint limits (elbow +-pi, 3.14 rad/s), so trajectories differ; accuracy must not.

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <numbers>
#include <string>

#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/urdf.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers_test.hpp"

namespace slithers {
namespace {

/// Plans from rest with the base frame at height `base_z` above the world origin.
metrics::Metrics plan_metrics(const model::RobotModel& m, const path::Path& p, double base_z) {
  auto shared = model::make_shared_model(m);
  EXPECT_TRUE(shared.ok()) << shared.error().message;
  if (!shared.ok()) return {};
  optim::State start = optim::zero_state(m);
  start.world_T_base.translation().z() = base_z;
  auto steps = optim::plan_all(shared.value(), p, optim::PlannerOptions{}, start);
  EXPECT_TRUE(steps.ok()) << steps.error().message;
  if (!steps.ok()) return {};
  EXPECT_EQ(steps->size(), p.size());
  return metrics::compute(m, steps.value(), start);
}

TEST(UrdfPlan, PaperPathsWithImportedHuskyMeetBuiltinAccuracy) {
  model::UrdfImportOptions o;
  o.base_link = "base_link";
  o.tip_link = "ur_arm_tool0";
  o.base_kind = model::BaseKind::kDifferentialDrive;
  o.base_velocity = {{-std::numbers::pi, std::numbers::pi}, {-5.0, 5.0}};  // PAPER.md
  auto imported = model::load_urdf_file(testing::urdf_file("husky_ur5e.urdf"), o);
  ASSERT_TRUE(imported.ok()) << imported.error().message;
  const model::RobotModel builtin = model::husky_ur5e();

  constexpr double kTracking = 1e-5;  // m and rad, largest error after t = 2 s
  // The Husky's base_link is 0.13228 m above its base_footprint (base_footprint_joint), the
  // ground frame the paper's model is written in. Started at that height, the imported model
  // faces the same geometry as the built-in one, so even the start transient must agree; started
  // on the ground (base_link at z = 0, arm 13 cm lower) only the tracking after it must.
  // The URDF also limits the joints (3.14 rad/s, elbow +-pi) where the built-in has no velocity
  // bounds, which slows the start transient; a copy with the built-in's limits isolates geometry.
  constexpr double kBaseLinkHeight = 0.13228;
  model::RobotModel same_limits = imported.value();
  for (std::size_t k = 2; k < same_limits.variables.size(); ++k) {
    same_limits.variables[k].position = builtin.variables[k].position;
    same_limits.variables[k].velocity = builtin.variables[k].velocity;
  }
  for (const std::string& name : path::generator_names()) {
    auto p = path::generate(name, path::GeneratorParams{});  // T = 20 s, dt = 0.1 s
    ASSERT_TRUE(p.ok()) << p.error().message;
    const metrics::Metrics b = plan_metrics(builtin, p.value(), 0.0);
    const metrics::Metrics u = plan_metrics(imported.value(), p.value(), kBaseLinkHeight);
    const metrics::Metrics g = plan_metrics(imported.value(), p.value(), 0.0);
    const metrics::Metrics e = plan_metrics(same_limits, p.value(), kBaseLinkHeight);
    std::cout << "[ figures  ] " << name
              << " (built-in / URDF at base_link height / URDF on the ground / URDF with the built-in's limits): "
              << "position RMSE " << b.whole.position_rmse << " / " << u.whole.position_rmse << " / "
              << g.whole.position_rmse << " / " << e.whole.position_rmse << " m; rotation RMSE "
              << b.whole.rotation_rmse << " / " << u.whole.rotation_rmse << " / " << g.whole.rotation_rmse << " / "
              << e.whole.rotation_rmse << " rad; max errors after 2 s " << b.steady.max_position_error << " / "
              << u.steady.max_position_error << " / " << g.steady.max_position_error << " / "
              << e.steady.max_position_error << " m, " << b.steady.max_rotation_error << " / "
              << u.steady.max_rotation_error << " / " << g.steady.max_rotation_error << " / "
              << e.steady.max_rotation_error << " rad; converged " << b.converged_steps << " / "
              << u.converged_steps << " / " << g.converged_steps << " / " << e.converged_steps << " of "
              << p->size() << "\n";
    EXPECT_EQ(u.bound_violations, 0u) << name;
    EXPECT_EQ(g.bound_violations, 0u) << name;
    // The comparison says nothing while the planner itself does not track with the built-in, and
    // the built-in tracks every generator path after 2 s: not tracking is a failure, not a skip.
    if (b.steady.max_position_error > kTracking || b.steady.max_rotation_error > kTracking) {
      ADD_FAILURE() << "the planner does not track " << name << " with the built-in husky_ur5e (max error after 2 s "
                    << b.steady.max_position_error << " m, " << b.steady.max_rotation_error << " rad > " << kTracking
                    << "), so no accuracy comparison";
      continue;
    }
    // After the start transient the built-in tracks to micrometres (MEASURED.md); so must the
    // imported model, from either start.
    EXPECT_LE(u.steady.max_position_error, kTracking) << name;
    EXPECT_LE(u.steady.max_rotation_error, kTracking) << name;
    EXPECT_LE(g.steady.max_position_error, kTracking) << name;
    EXPECT_LE(g.steady.max_rotation_error, kTracking) << name;
    // Same geometry and limits: the whole-path RMSE (dominated by the start transient) agrees too.
    EXPECT_LE(e.whole.position_rmse, 1.5 * b.whole.position_rmse + 1e-3) << name;
    EXPECT_LE(e.whole.rotation_rmse, 1.5 * b.whole.rotation_rmse + 1e-3) << name;
  }
}

}  // namespace
}  // namespace slithers
