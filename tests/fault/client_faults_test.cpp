// Clients that misbehave, against a real server in this process (so that its active call count
// and steps solved can be watched): killed mid-stream, channel destroyed mid-stream, cancelled,
// garbage on the socket, and readers that stop reading. After each, the server's calls drain to
// zero and it still serves a plan that is bit-identical to the in-process planner's.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <random>
#include <thread>

#include "fault_support.hpp"
#include "service_test_support.hpp"

namespace slithers::fault {
namespace {

namespace v1 = ::slithers::v1;
using testing::core_plan;
using testing::generated_request;
using testing::run_plan;
using testing::start_server;
using testing::steps_identical;
using testing::test_config;
using Clock = std::chrono::steady_clock;


/// The server is idle and still plans correctly (compared bit for bit with the core planner).
::testing::AssertionResult serves_a_correct_plan(testing::LiveServer& live) {
  if (!live.server->wait_idle(std::chrono::seconds(20))) {
    return ::testing::AssertionFailure() << "server not idle after 20 s: " << live.server->active_calls()
                                         << " calls still in progress";
  }
  const auto out = run_plan(*live.stub, generated_request("husky_ur5e", "sine", 5.0, 0.1));
  if (!out.status.ok()) return ::testing::AssertionFailure() << "follow-up plan failed: " << out.status.error_message();
  if (!out.summary) return ::testing::AssertionFailure() << "follow-up plan without summary";
  auto same = steps_identical(out.steps, core_plan("husky_ur5e", "sine", 5.0, 0.1));
  if (!same) return same;
  if (live.server->active_calls() != 0) {
    // The follow-up call itself may take a moment to be released after its status was sent.
    if (!live.server->wait_idle(std::chrono::seconds(10))) {
      return ::testing::AssertionFailure() << live.server->active_calls() << " calls in progress after the plan";
    }
  }
  return ::testing::AssertionSuccess();
}

/// A channel of its own (its own connection), BDP probing off so that flow-control windows stay at
/// their initial size.
std::shared_ptr<grpc::Channel> own_channel(const testing::LiveServer& live, int id) {
  grpc::ChannelArguments args;
  args.SetInt("slithers.fault.client", id);
  args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  args.SetMaxReceiveMessageSize(64 * 1024 * 1024);
  return grpc::CreateCustomChannel(live.address(), grpc::InsecureChannelCredentials(), args);
}

/// A Plan of `steps` steps (dt 0.1) of the vertical helix.
v1::PlanRequest long_request(int steps) { return generated_request("husky_ur5e", "vertical_helix", steps * 0.1, 0.1); }

TEST(ClientFaults, KilledClientProcessFreesItsCalls) {
  auto live = start_server(test_config());
  ASSERT_NE(live, nullptr);
  ScratchDir logs;
  // slithers-load with 4 clients streaming 50000-step plans, killed with SIGKILL mid-stream.
  auto client = Process::start({SLITHERS_LOAD_BIN, "--target", live->address(), "--clients", "4", "--duration", "60",
                                "--warmup", "0", "--path-seconds", "5000", "--progress", "0"},
                               logs.file("load.out"), logs.file("load.err"));
  ASSERT_TRUE(eventually([&] { return live->server->active_calls() == 4; }, std::chrono::seconds(30)))
      << "active calls: " << live->server->active_calls();
  const auto before = live->server->steps_solved();
  ASSERT_TRUE(eventually([&] { return live->server->steps_solved() > before + 100; }, std::chrono::seconds(30)));
  EXPECT_EQ(client.stop(SIGKILL), 128 + SIGKILL);
  EXPECT_TRUE(live->server->wait_idle(std::chrono::seconds(20))) << live->server->active_calls() << " calls left";
  EXPECT_EQ(live->server->active_calls(), 0);
  // The killed calls stopped solving (well before their 50000 steps each).
  const auto after_idle = live->server->steps_solved();
  EXPECT_LT(after_idle, 4u * 50000u);
  EXPECT_TRUE(serves_a_correct_plan(*live));
}

TEST(ClientFaults, ChannelDestroyedMidStreamFreesTheCall) {
  auto live = start_server(test_config());
  ASSERT_NE(live, nullptr);
  for (int round = 0; round < 3; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    {
      auto channel = own_channel(*live, round);
      auto stub = v1::PlannerService::NewStub(channel);
      auto ctx = std::make_unique<grpc::ClientContext>();
      auto reader = stub->Plan(ctx.get(), long_request(10000));
      v1::PlanResponse resp;
      for (int i = 0; i < 5; ++i) ASSERT_TRUE(reader->Read(&resp));
      ASSERT_EQ(live->server->active_calls(), 1);
      // Gone without Finish(): the reader, the context (which cancels the call) and the channel.
      reader.reset();
      ctx.reset();
      stub.reset();
      channel.reset();
    }
    EXPECT_TRUE(live->server->wait_idle(std::chrono::seconds(20))) << live->server->active_calls() << " calls left";
  }
  EXPECT_LT(live->server->steps_solved(), 3u * 10000u);
  EXPECT_TRUE(serves_a_correct_plan(*live));
}

TEST(ClientFaults, CancelMidStreamStopsTheSolver) {
  auto live = start_server(test_config());
  ASSERT_NE(live, nullptr);
  auto channel = own_channel(*live, 1);
  auto stub = v1::PlannerService::NewStub(channel);
  grpc::ClientContext ctx;
  auto reader = stub->Plan(&ctx, long_request(50000));
  v1::PlanResponse resp;
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(reader->Read(&resp));
  ctx.TryCancel();
  while (reader->Read(&resp)) {
  }
  const auto status = reader->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::CANCELLED) << status.error_message();
  ASSERT_TRUE(live->server->wait_idle(std::chrono::seconds(20))) << live->server->active_calls() << " calls left";
  // Idle means the solver stopped: the count no longer moves.
  const auto stopped = live->server->steps_solved();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(live->server->steps_solved(), stopped);
  EXPECT_LT(stopped, 50000u);
  EXPECT_TRUE(serves_a_correct_plan(*live));
}

TEST(ClientFaults, GarbageOnTheSocketIsDroppedAndOthersAreServed) {
  auto live = start_server(test_config());
  ASSERT_NE(live, nullptr);
  const int port = live->server->port();
  std::mt19937 rng{20240607};
  SCOPED_TRACE("seed 20240607");

  // 1. Random bytes: the server closes the connection (not a valid HTTP/2 preface).
  {
    RawConnection c(port);
    std::string junk(64 * 1024, '\0');
    for (auto& ch : junk) ch = static_cast<char>(rng() & 0xff);
    c.send(junk);  // may fail half way once the server closed
    EXPECT_TRUE(c.drain(std::chrono::seconds(10)).closed) << "random bytes: connection still open after 10 s";
  }
  // 2. An HTTP/1.1 request: refused and closed.
  {
    RawConnection c(port);
    ASSERT_TRUE(c.send("GET /slithers.v1.PlannerService/ListRobots HTTP/1.1\r\nHost: localhost\r\n"
                       "Connection: keep-alive\r\n\r\n"));
    EXPECT_TRUE(c.drain(std::chrono::seconds(10)).closed) << "HTTP/1.1: connection still open after 10 s";
  }
  // 3. A valid preface, then a frame header announcing 16 MiB of a bogus frame type, then junk.
  {
    RawConnection c(port);
    std::string bytes = "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n";
    bytes += std::string("\x00\x00\x00\x04\x00\x00\x00\x00\x00", 9);  // empty SETTINGS
    bytes += std::string("\xff\xff\xff\x01\x05\x00\x00\x00\x01", 9);  // HEADERS, 16 MiB length
    for (int i = 0; i < 4096; ++i) bytes += static_cast<char>(rng() & 0xff);
    c.send(bytes);
    EXPECT_TRUE(c.drain(std::chrono::seconds(10)).closed) << "bad frame: connection still open after 10 s";
  }
  // 4. A truncated preface and then nothing, and a connection that sends nothing at all: both stay
  // open (idle) while other clients are served.
  RawConnection truncated(port);
  ASSERT_TRUE(truncated.send("PRI * HTTP/2.0\r\n"));
  RawConnection silent(port);
  EXPECT_TRUE(serves_a_correct_plan(*live));
  // Many at once.
  std::vector<std::unique_ptr<RawConnection>> crowd;
  for (int i = 0; i < 50; ++i) {
    crowd.push_back(std::make_unique<RawConnection>(port));
    crowd.back()->send(i % 2 == 0 ? std::string("PRI * HTTP/2.0\r\n\r\nSM\r\n") : std::string(1000, 'x'));
  }
  EXPECT_TRUE(serves_a_correct_plan(*live));
  crowd.clear();
  EXPECT_EQ(live->server->active_calls(), 0);
  EXPECT_TRUE(serves_a_correct_plan(*live));
}

TEST(ClientFaults, ReadersThatStopReadingHoldBoundedWorkAndMemory) {
  auto live = start_server(test_config());
  ASSERT_NE(live, nullptr);
  constexpr int kReaders = 4;
  constexpr int kSteps = 50000;
  // Per call: the plan queue (256 steps) plus what fits in the HTTP/2 flow-control windows and
  // the transport's buffers (~64 KiB at ~300 bytes a step, BDP off): well under 3000.
  constexpr std::uint64_t kBoundPerCall = 3000;
  const long rss_before = rss_kib(::getpid()).value_or(0);
  const auto solved_before = live->server->steps_solved();

  struct Stalled {
    std::shared_ptr<grpc::Channel> channel;
    std::unique_ptr<v1::PlannerService::Stub> stub;
    grpc::ClientContext ctx;
    std::unique_ptr<grpc::ClientReader<v1::PlanResponse>> reader;
  };
  std::vector<std::unique_ptr<Stalled>> stalled;
  for (int i = 0; i < kReaders; ++i) {
    auto s = std::make_unique<Stalled>();
    s->channel = own_channel(*live, 100 + i);
    s->stub = v1::PlannerService::NewStub(s->channel);
    s->reader = s->stub->Plan(&s->ctx, long_request(kSteps));
    v1::PlanResponse first;
    ASSERT_TRUE(s->reader->Read(&first));  // started; never read again
    stalled.push_back(std::move(s));
  }
  // Wait until the work stops growing: unchanged for 1 s (or give up after 60 s).
  std::uint64_t last = live->server->steps_solved();
  auto last_change = Clock::now();
  const auto give_up = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() - last_change < std::chrono::seconds(1) && Clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto now = live->server->steps_solved();
    if (now != last) {
      last = now;
      last_change = Clock::now();
    }
  }
  const auto held = last - solved_before;
  EXPECT_LT(held, kReaders * kBoundPerCall) << "steps solved for readers that stopped reading";
  EXPECT_EQ(live->server->active_calls(), kReaders);
  // Memory (server and these clients, one process): 4 x 50000 queued steps (several hundred bytes
  // each) are not held. The margin covers the solver threads, gRPC's buffers and allocator arenas.
  const long rss_stalled = rss_kib(::getpid()).value_or(0);
  EXPECT_LT(rss_stalled - rss_before, 64 * 1024) << "RSS grew from " << rss_before << " KiB to " << rss_stalled
                                                 << " KiB";

