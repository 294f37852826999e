// Every bad input gets the right status code and a message naming the field; nothing is solved.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>

#include "service_test_support.hpp"
#include "slithers/convert/convert.hpp"

namespace slithers::testing {
namespace {

using grpc::StatusCode;

class ServiceErrors : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto c = test_config();
    c.max_path_length = 1000;
    live_ = start_server(c).release();
  }
  static void TearDownTestSuite() {
    delete live_;
    live_ = nullptr;
  }

  /// Runs the plan and checks code, field text and that no step arrived.
  static ::testing::AssertionResult fails(const v1::PlanRequest& req, StatusCode code, const std::string& text) {
    const auto before = live_->server->steps_solved();
    const auto got = run_plan(*live_->stub, req);
    if (got.status.error_code() != code) {
      return ::testing::AssertionFailure() << "code " << got.status.error_code() << " (" << got.status.error_message()
                                           << "), want " << code;
    }
    if (got.status.error_message().find(text) == std::string::npos) {
      return ::testing::AssertionFailure() << "message '" << got.status.error_message() << "' does not contain '"
                                           << text << "'";
    }
    if (!got.steps.empty() || live_->server->steps_solved() != before) {
      return ::testing::AssertionFailure() << "steps were solved for a rejected request";
    }
    return ::testing::AssertionSuccess();
  }

  static v1::PlanRequest explicit_request(int n) {
    v1::PlanRequest req;
    req.set_robot_name("husky_ur5e");
    for (int i = 0; i < n; ++i) {
      auto* tp = req.mutable_path()->mutable_poses()->add_poses();
      tp->set_t(0.1 * i);
      tp->mutable_pose()->mutable_position()->set_x(1.0 + 0.01 * i);
      tp->mutable_pose()->mutable_position()->set_z(0.5);
      tp->mutable_pose()->mutable_orientation()->set_w(1.0);
    }
    return req;
  }

  static LiveServer* live_;
};
LiveServer* ServiceErrors::live_ = nullptr;

TEST_F(ServiceErrors, UnknownRobotIsNotFound) {
  EXPECT_TRUE(fails(generated_request("no_such_robot", "sine", 1.0), StatusCode::NOT_FOUND,
                    "robot_name: no hosted robot 'no_such_robot'"));
}

TEST_F(ServiceErrors, MissingRobotAndPath) {
  v1::PlanRequest req = generated_request("husky_ur5e", "sine", 1.0);
  req.clear_robot_name();
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "robot: required"));
  req = generated_request("husky_ur5e", "sine", 1.0);
  req.clear_path();
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "path: required"));
  req.mutable_path();  // present but neither poses nor generator
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "path: required"));
}

TEST_F(ServiceErrors, BadPosesNameTheirIndex) {
  auto req = explicit_request(5);
  req.mutable_path()->mutable_poses()->mutable_poses(3)->mutable_pose()->mutable_orientation()->set_w(0.5);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "path.poses.poses[3].pose.orientation: quaternion norm 0.5, expected 1"));

  req = explicit_request(5);
  req.mutable_path()->mutable_poses()->mutable_poses(1)->mutable_pose()->mutable_position()->set_y(
      std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "path.poses.poses[1].pose.position: must be finite"));

  req = explicit_request(5);
  req.mutable_path()->mutable_poses()->mutable_poses(2)->set_t(0.05);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "path.poses.poses[2].t: times must strictly increase"));

  req = explicit_request(5);
  req.mutable_path()->mutable_poses()->mutable_poses(4)->mutable_pose()->clear_orientation();
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "path.poses.poses[4].pose.orientation: required"));

  req = explicit_request(0);
  req.mutable_path()->mutable_poses();
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "path.poses.poses: must contain at least one pose"));

  // Finite times whose difference overflows: a step of infinite duration.
  req = explicit_request(3);
  req.mutable_path()->mutable_poses()->mutable_poses(0)->set_t(-1e308);
  req.mutable_path()->mutable_poses()->mutable_poses(1)->set_t(1e308);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT,
                    "path.poses.poses[1].t: inf s after the previous pose (t = -1e+308): a step lasts at most 60 s"));
}

