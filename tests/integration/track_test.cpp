// Track (closed loop): fed with the path's goals it reproduces Plan; fed with the plan's own
// states as measurements it still does; fed with a perturbed state its next step starts there.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstring>

#include "service_test_support.hpp"
#include "slithers/convert/convert.hpp"
#include "slithers/core/kinematics/kinematics.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers_test.hpp"

namespace slithers::testing {
namespace {

constexpr double kDuration = 3.0;  // 30 steps

/// One Track session: `start`, then each goal in turn, reading each answer after its goal.
std::vector<v1::StepResult> track_session(v1::PlannerService::Stub& stub, const v1::TrackStart& start,
                                          const std::vector<v1::TrackGoal>& goals, grpc::Status* status) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto stream = stub.Track(&ctx);
  v1::TrackRequest first;
  *first.mutable_start() = start;
  EXPECT_TRUE(stream->Write(first));
  std::vector<v1::StepResult> out;
  for (const auto& goal : goals) {
    v1::TrackRequest req;
    *req.mutable_goal() = goal;
    if (!stream->Write(req)) break;
    v1::TrackResponse resp;
    if (!stream->Read(&resp)) break;
    out.push_back(resp.step());
  }
  stream->WritesDone();
  *status = stream->Finish();
  return out;
}

class ServiceTrack : public ::testing::Test {
 protected:
  void SetUp() override {
    live_ = start_server(test_config());
    ASSERT_NE(live_, nullptr);
    path::GeneratorParams params;
    params.duration = kDuration;
    auto p = path::generate("vertical_helix", params);
    ASSERT_TRUE(p.ok());
    // The goals as sent (a pose on the wire is a unit quaternion), and as the server reads them.
    v1::PlanRequest req;
    req.set_robot_name("husky_ur5e");
    for (const auto& tp : *p) {
      auto* wire = req.mutable_path()->mutable_poses()->add_poses();
      convert::to_proto(tp, wire);
      wire_.push_back(wire->pose());
      auto read = convert::pose_from_proto(wire->pose(), "goal");
      ASSERT_TRUE(read.ok());
      path_.push_back({tp.t, *read});
    }
    plan_ = run_plan(*live_->stub, req);
    ASSERT_TRUE(plan_.status.ok()) << plan_.status.error_message();
    ASSERT_EQ(plan_.steps.size(), path_.size());
  }

  /// One Track session: start, then goal i (with measured[i] when set), reading each answer.
  std::vector<v1::StepResult> track(const std::vector<std::optional<v1::State>>& measured, grpc::Status* status) {
    v1::TrackStart start;
    start.set_robot_name("husky_ur5e");
    std::vector<v1::TrackGoal> goals(path_.size());
    for (std::size_t i = 0; i < path_.size(); ++i) {
      goals[i].set_t(path_[i].t);
      *goals[i].mutable_goal() = wire_[i];
      if (i < measured.size() && measured[i]) *goals[i].mutable_measured() = *measured[i];
    }
    return track_session(*live_->stub, start, goals, status);
  }

  std::unique_ptr<LiveServer> live_;
  std::vector<v1::Pose> wire_;
  path::Path path_;
  PlanOutcome plan_;
};

TEST_F(ServiceTrack, GoalsAloneReproducePlanBitwise) {
  grpc::Status status;
  const auto got = track({}, &status);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(got.size(), plan_.steps.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].u_size(), plan_.steps[i].u_size());
    for (int k = 0; k < got[i].u_size(); ++k) {
      EXPECT_EQ(std::memcmp(got[i].u().data() + k, plan_.steps[i].u().data() + k, sizeof(double)), 0) << "step " << i << " u[" << k << "]";
    }
    EXPECT_EQ(got[i].step(), i);
  }
}

TEST_F(ServiceTrack, PlansOwnStatesAsMeasurementsReproducePlan) {
  std::vector<std::optional<v1::State>> measured(path_.size());
  for (std::size_t i = 1; i < path_.size(); ++i) {
    v1::State s;
    *s.mutable_base_pose() = plan_.steps[i - 1].base_pose();
    *s.mutable_u() = plan_.steps[i - 1].u();
    measured[i] = s;
  }
  grpc::Status status;
  const auto got = track(measured, &status);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(got.size(), plan_.steps.size());
  // The base pose goes through a unit quaternion (about 1e-16 off the planner's rotation matrix),
  // so equality holds to round-off rather than bit for bit. A best-effort step (start transient)
  // ends at the penalty iteration's stationarity test (Newton decrease <= 1e-8 of phi,
  // newton_solver.cpp), which round-off moves by up to ~1e-6, and the steps after it start from
  // that history: 1e-6 (measured: <= 3e-9 here).
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double tol = 1e-6;
    for (int k = 0; k < got[i].u_size(); ++k) EXPECT_NEAR(got[i].u(k), plan_.steps[i].u(k), tol) << i << "," << k;
    EXPECT_NEAR(got[i].position_error(), plan_.steps[i].position_error(), tol) << i;
  }
}

