// The API keeps the word of planner.proto: NOT_FOUND stays NOT_FOUND however many models are
// hosted (bounded messages that list nothing), max_steps_per_message is capped rather than
// refused, an explicit path's first step lasts its own spacing, a measured state slightly
// outside its bounds (sensor noise) keeps a Track session going and is reported, and every step
// says which bounds it ended at.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "service_test_support.hpp"
#include "slithers/convert/convert.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/convert/status.hpp"
#include "slithers_test.hpp"

namespace slithers::testing {
namespace {

using grpc::StatusCode;

constexpr int kHostedModels = 3000;

/// A server whose model directory holds kHostedModels copies of the built-in Husky.
class ManyModels : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    auto m = model::builtin_model("husky_ur5e");
    ASSERT_TRUE(m.ok());
    for (int i = 0; i < kHostedModels; ++i) {
      m->name = fmt::format("site_robot_{:04}", i);
      std::ofstream(dir_->path() / (m->name + ".json")) << convert::model_to_json(convert::to_proto(*m));
    }
    auto c = test_config(dir_->str());
    c.max_models = kHostedModels + 10;
    c.max_repository_bytes = std::size_t{1} << 30;
    live_ = start_server(c).release();
    ASSERT_NE(live_, nullptr);
  }
  static void TearDownTestSuite() {
    delete live_;
    delete dir_;
  }

  /// A channel with every setting at its gRPC default (no raised metadata limit).
  static std::unique_ptr<v1::PlannerService::Stub> default_stub() {
    return v1::PlannerService::NewStub(grpc::CreateChannel(live_->address(), grpc::InsecureChannelCredentials()));
  }

  static void expect_bounded_not_found(const grpc::Status& s, const std::string& field) {
    EXPECT_EQ(s.error_code(), StatusCode::NOT_FOUND) << s.error_message();
    EXPECT_LE(s.error_message().size(), convert::kMaxStatusMessageBytes);
    EXPECT_NE(s.error_message().find(field + ": no hosted robot 'ghost'"), std::string::npos) << s.error_message();
    EXPECT_EQ(s.error_message().find("site_robot_"), std::string::npos) << "the message lists hosted models";
  }

  static TempDir* dir_;
  static LiveServer* live_;
};
TempDir* ManyModels::dir_ = nullptr;
LiveServer* ManyModels::live_ = nullptr;

TEST_F(ManyModels, AreAllHosted) {
  auto stub = default_stub();
  grpc::ClientContext ctx;
  v1::ListRobotsResponse resp;
  ASSERT_TRUE(stub->ListRobots(&ctx, {}, &resp).ok());
  EXPECT_GE(resp.robots_size(), kHostedModels);
}

TEST_F(ManyModels, UnknownNameIsNotFoundThroughADefaultClient) {
  auto stub = default_stub();
  {
    grpc::ClientContext ctx;
    v1::GetRobotRequest req;
    req.set_name("ghost");
    v1::GetRobotResponse resp;
    expect_bounded_not_found(stub->GetRobot(&ctx, req, &resp), "name");
  }
  {
    grpc::ClientContext ctx;
    v1::DeleteRobotRequest req;
    req.set_name("ghost");
    v1::DeleteRobotResponse resp;
    expect_bounded_not_found(stub->DeleteRobot(&ctx, req, &resp), "name");
  }
  expect_bounded_not_found(run_plan(*stub, generated_request("ghost", "sine", 1.0)).status, "robot_name");
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    auto stream = stub->Track(&ctx);
    v1::TrackRequest start;
    start.mutable_start()->set_robot_name("ghost");
    ASSERT_TRUE(stream->Write(start));
    stream->WritesDone();
    v1::TrackResponse resp;
    EXPECT_FALSE(stream->Read(&resp));
    expect_bounded_not_found(stream->Finish(), "start.robot_name");
  }
}

class Contract : public ::testing::Test {
 protected:
  void SetUp() override {
    live_ = start_server(test_config());
    ASSERT_NE(live_, nullptr);
  }
  std::unique_ptr<LiveServer> live_;
};

TEST_F(Contract, StatusMessagesAreBoundedWhateverTheRequestEchoes) {
  auto req = generated_request("husky_ur5e", std::string(100000, 'x'), 1.0);
  const auto got = run_plan(*live_->stub, req);
  EXPECT_EQ(got.status.error_code(), StatusCode::INVALID_ARGUMENT) << got.status.error_message();
  EXPECT_LE(got.status.error_message().size(), convert::kMaxStatusMessageBytes);
  EXPECT_NE(got.status.error_message().find("path.generator.name"), std::string::npos) << got.status.error_message();
  EXPECT_NE(got.status.error_message().find("[truncated]"), std::string::npos) << got.status.error_message();
}

TEST_F(Contract, MaxStepsPerMessageIsCappedNotRefused) {
  auto req = generated_request("husky_ur5e", "sine", 60.0);  // 600 steps
  req.set_max_steps_per_message(100000);
  const auto got = run_plan(*live_->stub, req, std::chrono::seconds(120));
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  EXPECT_EQ(got.steps.size(), 600u);
  // No message carries more than the cap: at least ceil(600 / 256) step messages + the summary.
  EXPECT_GE(got.messages, 4);
}

/// An explicit path sampled every `dt` from t0.
v1::PlanRequest explicit_request(double dt, int n) {
  path::GeneratorParams gp;
  gp.dt = dt;
  gp.duration = dt * n;
  auto p = path::generate("sine", gp);
  v1::PlanRequest req;
  req.set_robot_name("husky_ur5e");
  for (const auto& tp : *p) convert::to_proto(tp, req.mutable_path()->mutable_poses()->add_poses());
  return req;
}