TEST_F(ServiceErrors, BadGenerator) {
  EXPECT_TRUE(fails(generated_request("husky_ur5e", "zigzag", 1.0), StatusCode::INVALID_ARGUMENT,
                    "path.generator.name: unknown generator 'zigzag'"));
  EXPECT_TRUE(fails(generated_request("husky_ur5e", "sine", 1.0, -0.1), StatusCode::INVALID_ARGUMENT,
                    "path.generator.dt: must be in (0, 60] s, got -0.1"));
  // Reported as the generator's dt, not as the options' dt it would also set.
  EXPECT_TRUE(fails(generated_request("husky_ur5e", "sine", 200.0, 100.0), StatusCode::INVALID_ARGUMENT,
                    "path.generator.dt: must be in (0, 60] s, got 100"));
  EXPECT_TRUE(fails(generated_request("husky_ur5e", "sine", 0.01, 0.1), StatusCode::INVALID_ARGUMENT,
                    "path.generator.duration"));
  auto req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_path()->mutable_generator()->set_a(std::numeric_limits<double>::infinity());
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "path.generator.a: must be finite"));
}

TEST_F(ServiceErrors, PathOverTheLimitIsResourceExhausted) {
  EXPECT_TRUE(fails(generated_request("husky_ur5e", "sine", 200.0), StatusCode::RESOURCE_EXHAUSTED,
                    "more than the server's limit of 1000"));
  EXPECT_TRUE(fails(explicit_request(1001), StatusCode::RESOURCE_EXHAUSTED, "path.poses.poses: 1001 poses"));
}

TEST_F(ServiceErrors, BadOptionsNameTheField) {
  auto req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_options()->set_dt(0.0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "options.dt: must be in (0, 60] s, got 0"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  for (int i = 0; i < 7; ++i) req.mutable_options()->add_lambda_v(1.0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "options.lambda_v: expected 8 values"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  for (int i = 0; i < 5; ++i) req.mutable_options()->add_lambda_e(25.0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "options.lambda_e: expected 6 values"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  for (int i = 0; i < 8; ++i) req.mutable_options()->add_posture(i == 2 ? std::nan("") : 0.0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "options.posture[2] (shoulder_pan): must be finite"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_options()->set_max_iterations(0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "options.max_iterations: must be in [1, 100000]"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_options()->set_tolerance(-1.0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "options.tolerance"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_options()->set_algorithm(static_cast<v1::Algorithm>(42));
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "options.algorithm: unknown algorithm 42"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_options()->set_lookahead(0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "options.lookahead: must be in [1, 100], got 0"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_options()->set_lookahead(101);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "options.lookahead: must be in [1, 100], got 101"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_options()->set_lookahead(5);
  req.mutable_options()->set_algorithm(v1::ALGORITHM_NLOPT_SLSQP);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "options.lookahead: lookahead 5 needs algorithm newton"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_options()->set_singularity_weight(-1.0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "options.singularity_weight: must be finite and >= 0, got -1"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_options()->set_singularity_margin(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "options.singularity_margin: must be finite and >= 0, got nan"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  req.set_steady_start(-1.0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "steady_start"));
}

TEST_F(ServiceErrors, BadStartState) {
  auto req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_start()->mutable_base_pose()->mutable_orientation()->set_w(1.0);
  req.mutable_start()->mutable_base_pose()->mutable_position();
  for (int i = 0; i < 7; ++i) req.mutable_start()->add_u(0.0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "start.u: expected 8 values"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  for (int i = 0; i < 8; ++i) req.mutable_start()->add_u(0.0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "start.base_pose: required"));

  req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_start()->mutable_base_pose()->mutable_orientation()->set_w(1.0);
  req.mutable_start()->mutable_base_pose()->mutable_position();
  for (int i = 0; i < 8; ++i) req.mutable_start()->add_u(i == 1 ? std::nan("") : 0.0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "start.u[1]: must be finite"));

  // Finite but absurd (the fuzzer's measured base turn rate of 6e197 rad/s integrated to a non-finite pose).
  req = generated_request("husky_ur5e", "sine", 1.0);
  req.mutable_start()->mutable_base_pose()->mutable_orientation()->set_w(1.0);
  req.mutable_start()->mutable_base_pose()->mutable_position();
  for (int i = 0; i < 8; ++i) req.mutable_start()->add_u(i == 1 ? 6e197 : 0.0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "start.u[1] (base_v): 6e+197 is not a plausible state"));
}

TEST_F(ServiceErrors, BadInlineModelNamesTheField) {
  auto m = model::builtin_model("husky_ur5e");
  ASSERT_TRUE(m.ok());
  v1::PlanRequest req = generated_request("x", "sine", 1.0);
  *req.mutable_model() = convert::to_proto(*m);
  req.mutable_model()->mutable_joints(0)->mutable_screw()->mutable_omega()->set_z(0.5);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "model.joints[0].screw"));

  *req.mutable_model() = convert::to_proto(*m);
  req.mutable_model()->set_base_kind(v1::BASE_KIND_UNSPECIFIED);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "model.base_kind: unspecified"));

  *req.mutable_model() = convert::to_proto(*m);
  req.mutable_model()->mutable_variables(3)->mutable_position()->set_lower(5.0);
  req.mutable_model()->mutable_variables(3)->mutable_position()->set_upper(1.0);
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "model.variables[3].position: lower bound 5"));

  *req.mutable_model() = convert::to_proto(*m);
  req.mutable_model()->set_name("../../etc/passwd");
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "model.name: character '/' not allowed"));

  *req.mutable_model() = convert::to_proto(*m);
  req.mutable_model()->clear_home();
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "model.home: required"));

  *req.mutable_model() = convert::to_proto(*m);
  req.mutable_model()->mutable_joints()->RemoveLast();
  EXPECT_TRUE(fails(req, StatusCode::INVALID_ARGUMENT, "model.variables"));
}

