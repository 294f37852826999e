// Plan through the service against the core library in-process: the paper's six cases give the
// same steps bit for bit; batching, explicit paths and 16 concurrent streams change nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "service_test_support.hpp"
#include "slithers/convert/convert.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/path/path.hpp"

namespace slithers::testing {
namespace {

struct PaperCase {
  std::string robot;
  std::string path;
};

void PrintTo(const PaperCase& c, std::ostream* os) { *os << c.robot << " / " << c.path; }

std::string case_name(const ::testing::TestParamInfo<PaperCase>& info) {
  std::string out;
  bool upper = true;
  for (const char c : info.param.robot + "_" + info.param.path) {
    if (c == '_') {
      upper = true;
      continue;
    }
    out += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
    upper = false;
  }
  return out;
}

class ServicePlan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { live_ = start_server(test_config()).release(); }
  static void TearDownTestSuite() {
    delete live_;
    live_ = nullptr;
  }
  static LiveServer* live_;
};
LiveServer* ServicePlan::live_ = nullptr;

class PaperCases : public ServicePlan, public ::testing::WithParamInterface<PaperCase> {};

TEST_P(PaperCases, ServiceStepsEqualCoreBitwise) {
  ASSERT_NE(live_, nullptr);
  const auto& c = GetParam();
  const auto want = core_plan(c.robot, c.path);
  ASSERT_EQ(want.size(), 200u);
  const auto got = run_plan(*live_->stub, generated_request(c.robot, c.path));
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  EXPECT_TRUE(steps_identical(got.steps, want));
  ASSERT_TRUE(got.summary.has_value());
  EXPECT_TRUE(got.summary_last);

  // The summary equals the metrics the core computes from its own steps.
  auto m = model::builtin_model(c.robot);
  ASSERT_TRUE(m.ok());
  const metrics::Metrics ref = metrics::compute(*m, want, optim::zero_state(*m));
  const auto& s = *got.summary;
  EXPECT_EQ(s.steps_solved(), 200u);
  EXPECT_EQ(s.whole().steps(), ref.whole.steps);
  EXPECT_NEAR(s.whole().position_rmse(), ref.whole.position_rmse, 1e-12);
  EXPECT_NEAR(s.whole().rotation_rmse(), ref.whole.rotation_rmse, 1e-12);
  EXPECT_NEAR(s.steady().max_position_error(), ref.steady.max_position_error, 1e-12);
  EXPECT_EQ(s.bound_violations(), ref.bound_violations);
  EXPECT_EQ(s.converged_steps(), ref.converged_steps);
  ASSERT_TRUE(s.has_max_joint_jerk());
  EXPECT_NEAR(s.max_joint_jerk(), ref.max_joint_jerk, 1e-9 * std::max(1.0, ref.max_joint_jerk));
  ASSERT_EQ(s.whole().variables_size(), m->num_variables());
  EXPECT_EQ(s.whole().variables(0).name(), m->variables[0].name);
  EXPECT_EQ(s.has_max_translation_velocity(), c.robot == "holonomic_ur5e");
  EXPECT_EQ(s.replica_id(), "test-replica");
}

INSTANTIATE_TEST_SUITE_P(Paper, PaperCases,
                         ::testing::Values(PaperCase{"husky_ur5e", "vertical_helix"}, PaperCase{"husky_ur5e", "sine"},
                                           PaperCase{"husky_ur5e", "horizontal_helix"},
                                           PaperCase{"holonomic_ur5e", "vertical_helix"},
                                           PaperCase{"holonomic_ur5e", "sine"},
                                           PaperCase{"holonomic_ur5e", "horizontal_helix"}),
                         case_name);

TEST_F(ServicePlan, BatchedStepsEqualUnbatched) {
  ASSERT_NE(live_, nullptr);
  auto req = generated_request("husky_ur5e", "sine", 5.0);
  req.set_max_steps_per_message(16);
  const auto got = run_plan(*live_->stub, req);
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  EXPECT_TRUE(steps_identical(got.steps, core_plan("husky_ur5e", "sine", 5.0)));
  EXPECT_LE(got.messages, 51);  // never more than one message per step plus the summary
  for (std::size_t i = 0; i < got.steps.size(); ++i) EXPECT_EQ(got.steps[i].step(), i);
}

TEST_F(ServicePlan, ExplicitPathEqualsCoreOnTheSamePoses) {
  ASSERT_NE(live_, nullptr);
  path::GeneratorParams params;
  params.duration = 3.0;
  auto p = path::generate("horizontal_helix", params);
  ASSERT_TRUE(p.ok());
  v1::PlanRequest req;
  req.set_robot_name("holonomic_ur5e");
  path::Path sent;  // the poses as the server sees them (through the quaternion)
  for (const auto& tp : *p) {
    auto* pp = req.mutable_path()->mutable_poses()->add_poses();
    convert::to_proto(tp, pp);
    auto back = convert::pose_from_proto(pp->pose(), "pose");
    ASSERT_TRUE(back.ok());
    sent.push_back({tp.t, *back});
  }
  req.mutable_options()->set_dt(0.1);
  auto m = model::make_shared_model(*model::builtin_model("holonomic_ur5e"));
  ASSERT_TRUE(m.ok());
  optim::PlannerOptions options;
  auto want = optim::plan_all(*m, sent, options, optim::zero_state(**m));
  ASSERT_TRUE(want.ok());
  const auto got = run_plan(*live_->stub, req);
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  EXPECT_TRUE(steps_identical(got.steps, *want));
}

TEST_F(ServicePlan, InlineModelAndStartStateAreUsed) {
  ASSERT_NE(live_, nullptr);
  auto base = model::builtin_model("husky_ur5e");
  ASSERT_TRUE(base.ok());
  model::RobotModel custom = *base;
  custom.name = "inline_husky";
  custom.variables[1].velocity = {-1.0, 1.0};  // a slower base than the built-in
  // The server sees the model's home pose through the quaternion.
  auto sent_model = convert::model_from_proto(convert::to_proto(custom));
  ASSERT_TRUE(sent_model.ok()) << sent_model.error().message;
  auto shared = model::make_shared_model(**sent_model);
  ASSERT_TRUE(shared.ok());
  optim::State start = optim::zero_state(custom);
  start.u(3) = 0.3;
  start.world_T_base = lie::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, lie::Vec3::UnitZ())), lie::Vec3(0.5, 0.1, 0));
  v1::PlanRequest req;
  *req.mutable_model() = convert::to_proto(custom);
  *req.mutable_start() = convert::to_proto(start);
  auto* g = req.mutable_path()->mutable_generator();
  g->set_name("sine");
  g->set_duration(2.0);
  // The server sees the start pose through the quaternion.
  optim::State sent = start;
  sent.world_T_base = *convert::pose_from_proto(req.start().base_pose(), "p");
  path::GeneratorParams params;
  params.duration = 2.0;
  auto want = optim::plan_all(*shared, *path::generate("sine", params), optim::PlannerOptions{}, sent);
  ASSERT_TRUE(want.ok());
  const auto got = run_plan(*live_->stub, req);
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  EXPECT_TRUE(steps_identical(got.steps, *want));
  for (const auto& s : got.steps) EXPECT_LE(std::abs(s.u(1)), 1.0 + 1e-12);
}

