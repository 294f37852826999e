// Bearer-token authorisation over gRPC: missing, malformed and unknown tokens are UNAUTHENTICATED,
// read tokens may not change models (PERMISSION_DENIED), write tokens may; --auth-scope all guards
// every slithers.v1 call but not health; nothing changes on a refused call.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <csignal>

#include <filesystem>

#include "grpc/health/v1/health.grpc.pb.h"
#include "security_support.hpp"
#include "slithers/convert/convert.hpp"

namespace slithers::testing {
namespace {

constexpr const char* kWriteToken = "w-0123456789abcdef-write";
constexpr const char* kReadToken = "r-0123456789abcdef-read";
const std::string kWrite = std::string("Bearer ") + kWriteToken;
const std::string kRead = std::string("Bearer ") + kReadToken;

class AuthTest : public ::testing::Test {
 protected:
  void SetUp() override { start("writes"); }

  void start(const std::string& scope, bool with_file = true, const std::string& env_token = {}) {
    server_.reset();
    models_ = dir_.file("models");
    tokens_ = dir_.file("tokens");
    write_file(tokens_, std::string("# test tokens\n\n") + kWriteToken + "\n" + kReadToken + " read\n", 0600);
    auto c = base_config(models_);
    if (with_file) c.auth_token_file = tokens_;
    c.auth_token = env_token;
    c.auth_scope = scope;
    server_ = start_server(c);
    ASSERT_NE(server_, nullptr);
    stub_ = plaintext_stub(server_->port());
  }

  std::vector<std::string> names() {
    v1::ListRobotsResponse r;
    const auto st = list_robots(*stub_, kWrite, &r);
    EXPECT_TRUE(st.ok()) << st.error_message();
    std::vector<std::string> out;
    for (const auto& x : r.robots()) out.push_back(x.name());
    return out;
  }