TEST_F(ServiceErrors, ModelManagementErrors) {
  auto& stub = *live_->stub;
  {
    grpc::ClientContext ctx;
    v1::GetRobotRequest req;
    req.set_name("ghost");
    v1::GetRobotResponse resp;
    const auto s = stub.GetRobot(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), StatusCode::NOT_FOUND);
    EXPECT_NE(s.error_message().find("name: no hosted robot 'ghost'"), std::string::npos) << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    v1::DeleteRobotRequest req;
    req.set_name("husky_ur5e");
    v1::DeleteRobotResponse resp;
    const auto s = stub.DeleteRobot(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), StatusCode::FAILED_PRECONDITION);
    EXPECT_NE(s.error_message().find("built-in"), std::string::npos) << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    v1::DeleteRobotRequest req;
    req.set_name("ghost");
    v1::DeleteRobotResponse resp;
    EXPECT_EQ(stub.DeleteRobot(&ctx, req, &resp).error_code(), StatusCode::NOT_FOUND);
  }
  for (const std::string& bad : std::vector<std::string>{"..", "a/b", std::string("nul\0x", 5), std::string(65, 'a'), ""}) {
    grpc::ClientContext ctx;
    v1::DeleteRobotRequest req;
    req.set_name(bad);
    v1::DeleteRobotResponse resp;
    const auto s = stub.DeleteRobot(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT) << bad;
    EXPECT_EQ(s.error_message().rfind("name: ", 0), 0u) << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    v1::PutRobotRequest req;
    *req.mutable_model() = convert::to_proto(*model::builtin_model("husky_ur5e"));
    v1::PutRobotResponse resp;
    const auto s = stub.PutRobot(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), StatusCode::FAILED_PRECONDITION);
    EXPECT_NE(s.error_message().find("model.name: 'husky_ur5e' is a built-in"), std::string::npos) << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    v1::PutRobotRequest req;
    v1::PutRobotResponse resp;
    const auto s = stub.PutRobot(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("source: required"), std::string::npos) << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    v1::PutRobotRequest req;
    req.mutable_urdf()->set_text("/etc/passwd");
    v1::PutRobotResponse resp;
    const auto s = stub.PutRobot(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("urdf: expected URDF XML text"), std::string::npos) << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    v1::PutRobotRequest req;
    req.mutable_urdf()->set_text("<robot name='x'><link name='a'/>");
    req.mutable_urdf()->set_name("broken");
    v1::PutRobotResponse resp;
    const auto s = stub.PutRobot(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT) << s.error_message();
    EXPECT_EQ(s.error_message().rfind("urdf", 0), 0u) << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    v1::PutRobotRequest req;
    req.mutable_urdf()->set_text("<robot name='x'/>");
    req.mutable_urdf()->set_base_kind(v1::BASE_KIND_DIFFERENTIAL_DRIVE);
    req.mutable_urdf()->add_base_velocity();
    v1::PutRobotResponse resp;
    const auto s = stub.PutRobot(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("urdf.base_velocity: expected 2 intervals"), std::string::npos)
        << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    v1::PutRobotRequest req;
    req.mutable_urdf()->set_text("<robot name='x'><link name='a'/><link name='b'/>"
                                 "<joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
                                 "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint></robot>");
    req.mutable_urdf()->set_base_link("nope");
    v1::PutRobotResponse resp;
    const auto s = stub.PutRobot(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(s.error_message().rfind("urdf.base_link: no link named 'nope'", 0), 0u) << s.error_message();
  }
}

