// Limits: the server's deadline ceilings for Plan and Track, the overload answer, and the
// validation of the limit flags.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

#include "service_test_support.hpp"
#include "slithers/server/config.hpp"

namespace slithers::testing {
namespace {

server::ParsedConfig parse(std::vector<std::string> args) {
  args.insert(args.begin(), "slithers-server");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return server::parse_config(static_cast<int>(argv.size()), argv.data());
}

using TrackStream = grpc::ClientReaderWriter<v1::TrackRequest, v1::TrackResponse>;

/// A server started with a config and a Track session on it: husky_ur5e, TrackStart sent, the
/// client's deadline 30 s (far beyond the ceilings tested here).
struct TrackSession {
  std::unique_ptr<LiveServer> live;
  grpc::ClientContext ctx;
  std::unique_ptr<TrackStream> stream;
};

/// Null if the server did not start or the TrackStart could not be written.
std::unique_ptr<TrackSession> open_track(const server::ServerConfig& config) {
  auto session = std::make_unique<TrackSession>();
  session->live = start_server(config);
  if (session->live == nullptr) return nullptr;
  session->ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  session->stream = session->live->stub->Track(&session->ctx);
  v1::TrackRequest start;
  start.mutable_start()->set_robot_name("husky_ur5e");
  if (!session->stream->Write(start)) return nullptr;
  return session;
}

/// Goal i of a Track session (t = 0.1 (i + 1) s), a pose husky_ur5e reaches.
v1::TrackRequest goal_request(int i) {
  v1::TrackRequest req;
  auto* g = req.mutable_goal();
  g->set_t(0.1 * (i + 1));
  g->mutable_goal()->mutable_position()->set_x(1.0);
  g->mutable_goal()->mutable_position()->set_z(0.8);
  g->mutable_goal()->mutable_orientation()->set_w(1.0);
  return req;
}

TEST(ServerLimits, DefaultsAreValidAndFinite) {
  const auto p = parse({});
  ASSERT_FALSE(p.exit) << p.message;
  EXPECT_GT(p.config.max_plan_seconds, 0.0);
  EXPECT_GT(p.config.max_track_seconds, p.config.max_plan_seconds);
  EXPECT_GT(p.config.max_connection_age_seconds, 0.0);
  EXPECT_GE(p.config.max_connection_age_grace_seconds, p.config.max_track_seconds)
      << "an aged connection must not cut a Track session before its own ceiling";
}

TEST(ServerLimits, BadLimitFlagsAreRefusedWithTheFlagNamed) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--max-plan-seconds", "-1"}, "--max-plan-seconds"},
      {{"--max-track-seconds", "nan"}, "--max-track-seconds"},
      {{"--keepalive-time-seconds", "0"}, "--keepalive-time-seconds"},
      {{"--keepalive-timeout-seconds", "0.5"}, "--keepalive-timeout-seconds"},
      {{"--max-connection-age-seconds", "1e9"}, "--max-connection-age-seconds"},
      {{"--max-streams-per-connection", "0"}, "--max-streams-per-connection"},
  };
  for (const auto& [args, flag] : cases) {
    const auto p = parse(args);
    EXPECT_TRUE(p.exit) << flag;
    EXPECT_NE(p.exit_code, 0) << flag;
    EXPECT_NE(p.message.find(flag), std::string::npos) << p.message;
  }
}

TEST(ServerLimits, LimitFlagsComeFromTheEnvironmentToo) {
  ::setenv("SLITHERS_MAX_PLAN_SECONDS", "12.5", 1);
  const auto p = parse({});
  ::unsetenv("SLITHERS_MAX_PLAN_SECONDS");
  ASSERT_FALSE(p.exit) << p.message;
  EXPECT_DOUBLE_EQ(p.config.max_plan_seconds, 12.5);
}

