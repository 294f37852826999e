// Cancellation, deadlines and graceful shutdown: the server stops solving promptly and reports
// its health through the standard service.
#include <gtest/gtest.h>

#include <cstdio>
#include <future>
#include <string>
#include <thread>

#include "service_test_support.hpp"
#include "slithers/convert/protocol.hpp"

namespace slithers::testing {
namespace {

using grpc::StatusCode;
using ServingStatus = grpc::health::v1::HealthCheckResponse;

constexpr double kLongDuration = 10000.0;  // 100k steps at dt 0.1: far more than a test runs
constexpr std::uint64_t kLongSteps = 100000;

/// The streaming tests run greedy (lookahead 1) and with a horizon (5): same flow control and
/// cancellation.
class ServiceStreaming : public ::testing::TestWithParam<int> {
 protected:
  v1::PlanRequest long_request() const {
    auto req = generated_request("husky_ur5e", "sine", kLongDuration);
    req.mutable_options()->set_lookahead(GetParam());
    return req;
  }
};

std::string lookahead_name(const ::testing::TestParamInfo<int>& p) {
  std::string name = "N";  // appended: "N" + to_string() trips g++ 12's -Wrestrict at -O3
  name += std::to_string(p.param);
  return name;
}

INSTANTIATE_TEST_SUITE_P(Lookahead, ServiceStreaming, ::testing::Values(1, 5), lookahead_name);

TEST_P(ServiceStreaming, CancellationMidStreamStopsTheServersWork) {
  auto live = start_server(test_config());
  ASSERT_NE(live, nullptr);
  grpc::ClientContext ctx;
  auto reader = live->stub->Plan(&ctx, long_request());
  v1::PlanResponse resp;
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(reader->Read(&resp));
    ASSERT_TRUE(resp.has_step());  // one step per message (max_steps_per_message unset)
    EXPECT_EQ(resp.step().horizon(), static_cast<std::uint32_t>(GetParam())) << "step " << resp.step().step();
  }
  ctx.TryCancel();
  while (reader->Read(&resp)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), StatusCode::CANCELLED);
  ASSERT_TRUE(live->server->wait_idle(std::chrono::seconds(60))) << "the plan is still running after cancel";
  const auto solved = live->server->steps_solved();
  EXPECT_GE(solved, 20u);
  EXPECT_LT(solved, kLongSteps);
  // Nothing more is solved once the call is gone.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(live->server->steps_solved(), solved);
}