TEST_F(ServiceErrors, TooManyConcurrentPlansIsResourceExhausted) {
  auto c = test_config();
  c.max_concurrent_plans = 1;
  auto live = start_server(c);
  ASSERT_NE(live, nullptr);
  // A long plan whose reader stops after the first message holds the only slot.
  grpc::ClientContext ctx;
  auto reader = live->stub->Plan(&ctx, generated_request("husky_ur5e", "sine", 2000.0));
  v1::PlanResponse first;
  ASSERT_TRUE(reader->Read(&first));
  const auto second = run_plan(*live->stub, generated_request("husky_ur5e", "sine", 1.0));
  EXPECT_EQ(second.status.error_code(), StatusCode::RESOURCE_EXHAUSTED) << second.status.error_message();
  EXPECT_NE(second.status.error_message().find("limit 1"), std::string::npos) << second.status.error_message();
  ctx.TryCancel();
  while (reader->Read(&first)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), StatusCode::CANCELLED);
  ASSERT_TRUE(live->server->wait_idle(std::chrono::seconds(30)));
  // The slot is free again.
  const auto third = run_plan(*live->stub, generated_request("husky_ur5e", "sine", 1.0));
  EXPECT_TRUE(third.status.ok()) << third.status.error_message();
}

TEST_F(ServiceErrors, TrackProtocolErrors) {
  {
    grpc::ClientContext ctx;
    auto stream = live_->stub->Track(&ctx);
    v1::TrackRequest req;
    req.mutable_goal()->set_t(0.0);
    ASSERT_TRUE(stream->Write(req));
    stream->WritesDone();
    v1::TrackResponse resp;
    EXPECT_FALSE(stream->Read(&resp));
    const auto s = stream->Finish();
    EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("first message of a Track session must be start"), std::string::npos)
        << s.error_message();
  }
  {
    grpc::ClientContext ctx;
    auto stream = live_->stub->Track(&ctx);
    v1::TrackRequest req;
    req.mutable_start()->set_robot_name("ghost");
    ASSERT_TRUE(stream->Write(req));
    v1::TrackResponse resp;
    EXPECT_FALSE(stream->Read(&resp));
    const auto s = stream->Finish();
    EXPECT_EQ(s.error_code(), StatusCode::NOT_FOUND);
    EXPECT_NE(s.error_message().find("start.robot_name"), std::string::npos) << s.error_message();
  }
  // The first goal (at t0) is answered, the second (the first edited by `edit`) ends the session.
  const auto second_goal_fails = [&](const std::string& robot, double t0,
                                     const std::function<void(v1::TrackGoal&)>& edit, const std::string& text) {
    grpc::ClientContext ctx;
    auto stream = live_->stub->Track(&ctx);
    v1::TrackRequest start;
    start.mutable_start()->set_robot_name(robot);
    ASSERT_TRUE(stream->Write(start));
    v1::TrackRequest goal;
    goal.mutable_goal()->set_t(t0);
    goal.mutable_goal()->mutable_goal()->mutable_position()->set_x(1.0);
    goal.mutable_goal()->mutable_goal()->mutable_orientation()->set_w(1.0);
    ASSERT_TRUE(stream->Write(goal));
    v1::TrackResponse resp;
    ASSERT_TRUE(stream->Read(&resp));
    edit(*goal.mutable_goal());
    ASSERT_TRUE(stream->Write(goal));
    EXPECT_FALSE(stream->Read(&resp));
    const auto s = stream->Finish();
    EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find(text), std::string::npos) << s.error_message();
  };
  second_goal_fails("husky_ur5e", 0.0,
                    [](v1::TrackGoal& g) {
                      g.mutable_measured()->add_u(0.0);  // wrong size, no base pose
                      g.set_t(0.1);
                    },
                    "goal[1].measured.base_pose: required");
  second_goal_fails("husky_ur5e", 1.0, [](v1::TrackGoal&) {}, "goal[1].t: times must strictly increase");
  // Finite times whose difference overflows: a step of infinite duration (the fuzzer's; it
  // integrated the base to a non-finite pose).
  second_goal_fails("holonomic_ur5e", -1e308, [](v1::TrackGoal& g) { g.set_t(1e308); },
                    "goal[1].t: inf s after the previous goal (t = -1e+308): a step lasts at most 60 s (or set "
                    "goal[1].dt)");
}