  TempDir dir_;
  std::string models_, tokens_;
  std::unique_ptr<server::Server> server_;
  std::unique_ptr<v1::PlannerService::Stub> stub_;
};

TEST_F(AuthTest, MissingTokenIsUnauthenticated) {
  const auto put = put_robot(*stub_, model_named("mine"), std::nullopt);
  EXPECT_EQ(put.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(contains(put.error_message(), "authorization: Bearer <token>")) << put.error_message();
  EXPECT_EQ(delete_robot(*stub_, "mine", std::nullopt).error_code(), grpc::StatusCode::UNAUTHENTICATED);
}

TEST_F(AuthTest, MalformedHeaderIsUnauthenticated) {
  for (const std::string& h : {std::string("Basic dXNlcjpwYXNz"), std::string("Bearer"), std::string("Bearer   "),
                               std::string(kWriteToken), std::string("Token ") + kWriteToken}) {
    const auto st = put_robot(*stub_, model_named("mine"), h);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAUTHENTICATED) << "header '" << h << "'";
    EXPECT_TRUE(contains(st.error_message(), "malformed")) << st.error_message();
    EXPECT_FALSE(contains(st.error_message(), kWriteToken)) << st.error_message();
  }
  // Two authorization entries.
  grpc::ClientContext ctx;
  ctx.AddMetadata("authorization", kWrite);
  ctx.AddMetadata("authorization", kWrite);
  v1::PutRobotRequest req;
  *req.mutable_model() = model_named("mine");
  v1::PutRobotResponse resp;
  EXPECT_EQ(stub_->PutRobot(&ctx, req, &resp).error_code(), grpc::StatusCode::UNAUTHENTICATED);
}

TEST_F(AuthTest, UnknownTokenIsUnauthenticatedAndNotEchoed) {
  const std::string secret = "Bearer sixteen-plus-chars-but-unknown";
  const auto st = put_robot(*stub_, model_named("mine"), secret);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(contains(st.error_message(), "invalid token")) << st.error_message();
  EXPECT_FALSE(contains(st.error_message(), "sixteen-plus")) << st.error_message();
  // A known token with one character changed, and a prefix of one.
  std::string near = kWrite;
  near.back() = near.back() == 'e' ? 'f' : 'e';
  EXPECT_EQ(put_robot(*stub_, model_named("mine"), near).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(put_robot(*stub_, model_named("mine"), kWrite.substr(0, kWrite.size() - 1)).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
}

TEST_F(AuthTest, ReadTokenMayNotChangeModels) {
  const auto put = put_robot(*stub_, model_named("mine"), kRead);
  EXPECT_EQ(put.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_TRUE(contains(put.error_message(), "write token")) << put.error_message();
  ASSERT_TRUE(put_robot(*stub_, model_named("mine"), kWrite).ok());
  EXPECT_EQ(delete_robot(*stub_, "mine", kRead).error_code(), grpc::StatusCode::PERMISSION_DENIED);
}

TEST_F(AuthTest, WriteTokenPutsAndDeletes) {
  const auto put = put_robot(*stub_, model_named("mine"), kWrite);
  ASSERT_TRUE(put.ok()) << put.error_message();
  EXPECT_TRUE(std::filesystem::exists(models_ + "/mine.json"));
  const auto del = delete_robot(*stub_, "mine", kWrite);
  ASSERT_TRUE(del.ok()) << del.error_message();
  EXPECT_FALSE(std::filesystem::exists(models_ + "/mine.json"));
}

TEST_F(AuthTest, NothingChangesOnRefusedCalls) {
  ASSERT_TRUE(put_robot(*stub_, model_named("kept"), kWrite).ok());
  const auto names_before = names();
  const auto files_before = snapshot(models_);
  ASSERT_EQ(files_before.count("kept.json"), 1u);
  auto changed = model_named("kept");
  changed.set_description("changed by a refused call");
  for (const std::optional<std::string>& h :
       {std::optional<std::string>(), std::optional<std::string>("Bearer nope-nope-nope-nope-nope"),
        std::optional<std::string>("garbage"), std::optional<std::string>(kRead)}) {
    EXPECT_FALSE(put_robot(*stub_, changed, h).ok());
    EXPECT_FALSE(put_robot(*stub_, model_named("new_one"), h).ok());
    EXPECT_FALSE(delete_robot(*stub_, "kept", h).ok());
  }
  EXPECT_EQ(names(), names_before);
  EXPECT_EQ(snapshot(models_), files_before);
  EXPECT_EQ(server_->models().get("kept")->model->description, model_named("kept").description());
}

TEST_F(AuthTest, WritesScopeLeavesReadsAndPlanningOpen) {
  EXPECT_TRUE(list_robots(*stub_, std::nullopt).ok());
  EXPECT_TRUE(list_robots(*stub_, std::string("garbage")).ok());
  const auto plan = short_plan(*stub_, std::nullopt);
  EXPECT_TRUE(plan.ok()) << plan.error_message();
}

TEST_F(AuthTest, AllScopeGuardsEverySlithersCallButNotHealth) {
  start("all");
  EXPECT_EQ(list_robots(*stub_, std::nullopt).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(list_robots(*stub_, std::string("Bearer unknown-token-0000000")).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(list_robots(*stub_, kRead).ok());
  EXPECT_TRUE(list_robots(*stub_, kWrite).ok());
  {
    grpc::ClientContext ctx;
    v1::GetRobotRequest req;
    req.set_name("husky_ur5e");
    v1::GetRobotResponse resp;
    EXPECT_EQ(stub_->GetRobot(&ctx, req, &resp).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  EXPECT_EQ(short_plan(*stub_, std::nullopt).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  const auto plan = short_plan(*stub_, kRead);
  EXPECT_TRUE(plan.ok()) << plan.error_message();
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    auto stream = stub_->Track(&ctx);
    v1::TrackRequest first;
    first.mutable_start()->set_robot_name("husky_ur5e");
    stream->Write(first);
    stream->WritesDone();
    v1::TrackResponse resp;
    while (stream->Read(&resp)) {
    }
    EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  EXPECT_EQ(put_robot(*stub_, model_named("mine"), kRead).error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_TRUE(put_robot(*stub_, model_named("mine"), kWrite).ok());
  // Health stays open for probes.
  auto health = grpc::health::v1::Health::NewStub(
      grpc::CreateChannel(address_of(*server_), grpc::InsecureChannelCredentials()));
  grpc::ClientContext ctx;
  grpc::health::v1::HealthCheckRequest req;
  grpc::health::v1::HealthCheckResponse resp;
  ASSERT_TRUE(health->Check(&ctx, req, &resp).ok());
  EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING);
}

TEST_F(AuthTest, EnvironmentTokenIsAWriteToken) {
  const std::string env = "env-token-0123456789-abc";
  start("writes", false, env);
  EXPECT_TRUE(put_robot(*stub_, model_named("mine"), "Bearer " + env).ok());
  EXPECT_EQ(put_robot(*stub_, model_named("mine"), kWrite).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  // Both sources together.
  start("writes", true, env);
  EXPECT_TRUE(put_robot(*stub_, model_named("mine"), "Bearer " + env).ok());
  EXPECT_TRUE(put_robot(*stub_, model_named("mine"), kWrite).ok());
  EXPECT_EQ(put_robot(*stub_, model_named("mine"), kRead).error_code(), grpc::StatusCode::PERMISSION_DENIED);
}

TEST_F(AuthTest, ClientLibrarySendsTheToken) {
  auto o = client_options_for(server_->port());
  o.token = kWriteToken;
  auto c = client::Client::connect(o);
  ASSERT_TRUE(c) << c.error().message;
  auto put = c->put_robot(**convert::model_from_proto(model_named("mine")));
  ASSERT_TRUE(put) << put.error().message;
  EXPECT_TRUE(put->created);
  o.token = kReadToken;
  auto ro = client::Client::connect(o);
  ASSERT_TRUE(ro);
  EXPECT_EQ(ro->delete_robot("mine").error().code, Code::kPermissionDenied);
  o.token.clear();
  auto anon = client::Client::connect(o);
  ASSERT_TRUE(anon);
  EXPECT_EQ(anon->delete_robot("mine").error().code, Code::kUnauthenticated);
  EXPECT_TRUE(anon->list_robots());
  EXPECT_TRUE(c->delete_robot("mine").ok());
}

TEST(AuthOpenTest, NoTokenConfiguredLeavesWritesOpen) {
  TempDir dir;
  auto s = start_server(base_config(dir.file("models")));
  ASSERT_NE(s, nullptr);
  auto stub = plaintext_stub(s->port());
  EXPECT_TRUE(put_robot(*stub, model_named("mine"), std::nullopt).ok());
  EXPECT_TRUE(delete_robot(*stub, "mine", std::string("anything")).ok());
}

// ----- start-up errors of the token configuration -----

std::string start_error(const server::ServerConfig& c) {
  auto s = server::Server::start(c);
  return s ? std::string() : s.error().message;
}

TEST(AuthStartTest, TokenFileErrorsNameTheFlagAndNeverTheToken) {
  TempDir dir;
  auto c = base_config();
  c.auth_token_file = dir.file("absent");
  auto e = start_error(c);
  EXPECT_TRUE(contains(e, "--auth-token-file") && contains(e, "cannot read")) << e;

  write_file(dir.file("short"), "# one short token\nshort-secret\n");
  c.auth_token_file = dir.file("short");
  e = start_error(c);
  EXPECT_TRUE(contains(e, "--auth-token-file") && contains(e, ":2:") && contains(e, "at least 16")) << e;
  EXPECT_FALSE(contains(e, "short-secret")) << e;

  write_file(dir.file("role"), std::string(kWriteToken) + " admin\n");
  c.auth_token_file = dir.file("role");
  e = start_error(c);
  EXPECT_TRUE(contains(e, "role must be 'read' or 'write'")) << e;
  EXPECT_FALSE(contains(e, kWriteToken)) << e;

  write_file(dir.file("empty"), "# nothing\n\n");
  c.auth_token_file = dir.file("empty");
  e = start_error(c);
  EXPECT_TRUE(contains(e, "--auth-token-file") && contains(e, "no token")) << e;
}

TEST(AuthStartTest, WorldReadableTokenFileStartsWithAWarning) {
  TempDir dir;
  write_file(dir.file("tokens"), std::string(kWriteToken) + "\n", 0644);
  // Through the binary, to see the warning in its log.
  auto s = ServerProcess::start("world-readable", dir.path(), {"--auth-token-file", dir.file("tokens")});
  EXPECT_TRUE(contains(s.log(), "world-readable")) << s.log();
  EXPECT_FALSE(contains(s.log(), kWriteToken)) << s.log();
  EXPECT_EQ(s.stop(SIGTERM), 0);
}

TEST(AuthStartTest, BinaryRefusesShortTokensAndTokenFlags) {
  TempDir dir;
  write_file(dir.file("short"), "tiny-token\n");
  auto r = run_process({SLITHERS_SERVER_BIN, "--listen", "127.0.0.1:0", "--auth-token-file", dir.file("short")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.out + r.err, "at least 16")) << r.out << r.err;
  EXPECT_FALSE(contains(r.out + r.err, "tiny-token")) << r.out << r.err;
  r = run_process({"/usr/bin/env", "SLITHERS_AUTH_TOKEN=tiny-token", SLITHERS_SERVER_BIN, "--listen", "127.0.0.1:0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "SLITHERS_AUTH_TOKEN") && contains(r.err, "at least 16")) << r.err;
  r = run_process({SLITHERS_SERVER_BIN, "--listen", "127.0.0.1:0", "--auth-token", kWriteToken});
  EXPECT_NE(r.exit_code, 0);  // no such flag: tokens never go on the command line
  r = run_process({SLITHERS_SERVER_BIN, "--listen", "127.0.0.1:0", "--auth-scope", "all"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--auth-scope")) << r.err;
}

TEST(AuthLogTest, RefusedCallsAreLoggedWithMethodPeerAndReasonButNotTheToken) {
  TempDir dir;
  write_file(dir.file("tokens"), std::string(kReadToken) + " read\n");
  auto s = ServerProcess::start("logged", dir.path(), {"--auth-token-file", dir.file("tokens")});
  auto stub = plaintext_stub(s.port());
  const std::string unknown = "unknown-secret-token-value-42";
  EXPECT_EQ(put_robot(*stub, model_named("mine"), "Bearer " + unknown).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(delete_robot(*stub, "husky_ur5e", kRead).error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(s.stop(SIGTERM), 0);
  const std::string log = s.log();
  EXPECT_TRUE(contains(log, "auth: refused PutRobot peer=ipv4:127.0.0.1:")) << log;
  EXPECT_TRUE(contains(log, "invalid token")) << log;
  EXPECT_TRUE(contains(log, "auth: refused DeleteRobot")) << log;
  EXPECT_TRUE(contains(log, "PERMISSION_DENIED")) << log;
  EXPECT_FALSE(contains(log, unknown)) << log;
  EXPECT_FALSE(contains(log, kReadToken)) << log;
}

TEST(AuthStartTest, NoTokenIsWarnedAtStart) {
  TempDir dir;
  auto s = ServerProcess::start("open", dir.path());
  EXPECT_TRUE(contains(s.log(), "no auth token configured")) << s.log();
  EXPECT_EQ(s.stop(SIGTERM), 0);
}

}  // namespace
}  // namespace slithers::testing