TEST_P(ServiceStreaming, ClientThatStopsReadingDoesNotMakeTheServerSolveEverything) {
  auto live = start_server(test_config());
  ASSERT_NE(live, nullptr);
  // Without BDP probing the client's HTTP/2 window stays at its 64 KiB default, so what the server
  // may send ahead of the reader is its own queue plus that window (not megabytes of autotuning).
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  auto channel = grpc::CreateCustomChannel(live->address(), grpc::InsecureChannelCredentials(), args);
  auto stub = v1::PlannerService::NewStub(channel);
  grpc::ClientContext ctx;
  auto reader = stub->Plan(&ctx, long_request());
  v1::PlanResponse resp;
  ASSERT_TRUE(reader->Read(&resp));
  // Wait for the queue (256 steps) to fill, however slow the steps: a lookahead step under
  // ThreadSanitizer on a loaded machine can take longer than the 200 ms below (the first, the
  // start transient, did: the count stood at 1).
  const auto fill_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (live->server->steps_solved() < 256u && std::chrono::steady_clock::now() < fill_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Then for the solver to block on the full queue: the count stops growing well short of the
  // path (unchanged for 200 ms).
  std::uint64_t last = 0;
  int unchanged = 0;
  for (int i = 0; i < 1000 && unchanged < 10; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const auto now = live->server->steps_solved();
    unchanged = now == last && now > 0 ? unchanged + 1 : 0;
    last = now;
  }
  // The queue (256 steps) + a 64 KiB window of ~300 B steps (~220) + the step being solved.
  const auto held = live->server->steps_solved();
  EXPECT_LT(held, 2000u) << "the server did not stop solving for a reader that stopped reading";
  // It stopped because the queue was full, not because it was slow.
  EXPECT_GE(held, 256u) << "the server stopped before its queue of solved steps was full";
  std::printf("steps solved while the reader paused: %llu of %llu\n", static_cast<unsigned long long>(held),
              static_cast<unsigned long long>(kLongSteps));
  ctx.TryCancel();
  while (reader->Read(&resp)) {
  }
  (void)reader->Finish();
  EXPECT_TRUE(live->server->wait_idle(std::chrono::seconds(60)));
}

TEST(ServiceLifecycle, ShortDeadlineEndsWithDeadlineExceeded) {
  auto live = start_server(test_config());
  ASSERT_NE(live, nullptr);
  const auto got = run_plan(*live->stub, generated_request("husky_ur5e", "vertical_helix", kLongDuration),
                            std::chrono::milliseconds(200));
  EXPECT_EQ(got.status.error_code(), StatusCode::DEADLINE_EXCEEDED) << got.status.error_message();
  EXPECT_FALSE(got.summary.has_value());
  ASSERT_TRUE(live->server->wait_idle(std::chrono::seconds(60)));
  EXPECT_LT(live->server->steps_solved(), kLongSteps);
}

TEST(ServiceLifecycle, HealthAnswersCarryTheReplicaIdLikeEveryOtherCall) {
  auto live = start_server(test_config());
  ASSERT_NE(live, nullptr);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::health::v1::HealthCheckRequest req;
  grpc::health::v1::HealthCheckResponse resp;
  ASSERT_TRUE(live->health->Check(&ctx, req, &resp).ok());
  EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  const auto& md = ctx.GetServerInitialMetadata();
  ASSERT_EQ(md.count(convert::kReplicaMetadataKey), 1U);
  EXPECT_EQ(std::string(md.find(convert::kReplicaMetadataKey)->second.data(),
                        md.find(convert::kReplicaMetadataKey)->second.size()),
            "test-replica");
  // The planner's own calls carry it exactly once too (the interceptor leaves them alone).
  grpc::ClientContext list_ctx;
  v1::ListRobotsRequest list_req;
  v1::ListRobotsResponse list_resp;
  ASSERT_TRUE(live->stub->ListRobots(&list_ctx, list_req, &list_resp).ok());
  EXPECT_EQ(list_ctx.GetServerInitialMetadata().count(convert::kReplicaMetadataKey), 1U);
}

TEST(ServiceLifecycle, HealthServingThenNotServingDuringShutdown) {
  auto config = test_config();
  config.grace_seconds = 30.0;
  auto live = start_server(config);
  ASSERT_NE(live, nullptr);
  EXPECT_EQ(health_status(*live->health, ""), ServingStatus::SERVING);
  EXPECT_EQ(health_status(*live->health, "slithers.v1.PlannerService"), ServingStatus::SERVING);
  grpc::Status unknown;
  health_status(*live->health, "no.such.Service", &unknown);
  EXPECT_EQ(unknown.error_code(), StatusCode::NOT_FOUND);

  // An in-flight plan (its reader paused) keeps the server draining.
  grpc::ClientContext ctx;
  auto reader = live->stub->Plan(&ctx, generated_request("husky_ur5e", "sine", kLongDuration));
  v1::PlanResponse resp;
  ASSERT_TRUE(reader->Read(&resp));

  auto stopped = std::async(std::launch::async, [&] { live->server->shutdown(std::chrono::seconds(30)); });
  ServingStatus::ServingStatus seen = ServingStatus::SERVING;
  for (int i = 0; i < 500 && seen == ServingStatus::SERVING; ++i) {
    seen = health_status(*live->health, "");
    if (seen == ServingStatus::SERVING) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(seen, ServingStatus::NOT_SERVING);
  EXPECT_EQ(health_status(*live->health, "slithers.v1.PlannerService"), ServingStatus::NOT_SERVING);
  // New calls are refused while draining.
  const auto refused = run_plan(*live->stub, generated_request("husky_ur5e", "sine", 1.0));
  EXPECT_EQ(refused.status.error_code(), StatusCode::UNAVAILABLE) << refused.status.error_message();
  {
    grpc::ClientContext c2;
    v1::ListRobotsResponse r2;
    EXPECT_EQ(live->stub->ListRobots(&c2, v1::ListRobotsRequest{}, &r2).error_code(), StatusCode::UNAVAILABLE);
  }
  // The in-flight plan is still served; it ends when its client cancels, and shutdown completes.
  EXPECT_TRUE(reader->Read(&resp));
  EXPECT_EQ(stopped.wait_for(std::chrono::milliseconds(0)), std::future_status::timeout);
  ctx.TryCancel();
  while (reader->Read(&resp)) {
  }
  (void)reader->Finish();
  stopped.get();
  EXPECT_TRUE(live->server->shutting_down());
}

TEST(ServiceLifecycle, GraceOverStopsInFlightPlansWithUnavailable) {
  auto live = start_server(test_config());
  ASSERT_NE(live, nullptr);
  PlanOutcome got;
  std::promise<void> first;
  auto client = std::async(std::launch::async, [&] {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    auto reader = live->stub->Plan(&ctx, generated_request("husky_ur5e", "sine", kLongDuration));
    v1::PlanResponse resp;
    bool signalled = false;
    while (reader->Read(&resp)) {
      if (!signalled) first.set_value();
      signalled = true;
      ++got.messages;
    }
    if (!signalled) first.set_value();
    got.status = reader->Finish();
  });
  first.get_future().wait();
  live->server->shutdown(std::chrono::milliseconds(100));
  client.get();
  EXPECT_EQ(got.status.error_code(), StatusCode::UNAVAILABLE) << got.status.error_message();
  EXPECT_LT(live->server->steps_solved(), kLongSteps);
}

}  // namespace
}  // namespace slithers::testing