  // Others are still served, correctly, while the stalled calls hold their slots.
  EXPECT_TRUE([&]() -> ::testing::AssertionResult {
    const auto out = run_plan(*live->stub, generated_request("husky_ur5e", "sine", 5.0, 0.1));
    if (!out.status.ok()) return ::testing::AssertionFailure() << out.status.error_message();
    return steps_identical(out.steps, core_plan("husky_ur5e", "sine", 5.0, 0.1));
  }());
  std::printf("stalled readers: %llu steps solved for %d calls (bound %llu), RSS %ld -> %ld KiB\n",
              static_cast<unsigned long long>(held), kReaders,
              static_cast<unsigned long long>(kReaders * kBoundPerCall), rss_before, rss_stalled);

  for (auto& s : stalled) s->ctx.TryCancel();
  for (auto& s : stalled) {
    v1::PlanResponse r;
    while (s->reader->Read(&r)) {
    }
    EXPECT_EQ(s->reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  stalled.clear();
  EXPECT_TRUE(serves_a_correct_plan(*live));
}

TEST(ServerLimits, BackToBackCallsAtTheLimitAreNotRefused) {
  // As many clients as --max-concurrent-plans, each calling Plan again as soon as its previous
  // call returned OK: at no time are more than the limit in progress from the clients' side, so
  // none may be refused with RESOURCE_EXHAUSTED.
  constexpr int kClients = 4;
  constexpr int kCallsEach = 40;
  auto config = test_config();
  config.max_concurrent_plans = kClients;
  auto live = start_server(config);
  ASSERT_NE(live, nullptr);
  std::atomic<int> ok{0}, refused{0}, other{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < kClients; ++i) {
    threads.emplace_back([&, i] {
      auto channel = own_channel(*live, 200 + i);
      auto stub = v1::PlannerService::NewStub(channel);
      for (int k = 0; k < kCallsEach; ++k) {
        const auto out = run_plan(*stub, generated_request("husky_ur5e", "sine", 1.0, 0.1));
        if (out.status.ok()) {
          ++ok;
        } else if (out.status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
          ++refused;
        } else {
          ++other;
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(other.load(), 0);
  EXPECT_TRUE(live->server->wait_idle(std::chrono::seconds(20)));
  EXPECT_EQ(refused.load(), 0) << "of " << kClients * kCallsEach << " back-to-back calls at --max-concurrent-plans "
                                << kClients;
  EXPECT_EQ(ok.load(), kClients * kCallsEach);
}

}  // namespace
}  // namespace slithers::fault