TEST_F(ServicePlan, ReplicaIdInInitialMetadata) {
  ASSERT_NE(live_, nullptr);
  const auto got = run_plan(*live_->stub, generated_request("husky_ur5e", "sine", 0.5));
  ASSERT_TRUE(got.status.ok());
  const auto it = got.metadata.find("x-slithers-replica");
  ASSERT_NE(it, got.metadata.end());
  EXPECT_EQ(it->second, "test-replica");

  grpc::ClientContext ctx;
  v1::ListRobotsResponse resp;
  ASSERT_TRUE(live_->stub->ListRobots(&ctx, v1::ListRobotsRequest{}, &resp).ok());
  const auto md = ctx.GetServerInitialMetadata();
  const auto it2 = md.find("x-slithers-replica");
  ASSERT_NE(it2, md.end());
  EXPECT_EQ(std::string(it2->second.data(), it2->second.size()), "test-replica");
}

TEST_F(ServicePlan, SixteenConcurrentPlansAllMatchCore) {
  ASSERT_NE(live_, nullptr);
  const std::vector<PaperCase> cases{{"husky_ur5e", "vertical_helix"}, {"husky_ur5e", "sine"},
                                     {"husky_ur5e", "horizontal_helix"}, {"holonomic_ur5e", "vertical_helix"},
                                     {"holonomic_ur5e", "sine"},         {"holonomic_ur5e", "horizontal_helix"}};
  std::vector<std::vector<optim::StepResult>> want;
  for (const auto& c : cases) want.push_back(core_plan(c.robot, c.path));
  constexpr int kStreams = 16;
  std::vector<PlanOutcome> got(kStreams);
  std::vector<std::thread> threads;
  for (int i = 0; i < kStreams; ++i) {
    threads.emplace_back([&, i] {
      const auto& c = cases[static_cast<std::size_t>(i) % cases.size()];
      got[static_cast<std::size_t>(i)] = run_plan(*live_->stub, generated_request(c.robot, c.path));
    });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < kStreams; ++i) {
    SCOPED_TRACE("stream " + std::to_string(i));
    const auto& g = got[static_cast<std::size_t>(i)];
    ASSERT_TRUE(g.status.ok()) << g.status.error_message();
    EXPECT_TRUE(steps_identical(g.steps, want[static_cast<std::size_t>(i) % cases.size()]));
    EXPECT_TRUE(g.summary.has_value());
  }
}

}  // namespace
}  // namespace slithers::testing