TEST_F(Contract, AnExplicitPathsFirstStepLastsItsOwnSpacing) {
  auto req = explicit_request(0.2, 20);
  const auto unset = run_plan(*live_->stub, req);
  ASSERT_TRUE(unset.status.ok()) << unset.status.error_message();
  req.mutable_options()->set_dt(0.2);
  const auto explicit_02 = run_plan(*live_->stub, req);
  ASSERT_TRUE(explicit_02.status.ok());
  req.mutable_options()->set_dt(0.1);
  const auto explicit_01 = run_plan(*live_->stub, req);
  ASSERT_TRUE(explicit_01.status.ok());
  ASSERT_EQ(unset.steps.size(), explicit_02.steps.size());
  for (std::size_t i = 0; i < unset.steps.size(); ++i) {
    for (int j = 0; j < unset.steps[i].u_size(); ++j) {
      ASSERT_EQ(unset.steps[i].u(j), explicit_02.steps[i].u(j)) << "step " << i << " variable " << j;
    }
  }
  // The base's first displacement is v * dt: 0.2 s, not 0.1 s.
  EXPECT_NE(unset.steps[0].base_pose().position().x(), explicit_01.steps[0].base_pose().position().x());
}

TEST_F(Contract, StepsReportTheBoundsTheyEndedAt) {
  // The Husky's own 1 m/s is the sine's speed along x: the base falls behind and stays behind.
  const auto got = run_plan(*live_->stub, generated_request("husky_ur5e_limits", "sine", 5.0));
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  std::size_t unconverged = 0, steady_unconverged = 0;
  for (const auto& s : got.steps) {
    if (s.status() == v1::STEP_STATUS_CONVERGED) continue;
    ++unconverged;
    if (s.t() >= 2.0) ++steady_unconverged;
    EXPECT_GT(s.active_bounds_size(), 0) << "step " << s.step() << " did not converge without a bound active";
    for (const auto& b : s.active_bounds()) {
      EXPECT_LT(b.variable(), static_cast<uint32_t>(s.u_size()));
      EXPECT_NE(b.kind(), v1::LIMIT_KIND_UNSPECIFIED);
    }
  }
  EXPECT_GT(unconverged, 0u) << "the start transient saturates the base";
  ASSERT_TRUE(got.summary.has_value());
  EXPECT_EQ(got.summary->steady_unconverged_steps(), steady_unconverged);
  EXPECT_GT(steady_unconverged, 0u);
}

/// Closed loop with a noisy robot: each measured state is the planned one with noise of
/// `noise` relative to each variable's velocity/position scale, pushed up to 2 % beyond a bound
/// where the plan is at one.
TEST_F(Contract, NoisyMeasuredStatesOutsideTheirBoundsKeepATrackSessionGoing) {
  const auto m = *model::builtin_model("husky_ur5e");
  path::GeneratorParams gp;
  gp.duration = 8.0;
  const auto path = *path::generate("sine", gp);
  std::mt19937 rng{kSeed};
  std::uniform_real_distribution<double> noise(-0.02, 0.02);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto stream = live_->stub->Track(&ctx);
  v1::TrackRequest start;
  start.mutable_start()->set_robot_name("husky_ur5e");
  ASSERT_TRUE(stream->Write(start));
  std::optional<v1::StepResult> last;
  std::size_t outside = 0, reported = 0;
  double max_late_error = 0.0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    v1::TrackRequest req;
    auto* g = req.mutable_goal();
    g->set_t(path[i].t);
    convert::to_proto(path[i].pose, g->mutable_goal());
    if (last) {
      v1::State* meas = g->mutable_measured();
      *meas->mutable_base_pose() = last->base_pose();
      bool out = false;
      for (int j = 0; j < last->u_size(); ++j) {
        const auto& v = m.variables[static_cast<std::size_t>(j)];
        const model::Interval& iv = j < m.num_base() ? v.velocity : v.position;
        // Velocity noise of 2 % of the bound for the base, 2 % of a radian for joints.
        const double scale = j < m.num_base() ? iv.upper : 1.0;
        double x = last->u(j) + scale * noise(rng);
        if (x > iv.upper * 1.02) x = iv.upper * 1.02;
        if (x < iv.lower * 1.02) x = iv.lower * 1.02;
        out = out || !iv.contains(x, 1e-9 * (1.0 + std::abs(x)));
        meas->add_u(x);
      }
      if (out) ++outside;
    }
    ASSERT_TRUE(stream->Write(req)) << "goal " << i;
    v1::TrackResponse resp;
    ASSERT_TRUE(stream->Read(&resp)) << "the session ended at goal " << i;
    if (resp.step().start_outside_bounds_size() > 0) ++reported;
    for (const auto& x : resp.step().start_outside_bounds()) {
      EXPECT_LE(std::abs(x.amount()), 0.02 * 5.0 + 1e-12);
      EXPECT_NE(x.amount(), 0.0);
    }
    if (path[i].t >= 3.0) max_late_error = std::max(max_late_error, resp.step().position_error());
    last = resp.step();
  }
  stream->WritesDone();
  const auto status = stream->Finish();
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_GT(outside, 0u) << "the test should push measured states beyond their bounds";
  EXPECT_EQ(reported, outside) << "each step from a state outside its bounds says so";
  // Noise of 2 % of a radian per joint moves the end effector by centimetres; the planner keeps
  // correcting (no drift, no lost session).
  EXPECT_LT(max_late_error, 0.1);
}

}  // namespace
}  // namespace slithers::testing