/// Sends TrackStart (lookahead `lookahead`) and one goal at t = 1 whose preview `edit` fills;
/// the session must end with `code` and a message containing `text`, no step answered.
::testing::AssertionResult track_preview_fails(v1::PlannerService::Stub& stub, int lookahead,
                                               const std::function<void(v1::TrackGoal&)>& edit, StatusCode code,
                                               const std::string& text) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  auto stream = stub.Track(&ctx);
  v1::TrackRequest start;
  start.mutable_start()->set_robot_name("husky_ur5e");
  start.mutable_start()->mutable_options()->set_lookahead(lookahead);
  if (!stream->Write(start)) return ::testing::AssertionFailure() << "start not written";
  v1::TrackRequest goal;
  auto* g = goal.mutable_goal();
  g->set_t(1.0);
  g->mutable_goal()->mutable_position()->set_x(1.0);
  g->mutable_goal()->mutable_orientation()->set_w(1.0);
  edit(*g);
  (void)stream->Write(goal);
  v1::TrackResponse resp;
  if (stream->Read(&resp)) return ::testing::AssertionFailure() << "a step was answered: " << resp.ShortDebugString();
  const auto s = stream->Finish();
  if (s.error_code() != code) {
    return ::testing::AssertionFailure() << "code " << s.error_code() << " (" << s.error_message() << "), want " << code;
  }
  if (s.error_message().find(text) == std::string::npos) {
    return ::testing::AssertionFailure() << "message '" << s.error_message() << "' does not contain '" << text << "'";
  }
  return ::testing::AssertionSuccess();
}

void add_preview(v1::TrackGoal& g, double t, double x = 1.0) {
  auto* p = g.add_preview();
  p->set_t(t);
  p->mutable_pose()->mutable_position()->set_x(x);
  p->mutable_pose()->mutable_orientation()->set_w(1.0);
}

