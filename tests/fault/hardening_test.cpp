// Issue 15 ("Hardening, round two"), each finding against a real slithers-server subprocess on
// 127.0.0.1: a deeply nested URDF, a fatal signal, client strings in the log, Track streams that
// never start, stalled 100 000-pose plans and the memory they hold, model caps, and a second
// server on a port in use.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <sstream>
#include <thread>

#include "fault_support.hpp"
#include "service_test_support.hpp"
#include "slithers/convert/convert.hpp"
#include "slithers/server/config.hpp"
#include "slithers/server/logging.hpp"
#include "slithers/v1/planner.grpc.pb.h"

namespace slithers::fault {
namespace {

namespace v1 = ::slithers::v1;
using Clock = std::chrono::steady_clock;
using testing::generated_request;
using testing::run_plan;

std::unique_ptr<v1::PlannerService::Stub> stub_for(const Server& s) {
  return v1::PlannerService::NewStub(grpc::CreateChannel(s.address(), grpc::InsecureChannelCredentials()));
}


grpc::Status list_robots(v1::PlannerService::Stub& stub) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  v1::ListRobotsResponse resp;
  return stub.ListRobots(&ctx, v1::ListRobotsRequest(), &resp);
}

grpc::Status put_urdf(v1::PlannerService::Stub& stub, const std::string& text) {
  v1::PutRobotRequest req;
  req.mutable_urdf()->set_text(text);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  v1::PutRobotResponse resp;
  return stub.PutRobot(&ctx, req, &resp);
}

grpc::Status put_model(v1::PlannerService::Stub& stub, const model::RobotModel& m) {
  v1::PutRobotRequest req;
  *req.mutable_model() = convert::to_proto(m);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  v1::PutRobotResponse resp;
  return stub.PutRobot(&ctx, req, &resp);
}

grpc::Status get_robot(v1::PlannerService::Stub& stub, const std::string& name) {
  v1::GetRobotRequest req;
  req.set_name(name);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  v1::GetRobotResponse resp;
  return stub.GetRobot(&ctx, req, &resp);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// ----- 1. URDF nesting, fatal signals -----

TEST(Hardening, DeepAttributeNestingIsInvalidArgumentAndTheServerKeepsServing) {
  ScratchDir dir;
  auto server = Server::start(dir.path());
  auto stub = stub_for(server);
  for (const int n : {50000, 100000, 200000}) {
    std::string xml = R"(<robot name="n">)";
    for (int i = 0; i < n; ++i) xml += R"(<a x="/>">)";
    for (int i = 0; i < n; ++i) xml += "</a>";
    xml += "</robot>";
    const auto s = put_urdf(*stub, xml);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << n << " levels: " << s.error_message();
    EXPECT_NE(s.error_message().find("nested more than 1000 deep"), std::string::npos) << s.error_message();
    ASSERT_FALSE(server.exited()) << n << " levels killed the server:\n" << server.log();
    EXPECT_TRUE(list_robots(*stub).ok()) << n << " levels";
  }
}

TEST(Hardening, FatalSignalWritesItsNameAndABacktraceBeforeTheProcessDies) {
  ScratchDir dir;
  auto server = Server::start(dir.path());
  ASSERT_TRUE(list_robots(*stub_for(server)).ok());
  ASSERT_EQ(::kill(server.pid(), SIGSEGV), 0);
  EXPECT_TRUE(eventually([&] { return server.exited(); }, std::chrono::seconds(30)));
  EXPECT_EQ(server.stop(0), 128 + SIGSEGV) << "the process must still die of the signal";
  const std::string log = server.log();
  EXPECT_NE(log.find("fatal signal SIGSEGV (11)"), std::string::npos) << log;
  EXPECT_NE(log.find("backtrace:"), std::string::npos) << log;
  EXPECT_NE(log.find("end of backtrace"), std::string::npos) << log;
  // backtrace_symbols_fd: one "object(symbol+offset) [address]" line a frame.
  const auto frames = lines_of(log.substr(log.find("backtrace:")));
  const auto with_address = std::count_if(frames.begin(), frames.end(),
                                          [](const std::string& l) { return l.find("[0x") != std::string::npos; });
  EXPECT_GE(with_address, 2) << log;
}

// ----- 2. Client strings in the log -----

TEST(Hardening, ANewlineInANameCannotForgeALogLine) {
  ScratchDir dir;
  auto server = Server::start(dir.path(), {"--log-level", "info"});
  auto stub = stub_for(server);
  // (Bytes of invalid UTF-8 cannot reach the server in a string field: protobuf refuses the message.)
  const std::string forged = "x\n2026-01-01T00:00:00.000+0000 critical [1] FORGED line\r\x1b[31m\xE2\x80\xA8";
  EXPECT_FALSE(get_robot(*stub, forged).ok());
  auto plan = generated_request("husky_ur5e", "sine", 1.0, 0.1);
  plan.set_robot_name(forged);
  plan.set_request_id(forged);
  EXPECT_FALSE(run_plan(*stub, plan).status.ok());
  ASSERT_TRUE(list_robots(*stub).ok());
  const std::string log = server.log();
  for (const auto& line : lines_of(log)) {
    EXPECT_NE(line.rfind("2026-01-01T00:00:00.000+0000 critical", 0), 0u) << "a forged line: " << line;
    if (line.find("FORGED") != std::string::npos) {
      EXPECT_NE(line.find("\\x0A2026-01-01T00:00:00.000+0000 critical [1] FORGED"), std::string::npos) << line;
    }
    EXPECT_EQ(line.find('\x1b'), std::string::npos) << line;
    EXPECT_EQ(line.find('\r'), std::string::npos) << line;
  }
  EXPECT_NE(log.find(R"(GetRobot peer=)"), std::string::npos) << log;
  EXPECT_NE(log.find(R"(robot=x\x0A2026-01-01T00:00:00.000+0000 critical [1] FORGED line\x0D\x1B[31m\u{2028})"),
            std::string::npos)
      << log;
}

TEST(Hardening, AHugeNameLeavesOneBoundedLogLine) {
  ScratchDir dir;
  auto server = Server::start(dir.path(), {"--log-level", "info", "--max-message-bytes", "8388608"});
  auto stub = stub_for(server);
  ASSERT_TRUE(list_robots(*stub).ok());
  const std::size_t before = server.log().size();
  const std::string huge(4u << 20, 'N');
  EXPECT_EQ(get_robot(*stub, huge).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  ASSERT_TRUE(list_robots(*stub).ok());
  const std::string added = server.log().substr(before);
  const auto lines = lines_of(added);
  int get_lines = 0;
  for (const auto& l : lines) {
    if (l.find("GetRobot") == std::string::npos) continue;
    ++get_lines;
    EXPECT_LT(l.size(), 1024u) << l.substr(0, 2000);
    EXPECT_NE(l.find("...(truncated, 4194304 bytes)"), std::string::npos) << l.substr(0, 2000);
  }
  EXPECT_EQ(get_lines, 1) << added.substr(0, 4000);
  EXPECT_LT(added.size(), 4096u) << "the log grew by " << added.size() << " bytes";
}

TEST(Hardening, CallsRefusedByAuthLogTheRefusalNotThePayload) {
  ScratchDir dir;
  const std::string tokens = dir.file("tokens");
  {
    std::FILE* f = std::fopen(tokens.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("s3cr3t-token-for-the-test write\n", f);
    std::fclose(f);
    ::chmod(tokens.c_str(), 0600);
  }
  auto server = Server::start(dir.path(), {"--log-level", "info", "--auth-token-file", tokens, "--auth-scope", "all"});
  auto stub = stub_for(server);
  const std::size_t before = server.log().size();
  for (int i = 0; i < 5; ++i) {
    auto plan = generated_request(std::string(1u << 20, 'R'), "sine", 1.0, 0.1);
    plan.set_request_id("id-" + std::string(100, 'I'));
    EXPECT_EQ(run_plan(*stub, plan).status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  const std::string added = server.log().substr(before);
  EXPECT_LT(added.size(), 5u * 1024) << "5 refused 1 MiB plans wrote " << added.size() << " bytes";
  EXPECT_EQ(added.find("RRRR"), std::string::npos) << added.substr(0, 2000);
  EXPECT_EQ(added.find("id-III"), std::string::npos) << added.substr(0, 2000);
  EXPECT_NE(added.find("UNAUTHENTICATED"), std::string::npos) << added;
}

TEST(Hardening, JsonLogFormatWritesOneEscapedObjectALine) {
  ScratchDir dir;
  auto server = Server::start(dir.path(), {"--log-level", "info", "--log-format", "json"});
  auto stub = stub_for(server);
  EXPECT_FALSE(get_robot(*stub, "bad\n\"name\"\\").ok());
  ASSERT_TRUE(list_robots(*stub).ok());
  ASSERT_EQ(server.stop(SIGTERM), 0);
  std::string out = server.log();
  const auto lines = lines_of(out);
  int objects = 0;
  for (const auto& l : lines) {
    if (l.rfind("listening on port ", 0) == 0) continue;  // the port line for scripts (stdout)
    ++objects;
    EXPECT_EQ(l.rfind(R"({"time":")", 0), 0u) << l;
    EXPECT_NE(l.find(R"(","level":")"), std::string::npos) << l;
    EXPECT_NE(l.find(R"(,"msg":")"), std::string::npos) << l;
    EXPECT_EQ(l.back(), '}') << l;
  }
  EXPECT_GE(objects, 3) << out;
  // The name: escaped for the log line (\x0A, \\), then for JSON (\" and \\).
  EXPECT_NE(out.find(R"(robot=bad\\x0A\"name\"\\\\)"), std::string::npos) << out;
}

// ----- 3. Exhaustion -----

TEST(Hardening, SilentTrackStreamsAreEndedAfterTheStartTimeoutAndPlansGetThrough) {
  ScratchDir dir;
  constexpr int kSlots = 64;
  // The start timeout leaves a loaded machine time to admit all the silent streams before the
  // first Plan probe: a probe admitted while they still arrive would take the slot one of them
  // needs (that stream would be refused, not ended by the timeout).
  constexpr int kStartTimeoutSeconds = 6;
  auto server = Server::start(dir.path(), {"--log-level", "info", "--track-start-timeout-seconds",
                                           std::to_string(kStartTimeoutSeconds), "--max-concurrent-plans",
                                           std::to_string(kSlots)});
  struct Silent {
    grpc::ClientContext ctx;
    std::unique_ptr<grpc::ClientReaderWriter<v1::TrackRequest, v1::TrackResponse>> stream;
  };
  auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::PlannerService::NewStub(channel);
  std::vector<std::unique_ptr<Silent>> silent;
  for (int i = 0; i < kSlots; ++i) {
    auto s = std::make_unique<Silent>();
    // The deadline only keeps a server that never ends them from hanging the test (it then
    // fails DEADLINE_EXCEEDED instead of CANCELLED below).
    s->ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    s->stream = stub->Track(&s->ctx);  // sends its headers, never a message
    silent.push_back(std::move(s));
  }
  // Once the server has them all they hold every slot: a Plan is refused ...
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const auto plan = generated_request("husky_ur5e", "sine", 1.0, 0.1);
  grpc::Status refused;
  EXPECT_TRUE(eventually(
      [&] {
        refused = run_plan(*stub, plan).status;
        return refused.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED;
      },
      std::chrono::seconds(kStartTimeoutSeconds - 3)))
      << refused.error_message();
  // ... until the start timeout ends them.
  for (auto& s : silent) {
    v1::TrackResponse r;
    EXPECT_FALSE(s->stream->Read(&r));
    EXPECT_EQ(s->stream->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  EXPECT_TRUE(eventually([&] { return run_plan(*stub, plan).status.ok(); }, std::chrono::seconds(30)));
  EXPECT_NE(server.log().find("no TrackStart within " + std::to_string(kStartTimeoutSeconds) +
                              " s of opening the session (--track-start-timeout-seconds)"),
            std::string::npos)
      << server.log();
}

TEST(Hardening, AStartedTrackSessionWithoutGoalsIsEndedAfterTheIdleTimeout) {
  ScratchDir dir;
  auto server = Server::start(dir.path(), {"--log-level", "info", "--track-start-timeout-seconds", "2",
                                           "--track-idle-timeout-seconds", "2"});
  auto stub = stub_for(server);
  grpc::ClientContext ctx;
  auto stream = stub->Track(&ctx);
  v1::TrackRequest start;
  start.mutable_start()->set_robot_name("husky_ur5e");
  ASSERT_TRUE(stream->Write(start));
  v1::TrackRequest goal;
  goal.mutable_goal()->set_t(0.0);
  auto* pose = goal.mutable_goal()->mutable_goal();
  pose->mutable_position()->set_x(0.5);
  pose->mutable_position()->set_z(0.8);
  pose->mutable_orientation()->set_w(1.0);
  ASSERT_TRUE(stream->Write(goal));
  v1::TrackResponse r;
  ASSERT_TRUE(stream->Read(&r)) << "the first goal is answered";
  EXPECT_FALSE(stream->Read(&r));  // then nothing is sent: the session is ended
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_NE(server.log().find("no goal for 2 s (--track-idle-timeout-seconds)"), std::string::npos) << server.log();
}

/// 100 000 explicit poses along a slow circle in front of the robot.
v1::PlanRequest explicit_request(int poses) {
  v1::PlanRequest req;
  req.set_robot_name("husky_ur5e");
  auto* path = req.mutable_path()->mutable_poses();
  for (int i = 0; i < poses; ++i) {
    auto* p = path->add_poses();
    const double t = 0.1 * i;
    p->set_t(t);
    p->mutable_pose()->mutable_position()->set_x(0.6 + 0.1 * std::cos(0.01 * t));
    p->mutable_pose()->mutable_position()->set_y(0.1 * std::sin(0.01 * t));
    p->mutable_pose()->mutable_position()->set_z(0.8);
    p->mutable_pose()->mutable_orientation()->set_w(1.0);
  }
  return req;
}

/// Median of 5 readings of VmRSS (KiB), 100 ms apart.
long rss_median(pid_t pid) {
  std::vector<long> v;
  for (int i = 0; i < 5; ++i) {
    v.push_back(rss_kib(pid).value_or(0));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::sort(v.begin(), v.end());
  return v[2];
}

TEST(Hardening, StalledLongPlansStayWithinTheMemoryBudgetAndMemoryIsReturned) {
  ScratchDir dir;
  constexpr long kBudgetMiB = 512;  // the default --max-inflight-bytes
  auto server = Server::start(dir.path(), {"--max-inflight-bytes", std::to_string(kBudgetMiB << 20)});
  auto stub = stub_for(server);
  const auto request = explicit_request(100000);
  ASSERT_TRUE(run_plan(*stub, generated_request("husky_ur5e", "sine", 5.0, 0.1)).status.ok());  // warm
  const long rss_start = rss_median(server.pid());

  struct Stalled {
    std::shared_ptr<grpc::Channel> channel;
    std::unique_ptr<v1::PlannerService::Stub> stub;
    grpc::ClientContext ctx;
    std::unique_ptr<grpc::ClientReader<v1::PlanResponse>> reader;
  };
  std::vector<std::unique_ptr<Stalled>> stalled;
  for (int i = 0; i < 16; ++i) {
    auto s = std::make_unique<Stalled>();
    grpc::ChannelArguments args;
    args.SetInt("slithers.hardening.client", i);
    args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
    s->channel = grpc::CreateCustomChannel(server.address(), grpc::InsecureChannelCredentials(), args);
    s->stub = v1::PlannerService::NewStub(s->channel);
    s->reader = s->stub->Plan(&s->ctx, request);
    v1::PlanResponse first;
    ASSERT_TRUE(s->reader->Read(&first)) << "plan " << i << ": " << s->reader->Finish().error_message();
    stalled.push_back(std::move(s));
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the solvers fill their queues and stop
  const long rss_stalled = rss_median(server.pid());
  EXPECT_LT(rss_stalled - rss_start, kBudgetMiB * 1024)
      << "16 stalled plans: RSS " << rss_start << " -> " << rss_stalled << " KiB";

  for (auto& s : stalled) s->ctx.TryCancel();
  for (auto& s : stalled) {
    v1::PlanResponse r;
    while (s->reader->Read(&r)) {
    }
    EXPECT_EQ(s->reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  stalled.clear();
  ASSERT_TRUE(run_plan(*stub, generated_request("husky_ur5e", "sine", 5.0, 0.1)).status.ok());
  long rss_end = 0;
  const bool returned = eventually(
      [&] {
        rss_end = rss_median(server.pid());
        return rss_end - rss_start < 50 * 1024;
      },
      std::chrono::seconds(20));
  EXPECT_TRUE(returned) << "RSS " << rss_start << " KiB at start, " << rss_end << " KiB after the cancelled plans";
  std::printf("16 stalled 100000-pose plans: server RSS %ld KiB at start, %ld stalled, %ld after cancel\n", rss_start,
              rss_stalled, rss_end);
}

TEST(Hardening, APlanBeyondTheMemoryBudgetIsRefused) {
  ScratchDir dir;
  auto server = Server::start(dir.path(), {"--max-inflight-bytes", std::to_string(4u << 20)});
  auto stub = stub_for(server);
  const auto out = run_plan(*stub, explicit_request(100000));
  EXPECT_EQ(out.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << out.status.error_message();
  EXPECT_NE(out.status.error_message().find("--max-inflight-bytes"), std::string::npos) << out.status.error_message();
  EXPECT_TRUE(run_plan(*stub, generated_request("husky_ur5e", "sine", 5.0, 0.1)).status.ok()) << "a short one fits";
}

TEST(Hardening, ModelSizeCountAndRepositoryCapsRefuseWithResourceExhausted) {
  ScratchDir dir;
  auto server = Server::start(dir.path(), {"--model-dir", dir.file("models"), "--max-model-bytes", "65536",
                                           "--max-models", "3", "--max-repository-bytes", "100000"});
  auto stub = stub_for(server);
  auto big = variant("big", 1);
  big.description = std::string(70000, 'd');
  const auto too_big = put_model(*stub, big);
  EXPECT_EQ(too_big.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << too_big.error_message();
  EXPECT_NE(too_big.error_message().find("--max-model-bytes"), std::string::npos) << too_big.error_message();
  // Count: three fit, a fourth does not; replacing one is no new model.
  for (const char* n : {"m1", "m2", "m3"}) EXPECT_TRUE(put_model(*stub, variant(n, 1)).ok()) << n;
  const auto fourth = put_model(*stub, variant("m4", 1));
  EXPECT_EQ(fourth.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << fourth.error_message();
  EXPECT_NE(fourth.error_message().find("--max-models"), std::string::npos) << fourth.error_message();
  EXPECT_TRUE(put_model(*stub, variant("m1", 2)).ok());
  // Repository bytes: two 40 kB models fill most of the 100 kB.
  auto half = variant("m2", 3);
  half.description = std::string(40000, 'h');
  EXPECT_TRUE(put_model(*stub, half).ok());
  half.name = "m3";
  const auto full = put_model(*stub, half);
  EXPECT_TRUE(full.ok()) << full.error_message();
  half.name = "m1";
  const auto over = put_model(*stub, half);
  EXPECT_EQ(over.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << over.error_message();
  EXPECT_NE(over.error_message().find("--max-repository-bytes"), std::string::npos) << over.error_message();
  EXPECT_EQ(list_dir(dir.file("models")).size(), 3u);
}

TEST(Hardening, ASecondServerOnAPortInUseExitsNonZeroNamingThePort) {
  ScratchDir dir;
  auto first = Server::start(dir.path());
  const std::string port = std::to_string(first.port());
  const auto second = run({SLITHERS_SERVER_BIN, "--listen", "127.0.0.1:" + port, "--log-level", "warn"},
                          std::chrono::seconds(30));
  EXPECT_NE(second.exit_code, 0) << second.output;
  EXPECT_NE(second.exit_code, 128 + SIGKILL) << "still running after 30 s: " << second.output;
  EXPECT_NE(second.output.find("(port " + port + ")"), std::string::npos) << second.output;
  EXPECT_TRUE(list_robots(*stub_for(first)).ok()) << "the first server still answers";
}

TEST(Hardening, AFailedTlsHandshakeIsLoggedThroughTheServersLogger) {
  // gRPC 1.51 does not give the peer address of a failed handshake to the application (its own
  // lines about it carry none, deploy/README.md "Limits"): the closest the server can do is to
  // log gRPC's line in its own format, escaped, as a warning that says the address is missing.
  ScratchDir dir;
  const auto cert = run({"openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj",
                         "/CN=localhost", "-addext", "subjectAltName=IP:127.0.0.1", "-keyout", dir.file("key.pem"),
                         "-out", dir.file("cert.pem")});
  ASSERT_EQ(cert.exit_code, 0) << "openssl (scripts/install-deps.sh test) could not make a certificate: "
                               << cert.output;
  auto server = Server::start(dir.path(), {"--log-format", "json", "--tls-cert", dir.file("cert.pem"), "--tls-key",
                                           dir.file("key.pem")});
  {
    RawConnection raw(server.port());
    raw.send("GET / HTTP/1.1\r\nHost: x\r\n\r\n");  // plaintext HTTP to a TLS port
    (void)raw.drain(std::chrono::milliseconds(2000));
  }
  std::string line;
  EXPECT_TRUE(eventually(
      [&] {
        for (const auto& l : lines_of(server.log())) {
          if (l.find("TLS handshake failed") != std::string::npos) line = l;
        }
        return !line.empty();
      },
      std::chrono::seconds(10)))
      << server.log();
  EXPECT_EQ(line.rfind(R"({"time":")", 0), 0u) << line;
  EXPECT_NE(line.find(R"("level":"warning")"), std::string::npos) << line;
  EXPECT_NE(line.find("does not report the peer address"), std::string::npos) << line;
  EXPECT_TRUE(list_robots(*stub_for(server)).error_code() == grpc::StatusCode::UNAVAILABLE) << "plaintext refused";
}

// ----- flags and the escaping itself -----

TEST(Hardening, NewFlagsAreValidatedAndNamed) {
  const auto parse = [](std::vector<std::string> args) {
    args.insert(args.begin(), "slithers-server");
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    return server::parse_config(static_cast<int>(argv.size()), argv.data());
  };
  const auto defaults = parse({});
  ASSERT_FALSE(defaults.exit) << defaults.message;
  EXPECT_EQ(defaults.config.log_format, "text");
  EXPECT_EQ(defaults.config.track_start_timeout_seconds, 5.0);
  EXPECT_EQ(defaults.config.track_idle_timeout_seconds, 60.0);
  EXPECT_EQ(defaults.config.max_inflight_bytes, 512u << 20);
  EXPECT_EQ(defaults.config.max_model_bytes, 1u << 20);
  EXPECT_EQ(defaults.config.max_models, 256);
  EXPECT_EQ(defaults.config.max_repository_bytes, 64u << 20);
  for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
           {"--log-format", "xml"},
           {"--track-start-timeout-seconds", "0"},
           {"--track-idle-timeout-seconds", "-1"},
           {"--max-model-bytes", "10"},
           {"--max-models", "-1"}}) {
    const auto p = parse({flag, value});
    EXPECT_TRUE(p.exit) << flag;
    EXPECT_NE(p.exit_code, 0) << flag;
    EXPECT_NE(p.message.find(flag), std::string::npos) << flag << ": " << p.message;
  }
  const auto repo = parse({"--max-model-bytes", "4096", "--max-repository-bytes", "2048"});
  EXPECT_NE(repo.message.find("--max-repository-bytes"), std::string::npos) << repo.message;
}

TEST(Hardening, LogSafeEscapesAndTruncates) {
  using server::log_safe;
  EXPECT_EQ(log_safe("plain name_1.2-x"), "plain name_1.2-x");
  EXPECT_EQ(log_safe("a\nb\r\t\x7f\\"), "a\\x0Ab\\x0D\\x09\\x7F\\\\");
  EXPECT_EQ(log_safe("caf\xC3\xA9"), "caf\xC3\xA9");                      // valid UTF-8 kept
  EXPECT_EQ(log_safe("\xC3\x28\xFF"), "\\xC3(\\xFF");                      // invalid bytes escaped
  EXPECT_EQ(log_safe("\xE2\x80\xA8\xE2\x80\xAE\xC2\x85"), "\\u{2028}\\u{202E}\\u{0085}");  // separators, bidi, NEL
  EXPECT_EQ(log_safe(std::string(1000, 'x'), 10), "xxxxxxxxxx...(truncated, 1000 bytes)");
  EXPECT_EQ(log_safe("\xC3\xA9\xC3\xA9", 3), "\xC3\xA9...(truncated, 4 bytes)");  // whole characters only
}

}  // namespace
}  // namespace slithers::fault