TEST(ServerLimits, PlanLongerThanTheCeilingEndsDeadlineExceededNamingTheFlag) {
  auto config = test_config();
  config.max_plan_seconds = 0.001;  // far below any plan of 50,000 steps
  config.max_path_length = 100'000;
  auto live = start_server(config);
  ASSERT_NE(live, nullptr);
  const auto outcome = run_plan(*live->stub, generated_request("husky_ur5e", "sine", 5000.0, 0.1));
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << outcome.status.error_message();
  EXPECT_NE(outcome.status.error_message().find("--max-plan-seconds"), std::string::npos)
      << outcome.status.error_message();
  EXPECT_LT(outcome.steps.size(), 50'000U);
  EXPECT_FALSE(outcome.summary.has_value());
  EXPECT_TRUE(live->server->wait_idle(std::chrono::seconds(10)));
}

TEST(ServerLimits, ClientDeadlineShorterThanTheCeilingIsTheClients) {
  auto config = test_config();
  config.max_path_length = 100'000;
  auto live = start_server(config);
  ASSERT_NE(live, nullptr);
  const auto outcome =
      run_plan(*live->stub, generated_request("husky_ur5e", "sine", 5000.0, 0.1), std::chrono::milliseconds(20));
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_EQ(outcome.status.error_message().find("--max-plan-seconds"), std::string::npos)
      << outcome.status.error_message();
  EXPECT_TRUE(live->server->wait_idle(std::chrono::seconds(10)));
}

TEST(ServerLimits, IdleTrackSessionPastTheCeilingIsEndedAndFreesItsSlot) {
  auto config = test_config();
  config.max_track_seconds = 1.0;
  config.max_concurrent_plans = 1;
  auto session = open_track(config);
  ASSERT_NE(session, nullptr);
  auto& live = session->live;
  auto& stream = session->stream;
  // Send nothing more: the server ends the session at its ceiling, long before our deadline.
  v1::TrackResponse resp;
  EXPECT_FALSE(stream->Read(&resp));
  const grpc::Status status = stream->Finish();
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << "the client's own deadline was 30 s";
  ASSERT_TRUE(live->server->wait_idle(std::chrono::seconds(10)));
  // The slot is free again: a plan runs.
  const auto outcome = run_plan(*live->stub, generated_request("husky_ur5e", "sine", 2.0, 0.1));
  EXPECT_TRUE(outcome.status.ok()) << outcome.status.error_message();
}

TEST(ServerLimits, TrackSessionQuietAfterGoalsIsCancelledAtTheCeiling) {
  auto config = test_config();
  config.max_track_seconds = 1.0;
  config.track_idle_timeout_seconds = 0.0;  // off: only the ceiling ends the session
  auto session = open_track(config);
  ASSERT_NE(session, nullptr);
  auto& live = session->live;
  auto& stream = session->stream;
  for (int i = 0; i < 2; ++i) {
    v1::TrackResponse resp;
    ASSERT_TRUE(stream->Write(goal_request(i)) && stream->Read(&resp)) << "goal " << i;
  }
  // Then nothing: the watchdog, not a reaction, ends the session at its ceiling (and logs how
  // many goals it had, counted by the reactions on gRPC's threads).
  v1::TrackResponse resp;
  EXPECT_FALSE(stream->Read(&resp));
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_TRUE(live->server->wait_idle(std::chrono::seconds(10)));
}

TEST(ServerLimits, TrackGoalAfterTheCeilingGetsDeadlineExceededNamingTheFlag) {
  auto config = test_config();
  config.max_track_seconds = 0.5;
  auto session = open_track(config);
  ASSERT_NE(session, nullptr);
  auto& stream = session->stream;
  // Goals keep the session busy past its ceiling; the first one read after it is refused.
  grpc::Status status;
  for (int i = 0; i < 100'000; ++i) {
    v1::TrackResponse resp;
    if (!stream->Write(goal_request(i)) || !stream->Read(&resp)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  stream->WritesDone();
  status = stream->Finish();
  ASSERT_FALSE(status.ok());
  if (status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
    EXPECT_NE(status.error_message().find("--max-track-seconds"), std::string::npos) << status.error_message();
  } else {
    // The watchdog got there first (it cancels a session between goals).
    EXPECT_EQ(status.error_code(), grpc::StatusCode::CANCELLED) << status.error_message();
  }
}

TEST(ServerLimits, OverloadIsRefusedAtOnceWithResourceExhausted) {
  auto config = test_config();
  config.max_concurrent_plans = 1;
  config.max_path_length = 100'000;
  auto live = start_server(config);
  ASSERT_NE(live, nullptr);
  // One long plan holds the only slot (its reader never reads, so it stays in progress).
  grpc::ClientContext hold;
  hold.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto reader = live->stub->Plan(&hold, generated_request("husky_ur5e", "sine", 5000.0, 0.1));
  v1::PlanResponse first;
  ASSERT_TRUE(reader->Read(&first));
  const auto refused = run_plan(*live->stub, generated_request("husky_ur5e", "sine", 2.0, 0.1));
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << refused.status.error_message();
  EXPECT_NE(refused.status.error_message().find("limit 1"), std::string::npos) << refused.status.error_message();
  hold.TryCancel();
  while (reader->Read(&first)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_TRUE(live->server->wait_idle(std::chrono::seconds(10)));
}

}  // namespace
}  // namespace slithers::testing