TEST_F(ServiceErrors, TrackPreviewErrorsNameTheField) {
  auto& stub = *live_->stub;
  const auto code = StatusCode::INVALID_ARGUMENT;
  EXPECT_TRUE(track_preview_fails(
      stub, 5, [](v1::TrackGoal& g) { add_preview(g, 1.0); }, code,
      "goal[0].preview[0].t: must be after goal[0].t (1), got 1"));
  EXPECT_TRUE(track_preview_fails(
      stub, 5,
      [](v1::TrackGoal& g) {
        add_preview(g, 1.1);
        add_preview(g, 1.3);
        add_preview(g, 1.2);
      },
      code, "goal[0].preview[2].t: must be after goal[0].preview[1].t (1.3), got 1.2"));
  EXPECT_TRUE(track_preview_fails(
      stub, 5,
      [](v1::TrackGoal& g) {
        add_preview(g, 1.1);
        add_preview(g, std::numeric_limits<double>::quiet_NaN());
      },
      code, "goal[0].preview[1].t: must be finite, got nan"));
  EXPECT_TRUE(track_preview_fails(
      stub, 5, [](v1::TrackGoal& g) { add_preview(g, std::numeric_limits<double>::infinity()); }, code,
      "goal[0].preview[0].t: must be finite, got inf"));
  EXPECT_TRUE(track_preview_fails(
      stub, 5, [](v1::TrackGoal& g) { g.add_preview()->set_t(1.1); }, code,
      "goal[0].preview[0].pose: required"));
  EXPECT_TRUE(track_preview_fails(
      stub, 5,
      [](v1::TrackGoal& g) {
        add_preview(g, 1.1);
        g.mutable_preview(0)->mutable_pose()->mutable_orientation()->set_w(0.5);
      },
      code, "goal[0].preview[0].pose.orientation"));
  EXPECT_TRUE(track_preview_fails(
      stub, 5,
      [](v1::TrackGoal& g) {
        add_preview(g, 1.1);
        g.mutable_preview(0)->mutable_pose()->mutable_position()->set_y(std::numeric_limits<double>::quiet_NaN());
      },
      code, "goal[0].preview[0].pose.position"));
  EXPECT_TRUE(track_preview_fails(
      stub, 5, [](v1::TrackGoal& g) { add_preview(g, 1e308); }, code,
      "goal[0].preview[0].t: 1e+308 s after goal[0].t (1): a step lasts at most 60 s"));
  EXPECT_TRUE(track_preview_fails(
      stub, 5, [](v1::TrackGoal& g) { g.set_dt(61.0); }, code, "goal[0].dt: must be in (0, 60] s, got 61"));
  // The greedy planner ignores a preview, but it is still checked.
  EXPECT_TRUE(track_preview_fails(
      stub, 1, [](v1::TrackGoal& g) { add_preview(g, 0.5); }, code, "goal[0].preview[0].t: must be after"));
  EXPECT_TRUE(track_preview_fails(
      stub, 5,
      [](v1::TrackGoal& g) {
        for (int i = 1; i <= 101; ++i) add_preview(g, 1.0 + 0.1 * i);
      },
      code, "goal[0].preview: at most 100 goals, got 101"));
  // At the limit it is served, and its horizon is the options' lookahead.
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  auto stream = stub.Track(&ctx);
  v1::TrackRequest start;
  start.mutable_start()->set_robot_name("husky_ur5e");
  start.mutable_start()->mutable_options()->set_lookahead(3);
  ASSERT_TRUE(stream->Write(start));
  v1::TrackRequest goal;
  auto* g = goal.mutable_goal();
  g->set_t(1.0);
  g->mutable_goal()->mutable_position()->set_x(1.0);
  g->mutable_goal()->mutable_orientation()->set_w(1.0);
  for (int i = 1; i <= 100; ++i) add_preview(*g, 1.0 + 0.1 * i);
  ASSERT_TRUE(stream->Write(goal));
  v1::TrackResponse resp;
  ASSERT_TRUE(stream->Read(&resp));
  EXPECT_EQ(resp.step().horizon(), 3u);
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
}

}  // namespace
}  // namespace slithers::testing