TEST_F(ServiceTrack, PerturbedMeasuredStateIsWhereTheNextStepStarts) {
  constexpr std::size_t kAt = 10;
  auto m = model::make_shared_model(*model::builtin_model("husky_ur5e"));
  ASSERT_TRUE(m.ok());
  // The measured state: the plan's state before step kAt, moved 0.2 m sideways and turned, with
  // the elbow 0.05 rad off.
  auto base = convert::pose_from_proto(plan_.steps[kAt - 1].base_pose(), "b");
  ASSERT_TRUE(base.ok());
  optim::State measured_state;
  measured_state.world_T_base =
      *base * lie::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, lie::Vec3::UnitZ())), lie::Vec3(0.0, 0.2, 0.0));
  measured_state.u = Eigen::Map<const Eigen::VectorXd>(plan_.steps[kAt - 1].u().data(), plan_.steps[kAt - 1].u_size());
  measured_state.u(4) += 0.05;
  std::vector<std::optional<v1::State>> measured(path_.size());
  measured[kAt] = convert::to_proto(measured_state);
  grpc::Status status;
  const auto got = track(measured, &status);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_GT(got.size(), kAt);

  // Independent of the service: the base moves from the measured pose by the step's velocities.
  const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(got[kAt].u().data(), got[kAt].u_size());
  const auto sent_base = convert::pose_from_proto(measured[kAt]->base_pose(), "m");
  ASSERT_TRUE(sent_base.ok());
  const lie::SE3 expected_base = kinematics::advance_base(**m, *sent_base, u.head(2), 0.1);
  const auto got_base = convert::pose_from_proto(got[kAt].base_pose(), "g");
  ASSERT_TRUE(got_base.ok());
  EXPECT_TRUE(se3_near(*got_base, expected_base, 1e-9));
  const auto plan_base = convert::pose_from_proto(plan_.steps[kAt].base_pose(), "p");
  EXPECT_GT((got_base->translation() - plan_base->translation()).norm(), 0.1);

  // And it is exactly what the core planner does with the same measurement.
  auto planner = optim::StepPlanner::create(*m, optim::PlannerOptions{}, optim::zero_state(**m));
  ASSERT_TRUE(planner.ok());
  for (std::size_t i = 0; i < kAt; ++i) {
    (void)planner->step(path_[i].pose, path_[i].t, i == 0 ? 0.1 : path_[i].t - path_[i - 1].t);
  }
  optim::State sent = measured_state;
  sent.world_T_base = *sent_base;
  ASSERT_TRUE(planner->set_measured_state(sent).ok());
  const auto want = planner->step(path_[kAt].pose, path_[kAt].t, path_[kAt].t - path_[kAt - 1].t);
  for (int k = 0; k < u.size(); ++k) EXPECT_EQ(u(k), want.u(k)) << k;
}

}  // namespace
}  // namespace slithers::testing

namespace slithers::testing {
namespace {

constexpr int kLookahead = 5;

/// Lookahead in Track: a session whose goals carry the next goals of the path as their preview
/// plans what Plan plans on that path, on both base kinds.
class ServiceTrackLookahead : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    live_ = start_server(test_config());
    ASSERT_NE(live_, nullptr);
    path::GeneratorParams params;
    params.duration = kDuration;
    auto p = path::generate("vertical_helix", params);
    ASSERT_TRUE(p.ok());
    for (const auto& tp : *p) {
      v1::TimedPose wire;
      convert::to_proto(tp, &wire);
      wire_.push_back(wire);
    }
  }

  v1::PlannerOptions options() const {
    v1::PlannerOptions o;
    o.set_dt(0.1);
    o.set_lookahead(kLookahead);
    return o;
  }

  PlanOutcome plan() const {
    v1::PlanRequest req;
    req.set_robot_name(GetParam());
    *req.mutable_options() = options();
    for (const auto& w : wire_) *req.mutable_path()->mutable_poses()->add_poses() = w;
    return run_plan(*live_->stub, req);
  }

  /// Goal i with the next `preview` goals of the path (fewer near its end) as its preview.
  std::vector<v1::StepResult> track(std::size_t preview, grpc::Status* status) const {
    v1::TrackStart start;
    start.set_robot_name(GetParam());
    *start.mutable_options() = options();
    std::vector<v1::TrackGoal> goals(wire_.size());
    for (std::size_t i = 0; i < wire_.size(); ++i) {
      goals[i].set_t(wire_[i].t());
      *goals[i].mutable_goal() = wire_[i].pose();
      for (std::size_t j = i + 1; j < std::min(wire_.size(), i + 1 + preview); ++j) {
        auto* p = goals[i].add_preview();
        p->set_t(wire_[j].t());
        *p->mutable_pose() = wire_[j].pose();
      }
    }
    return track_session(*live_->stub, start, goals, status);
  }

  std::unique_ptr<LiveServer> live_;
  std::vector<v1::TimedPose> wire_;
};

INSTANTIATE_TEST_SUITE_P(BuiltinRobots, ServiceTrackLookahead, ::testing::Values("husky_ur5e", "holonomic_ur5e"));

/// got and want step by step: u bit for bit, the same horizon.
::testing::AssertionResult same_steps(const std::vector<v1::StepResult>& got, const std::vector<v1::StepResult>& want) {
  if (got.size() != want.size()) return ::testing::AssertionFailure() << got.size() << " steps, want " << want.size();
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (got[i].horizon() != want[i].horizon()) {
      return ::testing::AssertionFailure() << "step " << i << ": horizon " << got[i].horizon() << ", want "
                                           << want[i].horizon();
    }
    if (got[i].u_size() != want[i].u_size()) return ::testing::AssertionFailure() << "step " << i << ": u size";
    for (int k = 0; k < got[i].u_size(); ++k) {
      if (std::memcmp(got[i].u().data() + k, want[i].u().data() + k, sizeof(double)) != 0) {
        return ::testing::AssertionFailure() << "step " << i << " u[" << k << "]: " << got[i].u(k) << ", want "
                                             << want[i].u(k) << " (difference " << got[i].u(k) - want[i].u(k) << ")";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

TEST_P(ServiceTrackLookahead, PreviewsReproducePlanBitwise) {
  const auto planned = plan();
  ASSERT_TRUE(planned.status.ok()) << planned.status.error_message();
  ASSERT_EQ(planned.steps.size(), wire_.size());
  // Plan's horizon: the lookahead, shrinking over the last goals.
  for (std::size_t i = 0; i < planned.steps.size(); ++i) {
    EXPECT_EQ(planned.steps[i].horizon(), std::min<std::size_t>(kLookahead, wire_.size() - i)) << "step " << i;
  }
  // The summary states that range.
  ASSERT_TRUE(planned.summary.has_value());
  EXPECT_EQ(planned.summary->min_horizon(), 1u);
  EXPECT_EQ(planned.summary->max_horizon(), static_cast<std::uint32_t>(kLookahead));
  grpc::Status status;
  // Exactly the N - 1 goals a horizon uses, and more than that (the rest is ignored).
  for (const std::size_t preview : {std::size_t{kLookahead - 1}, std::size_t{kLookahead + 3}}) {
    const auto got = track(preview, &status);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_TRUE(same_steps(got, planned.steps)) << "preview " << preview;
  }
}

TEST_P(ServiceTrackLookahead, ShorterPreviewShortensTheHorizon) {
  const auto planned = plan();
  ASSERT_TRUE(planned.status.ok()) << planned.status.error_message();
  grpc::Status status;
  // Without a preview each step is greedy, whatever the lookahead: not Plan's lookahead steps.
  const auto greedy = track(0, &status);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(greedy.size(), wire_.size());
  for (const auto& s : greedy) EXPECT_EQ(s.horizon(), 1u) << "step " << s.step();
  EXPECT_FALSE(same_steps(greedy, planned.steps));
  // Two goals ahead: a horizon of three (fewer at the end).
  const auto short_preview = track(2, &status);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(short_preview.size(), wire_.size());
  for (std::size_t i = 0; i < short_preview.size(); ++i) {
    EXPECT_EQ(short_preview[i].horizon(), std::min<std::size_t>(3, wire_.size() - i)) << "step " << i;
  }
}

}  // namespace
}  // namespace slithers::testing
